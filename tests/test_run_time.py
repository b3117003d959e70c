"""The run-time table (issue 15 item 3): per-rule seconds, the critical path through the
job graph and the idle core time, on constructed job records with known answers."""

import base64
import json
import math

import numpy as np
import pandas as pd
import pytest

from skyline.errors import BadInputError
from skyline.experiments.run_time import (
    SUMMARY_ROWS,
    assign_runs,
    critical_path,
    idle_core_seconds,
    job_graph,
    run_time_table,
)
from skyline.experiments.workflow import read_benchmarks, read_job_records, read_snakemake_runs

T0 = 1_800_000_000.0


def _jobs(specs):
    """``specs``: (job, rule, start, end, inputs, outputs), times relative to T0."""
    return pd.DataFrame(
        [
            {
                "job": j,
                "rule": r,
                "start": T0 + s,
                "end": T0 + e,
                "inputs": list(i),
                "outputs": list(o),
            }
            for j, r, s, e, i, o in specs
        ]
    )


# A diamond with a tail: a -> (b, c) -> d, and e alone. On 2 cores:
#   a 0-10, b 10-40, c 10-15, d 40-45 (waits on b), e 15-35.
# The longest chain is a-b-d: 10 + 30 + 5 = 45 s although c-d (a shorter branch) also
# feeds d; e is long (20 s) but on no chain.
DIAMOND = [
    ("a/x", "make", 0, 10, ["data/raw.txt"], ["r/a.txt"]),
    ("b/x", "slow", 10, 40, ["r/a.txt"], ["r/b.txt", "r/b2.txt"]),
    ("c/x", "fast", 10, 15, ["r/a.txt"], ["r/c.txt"]),
    ("d/x", "merge", 40, 45, ["r/b2.txt", "r/c.txt"], ["r/d.txt"]),
    ("e/x", "alone", 15, 35, ["data/raw.txt"], ["r/e.txt"]),
]


def test_job_graph_links_inputs_to_the_jobs_that_made_them():
    g = job_graph(_jobs(DIAMOND))
    assert g == {"a/x": set(), "b/x": {"a/x"}, "c/x": {"a/x"}, "d/x": {"b/x", "c/x"}, "e/x": set()}


def test_critical_path_is_the_longest_chain():
    path, seconds = critical_path(_jobs(DIAMOND))
    assert path == ["a/x", "b/x", "d/x"] and seconds == pytest.approx(45.0)
    # make the short branch long: the path moves to it
    specs = [s if s[0] != "c/x" else ("c/x", "fast", 10, 50, s[4], s[5]) for s in DIAMOND]
    specs = [s if s[0] != "d/x" else ("d/x", "merge", 50, 55, s[4], s[5]) for s in specs]
    path, seconds = critical_path(_jobs(specs))
    assert path == ["a/x", "c/x", "d/x"] and seconds == pytest.approx(55.0)
    # a lone job longer than every chain is the path by itself
    specs = [s if s[0] != "e/x" else ("e/x", "alone", 0, 60, s[4], s[5]) for s in DIAMOND]
    assert critical_path(_jobs(specs)) == (["e/x"], pytest.approx(60.0))
    assert critical_path(_jobs(DIAMOND).iloc[:0]) == ([], 0.0)


def test_critical_path_does_not_depend_on_row_order_and_rejects_a_cycle():
    jobs = _jobs(DIAMOND)
    assert critical_path(jobs.iloc[::-1]) == critical_path(jobs)
    cyclic = _jobs([("p", "r", 0, 1, ["y"], ["x"]), ("q", "r", 1, 2, ["x"], ["y"])])
    with pytest.raises(ValueError, match="cycle"):
        critical_path(cyclic)


