"""Rule `collection_merge`: the shards of a collection merged into one detections table
(sorted by photo path) and one list of bad inputs."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import pandas as pd

from skyline.data.io import read_collection, read_table, write_collection, write_table

with script_logging(snakemake) as log:
    parts = [read_collection(f) for f in snakemake.input.detections]
    detections = pd.concat(parts, ignore_index=True).sort_values("source_path", kind="stable")
    bad = pd.concat([read_table(f) for f in snakemake.input.bad], ignore_index=True)
    bad = bad.sort_values(["path", "reason"], kind="stable").reset_index(drop=True)
    write_collection(detections.reset_index(drop=True), snakemake.output.detections)
    write_table(
        bad,
        snakemake.output.bad,
        title="Collection: photos not processed",
        notes=f"paths relative to {snakemake.params.root}",
    )
    truth = detections["error"].notna()
    log.info(
        "%d photos in %d shards, %d bad inputs; verdicts %s; %d with truth, median error %.2f px",
        len(detections),
        len(parts),
        len(bad),
        detections["verdict"].value_counts().to_dict(),
        int(truth.sum()),
        detections.loc[truth, "error"].median() if truth.any() else float("nan"),
    )
