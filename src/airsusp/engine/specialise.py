"""Each model's own copy of a compiled kernel: the engine written once, compiled per model.

The engine's compiled functions call a model only through the hook
templates of :mod:`airsusp.models.compiled` (``model_rhs``, ...). For a
model, :func:`for_model` copies a kernel and, recursively, every compiled
function it calls that reaches a hook: the copy is the same Python code
(same bytecode, same file) with its global names rebound - a callee to the
callee's copy, a hook template to the model's own functions and data
(:func:`~airsusp.models.compiled.model_bindings`). numba then compiles the
copy with the one model inlined where the template was. A function that
reaches no hook (dense output, the error norm, the tableau) is not copied:
one compiled version serves every model.

So a command on one model compiles no other model's code, and a new model
adds nothing to another model's compile. Each copy is cached on disk under its
model's name, keyed on what it compiles (:mod:`airsusp._numba_cache`).

Numba resolves a global at compile time from the function's ``__globals__``,
which is what makes the rebinding work; a call through a module attribute
(``module.function(...)``) would not be rebound, so the engine imports the
compiled functions it calls by name. A hook left unbound fails to compile
(:mod:`airsusp.models.compiled`), so a missed path cannot run a wrong model.

Calls between the copies are typed by value (:func:`typed_by_value`): numba
would otherwise compile a callee once more for each literal constant a
caller passes it (``derivative(..., MODE_ZERO)`` beside
``derivative(..., mode)``), twice or three times over for the largest
functions of the engine; the code is the same, so are the bits.
"""

from __future__ import annotations

import types as pytypes
from collections.abc import Callable

from numba import njit, types
from numba.core.dispatcher import Dispatcher

from airsusp._numba_cache import MODEL_ATTRIBUTE
from airsusp.models.compiled import HOOKS, model_bindings

__all__ = ["MODEL_ATTRIBUTE", "for_model", "python_copy", "reaches_model", "typed_by_value"]

_HOOK_FUNCTIONS = {hook.py_func for hook in HOOKS}
_reaches: dict[Callable, bool] = {}
_copies: dict[tuple, Dispatcher] = {}
_python_copies: dict[tuple[Callable, str], pytypes.FunctionType] = {}


def _names(code: pytypes.CodeType) -> set[str]:
    """Every global or attribute name a code object (and its nested code) uses."""
    names = set(code.co_names)
    for constant in code.co_consts:
        if isinstance(constant, pytypes.CodeType):
            names |= _names(constant)
    return names


def _python_function(target) -> Callable:
    return target.py_func if isinstance(target, Dispatcher) else target


def _callees(function: Callable) -> list[Dispatcher]:
    """The compiled functions ``function``'s code names as globals."""
    namespace = function.__globals__
    return [namespace[name] for name in sorted(_names(function.__code__))
            if isinstance(namespace.get(name), Dispatcher)]


def reaches_model(target) -> bool:
    """Whether a compiled function (or a Python function to compile) calls a model hook."""
    function = _python_function(target)
    if function in _HOOK_FUNCTIONS:
        return True
    if function not in _reaches:
        _reaches[function] = False  # a recursive call graph ends here
        _reaches[function] = any(reaches_model(callee) for callee in _callees(function))
    return _reaches[function]


def typed_by_value(dispatcher: Dispatcher) -> Dispatcher:
    """Make calls from compiled code type ``dispatcher``'s arguments by value, not literal.

    A caller passing the constant ``0`` where another passes an ``int64``
    would compile a second version of the callee, for ``Literal[int](0)``.
    (A function that needs a literal argument, to index a heterogeneous
    tuple with it, fails to compile with this: none of the engine's does.)
    """
    if getattr(dispatcher, "_airsusp_by_value", False) or dispatcher.targetoptions.get("inline"):
        return dispatcher
    by_literal = dispatcher.get_call_template

    def get_call_template(args, kws):
        return by_literal(tuple(types.unliteral(a) for a in args),
                          {k: types.unliteral(v) for k, v in kws.items()})

    dispatcher.get_call_template = get_call_template
    dispatcher._airsusp_by_value = True
    return dispatcher


def _options(target, options: dict | None) -> tuple[dict, list]:
    """numba options and explicit signatures to compile a copy with."""
    if not isinstance(target, Dispatcher):
        return dict(options or {}), []
    chosen = {key: value for key, value in target.targetoptions.items() if key != "nopython"}
    chosen["cache"] = target._cache.__class__.__name__ != "NullCache"
    if target.locals:
        chosen["locals"] = target.locals
    chosen.update(options or {})
    # A dispatcher made from explicit signatures compiles no others: keep them.
    signatures = [] if target._can_compile else list(target.nopython_signatures)
    return chosen, signatures


def for_model(target, model, options: dict | None = None, signature=None) -> Dispatcher:
    """The compiled function ``target`` specialised to one model.

    Parameters
    ----------
    target : numba dispatcher or Python function
        A compiled function of the engine, or a plain Python function to
        compile (then ``options`` gives its numba options).
    model : ModelSpec
        The model declaration (:data:`airsusp.models.MODELS`).
    options : dict, optional
        numba options (``cache``, ``parallel``, ``nogil``, ...), over the
        dispatcher's own.
    signature : numba signature, optional
        Compile eagerly for this signature only.

    Returns
    -------
    numba dispatcher
        The model's copy, made once per process; ``target`` itself when it
        reaches no model hook and ``options`` and ``signature`` are not given.
    """
    function = _python_function(target)
    key = (function, model.name, repr(options), repr(signature))
    if key in _copies:
        return _copies[key]
    if (isinstance(target, Dispatcher) and options is None and signature is None
            and not reaches_model(target)):
        return target
    copy = python_copy(function, model)
    chosen, signatures = _options(target, options)
    if signature is not None:
        signatures = [signature]
    dispatcher = njit(signatures, **chosen)(copy) if signatures else njit(**chosen)(copy)
    _copies[key] = typed_by_value(dispatcher)
    return dispatcher


def python_copy(target, model) -> pytypes.FunctionType:
    """The Python function of ``target``'s copy for one model (not compiled).

    Its global names are rebound: a compiled callee that reaches a model
    hook to that callee's copy (:func:`for_model`), a hook template to the
    model's functions and data. The copy carries :data:`MODEL_ATTRIBUTE`.
    """
    function = _python_function(target)
    key = (function, model.name)
    if key in _python_copies:
        return _python_copies[key]
    namespace = dict(function.__globals__)
    if function in _HOOK_FUNCTIONS:
        namespace.update(model_bindings(model))
    else:
        for name in _names(function.__code__):
            callee = namespace.get(name)
            if isinstance(callee, Dispatcher):
                namespace[name] = (for_model(callee, model) if reaches_model(callee)
                                   else typed_by_value(callee))
    copy = pytypes.FunctionType(function.__code__, namespace, function.__name__,
                                function.__defaults__, function.__closure__)
    for attribute in ("__module__", "__doc__", "__kwdefaults__"):
        setattr(copy, attribute, getattr(function, attribute))
    # A name of its own: numba names a function's machine code after its
    # qualified name and a per-process counter, so two models' copies compiled
    # in different processes (the parallel warm-up) could otherwise carry the
    # same symbol, and a process loading both from the cache would link one
    # model's callee into the other's kernel.
    copy.__qualname__ = f"{function.__qualname__}__{model.name}"
    setattr(copy, MODEL_ATTRIBUTE, model.name)
    _python_copies[key] = copy
    return copy
