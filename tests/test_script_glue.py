"""skyline.experiments.workflow.script_logging, the frame of every rule's script: its log file, the
failure that names the rule, and the objects frozen at the end of a Snakemake job (so the
job's interpreter skips walking them in its final garbage collections)."""

import subprocess
import sys
import textwrap
from types import SimpleNamespace

import pytest

from skyline.experiments.workflow import ends_with_script

# A script's frame in a fresh interpreter, as in a Snakemake job: Snakemake's own object
# (the one its `script:` preamble unpickles) or a stand-in; prints the frozen object count.
JOB = textwrap.dedent("""
    import gc, logging, sys
    from snakemake.iocontainers import (InputFiles, Log, OutputFiles, Params, ResourceList,
                                        Snakemake, Wildcards)
    from skyline.experiments.workflow import script_logging

    log, kind, fail = sys.argv[1], sys.argv[2], sys.argv[3] == "fail"
    if kind == "snakemake":
        smk = Snakemake(InputFiles(), OutputFiles(), Params(), Wildcards(), 1, ResourceList(),
                        Log([log]), {}, "tiny_rule", None, ".")
    else:
        from types import SimpleNamespace
        smk = SimpleNamespace(log=[log], rule="tiny_rule", threads=1)
    try:
        with script_logging(smk) as logger:
            logger.info("working")
            if fail:
                raise ValueError("bad key 'x'")
    finally:
        print(gc.get_freeze_count(), flush=True)
""")


def _job(tmp_path, kind, fail=False):
    log = tmp_path / f"{kind}.log"
    out = subprocess.run(
        [sys.executable, "-c", JOB, str(log), kind, "fail" if fail else "ok"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    return out, int(out.stdout.strip().splitlines()[-1]), log.read_text()


@pytest.mark.parametrize("fail", [False, True])
def test_a_snakemake_job_ends_with_its_objects_frozen(tmp_path, fail):
    out, frozen, log = _job(tmp_path, "snakemake", fail)
    assert (out.returncode != 0) == fail
    # every object of the imports (snakemake, logging, numpy through skyline.experiments.workflow)
    assert frozen > 10_000
    assert "skyline.rule.tiny_rule: working" in log
    if fail:
        assert "tiny_rule failed: bad key 'x'" in log and "Traceback" in log
        assert "ValueError: bad key 'x'" in out.stderr


def test_a_stand_in_object_freezes_nothing(tmp_path):
    # a test running a script in its own process (tests/test_confidence.py) goes on after it
    out, frozen, log = _job(tmp_path, "stand-in")
    assert out.returncode == 0 and frozen == 0
    assert "skyline.rule.tiny_rule: working" in log


def test_ends_with_script_knows_snakemakes_object():
    from snakemake.iocontainers import Snakemake

    assert ends_with_script(Snakemake.__new__(Snakemake))
    assert not ends_with_script(SimpleNamespace(log=[], rule="r"))
    assert not ends_with_script(None)


# The preamble of a Snakemake `script:` puts the job's object into __main__ before the
# script's first line; the script's first import is skyline.experiments.workflow.
PAUSE = textwrap.dedent("""
    import gc, sys
    if sys.argv[1] == "snakemake":
        from snakemake.iocontainers import (InputFiles, Log, OutputFiles, Params, ResourceList,
                                            Snakemake, Wildcards)
        snakemake = Snakemake(InputFiles(), OutputFiles(), Params(), Wildcards(), 1, ResourceList(),
                              Log([]), {}, "tiny_rule", None, ".")
    else:
        from types import SimpleNamespace
        snakemake = SimpleNamespace(log=[], rule="tiny_rule", threads=1)
    from skyline.experiments.workflow import script_logging
    import pandas  # a job's imports
    during = gc.isenabled()
    with script_logging(snakemake):
        inside, frozen = gc.isenabled(), gc.get_freeze_count()
    print(during, inside, frozen)
""")


@pytest.mark.parametrize("kind", ["snakemake", "stand-in"])
def test_a_jobs_imports_run_without_the_collector(kind):
    out = subprocess.run(
        [sys.executable, "-c", PAUSE, kind], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    during, inside, frozen = out.stdout.split()
    # a job: paused through the imports, running again (the imports frozen) in the script
    if kind == "snakemake":
        assert (during, inside) == ("False", "True") and int(frozen) > 50_000
    else:  # any other process is left alone
        assert (during, inside, frozen) == ("True", "True", "0")


def _top_modules(node):
    import ast

    if isinstance(node, ast.Import):
        return [a.name.split(".")[0] for a in node.names]
    return [(node.module or "").split(".")[0]]


def test_every_script_imports_the_workflow_glue_first(repo_root):
    # else the imports before it run with the collector (0.1-0.3 CPU s a job); only the
    # standard library may come before it (os, to set OMP_NUM_THREADS before numpy loads)
    import ast

    for path in sorted((repo_root / "scripts").glob("*.py")):
        tree = ast.parse(path.read_text())
        first = next(
            n
            for n in tree.body
            if isinstance(n, (ast.Import, ast.ImportFrom))
            and not set(_top_modules(n)) <= sys.stdlib_module_names
        )
        assert (
            isinstance(first, ast.ImportFrom) and first.module == "skyline.experiments.workflow"
        ), path.name
