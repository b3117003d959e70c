"""The import layers of ``skyline/`` (CONTRIBUTING.md, "Layers"), checked on the code's
own imports, those inside functions included:

- no cycle between modules, nor between first-level units (``skyline.data``,
  ``skyline.geoloc``, ``skyline.dp`` ...);
- the library never imports the reproduction, ``skyline.experiments``;
- ``skyline.data`` is the bottom layer: it imports nothing of skyline but itself and
  ``skyline.errors``.
"""

import ast
import graphlib
from collections import defaultdict
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "skyline"


def _module_name(path, root):
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def import_graph(root=PACKAGE):
    """``{module: {modules it imports}}`` over the package folder ``root``: every
    ``import`` and ``from ... import`` anywhere in a module (inside functions too),
    relative imports resolved; ``from pkg import name`` counts ``pkg.name`` when that is
    a module, else ``pkg``."""
    files = {_module_name(p, root): p for p in sorted(root.rglob("*.py"))}
    top = root.name

    def known(name):
        while name and name not in files:
            name = name.rpartition(".")[0]
        return name or None

    graph = {}
    for here, path in files.items():
        is_package = path.name == "__init__.py"
        out = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here.split(".") if is_package else here.split(".")[:-1]
                    base = base[: len(base) - (node.level - 1)]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                for a in node.names:
                    full = f"{source}.{a.name}"
                    targets.append(full if full in files else source)
            for t in targets:
                if t.split(".")[0] == top:
                    m = known(t)
                    if m is not None and m != here:
                        out.add(m)
        graph[here] = out
    return graph


def unit(module):
    """The first-level unit of a module: ``skyline.geoloc`` for ``skyline.geoloc.dem``,
    ``skyline.dp`` for itself; the package ``skyline`` for its ``__init__``."""
    return ".".join(module.split(".")[:2])


def cycles(graph):
    """The strongly connected components of more than one node of ``graph``, sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def unit_graph(graph):
    out = defaultdict(set)
    for a, targets in graph.items():
        for b in targets:
            ua, ub = unit(a), unit(b)
            if ua != ub and "skyline" not in (ua, ub):
                out[ua].add(ub)
    return dict(out)


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_no_module_cycles(graph):
    assert cycles(graph) == []


def test_no_cycles_between_first_level_units(graph):
    assert cycles(unit_graph(graph)) == []


def test_the_library_never_imports_the_reproduction(graph):
    wrong = sorted(
        f"{a} -> {b}"
        for a, bs in graph.items()
        for b in bs
        if not a.startswith("skyline.experiments") and b.startswith("skyline.experiments")
    )
    assert wrong == []


def test_data_is_the_bottom_layer(graph):
    wrong = sorted(
        f"{a} -> {b}"
        for a, bs in graph.items()
        if a.startswith("skyline.data")
        for b in bs
        if not (b.startswith("skyline.data") or b == "skyline.errors")
    )
    assert wrong == []


def test_layers_have_an_order(graph):
    """The first-level units sort into layers, each importing only those below it."""
    order = list(graphlib.TopologicalSorter(unit_graph(graph)).static_order())
    assert (
        order.index("skyline.data")
        < order.index("skyline.geoloc")
        < order.index("skyline.experiments")
    )


def test_the_checks_find_what_they_look_for(tmp_path):
    """A constructed package with a cycle inside a function, an upward import from its
    data layer and a library module importing its experiments: each check sees it."""
    pkg = tmp_path / "skyline"
    for sub in ("data", "geoloc", "experiments"):
        (pkg / sub).mkdir(parents=True)
        (pkg / sub / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "data" / "io.py").write_text("def f():\n    from skyline.geoloc import dem\n")
    (pkg / "geoloc" / "dem.py").write_text("from ..data import io\n")
    (pkg / "geoloc" / "search.py").write_text("import skyline.experiments.loops\n")
    (pkg / "experiments" / "loops.py").write_text("from skyline.geoloc.dem import x\n")
    g = import_graph(pkg)
    assert g["skyline.data.io"] == {"skyline.geoloc.dem"}
    assert g["skyline.geoloc.dem"] == {"skyline.data.io"}
    assert cycles(g) == [["skyline.data.io", "skyline.geoloc.dem"]]
    assert cycles(unit_graph(g)) == [["skyline.data", "skyline.experiments", "skyline.geoloc"]]
    assert "skyline.experiments.loops" in g["skyline.geoloc.search"]
