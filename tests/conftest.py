"""Shared fixtures. Tests that need the real photos take ``shared_data`` and skip without it.

The workflow runs (``tiny_run``, ``tiny_run_again``, ``collection_run``) start in the
background as soon as the tests are collected, and only when a collected test uses them
(for the whole suite, ``make test``, before collecting):
they take most of the suite's CPU time, and running them beside the single-threaded
library tests keeps both cores busy (tests/workflow_runs.py).
"""

import gc

# Collecting imports every test module (torch, scikit-learn, the whole library): a million
# objects and no garbage, which the collector would walk over and over as they are made.
# It is paused until the collection ends, and what the imports made is then frozen, so that
# the collections during the tests skip it too (as skyline.experiments.workflow does for a job).
gc.disable()

import os  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import workflow_runs as wr  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
SHARED_DATA = Path(os.environ.get("SKYLINE_SHARED_DATA", REPO.parent / "shared" / "data"))

# Keep torch, BLAS and numba to one thread in tests: the machine has two cores and the suite
# must stay fast and deterministic (set before numba is first imported).
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

#: Background runs by fixture name, in the order they start (the shortest first, so
#: that its tests, which come earlier in the suite, wait least).
_RUN_ORDER = ("collection_run", "tiny_run", "tiny_run_again")
_RUNS = {}
_BASE = []


def _start(name):
    """Start the background run of fixture ``name`` (once) in a fresh folder."""
    if name in _RUNS:
        return _RUNS[name]
    if not _BASE:
        _BASE.append(Path(tempfile.mkdtemp(prefix="skyline-test-runs-")))
    base = _BASE[0]
    if name == "collection_run":
        photos, workdir = base / "photos", base / "collection"
        names = wr.write_collection_photos(photos)
        workdir.mkdir()
        # one job at a time: on a cold numba cache (a fresh clone) two shards side by side
        # would each compile the detection kernels (about 3 CPU s), and the run has the
        # time while the tiny runs go on
        run = wr.BackgroundRun(
            wr.collection_command(workdir, photos, cores=1), workdir, (workdir, photos, names)
        )
    else:
        workdir = base / name
        tiny = wr.write_tiny_config(workdir)
        # the first run renders one data set alone first, the second waits for the first to
        # render all of them: the renderer's numba kernels are compiled once (workflow_runs.py)
        if name == "tiny_run_again":
            after, first = wr.data_sets_rendered(_start("tiny_run"), tiny), None
        else:
            after, first = None, wr.first_data_set_command(workdir, tiny)
        run = wr.BackgroundRun(wr.tiny_command(workdir), workdir, workdir, after=after, first=first)
    _RUNS[name] = run
    return run


def _whole_suite(config):
    """Whether this session is the whole suite (``make test``: no paths, no selection)."""
    opt = config.option
    selected = (
        opt.markexpr or opt.keyword or opt.deselect or opt.collectonly or getattr(opt, "lf", False)
    )  # --lf: only with the cache plugin
    return (
        config.args_source == pytest.Config.ArgsSource.TESTPATHS
        and not selected
        and not os.environ.get("PYTEST_XDIST_WORKER")
    )


def pytest_sessionstart(session):
    # The whole suite needs every run: start them before collecting, which takes about
    # 7 s of one core (importing every test module) while the other would wait.
    if _whole_suite(session.config):
        for name in _RUN_ORDER:
            _start(name)


def pytest_collection_finish(session):
    gc.freeze()  # the imports of collection are done (top of this module)
    gc.enable()
    # Under pytest-xdist every worker collects every test: each would start every run,
    # so there the runs start when a test first asks for them.
    if session.config.option.collectonly or os.environ.get("PYTEST_XDIST_WORKER"):
        return
    wanted = {name for item in session.items for name in getattr(item, "fixturenames", ())}
    for name in _RUN_ORDER:
        if name in wanted:
            _start(name)


def pytest_sessionfinish(session, exitstatus):
    for run in _RUNS.values():
        run.stop()
    for base in _BASE:
        shutil.rmtree(base, ignore_errors=True)


def pytest_unconfigure(config):
    # The session's process ends next: its final garbage collections would walk every
    # object the tests' imports made (torch, scikit-learn, the whole library: 0.8 CPU s);
    # frozen ones are skipped (as in skyline.experiments.workflow.script_logging for the jobs).
    gc.freeze()


@pytest.fixture(scope="session")
def tiny_run():
    """Folder of a finished run of the default target on tests/data/tiny_config.yaml."""
    return _start("tiny_run").wait()


@pytest.fixture(scope="session")
def tiny_run_again():
    """A second, independent run of the tiny config in another fresh folder (started once
    ``tiny_run`` has rendered its data sets): the byte-identity check of the same config
    and seed."""
    return _start("tiny_run_again").wait()


@pytest.fixture(scope="session")
def collection_run():
    """``(workdir, photos, names)`` of a finished ``detect_collection`` run on 10
    constructed photos and a corrupt JPEG, in shards of ``COLLECTION_SHARD``."""
    return _start("collection_run").wait()


@pytest.fixture(scope="session")
def shared_data():
    """Path to the real-data folder (``SKYLINE_SHARED_DATA``, by default ``shared/data``
    beside the repository: real photos and DEM tiles); skips when it is absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"real data folder {SHARED_DATA} is absent (tests on real photos skipped)")
    return SHARED_DATA


@pytest.fixture(scope="session")
def repo_root():
    return REPO


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
