"""Where the time of a workflow run goes: per-rule job seconds, the critical path through
the job graph and the idle core time (a full default run within
15 minutes on 2 cores needs to know which jobs bound it).

The inputs are plain tables, read by :func:`skyline.experiments.workflow.read_benchmarks`
(Snakemake's benchmark files), :func:`skyline.experiments.workflow.read_job_records` (start / end /
input / output of every job, from Snakemake's metadata) and
:func:`skyline.experiments.workflow.read_snakemake_runs` (the start and core count of every
``snakemake`` invocation).
"""

import graphlib

import numpy as np
import pandas as pd

#: Rows of :func:`run_time_table` that describe the run as a whole, not one rule.
SUMMARY_ROWS = ("(all rules)", "(critical path)", "(wall time)", "(idle core time)")


def job_graph(jobs):
    """The predecessors of every job: ``{job: set of jobs whose output it reads}``.

    Parameters
    ----------
    jobs : pandas.DataFrame
        One row per job with columns ``job`` (unique str), ``inputs`` and ``outputs``
        (lists of paths). A job depends on another when one of its inputs is one of the
        other's outputs; inputs that no job made (source data) add no edge.

    Returns
    -------
    dict
        ``job -> set`` of predecessor job ids, with an entry for every job.
    """
    maker = {}
    for job, outputs in zip(jobs["job"], jobs["outputs"]):
        for path in outputs:
            maker[str(path)] = job
    return {
        job: {maker[str(p)] for p in inputs if str(p) in maker and maker[str(p)] != job}
        for job, inputs in zip(jobs["job"], jobs["inputs"])
    }


def critical_path(jobs):
    """The longest chain of dependent jobs, weighted by each job's seconds.

    Its length is the wall time the run would take with unlimited cores: no schedule
    finishes sooner, so it bounds what more cores (or a cluster) can gain, and its jobs
    are the ones whose speed-up shortens the run.

    Parameters
    ----------
    jobs : pandas.DataFrame
        Columns ``job``, ``inputs``, ``outputs`` (see :func:`job_graph`) and ``start``,
        ``end`` (seconds since the epoch); a job's weight is ``end - start``.

    Returns
    -------
    path : list of str
        The job ids from the first job of the chain to the last (empty without jobs).
    seconds : float
        The sum of the chain's job seconds.

    Raises
    ------
    ValueError
        If the dependencies form a cycle (the records cannot come from one workflow).
    """
    if len(jobs) == 0:
        return [], 0.0
    preds = job_graph(jobs)
    weight = dict(zip(jobs["job"], (jobs["end"] - jobs["start"]).clip(lower=0.0)))
    try:
        order = list(graphlib.TopologicalSorter(preds).static_order())
    except graphlib.CycleError as exc:
        raise ValueError(f"the job records form a dependency cycle: {exc.args[1]}") from None
    best, back = {}, {}
    for job in order:
        # ties go to the smallest job id, so that the same records give the same path
        prev = max(sorted(preds[job]), key=lambda p: best[p], default=None)
        best[job] = weight[job] + (best[prev] if prev is not None else 0.0)
        back[job] = prev
    last = max(sorted(best), key=lambda j: best[j])
    path = [last]
    while back[path[-1]] is not None:
        path.append(back[path[-1]])
    return path[::-1], float(best[last])


def assign_runs(jobs, runs):
    """The run each job belongs to: the latest run that started at or before the job.

    Parameters
    ----------
    jobs : pandas.DataFrame
        Column ``start`` (seconds since the epoch).
    runs : pandas.DataFrame
        Columns ``start`` (seconds since the epoch) and ``cores``, one row per
        ``snakemake`` invocation. Jobs that start before every run get run 0.

    Returns
    -------
    numpy.ndarray
        Integer position in ``runs`` sorted by ``start``, one per job.
    """
    starts = np.sort(np.asarray(runs["start"], dtype=float))
    if starts.size == 0:
        return np.zeros(len(jobs), dtype=int)
    return np.clip(
        np.searchsorted(starts, np.asarray(jobs["start"], dtype=float), side="right") - 1, 0, None
    )


