"""Rule `dataset_summary`: one row per configured data set (results/tables/datasets.parquet)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

from pathlib import Path

import pandas as pd

from skyline.data.summary import summarize
from skyline.data.io import read_manifest, write_table

with script_logging(snakemake):
    manifests = {Path(p).parent.name: read_manifest(p) for p in snakemake.input.manifests}
    bad = {Path(p).parent.name: pd.read_parquet(p) for p in snakemake.input.bad}
    table = summarize(manifests, bad, snakemake.params.missing)
    write_table(
        table,
        snakemake.output[0],
        title="Data sets",
        thesis_section="4.1",
        notes="Images per data set, their split and ground-truth coverage.",
    )
