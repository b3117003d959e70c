"""Glue between Snakemake ``script:`` entry points and the library.

The only module that knows about the ``snakemake`` object and Snakemake's own files
(benchmark files, ``.snakemake/metadata``, ``.snakemake/log``); the library stays free
of Snakemake imports.
"""

import gc
import sys


def ends_with_script(smk):
    """Whether ``smk`` is the ``snakemake`` object of a Snakemake job, whose process runs
    the one script and ends with it (not a stand-in object of a test running a script in
    its own process).

    Parameters
    ----------
    smk : object
        The ``snakemake`` object a script got.

    Returns
    -------
    bool
        True when ``smk`` is an instance of a Snakemake class.
    """
    return type(smk).__module__.partition(".")[0] == "snakemake"


# A Snakemake job's process runs one script, which imports this module before the rest of
# the library (the preamble has put the job's `snakemake` object into __main__). Its imports
# (pandas, numba, torch, matplotlib, the library) make a million objects and no garbage; the
# collector would walk them over and over as they are made: 0.1 CPU s a job with pandas
# alone, 0.3 with torch. It is paused until the script's own work begins (script_logging),
# which freezes what the imports made and starts it again.
if ends_with_script(getattr(sys.modules.get("__main__"), "snakemake", None)):
    gc.disable()

import base64  # noqa: E402  (after the pause, on purpose)
import contextlib  # noqa: E402
import json  # noqa: E402
import logging  # noqa: E402
import re  # noqa: E402
import traceback  # noqa: E402
from datetime import datetime  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from skyline.errors import BadInputError  # noqa: E402


