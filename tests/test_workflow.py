"""The Snakefile end to end on a tiny config (tests/data/tiny_config.yaml), within minutes."""

import hashlib
from pathlib import Path

import pandas as pd
import pytest
import workflow_runs as wr
import yaml

from skyline.data.io import TIMING_COLUMNS, read_manifest

pytestmark = pytest.mark.workflow

REPO = Path(__file__).resolve().parent.parent


def _snakemake(workdir, *args, check=True):
    return wr.run(wr.tiny_command(workdir, *args), check=check)


def _planned_rules(workdir, *args):
    return wr.planned_jobs(_snakemake(workdir, "-n", *args))


def test_full_run_produces_report(tiny_run):
    report = (tiny_run / "results" / "report" / "index.html").read_text()
    assert "<table>" in report and "data:image/png;base64," in report
    md = (tiny_run / "results" / "report" / "report.md").read_text()
    assert "Data sets" in md
    datasets = pd.read_parquet(tiny_run / "results" / "tables" / "datasets.parquet")
    assert set(datasets["dataset"]) >= {"basalt", "web"}
    m = read_manifest(tiny_run / "results" / "data" / "basalt" / "manifest.parquet")
    assert (m["split"] == "train").sum() == 3
    for rule_dir in (tiny_run / "results" / "logs").iterdir():
        assert any(rule_dir.iterdir()), f"rule {rule_dir.name} wrote no log"
    # the grouped cross-validation of the context method ran beside the thesis method
    cv = pd.read_parquet(tiny_run / "results" / "tables" / "table_context_cv.parquet")
    assert set(cv["dataset"]) == {"alps", "web"}
    # the context method, the shipped thesis method, and the same judged by real-path verifiers
    assert cv["method"].nunique() == 3 and cv["method"].str.endswith("(real verifier)").sum() == 2
    rec = pd.read_parquet(tiny_run / "results" / "context" / "crossval.parquet")
    assert set(rec["fold"]) == {0, 1} and rec.groupby("image_id")["fold"].nunique().max() == 1
    assert "fig_4_real_failures" in md
    # the thin-sky measure by the same folds, in the report's chapter 5
    thin = pd.read_parquet(tiny_run / "results" / "tables" / "table_context_thin_sky.parquet")
    assert set(thin["dataset"]) == {"alps", "web"} and 0 in set(thin["sky_rows"])
    chapter5 = md.split("## Chapter 5", 1)[1].split("\n## ", 1)[0]
    assert "table_context_thin_sky" in chapter5
    # chapter 6 by grouped cross-validation on the (here synthetic) photos with sky masks
    t61 = pd.read_parquet(tiny_run / "results" / "tables" / "table_6_1_real.parquet")
    assert set(t61["method"]) == {"dcsi", "fcn8s"} and {"accuracy", "accuracy_thesis"} <= set(
        t61.columns
    )
    assert set(t61["postprocessing"]) == {"raw", "pp1", "pp2"}


def test_nothing_left_to_do_and_param_change_reruns_only_dependants(tiny_run):
    assert _planned_rules(tiny_run) == {}
    tiny = yaml.safe_load((tiny_run / "tiny.yaml").read_text())
    tiny.setdefault("report", {})["title"] = "changed title"
    (tiny_run / "tiny.yaml").write_text(yaml.safe_dump(tiny))
    try:
        assert _planned_rules(tiny_run) == {"report": 1, "all": 1}
    finally:
        tiny["report"]["title"] = "skyline tiny"
        (tiny_run / "tiny.yaml").write_text(yaml.safe_dump(tiny))


def test_same_seed_same_outputs(tiny_run, tmp_path):
    """Rebuilding a manifest from the same config and seed gives identical bytes."""
    target = "results/data/web/manifest.parquet"
    before = (tiny_run / target).read_bytes()
    images = sorted((tiny_run / "results" / "data" / "web" / "images").iterdir())
    image_bytes = [p.read_bytes() for p in images]
    _snakemake(tiny_run, "-f", target)
    assert (tiny_run / target).read_bytes() == before
    assert [p.read_bytes() for p in images] == image_bytes