def idle_core_seconds(jobs, runs):
    """Wall time and idle core time of the runs that made ``jobs``.

    For each run, the wall time is from its first job's start to its last job's end and
    the idle core time is ``cores x wall - sum of its job seconds``: core time no job
    used (waiting on a dependency, a job using fewer cores than it could, scheduling
    gaps). Times between two runs count in neither.

    Parameters
    ----------
    jobs : pandas.DataFrame
        Columns ``start`` and ``end`` (seconds since the epoch).
    runs : pandas.DataFrame
        Columns ``start`` and ``cores`` (see :func:`assign_runs`).

    Returns
    -------
    wall : float
        Sum over runs of the wall time (0 without jobs).
    idle : float
        Sum over runs of the idle core time; NaN without runs (the cores are unknown).
    """
    if len(jobs) == 0:
        return 0.0, (0.0 if len(runs) else float("nan"))
    run = assign_runs(jobs, runs)
    cores = np.asarray(runs.sort_values("start")["cores"], dtype=float)
    wall, idle = 0.0, 0.0
    for r in np.unique(run):
        sel = jobs[run == r]
        span = float(sel["end"].max() - sel["start"].min())
        wall += span
        used = float((sel["end"] - sel["start"]).clip(lower=0.0).sum())
        idle += (cores[r] * span - used) if cores.size else float("nan")
    return wall, idle


def run_time_table(benchmarks, jobs, runs):
    """The run-time table of a workflow run (``results/benchmarks/tables/run_time.parquet``).

    Parameters
    ----------
    benchmarks : pandas.DataFrame
        One row per job benchmark file: ``rule``, ``seconds`` (wall), ``cpu_seconds``,
        ``max_rss_mb`` (see :func:`skyline.experiments.workflow.read_benchmarks`).
    jobs : pandas.DataFrame
        One row per job: ``job``, ``rule``, ``start``, ``end``, ``inputs``, ``outputs``
        (see :func:`skyline.experiments.workflow.read_job_records`); may be empty, then the critical
        path and the idle time are 0 / NaN.
    runs : pandas.DataFrame
        ``start`` and ``cores`` of each ``snakemake`` invocation
        (:func:`skyline.experiments.workflow.read_snakemake_runs`).

    Returns
    -------
    pandas.DataFrame
        One row per rule, most seconds first: ``rule``, ``jobs`` (count), ``seconds``
        (sum of job wall seconds), ``seconds_max`` (the longest job), ``cpu_seconds``,
        ``max_rss_mb`` (the largest job), ``share`` (of all job seconds) and
        ``critical_seconds`` (seconds of this rule's jobs on the critical path). Then
        the rows of :data:`SUMMARY_ROWS`: all rules together, the critical path (``jobs``:
        its length in jobs), the wall time and the idle core time of the runs; their
        ``seconds`` column holds the figure.
    """
    path, path_seconds = critical_path(jobs)
    on_path = jobs[jobs["job"].isin(path)] if len(jobs) else jobs
    crit = (
        (on_path["end"] - on_path["start"]).clip(lower=0.0).groupby(on_path["rule"]).sum()
        if len(on_path)
        else pd.Series(dtype=float)
    )
    g = benchmarks.groupby("rule")
    table = pd.DataFrame(
        {
            "jobs": g.size(),
            "seconds": g["seconds"].sum(),
            "seconds_max": g["seconds"].max(),
            "cpu_seconds": g["cpu_seconds"].sum(),
            "max_rss_mb": g["max_rss_mb"].max(),
        }
    ).reset_index()
    table["jobs"] = table["jobs"].astype("int64")
    total = float(table["seconds"].sum())
    table["share"] = table["seconds"] / total if total > 0 else 0.0
    table["critical_seconds"] = table["rule"].map(crit).fillna(0.0).astype(float)
    table = table.sort_values(["seconds", "rule"], ascending=[False, True], ignore_index=True)
    wall, idle = idle_core_seconds(jobs, runs)
    nan = float("nan")
    summary = pd.DataFrame(
        {
            "rule": list(SUMMARY_ROWS),
            "jobs": np.array(
                [int(table["jobs"].sum()), len(path), len(jobs), len(jobs)], dtype="int64"
            ),
            "seconds": [total, path_seconds, wall, idle],
            "seconds_max": [
                float(table["seconds_max"].max()) if len(table) else nan,
                nan,
                nan,
                nan,
            ],
            "cpu_seconds": [float(table["cpu_seconds"].sum()), nan, nan, nan],
            "max_rss_mb": [float(table["max_rss_mb"].max()) if len(table) else nan, nan, nan, nan],
            "share": [1.0 if total > 0 else 0.0, nan, nan, nan],
            "critical_seconds": [float(table["critical_seconds"].sum()), path_seconds, nan, nan],
        }
    )
    return pd.concat([table, summary], ignore_index=True)
