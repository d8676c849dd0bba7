"""Where numba keeps airsusp's compiled kernels: keyed on what each compiles, healing itself.

numba's own ``cache=True`` keys a function's cache on its source file's
time stamp. That is both too strict (a comment anywhere in the file
recompiles every function of it) and too loose (a kernel that inlines a
function of another file is loaded stale after that file changed). Here
each cached function is keyed instead on a digest of what it compiles
(:func:`compiled_digest`): its bytecode and constants, and recursively
those of every compiled function and the value of every global it uses -
for a model's copy of a kernel (:mod:`airsusp.engine.specialise`), that
model's functions. Editing the CLI, the report, a docstring or a Python
analysis recompiles nothing; editing one model recompiles that model's
kernels only. Upgrading numba or Python, or another CPU, starts fresh
entries as numba always does (its index records its version and the
target machine).

The folder is ``$NUMBA_CACHE_DIR`` if set, else ``~/.cache/airsusp`` (or
the system's temporary folder if neither exists nor can be made); entries
go to ``<folder>/kernels/<model or shared>/<package folder>/``, relative
to the package, so a cache built in one installation serves another of
the same sources (a prebuilt cache in a container image or on a cluster
node: docs/performance.md).

Two faults of numba's own cache are handled here, for airsusp's kernels only:

* A corrupt entry (a truncated file: ``EOFError``; random bytes:
  ``UnpicklingError``) is reported in one line on stderr, deleted (or
  bypassed when the folder is read-only) and the kernel recompiled; the run
  succeeds.
* A read-only folder holding a pre-built cache (a shared installation, a
  container image) is used as it is: numba's locator refuses any folder it
  cannot write to; airsusp's accepts a readable one, and a kernel that is not
  in it is compiled in memory without trying to save it.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import re
import sys
import tempfile
import types
from pathlib import Path

import numba
import numba.core.dispatcher
import numpy as np
from numba.core import caching

__all__ = ["MODEL_ATTRIBUTE", "cache_directory", "compiled_digest"]

_PACKAGE = Path(__file__).resolve().parent

#: What a damaged cache file raises when numba unpickles it.
_CORRUPT = (EOFError, ValueError, TypeError, AttributeError, ImportError, IndexError,
            KeyError, MemoryError, OverflowError, pickle.UnpicklingError)

_notices: set[str] = set()


def _notice(kind: str, text: str) -> None:
    """One line on stderr, once per kind and process."""
    if kind not in _notices:
        _notices.add(kind)
        print(f"airsusp: {text}", file=sys.stderr)


#: Attribute a model's copy of a kernel carries: the model's name
#: (:mod:`airsusp.engine.specialise`); its cache entries are filed under it.
MODEL_ATTRIBUTE = "__airsusp_model__"

_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")
_digests: dict[object, str] = {}


def _code_names(code: types.CodeType) -> list[str]:
    names = set(code.co_names)
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            names.update(_code_names(constant))
    return sorted(names)


def _code_text(code: types.CodeType, docstring: str | None) -> list[bytes]:
    """What a code object compiles to: bytecode, names and constants (not its docstring)."""
    parts = [code.co_code, repr((code.co_argcount, code.co_kwonlyargcount, code.co_varnames,
                                 code.co_names, code.co_freevars)).encode()]
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            parts.extend(_code_text(constant, None))
        elif not (docstring is not None and constant is docstring):
            parts.append(_constant_text(constant).encode())
    return parts


def _constant_text(value) -> str:
    """repr of a constant, with sets sorted (string hashes differ between processes)."""
    if isinstance(value, frozenset | set):
        return "{" + ", ".join(sorted(_constant_text(item) for item in value)) + "}"
    if isinstance(value, tuple):
        return "(" + ", ".join(_constant_text(item) for item in value) + ")"
    return _ADDRESS.sub("", repr(value))


def _value_digest(value, names: list[str], module_depth: int = 0) -> str:
    """A digest of a global a compiled function reads (numba freezes it at compile time)."""
    if isinstance(value, numba.core.dispatcher.Dispatcher):
        options = repr(sorted(value.targetoptions.items())).encode()
        return hashlib.sha256(options + compiled_digest(value.py_func).encode()).hexdigest()
    if isinstance(value, types.FunctionType):
        if (value.__module__ or "").startswith("airsusp"):
            return compiled_digest(value)
        return f"{value.__module__}.{value.__qualname__}"
    if isinstance(value, types.ModuleType):
        if not value.__name__.startswith("airsusp") or module_depth:
            return value.__name__
        # Only the attributes the code names (``L.PACKED_SIZE``) are compiled in.
        return hashlib.sha256(repr([(name, _value_digest(value.__dict__[name], names, 1))
                                    for name in names if name in value.__dict__]
                                   ).encode()).hexdigest()
    if isinstance(value, np.ndarray):
        return hashlib.sha256(repr((value.dtype.str, value.shape)).encode()
                              + np.ascontiguousarray(value).tobytes()).hexdigest()
    if isinstance(value, tuple):
        return repr(tuple(_value_digest(item, names, module_depth) for item in value))
    return _constant_text(value)


def compiled_digest(function: types.FunctionType) -> str:
    """A digest of everything numba compiles into ``function``.

    The function's bytecode and constants (its docstring and line numbers
    left out), the values of its closure cells, and the digest of every
    global it names: recursively for airsusp's compiled and Python
    functions, by value for arrays and numbers, by the attributes it names
    for an airsusp module. Two functions with equal digests compile to the
    same machine code (for the same numba, Python and CPU).
    """
    if function in _digests:
        return _digests[function]
    _digests[function] = f"cycle:{function.__module__}.{function.__qualname__}"
    code = function.__code__
    names = _code_names(code)
    digest = hashlib.sha256()
    digest.update(f"{function.__module__}.{function.__qualname__}".encode())
    for part in _code_text(code, function.__doc__):
        digest.update(part)
    for cell in function.__closure__ or ():
        digest.update(_value_digest(cell.cell_contents, names).encode())
    namespace = function.__globals__
    for name in names:
        if name in namespace:
            digest.update(f"{name}={_value_digest(namespace[name], names)}".encode())
    _digests[function] = digest.hexdigest()
    return _digests[function]


class _LazyStamp:
    """A function's digest, computed when numba first compares or saves it.

    numba takes the stamp when a function is decorated, before the module's
    later functions (its callees) exist; the digest must see them.
    """

    def __init__(self, function: types.FunctionType) -> None:
        self._function = function

    def value(self) -> str:
        return compiled_digest(self._function)

    def __eq__(self, other) -> bool:
        return self.value() == (other.value() if isinstance(other, _LazyStamp) else other)

    def __ne__(self, other) -> bool:
        return not self == other

    def __hash__(self) -> int:
        return hash(self.value())

    def __reduce__(self):
        return (str, (self.value(),))


def _readable_folder(folder: Path) -> bool:
    return folder.is_dir() and os.access(folder, os.R_OK | os.X_OK)


def cache_directory() -> Path:
    """The numba cache folder of airsusp's kernels (entries keyed on what they compile).

    A folder that exists and can be read is used even if it cannot be written
    (a pre-built, read-only cache); one that does not exist is made, else a
    folder under the system's temporary folder is used.
    """
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path.home() / ".cache" / "airsusp")
    folder = Path(base) / "kernels"
    if _readable_folder(folder):
        return folder
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        folder = Path(tempfile.gettempdir()) / "airsusp-numba" / folder.name
        folder.mkdir(parents=True, exist_ok=True)
    return folder


def _discard(path: str, error: BaseException) -> None:
    """Delete a corrupt cache file (or leave it, in a read-only folder), with a notice."""
    try:
        os.unlink(path)
        action = "deleted"
    except OSError:
        action = "bypassed (read-only)"
    _notice("corrupt", f"compiled-kernel cache file {Path(path).name} is corrupt "
                       f"({type(error).__name__}): {action}, recompiling")


class _HealingCacheFile(caching.IndexDataCacheFile):
    """numba's index/data cache file, tolerant of corrupt files and read-only folders."""

    def _load_index(self):
        try:
            return super()._load_index()
        except _CORRUPT as error:
            _discard(self._index_path, error)
            return {}
        except OSError:
            return {}

    def _load_data(self, name):
        try:
            return super()._load_data(name)
        except _CORRUPT as error:
            _discard(self._data_path(name), error)
            raise OSError("corrupt cache data") from error  # numba's load() -> a miss

    def save(self, key, data):
        try:
            super().save(key, data)
        except OSError as error:
            _notice("save", f"cannot save compiled kernels in {self._cache_path} "
                            f"({error.strerror or error}): compiled for this run only")


