"""The package's layers (issue 24): each module imports only from its own layer or below,
and the import graph has no cycle.

The layers, lowest first (:data:`LAYERS`, the first pattern that matches a module wins):

0. ``foundation`` - what everything else is written in: ``errors``, ``_lazy``,
   ``_numba_cache``, ``_parameter_checks``, ``_version``, ``tomlfile``, ``sizes``,
   ``geometry``, ``physics/*`` and the parameter sets: ``quarter_params`` (the quarter
   car's), ``vehicle_params`` (the half car's, built on it) and ``params`` (either kind:
   presets, files, overrides; re-exports ``quarter_params``).
1. ``models`` - ``models/*``: the declared models, their compiled right-hand sides
   and the half car's linear model (with the linearisation primitives it is built
   from, ``models/linearisation.py``).
2. ``inputs`` - what a run is made of besides a model, and what reads a model's
   declaration without running it: ``control`` (valve laws), ``actuation``,
   ``excitation``, ``roads``, ``plausibility`` (it reads the valve laws and the
   excitations), ``units`` (the state units from the models' declarations) and
   ``result`` (what a run returns). No model imports any of them.
3. ``engine`` - ``engine/*``: the integrators, and ``simulation`` (:func:`airsusp.simulate`,
   one run: it imports only the engine and below, and the analysis runs it).
4. ``analysis`` - ``analysis/*``: what is computed from runs or from the linear model.
5. ``applications`` - ``studies/*``, ``report/*``, ``plotting``, ``plotting_atlas``,
   ``results_folder``.
6. ``cli`` - ``cli/*`` and ``__main__``.
7. ``package`` - ``airsusp/__init__.py``: the public names (lazy) and what it wires up
   (the plausibility warnings of a new parameter set, :mod:`airsusp._parameter_checks`).

A subpackage's ``__init__`` is in its subpackage's layer. Every ``import`` counts: at
module level, under ``if TYPE_CHECKING:``, and inside a function body (a deferred import
is an edge of the graph all the same). ``from airsusp.a import b`` is an edge to the
module ``airsusp.a.b`` when there is one, else to ``airsusp.a``.

The cycles are the strongly connected components of that graph; the two inside
``engine/`` that this change could not break (:data:`KNOWN_CYCLES`) are listed, and
the test fails if they grow, if another appears, or once one is gone (take it off).
"""

from __future__ import annotations

import ast
import importlib.util
from collections import defaultdict
from fnmatch import fnmatchcase
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "airsusp"

#: (layer, module patterns), lowest first.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("foundation", ("airsusp.errors", "airsusp._lazy", "airsusp._numba_cache",
                    "airsusp._parameter_checks", "airsusp._version", "airsusp.tomlfile",
                    "airsusp.sizes", "airsusp.geometry", "airsusp.physics", "airsusp.physics.*",
                    "airsusp.quarter_params", "airsusp.vehicle_params", "airsusp.params")),
    ("models", ("airsusp.models", "airsusp.models.*")),
    ("inputs", ("airsusp.control", "airsusp.actuation", "airsusp.excitation", "airsusp.roads",
                "airsusp.plausibility", "airsusp.units", "airsusp.result")),
    ("engine", ("airsusp.engine", "airsusp.engine.*", "airsusp.simulation")),
    ("analysis", ("airsusp.analysis", "airsusp.analysis.*")),
    ("applications", ("airsusp.studies", "airsusp.studies.*", "airsusp.report",
                      "airsusp.report.*", "airsusp.plotting", "airsusp.plotting_atlas",
                      "airsusp.results_folder", "airsusp.system")),
    ("cli", ("airsusp.cli", "airsusp.cli.*", "airsusp.__main__")),
    ("package", ("airsusp",)),
)
#: Cycles left to break, each inside one layer, by modules this test's author may not
#: edit (src/airsusp/engine/*.py has its own owner): a deferred import back into the
#: module that imports it. The test fails on any other cycle, and on one of these
#: growing; remove an entry once its cycle is broken (the test then says so).
KNOWN_CYCLES: tuple[frozenset[str], ...] = (
    # batch_time imports reference at module level; a method of reference's
    # run (``result``) imports batch_time's channel_extras in its body.
    frozenset({"airsusp.engine.batch_time", "airsusp.engine.reference"}),
    # batch's _compiled imports warmup in its body; warmup imports batch in three
    # function bodies (compile_part, _part_functions, _prepare_batch).
    frozenset({"airsusp.engine.batch", "airsusp.engine.warmup"}),
)
LAYER_NAMES = [name for name, _ in LAYERS]