def test_idle_core_time_per_run():
    jobs = _jobs(DIAMOND)
    runs = pd.DataFrame({"start": [T0 - 5.0], "cores": [2]})
    wall, idle = idle_core_seconds(jobs, runs)
    # wall 45 s on 2 cores = 90 core seconds; jobs used 10 + 30 + 5 + 5 + 20 = 70
    assert wall == pytest.approx(45.0) and idle == pytest.approx(20.0)
    # a second run (4 cores) holding only a later job: the gap between runs is not wall time
    later = pd.concat(
        [jobs, _jobs([("f/x", "late", 1000, 1010, [], ["r/f.txt"])])], ignore_index=True
    )
    runs2 = pd.DataFrame({"start": [T0 - 5.0, T0 + 999.0], "cores": [2, 4]})
    assert list(assign_runs(later, runs2)) == [0, 0, 0, 0, 0, 1]
    wall, idle = idle_core_seconds(later, runs2)
    assert wall == pytest.approx(55.0) and idle == pytest.approx(20.0 + 4 * 10 - 10)
    assert math.isnan(idle_core_seconds(jobs, runs.iloc[:0])[1])


def test_run_time_table_per_rule_and_summary():
    jobs = _jobs(DIAMOND)
    bench = pd.DataFrame(
        {
            "rule": ["make", "slow", "fast", "merge", "alone", "alone"],
            "job": ["a/x", "b/x", "c/x", "d/x", "e/x", "e/y"],
            "seconds": [10.0, 30.0, 5.0, 5.0, 20.0, 4.0],
            "cpu_seconds": [9.0, 55.0, 4.0, 5.0, 19.0, 3.0],
            "max_rss_mb": [100.0, 900.0, 50.0, 60.0, 200.0, 300.0],
        }
    )
    t = run_time_table(bench, jobs, pd.DataFrame({"start": [T0], "cores": [2]}))
    rules = t[~t["rule"].isin(SUMMARY_ROWS)].set_index("rule")
    assert list(rules.index) == ["slow", "alone", "make", "fast", "merge"]  # most seconds first
    assert rules.loc["alone", "jobs"] == 2 and rules.loc["alone", "seconds"] == pytest.approx(24.0)
    assert rules.loc["alone", "seconds_max"] == pytest.approx(20.0)
    assert rules.loc["alone", "max_rss_mb"] == pytest.approx(300.0)
    assert rules.loc["slow", "cpu_seconds"] == pytest.approx(55.0)
    assert rules["share"].sum() == pytest.approx(1.0)
    assert rules.loc["slow", "share"] == pytest.approx(30.0 / 74.0)
    assert dict(rules["critical_seconds"]) == pytest.approx(
        {"slow": 30.0, "make": 10.0, "merge": 5.0, "fast": 0.0, "alone": 0.0}
    )
    s = t[t["rule"].isin(SUMMARY_ROWS)].set_index("rule")
    assert list(s.index) == list(SUMMARY_ROWS)
    assert (
        s.loc["(all rules)", "seconds"] == pytest.approx(74.0) and s.loc["(all rules)", "jobs"] == 6
    )
    assert (
        s.loc["(critical path)", "seconds"] == pytest.approx(45.0)
        and s.loc["(critical path)", "jobs"] == 3
    )
    assert s.loc["(wall time)", "seconds"] == pytest.approx(45.0)
    assert s.loc["(idle core time)", "seconds"] == pytest.approx(20.0)
    # the table is a plain frame of str / numbers (a report table)
    assert t["rule"].map(type).eq(str).all() and np.issubdtype(t["jobs"].dtype, np.integer)


def _b64(path):
    return base64.urlsafe_b64encode(path.encode()).decode()