class _AirsuspLocator(caching.UserProvidedCacheLocator):
    """The cache folder and key of airsusp's kernels.

    Entries of a model's copy of a kernel go under the model's name, the
    others under ``shared``, in the package's own folder layout; the key is
    :func:`compiled_digest`, not the source file's time stamp; the
    disambiguator is the model's name, not the line number (a line added
    above a function keeps its entries). A readable, read-only folder is used.
    """

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._py_func = py_func
        self._lineno = py_func.__code__.co_firstlineno
        self._model = getattr(py_func, MODEL_ATTRIBUTE, None)
        relative = Path(py_file).resolve().relative_to(_PACKAGE).parent
        self._cache_path = os.path.join(numba.config.CACHE_DIR, self._model or "shared",
                                        *relative.parts)

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            Path(py_file).resolve().relative_to(_PACKAGE)
        except (ValueError, OSError):
            return None
        if not numba.config.CACHE_DIR:
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self

    def get_source_stamp(self):
        return _LazyStamp(self._py_func)

    def get_disambiguator(self):
        return self._model or "any"

    def ensure_cache_path(self):
        """Make the folder (if it can be made); a readable, read-only one is accepted."""
        try:
            super().ensure_cache_path()
        except OSError:
            if not _readable_folder(Path(self.get_cache_path())):
                raise


caching.IndexDataCacheFile = _HealingCacheFile
if _AirsuspLocator not in caching.CacheImpl._locator_classes:
    caching.CacheImpl._locator_classes.insert(0, _AirsuspLocator)

numba.config.CACHE_DIR = str(cache_directory())
