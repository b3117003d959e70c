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
SOURCES = (
    sorted(PACKAGE.rglob("*.py"))
    + sorted((REPO / "scripts").glob("*.py"))
    + sorted((REPO / "bench").glob("*.py"))
)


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
                elif (
                    alias.name.startswith("_")
                    and not alias.name.startswith("__")
                    and source != here
                ):
                    found.add(full)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if _is_skyline_module(alias.name) and alias.asname:
                    modules[alias.asname] = alias.name
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
        ):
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
    probe.write_text(
        "from ..data.masks import _hidden, rows_from_sky\nfrom ..edgeless import dcsi as d\n"
        "from ..data import masks\nimport skyline.dp as dp\nx = d._is_cnn\ny = masks._other\n"
        "z = d.mdcsi\nw = dp._dp_forward\nv = skyline.data.io._check\n"
    )
    assert private_uses(probe, "skyline.segment.probe") == {
        "skyline.data.masks._hidden",
        "skyline.edgeless.dcsi._is_cnn",
        "skyline.data.masks._other",
        "skyline.dp._dp_forward",
        "skyline.data.io._check",
    }


def test_no_module_uses_another_modules_private_names():
    uses = {(p.relative_to(REPO).as_posix(), u) for p in SOURCES for u in private_uses(p)}
    assert uses == set()


@pytest.mark.parametrize(
    "pattern", [r"\.\./shared", r"/work/", r"\bissues? #?\d+", r"\bthe issue\b"]
)
def test_no_outside_paths_or_tracker_references_in_code(pattern):
    hits = [
        f"{p.relative_to(REPO)}:{i}"
        for p in SOURCES
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if re.search(pattern, line, re.IGNORECASE)
    ]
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


# --------------------------------------------------------------------------- numpydoc
#: Where the public API is held to numpydoc docstrings: the whole library.
NUMPYDOC_CHECKED = ("skyline/",)

_SECTION = re.compile(r"^[ \t]*([A-Z][A-Za-z ]+)[ \t]*\n[ \t]*-{3,}[ \t]*$", re.M)


def _sections(doc):
    """Section title -> its text, of a numpydoc docstring."""
    heads = list(_SECTION.finditer(doc))
    return {
        m.group(1).strip(): doc[m.end() : heads[k + 1].start() if k + 1 < len(heads) else len(doc)]
        for k, m in enumerate(heads)
    }


def _arguments(fn):
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    names += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
    return [n for n in names if n not in ("self", "cls")]


def _returns_value(fn):
    """Whether ``fn`` itself (not a function nested in it) returns a value or yields."""
    todo, found = list(fn.body), False
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        if (
            isinstance(node, ast.Return)
            and node.value is not None
            and not (isinstance(node.value, ast.Constant) and node.value.value is None)
        ):
            found = True
        if isinstance(node, (ast.Yield, ast.YieldFrom)):
            found = True
        todo.extend(ast.iter_child_nodes(node))
    return found


def _public_api(tree):
    """``(qualified name, node)`` of the public functions, classes and methods of a module
    (properties are documented by their one-line docstring)."""
    for node in tree.body:
        if isinstance(
            node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)
        ) and not node.name.startswith("_"):
            yield node.name, node
            if isinstance(node, ast.ClassDef):
                for m in node.body:
                    if (
                        isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef))
                        and not m.name.startswith("_")
                        and not any(
                            isinstance(d, ast.Name)
                            and d.id in ("property", "cached_property")
                            or isinstance(d, ast.Attribute)
                            and d.attr in ("setter", "cached_property")
                            for d in m.decorator_list
                        )
                    ):
                        yield f"{node.name}.{m.name}", m