def test_typo_in_config_key_fails_with_its_name(tmp_path):
    tiny = yaml.safe_load((REPO / "tests" / "data" / "tiny_config.yaml").read_text())
    tiny["sed"] = 1
    (tmp_path / "tiny.yaml").write_text(yaml.safe_dump(tiny))
    out = _snakemake(tmp_path, "-n", check=False)
    assert out.returncode != 0
    assert "sed" in out.stdout + out.stderr and "unknown config key" in out.stdout + out.stderr


def _result_hashes(workdir, skip=("logs", "benchmarks")):
    """sha256 of every file under results/ except the folders ``skip``."""
    root = workdir / "results"
    return {
        p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file() and p.relative_to(root).parts[0] not in skip
    }


def test_timings_live_only_in_the_benchmark_files(tiny_run):
    for path in sorted((tiny_run / "results").rglob("*.parquet")):
        rel = path.relative_to(tiny_run / "results")
        cols = set(pd.read_parquet(path).columns)
        if rel.parts[0] == "benchmarks":
            continue
        assert not cols & set(TIMING_COLUMNS), (
            f"{rel} holds timing column(s) {cols & set(TIMING_COLUMNS)}"
        )
    speed = (tiny_run / "results" / "benchmarks" / "report" / "speed.md").read_text()
    assert "seconds_per_image" in speed and "msee_ms_mean" in speed
    t = pd.read_parquet(tiny_run / "results" / "benchmarks" / "edges_paths" / "web.timings.parquet")
    assert set(t.columns) == {"image_id", "method", "seconds"} and (t["seconds"] > 0).all()


def test_run_time_table_covers_every_job(tiny_run):
    """results/benchmarks/tables/run_time.parquet: every rule that ran before it, its jobs
    counted once, a critical path no longer than the run, on the report's run-time page."""
    bench = tiny_run / "results" / "benchmarks"
    t = pd.read_parquet(bench / "tables" / "run_time.parquet").set_index("rule")
    tsv = [p for p in bench.rglob("*.tsv") if p.parent.name not in ("run_time", "report")]
    summary = ["(all rules)", "(critical path)", "(wall time)", "(idle core time)"]
    assert set(t.index) == {p.parent.name for p in tsv} | set(summary)
    assert t.loc["(all rules)", "jobs"] == len(tsv) == t.drop(summary)["jobs"].sum()
    path, wall = t.loc["(critical path)", "seconds"], t.loc["(wall time)", "seconds"]
    # every chain starts at a data set or at the DEM's horizon index: at least a manifest or
    # an index shard and the job that reads it
    assert 0 < path <= wall + 1e-6 and t.loc["(critical path)", "jobs"] >= 2
    starts = [r for r in ("manifest_synthetic", "locate_index_tile") if r in t.index]
    assert t.loc[starts, "critical_seconds"].max() > 0
    assert t.loc["(all rules)", "critical_seconds"] == pytest.approx(path)
    assert t.loc["(idle core time)", "seconds"] >= -1e-6
    speed = (bench / "report" / "speed.md").read_text()
    assert "## run_time" in speed and "(critical path)" in speed


def test_same_config_and_seed_give_byte_identical_results(tiny_run, tiny_run_again):
    """A second run of the tiny config in a fresh folder (``tiny_run_again``, run beside
    the first) gives the same bytes in every result file, the rendered data
    sets included (logs and benchmarks/ hold wall-clock times)."""
    first, again = _result_hashes(tiny_run), _result_hashes(tiny_run_again)
    assert sorted(first) == sorted(again)
    assert len(first) > 100 and any(k.startswith("data/") for k in first)
    differ = sorted(k for k in first if first[k] != again[k])
    assert differ == [], f"{len(differ)} of {len(first)} result files differ: {differ[:10]}"
    run_time = pd.read_parquet(
        tiny_run_again / "results" / "benchmarks" / "tables" / "run_time.parquet"
    )
    print("second tiny run:\n" + run_time.to_string())