def test_readers_of_snakemake_files(tmp_path):
    """Benchmark files, metadata records (one per output, grouped into jobs) and run logs
    in the layouts Snakemake 9 writes."""
    bench = tmp_path / "results" / "benchmarks"
    (bench / "slow").mkdir(parents=True)
    (bench / "slow" / "x.tsv").write_text(
        "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
        "30.5\t0:00:30\t900.1\t1\t1\t1\t0\t0\t95.0\t55.2\n"
    )
    (bench / "make").mkdir()
    (bench / "make" / "a.tsv").write_text("s\th:m:s\tmax_rss\tcpu_time\n10.0\t0:00:10\t-\t9.0\n")
    (bench / "tables").mkdir()
    (bench / "tables" / "t.parquet").write_bytes(b"not a benchmark, not read")
    b = read_benchmarks(bench)
    assert b["job"].tolist() == ["make/a", "slow/x"] and b["rule"].tolist() == ["make", "slow"]
    assert b["seconds"].tolist() == [10.0, 30.5] and b["cpu_seconds"].tolist() == [9.0, 55.2]
    assert math.isnan(b.loc[0, "max_rss_mb"]) and b.loc[1, "max_rss_mb"] == pytest.approx(900.1)
    (bench / "make" / "empty.tsv").write_text("")
    with pytest.raises(BadInputError, match="empty.tsv"):
        read_benchmarks(bench)

    meta = tmp_path / ".snakemake" / "metadata"
    meta.mkdir(parents=True)

    def record(out, rule, h, start, end, inputs, log, incomplete=False):
        rec = {
            "rule": rule,
            "input": inputs,
            "log": [log],
            "job_hash": h,
            "starttime": start,
            "endtime": end,
            "incomplete": incomplete,
        }
        key = _b64(out)
        if len(key) > 40:  # Snakemake splits long keys into '@'-prefixed folders
            parts = [key[i : i + 20] for i in range(0, len(key), 20)]
            path = meta.joinpath(*["@" + p for p in parts[:-1]], parts[-1])
            path.parent.mkdir(parents=True, exist_ok=True)
        else:
            path = meta / key
        path.write_text(json.dumps(rec))

    long_out = "results/" + "deep/" * 12 + "b2.txt"
    record("r/a.txt", "make", 1, T0, T0 + 10, ["data/raw.txt"], "results/logs/make/a.log")
    record("r/b.txt", "slow", 2, T0 + 10, T0 + 39, ["r/a.txt"], "results/logs/slow/x.log")
    record(long_out, "slow", 2, T0 + 10, T0 + 40, ["r/a.txt"], "results/logs/slow/x.log")
    record(
        "r/z.txt", "slow", 3, T0 + 50, None, ["r/a.txt"], "results/logs/slow/z.log", incomplete=True
    )
    jobs = read_job_records(meta)
    assert jobs["job"].tolist() == ["make/a", "slow/x"]
    assert jobs.loc[1, "outputs"] == sorted(["r/b.txt", long_out])
    assert jobs.loc[1, "start"] == T0 + 10 and jobs.loc[1, "end"] == T0 + 40
    assert critical_path(jobs) == (["make/a", "slow/x"], pytest.approx(40.0))
    assert len(read_job_records(tmp_path / "absent")) == 0
    (meta / _b64("r/bad.txt")).write_text("{not json")
    with pytest.raises(BadInputError, match="metadata record"):
        read_job_records(meta)

    logs = tmp_path / ".snakemake" / "log"
    logs.mkdir()
    (logs / "2026-12-16T165706.446808.snakemake.log").write_text(
        "Building DAG of jobs...\nProvided cores: 2\n"
    )
    (logs / "2026-12-16T171438.677662.snakemake.log").write_text(
        "Building DAG of jobs...\nNothing to be done.\n"
    )
    (logs / "2026-12-16T180000.000001.snakemake.log").write_text(
        "Provided cores: 8\nRules claiming\n"
    )
    runs = read_snakemake_runs(logs)
    assert runs["cores"].tolist() == [2, 8]
    assert runs["start"].iloc[1] - runs["start"].iloc[0] == pytest.approx(3773.553193, abs=1e-3)
    assert len(read_snakemake_runs(tmp_path / "absent")) == 0