def numpydoc_gaps(source):
    """What the public API of a module's ``source`` lacks of a numpydoc docstring: a
    docstring; for a function or method, a ``Parameters`` section naming every argument
    (other than ``self`` / ``cls``) when it takes any, and a ``Returns`` (or
    ``Yields``) section when it returns a value. A list of ``"name: what"``."""
    gaps = []
    for name, node in _public_api(ast.parse(source)):
        doc = ast.get_docstring(node)
        if not doc:
            gaps.append(f"{name}: no docstring")
            continue
        if isinstance(node, ast.ClassDef):
            continue
        sections = _sections(doc)
        args = _arguments(node)
        if args:
            if "Parameters" not in sections:
                gaps.append(f"{name}: no Parameters")
            else:
                missing = [
                    a
                    for a in args
                    if not re.search(rf"(?<![\w.]){re.escape(a)}\b", sections["Parameters"])
                ]
                if missing:
                    gaps.append(f"{name}: Parameters lacks {', '.join(missing)}")
        if _returns_value(node) and not ({"Returns", "Yields"} & set(sections)):
            gaps.append(f"{name}: no Returns")
    return gaps


def test_numpydoc_scan_finds_what_it_must():
    """The scanner on a constructed module (else the test below could pass by finding
    nothing): every kind of gap, and what is complete or exempt."""
    source = '''
def good(image, *, sigma=1.0, **kw):
    """Summary.

    Parameters
    ----------
    image : ndarray (H, W)
    sigma : float
    **kw
        Passed on.

    Returns
    -------
    ndarray
    """
    def inner():
        return 1
    return image

def no_doc(x):
    return x

def no_params(x):
    """Summary.

    Returns
    -------
    int
    """
    return x

def partial_params(x, y_value):
    """Summary.

    Parameters
    ----------
    x : float
        Not y, nor y_valu.
    """

def no_returns(x):
    """Summary.

    Parameters
    ----------
    x : float
    """
    if x:
        return None
    yield x

def no_args():
    """Summary, nothing returned."""
    def nested():
        return 2

def _private(x):
    return x

class Thing:
    """A class."""

    @property
    def size(self):
        """Its size."""
        return 1

    def method(self, k):
        """Summary.

        Parameters
        ----------
        k : int
        """

    def _hidden(self):
        return 0

class Bare:
    pass
'''
    assert numpydoc_gaps(source) == [
        "no_doc: no docstring",
        "no_params: no Parameters",
        "partial_params: Parameters lacks y_value",
        "no_returns: no Returns",
        "Bare: no docstring",
    ]


def test_public_api_has_numpydoc_docstrings():
    files = [
        p
        for p in sorted(PACKAGE.rglob("*.py"))
        if any(p.relative_to(REPO).as_posix().startswith(c) for c in NUMPYDOC_CHECKED)
    ]
    assert len(files) >= len(NUMPYDOC_CHECKED)
    gaps = [
        f"{p.relative_to(REPO)}: {g}"
        for p in files
        for g in numpydoc_gaps(p.read_text(encoding="utf-8"))
    ]
    assert gaps == []


def test_architecture_names_existing_paths_and_every_module():
    """docs/architecture.md's tree holds every module of skyline/, and every repository
    path and ``skyline.`` name it or CONTRIBUTING.md cites exists."""
    import glob
    import importlib

    arch = (REPO / "docs" / "architecture.md").read_text(encoding="utf-8")
    text = arch + (REPO / "CONTRIBUTING.md").read_text(encoding="utf-8")
    tree = arch[arch.index("```\nskyline/") :]
    tree = tree[: tree.index("```", 4)]
    words = set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", tree))
    unnamed = [
        p.relative_to(REPO).as_posix()
        for p in sorted(PACKAGE.rglob("*.py"))
        if "__pycache__" not in p.parts and p.stem not in words
    ]
    unnamed += [
        p.relative_to(REPO).as_posix()
        for p in sorted(PACKAGE.iterdir())
        if p.is_dir() and p.name != "__pycache__" and f"{p.name}/" not in tree
    ]
    assert unnamed == []
    paths = set(
        re.findall(r"`((?:skyline|rules|scripts|tests|bench|report|envs|profiles)/[^`\s]*)`", text)
    )
    missing = [p for p in sorted(paths) if not glob.glob(str(REPO / p.split("{")[0]))]
    names = set(re.findall(r"`(skyline(?:\.[A-Za-z_][A-Za-z_0-9]*)+)", text))
    for name in sorted(names):
        parts = name.split(".")
        for k in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:k]))
                break
            except ModuleNotFoundError:
                continue
        try:
            for attr in parts[k:]:
                obj = getattr(obj, attr)
        except AttributeError:
            missing.append(name)
    assert len(paths) > 5 and len(names) > 20 and missing == []
