"""Rule `manifest`: build results/data/{dataset}/manifest.parquet."""

# first: a job's imports run without the garbage collector (skyline.workflow)
from skyline.workflow import script_logging, threads

from pathlib import Path

import pandas as pd

from skyline.data import build_manifest
from skyline.data.io import atomic_path, write_manifest

with script_logging(snakemake) as log:
    threads(snakemake)
    out = Path(snakemake.output.manifest)
    df, bad = build_manifest(snakemake.params.dataset, out.parent, seed=snakemake.params.seed,
                             synth=snakemake.params.synth, on_bad_input=snakemake.params.on_bad_input,
                             progress=True)
    for item in bad:
        log.warning("skipped %s: %s", item.path, item.reason)
    write_manifest(df, out)
    bad_df = pd.DataFrame({"path": [b.path for b in bad], "reason": [b.reason for b in bad]},
                          columns=["path", "reason"]).astype(str)
    with atomic_path(snakemake.output.bad) as tmp:
        bad_df.to_parquet(tmp, index=False)
    log.info("%d images (%d train), %d skipped", len(df), int((df["split"] == "train").sum()), len(bad))
