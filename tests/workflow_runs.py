"""The Snakemake runs the workflow tests share, started in the background when the session's
tests are collected (tests/conftest.py), so that they run while the library tests do.

A run is a ``snakemake`` process in its own folder and process group; a test that needs
it waits for it (:meth:`BackgroundRun.wait`). The tiny config is run twice, in two
fresh folders: the first renders its first data set alone before the rest (so the
renderer's numba kernels are compiled once, not by two jobs at once), the second starts
once the first has rendered all its data sets (every kernel of the renderer cached); the
second run is the byte-identity check of test_workflow.py. The collection target runs once on
constructed photos (test_collection_workflow.py).
"""

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import yaml
from constructed import write_ridge_collection

REPO = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
#: Photos per shard of the collection runs (test_collection_workflow.py).
COLLECTION_SHARD = 4
# Single-threaded BLAS / torch / numba (the machine has 2 cores, shared by the runs and the
# library tests) and a fixed hash seed: the same environment for every run of the suite.
# numba's parallel kernels (the renderer) give the same bytes on any number of threads; on
# 2 threads beside other work their OpenMP barriers spin (a tiny data set: 3.8 -> 2.8 CPU s).
ENV = dict(os.environ, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1", PYTHONHASHSEED="0")
#: Every job of the suite's runs is single-threaded (``--max-threads 1``): two runs and the
#: library tests share the 2 cores, so a job of ``threads: 2`` (torch) would find its second
#: thread busy elsewhere and burn CPU waiting for it -- measured on the tiny config:
#: context_crossval 36 CPU s with 2 threads, 7 with one; the whole run 285 -> 218 CPU s.
JOB_THREADS = ("--max-threads", "1")


def tiny_command(workdir, *args):
    """``snakemake`` on the tiny config overlay ``workdir/tiny.yaml``, in ``workdir``."""
    return [
        str(SNAKEMAKE),
        "-s",
        str(REPO / "Snakefile"),
        "-d",
        str(workdir),
        "--configfile",
        str(REPO / "config.yaml"),
        str(Path(workdir) / "tiny.yaml"),
        "--cores",
        "2",
        *JOB_THREADS,
        "--quiet",
        "rules",
        *args,
    ]


def collection_command(workdir, photos, *args, cores=2):
    """``snakemake detect_collection`` on the photos folder ``photos``, in ``workdir``."""
    return [
        str(SNAKEMAKE),
        "detect_collection",
        "-s",
        str(REPO / "Snakefile"),
        "-d",
        str(workdir),
        "--configfile",
        str(REPO / "config.yaml"),
        "--cores",
        str(cores),
        *JOB_THREADS,
        "--quiet",
        "rules",
        "--config",
        f"collection={photos}",
        f"collection_shard={COLLECTION_SHARD}",
        *args,
    ]


def run(cmd, check=True, timeout=900):
    """Run ``cmd`` to its end; with ``check``, a failure raises with the output's tail."""
    out = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=timeout)
    if check and out.returncode != 0:
        raise AssertionError(
            f"{' '.join(cmd[1:])} failed:\n{out.stdout[-4000:]}\n{out.stderr[-6000:]}"
        )
    return out


def planned_jobs(out):
    """``{rule: job count}`` of a dry run's job table (empty when nothing is planned)."""
    m = re.search(r"job\s+count\n[- ]+\n(.*?)\ntotal", out.stdout + out.stderr, re.S)
    return (
        {}
        if not m
        else {ln.split()[0]: int(ln.split()[1]) for ln in m.group(1).strip().splitlines()}
    )


def write_tiny_config(workdir):
    """``workdir/tiny.yaml``: tests/data/tiny_config.yaml; returns the config."""
    workdir.mkdir(parents=True, exist_ok=True)
    tiny = yaml.safe_load((REPO / "tests" / "data" / "tiny_config.yaml").read_text())
    (workdir / "tiny.yaml").write_text(yaml.safe_dump(tiny))
    return tiny


