"""The examples in the docstrings of the public entry points run and give what they show."""

import doctest
import importlib

import pytest

#: (module, object): the entry points a user starts from
ENTRY_POINTS = [
    ("skyline.detection", "detect"),
    ("skyline.geoloc.localize", "localize"),
    ("skyline.geoloc.dem", "read_dem"),
    ("skyline.data.build", "build_manifest"),
    ("skyline.dp", "shortest_path"),
    ("skyline.data.tables", "cell_text"),
    ("skyline.geoloc.fitness", "mean_row_distance"),
    ("skyline.data.exif", "camera_from_exif"),
]


@pytest.mark.parametrize(("module", "name"), ENTRY_POINTS, ids=[n for _, n in ENTRY_POINTS])
def test_docstring_examples(module, name):
    mod = importlib.import_module(module)
    obj = getattr(mod, name)
    tests = doctest.DocTestFinder(recurse=False).find(obj, name, module=mod, globs=vars(mod).copy())
    examples = [t for t in tests if t.examples]
    assert examples, f"{module}.{name} has no Examples section"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in examples:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, (
        f"{result.failed} of {result.attempted} examples of {module}.{name} failed"
    )
