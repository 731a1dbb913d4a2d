"""The layers of aeroservo: a module imports only from its own layer or lower, and no import
cycles (top-level and function-level imports alike, relative ones resolved).

Layers, low to high (the data flow: a structure and its aerodynamics make a plant, analyses
and simulations take plants, models assemble them, studies run the models, figures and
reports show the studies, the command line drives them all):

=====  =======================================  ==============================================
level  packages                                 content
=====  =======================================  ==============================================
0      base: ``aeroservo/*.py``                 errors, input checks, BLAS threads, data files
1      structure                                FE model, modes, symmetry
2      aero                                     DLM, strip theory, splines, GAFs
3      rfa                                      rational function approximations
4      ase                                      state-space plants, the aircraft description
5      control, nonlinear, analysis             controllers, free-play simulation, flutter
6      io                                       files: TOML, model files, results
7      models                                   the example aircraft and sections
8      studies                                  flutter / trim / scenario studies of a model
9      plots                                    figures of results objects
10     validation, report                       validation cases, reports (may use plots)
11     cli                                      the command line
=====  =======================================  ==============================================

Packages of one level may import each other only in the directions :data:`SAME_LEVEL_ORDER`
allows, which must stay acyclic. Violations and cycles in code still being rewritten are listed
in :data:`KNOWN_VIOLATIONS` and :data:`KNOWN_CYCLES` (the goal is empty lists); an entry that
no longer occurs must be removed.
"""

from __future__ import annotations

import ast
import functools
from collections.abc import Iterable, Mapping
from pathlib import Path

ROOT = "aeroservo"
PACKAGE_DIR = Path(__file__).resolve().parents[1] / "src" / ROOT

#: layer of each top-level package of aeroservo (modules ``aeroservo/*.py``: level 0)
LEVELS: dict[str, int] = {
    "structure": 1,
    "aero": 2,
    "rfa": 3,
    "ase": 4,
    "control": 5,
    "nonlinear": 5,
    "analysis": 5,
    "io": 6,
    "models": 7,
    "studies": 8,
    "plots": 9,
    "validation": 10,
    "report": 10,
    "cli": 11,
}
BASE = "base"

#: imports allowed between packages of the same level, as (importer, imported); must stay
#: acyclic. analysis may use nonlinear (the harmonic balance of analysis.harmonic is built on
#: the piecewise-linear elements and their describing functions); nonlinear never imports
#: analysis; control imports neither, nor do validation and report import each other.
SAME_LEVEL_ORDER: frozenset[tuple[str, str]] = frozenset({("analysis", "nonlinear")})

#: "module -> imported module" of layer violations in code other engineers are rewriting
KNOWN_VIOLATIONS: frozenset[str] = frozenset({
})

#: import cycles (sorted module lists, joined by " <-> ") of code still being rewritten
KNOWN_CYCLES: frozenset[str] = frozenset({
})


# --------------------------------------------------------------------------------------------
# the module graph