def _modules() -> dict[str, tuple[Path, bool]]:
    """``{module name: (path, is a package)}`` of every module of src/airsusp."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        package = parts[-1] == "__init__"
        found[".".join(parts[:-1] if package else parts)] = (path, package)
    return found


MODULES = _modules()


def layer_of(module: str) -> int:
    for index, (_, patterns) in enumerate(LAYERS):
        if any(fnmatchcase(module, pattern) for pattern in patterns):
            return index
    raise AssertionError(f"{module} is in no layer: add it to LAYERS in tests/test_layers.py")


def _known(name: str) -> str:
    """The module ``name`` is, or the innermost package or module that holds it."""
    while name not in MODULES:
        name = name.rpartition(".")[0]
    return name


def imports(module: str) -> list[tuple[str, int, str]]:
    """``(imported airsusp module, line, "module" or "function")`` of every import in ``module``."""
    path, package = MODULES[module]
    tree = ast.parse(path.read_text("utf-8"))
    in_function = {id(node) for function in ast.walk(tree)
                   if isinstance(function, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)
                   for node in ast.walk(function)}
    found = []
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            anchor = module if package else module.rpartition(".")[0]
            base = (importlib.util.resolve_name("." * node.level + (node.module or ""), anchor)
                    if node.level else node.module or "")
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base
                       for alias in node.names]
        where = "function" if id(node) in in_function else "module"
        for target in targets:
            if target.partition(".")[0] == "airsusp" and _known(target) != module:
                found.append((_known(target), node.lineno, where))
    return found


def _graph() -> dict[str, dict[str, list[tuple[int, str]]]]:
    """``{importer: {imported: [(line, where), ...]}}`` over every module."""
    graph: dict[str, dict[str, list[tuple[int, str]]]] = {}
    for module in MODULES:
        edges: dict[str, list[tuple[int, str]]] = defaultdict(list)
        for target, line, where in imports(module):
            edges[target].append((line, where))
        graph[module] = dict(edges)
    return graph


def strongly_connected_components(graph: dict[str, dict]) -> list[list[str]]:
    """Tarjan's algorithm, iterative: the components of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(graph[root]))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, successors = work[-1]
            for successor in successors:
                if successor not in index:
                    index[successor] = low[successor] = len(index)
                    stack.append(successor)
                    on_stack.add(successor)
                    work.append((successor, iter(graph[successor])))
                    break
                if successor in on_stack:
                    low[node] = min(low[node], index[successor])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        components.append(sorted(component))
    return components


def _edge(importer: str, imported: str, where: list[tuple[int, str]]) -> str:
    lines = ", ".join(f"line {line} ({kind})" for line, kind in sorted(set(where)))
    return f"{importer} -> {imported}: {lines}"


def test_every_module_is_in_a_layer():
    for module in MODULES:
        layer_of(module)


def test_no_module_imports_from_a_higher_layer():
    upward = [
        f"{_edge(importer, imported, where)} [{LAYER_NAMES[layer_of(importer)]} imports "
        f"{LAYER_NAMES[layer_of(imported)]}]"
        for importer, edges in _graph().items() for imported, where in edges.items()
        if layer_of(imported) > layer_of(importer)]
    assert not upward, f"{len(upward)} imports from a higher layer:\n" + "\n".join(upward)


def test_the_import_graph_has_no_cycle():
    graph = _graph()
    components = [c for c in strongly_connected_components(graph)
                  if frozenset(c) not in KNOWN_CYCLES]
    lines = []
    for component in components:
        members = set(component)
        lines.append(f"cycle of {len(component)} modules: {', '.join(component)}")
        lines += [f"    {_edge(importer, imported, where)}" for importer in component
                  for imported, where in graph[importer].items() if imported in members]
    assert not components, f"{len(components)} import cycles:\n" + "\n".join(lines)


def test_the_known_cycles_are_still_there():
    # A known cycle that is broken is taken off KNOWN_CYCLES, so that it cannot return.
    found = {frozenset(c) for c in strongly_connected_components(_graph())}
    assert not set(KNOWN_CYCLES) - found, (
        "broken, remove from KNOWN_CYCLES: " + "; ".join(
            ", ".join(sorted(c)) for c in set(KNOWN_CYCLES) - found))


def test_the_walk_sees_deferred_and_relative_imports():
    # The test's own machinery: a function-level import is an edge, and a package's
    # own submodules resolve (airsusp.models -> airsusp.models.registry).
    assert "airsusp.models.registry" in {target for target, _, _ in imports("airsusp.models")}
    assert any(where == "function" for module in MODULES
               for _, _, where in imports(module))
    assert strongly_connected_components({"a": {"b": []}, "b": {"a": []}, "c": {}}) == [
        ["a", "b"]]
