"""Rule `manifest`: build results/data/{dataset}/manifest.parquet."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

from pathlib import Path

import pandas as pd

from skyline.data import build_manifest
from skyline.synth import synthetic_manifest
from skyline.data.io import atomic_path, write_manifest

with script_logging(snakemake) as log:
    threads(snakemake)
    out = Path(snakemake.output.manifest)
    dataset = snakemake.params.dataset
    if dataset["kind"] == "synthetic":
        df, bad = synthetic_manifest(
            dataset,
            out.parent,
            seed=snakemake.params.seed,
            synth=snakemake.params.synth,
            progress=True,
        )
    else:
        df, bad = build_manifest(
            dataset,
            out.parent,
            seed=snakemake.params.seed,
            on_bad_input=snakemake.params.on_bad_input,
        )
    for item in bad:
        log.warning("skipped %s: %s", item.path, item.reason)
    write_manifest(df, out)
    bad_df = pd.DataFrame(
        {"path": [b.path for b in bad], "reason": [b.reason for b in bad]},
        columns=["path", "reason"],
    ).astype(str)
    with atomic_path(snakemake.output.bad) as tmp:
        bad_df.to_parquet(tmp, index=False)
    log.info(
        "%d images (%d train), %d skipped", len(df), int((df["split"] == "train").sum()), len(bad)
    )
