"""Rule `segment_predict`: raw sky masks of a data set's test split by one method (thesis 6.2).

Writes the masks (raster Parquet, bool, True = sky) and the skylines as a paths table
(the DP path for dcsi / ale, the first non-sky row of the mask for the networks; a
column that is all sky has NaN); the seconds each image took go to ``timings``
(image_id, method, seconds; :func:`skyline.data.io.write_timings`).
"""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))

# then, before the library: a job's imports run without the garbage collector
# (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import time

import numpy as np
import pandas as pd

from skyline.data.image import load_image
from skyline.data.io import (
    load_skops,
    read_manifest,
    split_timings,
    write_paths,
    write_rasters,
    write_timings,
)
from skyline.segment.predict import NETWORKS, segment_sky

# the only non-default type an ExtraTreesClassifier file holds
ALE_TRUSTED = ["sklearn.tree._tree.Tree"]


def _load(method, model_path, n_threads):
    """The method's model and the width it works at."""
    # skops (scikit-learn) and torch take about 2.3 and 1.5 CPU seconds to import, more
    # than a tiny data set takes to segment: only what the method needs
    if method == "dcsi":
        from skyline.edgeless.dcsi import load_model

        return load_model(model_path)[0], None
    if method == "ale":
        return load_skops(model_path, ALE_TRUSTED), None
    if method in NETWORKS:
        import torch

        from skyline.segment.training import load_network

        torch.set_num_threads(n_threads)
        net, blob = load_network(model_path)
        return net, blob["extra"].get("work_width")
    raise ValueError(f"unknown segmentation method {method!r}")


with script_logging(snakemake) as log:
    n = threads(snakemake)
    method = snakemake.params.method
    manifest = read_manifest(snakemake.input.manifest)
    test = manifest[manifest["split"] == "test"]
    model, work_width = _load(method, snakemake.input.model, n)
    settings, seed = dict(snakemake.params.settings), int(snakemake.params.seed)
    masks, recs = {}, []
    for rec in test.itertuples(index=False):
        image = load_image(rec.path)
        t0 = time.perf_counter()
        sky, rows = segment_sky(image, method, model, settings, seed, work_width)
        seconds = time.perf_counter() - t0
        masks[rec.image_id] = sky
        recs.append(
            dict(
                image_id=rec.image_id,
                method=f"segment_{method}",
                rows=rows,
                start_col=0,
                end_col=sky.shape[1] - 1,
                cost_mean=np.nan,
                cost_std=np.nan,
                seconds=seconds,
            )
        )
    write_rasters(masks, snakemake.output.masks, method=method, convention="True = sky")
    paths, timings = split_timings(
        pd.DataFrame.from_records(
            recs,
            columns=[
                "image_id",
                "method",
                "rows",
                "start_col",
                "end_col",
                "cost_mean",
                "cost_std",
                "seconds",
            ],
        ),
        ("image_id", "method"),
    )
    write_paths(paths, snakemake.output.paths)
    write_timings(timings, snakemake.output.timings, title=f"seconds per image of segment_{method}")
    log.info(
        "%s on %s: %d images, %.3f s per image",
        method,
        snakemake.wildcards.dataset,
        len(recs),
        float(timings["seconds"].mean()) if len(recs) else float("nan"),
    )