def module_files(package_dir: Path = PACKAGE_DIR) -> dict[str, Path]:
    """Dotted module name -> file, for every ``.py`` of the package (``__init__`` files give the
    package's own name)."""
    out = {}
    for path in sorted(package_dir.rglob("*.py")):
        rel = path.relative_to(package_dir.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts.pop()
        if "__pycache__" in parts:
            continue
        out[".".join(parts)] = path
    return out


def _resolve_relative(module: str, is_package: bool, level: int, name: str | None) -> str:
    base = module.split(".") if is_package else module.split(".")[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join([*base, name] if name else base)


def _statements(body: list[ast.stmt]) -> Iterable[ast.stmt]:
    """Every statement, nested ones included (function and class bodies, branches, handlers,
    match cases): imports are statements, so expressions need not be walked."""
    for node in body:
        yield node
        for field in ("body", "orelse", "finalbody", "handlers", "cases"):
            sub = getattr(node, field, None)
            if isinstance(sub, list):
                yield from _statements(sub)


def imports_of(module: str, path: Path, known: Iterable[str]) -> set[str]:
    """The aeroservo modules ``module`` imports anywhere in its source (top level, functions,
    ``TYPE_CHECKING`` blocks): ``from p import name`` counts as importing ``p.name`` when that
    is a module, else ``p``."""
    known = set(known)
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    found: set[str] = set()
    for node in _statements(tree.body):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = _resolve_relative(module, is_package, node.level, node.module)
            else:
                base = node.module or ""
            names = []
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                names.append(sub if sub in known else base)
        else:
            continue
        for name in names:
            if name != ROOT and not name.startswith(ROOT + "."):
                continue
            # the longest known module that the dotted name starts with
            parts = name.split(".")
            while parts and ".".join(parts) not in known:
                parts.pop()
            if parts:
                found.add(".".join(parts))
    found.discard(module)
    return found


def import_graph(package_dir: Path = PACKAGE_DIR) -> dict[str, set[str]]:
    """Module -> the aeroservo modules it imports."""
    files = module_files(package_dir)
    return {m: imports_of(m, p, files) for m, p in files.items()}


@functools.cache
def _package_graph() -> dict[str, frozenset[str]]:
    """:func:`import_graph` of aeroservo, parsed once per session."""
    return {m: frozenset(i) for m, i in import_graph().items()}


def package_of(module: str) -> str:
    """Top-level package of a module (``base`` for ``aeroservo`` and ``aeroservo/*.py``)."""
    parts = module.split(".")
    if len(parts) == 1:
        return BASE
    if parts[1] in LEVELS:
        return parts[1]
    return BASE


def level_of(module: str) -> int:
    pkg = package_of(module)
    return 0 if pkg == BASE else LEVELS[pkg]


def layer_violations(graph: Mapping[str, Iterable[str]]) -> list[str]:
    """``"a -> b (layer x above layer y)"`` for every import of a higher layer, or of a same-level
    package in a direction :data:`SAME_LEVEL_ORDER` does not allow."""
    out = []
    for mod in sorted(graph):
        for imp in sorted(graph[mod]):
            pa, pb = package_of(mod), package_of(imp)
            la, lb = level_of(mod), level_of(imp)
            if lb > la:
                out.append(f"{mod} -> {imp} (layer {pb} above layer {pa})")
            elif lb == la and pa != pb and (pa, pb) not in SAME_LEVEL_ORDER:
                out.append(f"{mod} -> {imp} (layer {pb} beside layer {pa}: same level, "
                           f"not in SAME_LEVEL_ORDER)")
    return out


def cycles(graph: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        # iterative DFS (deep import chains would exceed the recursion limit)
        work = [(v, iter(sorted(graph.get(v, ()))))]
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        while work:
            node, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                    break
                if w in on_stack:
                    low[node] = min(low[node], index[w])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == node:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def _key(violation: str) -> str:
    return violation.split(" (", 1)[0]


# --------------------------------------------------------------------------------------------
# tests


def test_same_level_order_is_acyclic() -> None:
    pairs = set(SAME_LEVEL_ORDER)
    for a, b in pairs:
        assert LEVELS[a] == LEVELS[b], f"SAME_LEVEL_ORDER {a} -> {b}: not one level"
        assert (b, a) not in pairs, f"SAME_LEVEL_ORDER: {a} and {b} import each other"
    graph = {a: {b for x, b in pairs if x == a} for a, _ in pairs}
    assert not cycles(graph), f"SAME_LEVEL_ORDER has a cycle: {cycles(graph)}"


def test_every_package_has_a_layer() -> None:
    files = module_files()
    unknown = sorted({m.split(".")[1] for m in files
                      if "." in m and m.split(".")[1] not in LEVELS
                      and not (PACKAGE_DIR / f"{m.split('.')[1]}.py").is_file()})
    assert not unknown, f"packages without a layer in LEVELS: {unknown}"


def test_modules_import_only_their_layer_or_lower() -> None:
    found = layer_violations(_package_graph())
    new = [v for v in found if _key(v) not in KNOWN_VIOLATIONS]
    stale = sorted(KNOWN_VIOLATIONS - {_key(v) for v in found})
    for v in new:
        print(v)
    assert not new, "layer violations:\n" + "\n".join(new)
    assert not stale, ("KNOWN_VIOLATIONS entries that no longer occur (remove them):\n"
                       + "\n".join(stale))


def test_no_import_cycles() -> None:
    found = [" <-> ".join(c) for c in cycles(_package_graph())]
    new = [c for c in found if c not in KNOWN_CYCLES]
    stale = sorted(KNOWN_CYCLES - set(found))
    for c in new:
        print(c)
    assert not new, "import cycles (function-level imports count):\n" + "\n".join(new)
    assert not stale, "KNOWN_CYCLES entries that no longer occur (remove them):\n" + "\n".join(
        stale)


def test_the_checker_sees_imports_of_every_kind(tmp_path) -> None:
    pkg = tmp_path / ROOT
    (pkg / "structure").mkdir(parents=True)
    (pkg / "cli").mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "errors.py").write_text("")
    (pkg / "cli" / "__init__.py").write_text("")
    (pkg / "structure" / "__init__.py").write_text("from . import model\n")
    (pkg / "structure" / "model.py").write_text(
        "from ..errors import X\n"
        "def f():\n"
        "    from aeroservo.cli import main\n"
        "    import aeroservo.structure\n")
    graph = import_graph(pkg)
    assert graph["aeroservo.structure"] == {"aeroservo.structure.model"}
    assert graph["aeroservo.structure.model"] == {"aeroservo.errors", "aeroservo.cli",
                                                  "aeroservo.structure"}
    assert layer_violations(graph) == [
        "aeroservo.structure.model -> aeroservo.cli (layer cli above layer structure)"]
    assert cycles(graph) == [["aeroservo.structure", "aeroservo.structure.model"]]