@contextlib.contextmanager
def script_logging(smk):
    """Route logging and any exception of a rule's script into the rule's ``log:`` file.

    Use as ``with script_logging(snakemake): ...``, the script's last statement. The
    exception is re-raised so the job fails (and Snakemake removes its outputs); its
    traceback is in the log and its message on stderr, where it names the bad file or key.

    In a Snakemake job (``smk`` is Snakemake's own object, so the process is the job's and
    ends with the script) every object alive at the end is frozen (:func:`gc.freeze`):
    the interpreter's final garbage collections would otherwise walk every object the
    imports made, 0.1-0.5 CPU s a job (torch 0.5, numba with a kernel 0.3, pandas 0.15;
    26 of the 132 CPU s of the tiny config's jobs). Objects are still released as the
    interpreter shuts down, files closed and buffers flushed as usual.

    Parameters
    ----------
    smk : snakemake.script.Snakemake
        The ``snakemake`` object of a ``script:``.

    Yields
    ------
    logging.Logger
        The rule's logger (``skyline.rule.<rule>``).
    """
    if ends_with_script(smk):
        # the imports are done: what they made is never garbage (see the top of the module)
        gc.freeze()
        gc.enable()
    log_path = smk.log[0] if len(smk.log) else None
    handlers = [logging.StreamHandler(sys.stderr)]
    if log_path:
        handlers.append(logging.FileHandler(log_path, mode="w"))
    logging.basicConfig(
        level=logging.INFO,
        handlers=handlers,
        force=True,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    try:
        yield logging.getLogger(f"skyline.rule.{smk.rule}")
    except BaseException as exc:
        logging.getLogger("skyline").error(
            "%s failed: %s\n%s", smk.rule, exc, traceback.format_exc()
        )
        raise
    finally:
        if ends_with_script(smk):
            gc.freeze()


def threads(smk, default=1):
    """Limit numpy's (BLAS) and OpenCV's threads to the job's ``threads:``.

    Parameters
    ----------
    smk : snakemake.script.Snakemake
    default : int
        When the job has no ``threads``.

    Returns
    -------
    int
        The thread count set.
    """
    n = int(getattr(smk, "threads", default) or default)
    import cv2  # its kernels (filters, resizes, the patch CNN's correlations) too

    cv2.setNumThreads(n)
    try:
        import threadpoolctl

        threadpoolctl.threadpool_limits(n)
    except ImportError:  # pragma: no cover - threadpoolctl ships with scikit-learn
        pass
    return n


# --------------------------------------------------------------------------- run records
#: Columns of :func:`read_benchmarks`.
BENCHMARK_COLUMNS = ("rule", "job", "seconds", "cpu_seconds", "max_rss_mb")


def read_benchmarks(root):
    """Every Snakemake benchmark file under ``root`` (``results/benchmarks``), one row per job.

    The project writes benchmarks to ``results/benchmarks/{rule}/{wildcards}.tsv``
    (docs/architecture.md, "Workflow paths"), so the first folder below ``root`` names the rule.

    Parameters
    ----------
    root : str or Path
        The benchmarks folder.

    Returns
    -------
    pandas.DataFrame
        :data:`BENCHMARK_COLUMNS`: ``rule``, ``job`` (the file's path below ``root``
        without ``.tsv``), ``seconds`` (column ``s``: wall seconds; the mean of a
        ``repeat()`` benchmark's rows), ``cpu_seconds`` (``cpu_time``), ``max_rss_mb``
        (``max_rss``; NaN where Snakemake could not measure it). Sorted by ``job``.

    Raises
    ------
    BadInputError
        Naming the file, when a benchmark file is empty or has no ``s`` column.
    """
    root = Path(root)
    rows = []
    for path in sorted(root.rglob("*.tsv")):
        rel = path.relative_to(root)
        if len(rel.parts) < 2:
            continue  # not a rule's benchmark (the convention puts them in a rule folder)
        try:
            df = pd.read_csv(path, sep="\t", na_values=["-", "NA"])
        except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as exc:
            raise BadInputError(
                path, f"not a Snakemake benchmark file ({type(exc).__name__})"
            ) from None
        if "s" not in df.columns or len(df) == 0:
            raise BadInputError(path, "not a Snakemake benchmark file (no 's' column or no row)")
        num = df.apply(pd.to_numeric, errors="coerce")
        rows.append(
            {
                "rule": rel.parts[0],
                "job": rel.with_suffix("").as_posix(),
                "seconds": float(num["s"].mean()),
                "cpu_seconds": float(num["cpu_time"].mean()) if "cpu_time" in num else np.nan,
                "max_rss_mb": float(num["max_rss"].max()) if "max_rss" in num else np.nan,
            }
        )
    df = pd.DataFrame(rows, columns=list(BENCHMARK_COLUMNS))
    return df.astype({"seconds": float, "cpu_seconds": float, "max_rss_mb": float})


def _metadata_key(path, root):
    """The output path a ``.snakemake/metadata`` record is for: Snakemake names the file
    by the urlsafe base64 of the path, split into folders of ``@``-prefixed parts when
    longer than a file name may be."""
    parts = path.relative_to(root).parts
    b64 = "".join(p[1:] if p.startswith("@") else p for p in parts)
    return base64.urlsafe_b64decode(b64.encode()).decode()


def read_job_records(metadata_dir):
    """The jobs that made the current outputs, from Snakemake's ``.snakemake/metadata``.

    Snakemake keeps one record per output file (rule, input files, the job's start
    time and the output's modification time as its end); the records of one job share
    its rule and ``job_hash``. Incomplete records and records without times are left out.

    Parameters
    ----------
    metadata_dir : str or Path
        ``.snakemake/metadata`` of the run's folder.

    Returns
    -------
    pandas.DataFrame
        One row per job, sorted by ``start`` then ``job``: ``job`` (the job's log file
        below ``results/logs/`` without ``.log``, as in its benchmark file name; its
        first output without a log), ``rule``, ``start`` and ``end`` (seconds since the
        epoch), ``inputs`` and ``outputs`` (lists of paths). Empty when the folder is
        absent.

    Raises
    ------
    BadInputError
        Naming the record file, when one is not JSON.
    """
    root = Path(metadata_dir)
    groups = {}
    for path in sorted(p for p in root.rglob("*") if p.is_file()) if root.is_dir() else []:
        try:
            rec = json.loads(path.read_text())
            out = _metadata_key(path, root)
        except (ValueError, UnicodeDecodeError) as exc:
            raise BadInputError(
                path, f"not a Snakemake metadata record ({type(exc).__name__})"
            ) from None
        if rec.get("incomplete") or rec.get("starttime") is None or rec.get("endtime") is None:
            continue
        g = groups.setdefault(
            (rec.get("rule"), rec.get("job_hash")),
            {
                "rule": rec.get("rule"),
                "start": [],
                "end": [],
                "inputs": set(),
                "outputs": [],
                "log": list(rec.get("log") or []),
            },
        )
        g["start"].append(float(rec["starttime"]))
        g["end"].append(float(rec["endtime"]))
        g["inputs"].update(rec.get("input") or [])
        g["outputs"].append(out)
    rows = []
    for g in groups.values():
        outputs = sorted(g["outputs"])
        logs = [str(p) for p in g["log"]]
        if logs and logs[0].startswith("results/logs/"):
            job = logs[0][len("results/logs/") :].removesuffix(".log")
        else:
            job = outputs[0]
        rows.append(
            {
                "job": job,
                "rule": g["rule"],
                "start": min(g["start"]),
                "end": max(g["end"]),
                "inputs": sorted(g["inputs"]),
                "outputs": outputs,
            }
        )
    df = pd.DataFrame(rows, columns=["job", "rule", "start", "end", "inputs", "outputs"])
    return df.sort_values(["start", "job"], ignore_index=True)


_LOG_NAME = re.compile(r"^(\d{4}-\d\d-\d\dT\d{6}\.\d+)\.snakemake\.log$")
_CORES = re.compile(r"^Provided cores: (\d+)", re.M)


def read_snakemake_runs(log_dir):
    """Start time and core count of every ``snakemake`` invocation, from ``.snakemake/log``.

    Snakemake names each run's log by its local start time and writes ``Provided
    cores: N`` into it; runs without that line (dry runs, runs stopped before
    scheduling, remote executors) are left out.

    Parameters
    ----------
    log_dir : str or Path
        ``.snakemake/log`` of the run's folder.

    Returns
    -------
    pandas.DataFrame
        ``start`` (seconds since the epoch), ``cores`` (int), ``log`` (file name);
        sorted by ``start``. Empty when the folder is absent.
    """
    rows = []
    root = Path(log_dir)
    for path in sorted(root.iterdir()) if root.is_dir() else []:
        m = _LOG_NAME.match(path.name)
        if not m:
            continue
        cores = _CORES.search(path.read_text(errors="replace"))
        if cores:
            start = datetime.strptime(m.group(1), "%Y-%m-%dT%H%M%S.%f").timestamp()
            rows.append({"start": start, "cores": int(cores.group(1)), "log": path.name})
    return pd.DataFrame(rows, columns=["start", "cores", "log"]).astype(
        {"start": float, "cores": "int64"}
    )