def first_data_set_command(workdir, tiny):
    """``snakemake`` rendering only the first data set of the tiny config ``tiny``.

    Run before the whole tiny run on a cold numba cache (a fresh clone), so that one job
    compiles the renderer's kernels and writes them to the cache: two data sets rendering
    side by side would each compile them (measured on a cold cache: 22 CPU s for each of
    the two first render jobs, 2.5-3 s for a render job with the kernels cached).
    """
    cmd = tiny_command(workdir)
    # the target before the options (--quiet takes every word after it)
    cmd.insert(1, f"results/data/{tiny['datasets'][0]['name']}/manifest.parquet")
    return cmd


def data_sets_rendered(run, tiny):
    """A function telling whether ``run`` (of the tiny config ``tiny``) has written the
    manifests of all its data sets, or has ended.

    The second tiny run starts then: by that time the first has compiled and cached the
    numba kernels of the renderer (``cache=True``), which two runs starting together
    would each compile (about 30 CPU s of the 56 s a cold tiny run spends compiling).
    """
    manifests = [
        run.workdir / "results" / "data" / d["name"] / "manifest.parquet" for d in tiny["datasets"]
    ]
    return lambda: run.done() or all(m.is_file() for m in manifests)


def write_collection_photos(photos):
    """10 constructed ridge photos with masks and a corrupt JPEG; their names, sorted."""
    photos.mkdir(parents=True, exist_ok=True)
    names = write_ridge_collection(photos, 10, seed=3, h=64, w=160)
    (photos / "part00" / "broken.jpg").write_bytes(b"\xff\xd8 this is not a JPEG")
    return names


class BackgroundRun:
    """``cmd`` running in its own process group, its output in ``workdir/run.{out,err}``.

    With ``after`` (a function of no arguments), the run starts only once ``after()`` is
    true (polled in a thread), so that it can wait for another run to reach a point. With
    ``first`` (a command), that command runs to its end before ``cmd`` (in the same folder,
    its output in the same files); when it fails, ``cmd`` never starts and :meth:`wait`
    reports the failure.
    """

    def __init__(self, cmd, workdir, value=None, timeout=1200, after=None, first=None):
        self.cmd, self.workdir, self.value, self.timeout = cmd, Path(workdir), value, timeout
        self.proc = None
        self._stopped = False
        self._lock = threading.Lock()
        self._gate = None
        self._ended = threading.Event()  # set once no further command of this run will start
        self._out = open(self.workdir / "run.out", "w")
        self._err = open(self.workdir / "run.err", "w")
        if after is None and first is None:
            self._launch(cmd)
            self._ended.set()
        else:
            self._gate = threading.Thread(
                target=self._launch_when, args=(after, first), daemon=True
            )
            self._gate.start()

    def _launch(self, cmd):
        self.proc = subprocess.Popen(
            cmd, stdout=self._out, stderr=self._err, text=True, env=ENV, start_new_session=True
        )

    def _launch_when(self, ready, first):
        try:
            while ready is not None and not self._stopped and not ready():
                time.sleep(0.5)
            for cmd in ([first] if first is not None else []) + [self.cmd]:
                with self._lock:
                    if self._stopped:
                        return
                    self._launch(cmd)
                if cmd is not self.cmd and self.proc.wait() != 0:
                    return
        finally:
            self._ended.set()

    def wait(self):
        """Wait for the run; its ``value`` on success, else an AssertionError with the output."""
        if self._gate is not None:
            self._gate.join(timeout=self.timeout)
            if self._gate.is_alive() or self.proc is None:
                self.stop()
                raise AssertionError(f"{' '.join(self.cmd[1:])} did not start in {self.timeout} s")
        try:
            rc = self.proc.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self.stop()
            raise AssertionError(
                f"{' '.join(self.cmd[1:])} did not finish in {self.timeout} s"
            ) from None
        finally:
            self._out.close()
            self._err.close()
        if rc != 0:
            out = (self.workdir / "run.out").read_text()[-4000:]
            err = (self.workdir / "run.err").read_text()[-6000:]
            raise AssertionError(f"{' '.join(self.proc.args[1:])} failed ({rc}):\n{out}\n{err}")
        return self.value

    def done(self):
        """Whether the run has started and ended (its last command, or a failed ``first``)."""
        return self._ended.is_set() and self.proc is not None and self.proc.poll() is not None

    def stop(self):
        """End the run and the jobs it started (its process group) if still running."""
        with self._lock:
            self._stopped = True
        if self.proc is None:
            return
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
            except ProcessLookupError:
                pass
        self._out.close()
        self._err.close()
