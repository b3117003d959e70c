"""Rule `segment_tables`: accuracy and pixel distance, raw and post-processed (Tables 6.1-6.3).

Per-image scores go to ``results/segment/scores.parquet`` (columns dataset, method,
image_id, postprocessing, accuracy, pixel_distance); each table has one row per (test data
set, method) with the thesis's value for the corresponding thesis row beside ours,
followed by the thesis rows we cannot reproduce (pretrained networks). The seconds per
image of each method (from the timings of rule segment_predict) go to ``speed``.
"""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))

# then, before the library: a job's imports run without the garbage collector
# (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads


import numpy as np
import pandas as pd

from skyline.data.sky_mask import read_truth_sky
from skyline.data.io import atomic_path, read_manifest, read_rasters, read_table, write_timings
from skyline.segment.evaluate import score_segmentation, summarize
from skyline.experiments.report.segment import SEGMENT_TABLES, segmentation_tables


with script_logging(snakemake) as log:
    threads(snakemake)
    pp = dict(snakemake.params.postprocessing)
    datasets, methods = list(snakemake.params.datasets), list(snakemake.params.methods)
    manifests = dict(zip(datasets, snakemake.input.manifests))
    # the rule lists masks and timings as expand(dataset x method), in that order
    mask_files = dict(zip([(ds, m) for ds in datasets for m in methods], snakemake.input.masks))
    timing_files = dict(zip([(ds, m) for ds in datasets for m in methods], snakemake.input.timings))
    rows = []
    for ds in datasets:
        man = read_manifest(manifests[ds])
        test = man[man["split"] == "test"].set_index("image_id", drop=False)
        preds = {m: read_rasters(mask_files[ds, m]) for m in methods}
        for rec in test.itertuples(index=False):
            shape = (int(rec.height), int(rec.width))
            gt = read_truth_sky(
                rec.gt_rows, rec.has_horizon, getattr(rec, "sky_mask_path", None), shape
            )
            for m in methods:
                if rec.image_id not in preds[m]:
                    raise KeyError(f"{mask_files[ds, m]} lacks image {rec.image_id}")
                recs, _ = score_segmentation(
                    preds[m][rec.image_id],
                    gt,
                    rec.gt_rows,
                    min_ratio=pp["min_object_ratio"],
                    hole_connectivity=pp["hole_connectivity"],
                    object_connectivity=pp["object_connectivity"],
                )
                for r in recs:
                    rows.append(dict(dataset=ds, method=m, image_id=rec.image_id, **r))
        log.info("%s: scored %d test images x %d methods", ds, len(test), len(methods))
    scores = pd.DataFrame(
        rows,
        columns=["dataset", "method", "image_id", "postprocessing", "accuracy", "pixel_distance"],
    )
    with atomic_path(snakemake.output.scores) as tmp:
        scores.to_parquet(tmp, index=False)
    summary = summarize(scores)
    speed = []
    for ds in datasets:
        for m in methods:
            t = read_table(timing_files[ds, m])
            speed.append(
                dict(
                    dataset=ds,
                    method=m,
                    n_images=int(len(t)),
                    seconds_per_image=float(t["seconds"].mean()) if len(t) else np.nan,
                )
            )
    write_timings(
        pd.DataFrame(speed),
        snakemake.output.speed,
        title="Run time of the segmentation methods (Tables 6.1-6.3), seconds per image",
    )

    for kind, table in segmentation_tables(
        summary, methods, snakemake.params.train_dataset, datasets
    ).items():
        table.write(getattr(snakemake.output, SEGMENT_TABLES[kind][0]))
        log.info("%s\n%s", table.title, table.df.to_string(index=False))
