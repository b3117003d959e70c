"""Rule `report`: results/report/index.html (self-contained) and report.md, both
byte-identical for the same config and seed, and the run times of the stages
(results/benchmarks/report/speed.md, from the timing tables of results/benchmarks/)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

from pathlib import Path

import pandas as pd

from skyline.data.io import atomic_path
from skyline.experiments.report import collect, render, speed_markdown

with script_logging(snakemake) as log:
    out_md = Path(snakemake.output.md)
    # exactly the rules' outputs the stages registered (a stale file in results/ stays out)
    sections, missing = collect(None, None, snakemake.input.tables, snakemake.input.figures)
    skipped = []
    for p in snakemake.input.bad:
        df = pd.read_parquet(p)
        if len(df):
            df.insert(0, "dataset", Path(p).parent.name)
            skipped.append(df)
    skipped = pd.concat(skipped, ignore_index=True) if skipped else None
    md, html = render(
        sections, missing, snakemake.params.title, skipped=skipped, md_dir=out_md.parent
    )
    with atomic_path(out_md) as tmp:
        tmp.write_text(md)
    with atomic_path(snakemake.output.html) as tmp:
        tmp.write_text(html)
    with atomic_path(snakemake.output.speed) as tmp:
        tmp.write_text(speed_markdown(snakemake.input.speed, snakemake.params.title))
    log.info(
        "report: %d sections, %d missing items", sum(map(len, sections.values())), len(missing)
    )
