"""Rule `edges_keypoints`: training key points (thesis 3.1.2) of the training split.

Output ``results/samples/{dataset}/keypoints.parquet``: image_id str, row int32, col
int32, label bool (True = horizon); 343 positives uniformly along the truth and 343
negatives among the MSEE edges outside the margin, per training image.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np
import pandas as pd

from skyline.data.io import atomic_path, read_manifest, read_rasters
from skyline.edges.sampling import sample_keypoints

with script_logging(snakemake) as log:
    p = snakemake.params
    man = read_manifest(snakemake.input.manifest)
    train = man[man["split"] == "train"]
    if train.empty:
        raise ValueError(f"{snakemake.input.manifest}: data set has no training images")
    edges = read_rasters(snakemake.input.msee, train["image_id"])
    frames = []
    for i, rec in enumerate(train.itertuples(index=False)):
        pts, lab = sample_keypoints(
            rec.gt_rows,
            edges[rec.image_id],
            n_pos=p.sampling["n_pos"],
            n_neg=p.sampling["n_neg"],
            margin=p.sampling["margin"],
            seed=p.seed * 1000003 + i,
        )
        frames.append(
            pd.DataFrame(
                {
                    "image_id": rec.image_id,
                    "row": pts[:, 0].astype(np.int32),
                    "col": pts[:, 1].astype(np.int32),
                    "label": lab,
                }
            )
        )
        if lab.sum() < p.sampling["n_pos"] or (~lab).sum() < p.sampling["n_neg"]:
            log.warning(
                "%s: only %d positive / %d negative key points",
                rec.image_id,
                lab.sum(),
                (~lab).sum(),
            )
    df = pd.concat(frames, ignore_index=True)
    log.info(
        "%d key points (%d horizon) from %d training images", len(df), df["label"].sum(), len(train)
    )
    with atomic_path(snakemake.output[0]) as tmp:
        df.to_parquet(tmp, index=False)
