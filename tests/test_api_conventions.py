"""The conventions of CONTRIBUTING.md that a reader of the code can check mechanically:
no module uses another module's private names, writers take the object before the
path, and code refers to no file outside the repository nor to the issue tracker."""

import ast
import inspect
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "skyline"
SOURCES = sorted(PACKAGE.rglob("*.py")) + sorted((REPO / "scripts").glob("*.py")) + sorted((REPO / "bench").glob("*.py"))



def _module_name(path):
    rel = path.relative_to(REPO).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _resolve(module, level, here, is_package):
    """Absolute name of ``from <level dots><module> import ...`` in module ``here``."""
    if not level:
        return module or ""
    package = here.split(".") if is_package else here.split(".")[:-1]
    base = package[: len(package) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def _is_skyline_module(name):
    parts = name.split(".")
    if parts[0] != "skyline":
        return False
    target = REPO.joinpath(*parts)
    return target.with_suffix(".py").is_file() or (target / "__init__.py").is_file()


def private_uses(path, here=None):
    """``module.name`` of every private name of another skyline module that ``path``
    (the module ``here``, by default the one its place in the repository names)
    imports or reads as an attribute."""
    here = here or _module_name(path)
    is_package = path.name == "__init__.py"
    tree = ast.parse(path.read_text(encoding="utf-8"))
    modules = {}  # local name -> skyline module it is bound to
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            source = _resolve(node.module, node.level, here, is_package)
            if not source.startswith("skyline"):
                continue
            for alias in node.names:
                full = f"{source}.{alias.name}"
                if _is_skyline_module(full):
                    modules[alias.asname or alias.name] = full
                elif alias.name.startswith("_") and not alias.name.startswith("__") and source != here:
                    found.add(full)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if _is_skyline_module(alias.name) and alias.asname:
                    modules[alias.asname] = alias.name
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
            chain, value = [], node.value
            while isinstance(value, ast.Attribute):
                chain.append(value.attr)
                value = value.value
            if isinstance(value, ast.Name):
                root = modules.get(value.id, value.id if value.id == "skyline" else None)
                if root is not None:
                    target = ".".join([root] + chain[::-1])
                    if _is_skyline_module(target) and target != here:
                        found.add(f"{target}.{node.attr}")
    return found


def test_private_name_scan_finds_what_it_must(tmp_path):
    """The scanner itself, on a constructed module of skyline.segment (else the test
    below could pass by finding nothing)."""
    probe = tmp_path / "probe.py"
    probe.write_text("from .masks import _hidden, rows_from_sky\nfrom ..edgeless import dcsi as d\n"
                     "from . import masks\nimport skyline.dp as dp\nx = d._is_cnn\ny = masks._other\n"
                     "z = d.mdcsi\nw = dp._dp_forward\nv = skyline.data.io._check\n")
    assert private_uses(probe, "skyline.segment.probe") == {
        "skyline.segment.masks._hidden", "skyline.edgeless.dcsi._is_cnn", "skyline.segment.masks._other",
        "skyline.dp._dp_forward", "skyline.data.io._check"}


def test_no_module_uses_another_modules_private_names():
    uses = {(p.relative_to(REPO).as_posix(), u) for p in SOURCES for u in private_uses(p)}
    assert uses == set()


@pytest.mark.parametrize("pattern", [r"\.\./shared", r"/work/", r"\bissues? #?\d+", r"\bthe issue\b"])
def test_no_outside_paths_or_tracker_references_in_code(pattern):
    hits = [f"{p.relative_to(REPO)}:{i}" for p in SOURCES
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
            if re.search(pattern, line, re.IGNORECASE)]
    assert hits == []


def test_writers_take_the_object_before_the_path():
    import importlib

    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "__main__.py":  # importing it runs the command
            continue
        name = _module_name(path)
        module = importlib.import_module(name)
        for fname, func in inspect.getmembers(module, inspect.isfunction):
            if func.__module__ != name or not re.match(r"(write|save)(_|$)", fname):
                continue
            params = list(inspect.signature(func).parameters)
            if not params or params[0] in ("path", "out", "dest", "filename"):
                bad.append(f"{name}.{fname}{tuple(params)}")
    assert bad == []
