"""The Snakemake runs the workflow tests share, started in the background when the session's
tests are collected (tests/conftest.py), so that they run while the library tests do.

A run is a ``snakemake`` process in its own folder and process group; a test that needs
it waits for it (:meth:`BackgroundRun.wait`). The tiny config is run twice, in two
fresh folders at the same time: the second run is the byte-identity check of
test_workflow.py. The collection target runs once on constructed photos
(test_collection_workflow.py).
"""

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import yaml

from constructed import write_ridge_collection

REPO = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
#: Photos per shard of the collection runs (test_collection_workflow.py).
COLLECTION_SHARD = 4
# Single-threaded BLAS / torch (the machine has 2 cores) and a fixed hash seed: the same
# environment for every run of the suite.
ENV = dict(os.environ, OMP_NUM_THREADS="1", PYTHONHASHSEED="0")


def tiny_command(workdir, *args):
    """``snakemake`` on the tiny config overlay ``workdir/tiny.yaml``, in ``workdir``."""
    return [str(SNAKEMAKE), "-s", str(REPO / "Snakefile"), "-d", str(workdir),
            "--configfile", str(REPO / "config.yaml"), str(Path(workdir) / "tiny.yaml"),
            "--cores", "2", "--quiet", "rules", *args]


def collection_command(workdir, photos, *args):
    """``snakemake detect_collection`` on the photos folder ``photos``, in ``workdir``."""
    return [str(SNAKEMAKE), "detect_collection", "-s", str(REPO / "Snakefile"), "-d", str(workdir),
            "--configfile", str(REPO / "config.yaml"), "--cores", "2", "--quiet", "rules",
            "--config", f"collection={photos}", f"collection_shard={COLLECTION_SHARD}", *args]


def run(cmd, check=True, timeout=900):
    """Run ``cmd`` to its end; with ``check``, a failure raises with the output's tail."""
    out = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=timeout)
    if check and out.returncode != 0:
        raise AssertionError(f"{' '.join(cmd[1:])} failed:\n{out.stdout[-4000:]}\n{out.stderr[-6000:]}")
    return out


def planned_jobs(out):
    """``{rule: job count}`` of a dry run's job table (empty when nothing is planned)."""
    m = re.search(r"job\s+count\n[- ]+\n(.*?)\ntotal", out.stdout + out.stderr, re.S)
    return {} if not m else {ln.split()[0]: int(ln.split()[1]) for ln in m.group(1).strip().splitlines()}


def write_tiny_config(workdir):
    """``workdir/tiny.yaml``: tests/data/tiny_config.yaml."""
    workdir.mkdir(parents=True, exist_ok=True)
    tiny = yaml.safe_load((REPO / "tests" / "data" / "tiny_config.yaml").read_text())
    (workdir / "tiny.yaml").write_text(yaml.safe_dump(tiny))


def write_collection_photos(photos):
    """10 constructed ridge photos with masks and a corrupt JPEG; their names, sorted."""
    photos.mkdir(parents=True, exist_ok=True)
    names = write_ridge_collection(photos, 10, seed=3, h=64, w=160)
    (photos / "part00" / "broken.jpg").write_bytes(b"\xff\xd8 this is not a JPEG")
    return names


class BackgroundRun:
    """``cmd`` running in its own process group, its output in ``workdir/run.{out,err}``."""

    def __init__(self, cmd, workdir, value=None, timeout=1200):
        self.cmd, self.workdir, self.value, self.timeout = cmd, Path(workdir), value, timeout
        self._out = open(self.workdir / "run.out", "w")
        self._err = open(self.workdir / "run.err", "w")
        self.proc = subprocess.Popen(cmd, stdout=self._out, stderr=self._err, text=True, env=ENV,
                                     start_new_session=True)

    def wait(self):
        """Wait for the run; its ``value`` on success, else an AssertionError with the output."""
        try:
            rc = self.proc.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self.stop()
            raise AssertionError(f"{' '.join(self.cmd[1:])} did not finish in {self.timeout} s") from None
        finally:
            self._out.close()
            self._err.close()
        if rc != 0:
            out = (self.workdir / "run.out").read_text()[-4000:]
            err = (self.workdir / "run.err").read_text()[-6000:]
            raise AssertionError(f"{' '.join(self.cmd[1:])} failed ({rc}):\n{out}\n{err}")
        return self.value

    def stop(self):
        """End the run and the jobs it started (its process group) if still running."""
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
