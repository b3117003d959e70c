"""Rule `segment_predict`: raw sky masks of a data set's test split by one method (thesis 6.2).

Writes the masks (raster Parquet, bool, True = sky) and the skylines as a paths table
(the DP path for dcsi / ale, the first non-sky row of the mask for the networks; a
column that is all sky has NaN); the seconds each image took go to ``timings``
(image_id, method, seconds; :func:`skyline.data.io.write_timings`).
"""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))

import time

import numpy as np
import pandas as pd

from skyline.errors import BadInputError
from skyline.data.image import load_image
from skyline.data.io import read_manifest, split_timings, write_paths, write_rasters, write_timings
from skyline.segment import rows_from_sky
from skyline.workflow import script_logging, threads

# the only non-default type an ExtraTreesClassifier file holds
ALE_TRUSTED = ["sklearn.tree._tree.Tree"]


def _segmenter(method, model_path, settings, seed, n_threads):
    # Each method imports only what it needs: skops (scikit-learn) and torch take about
    # 3.5 and 2 CPU seconds to import, more than a tiny data set takes to segment.
    if method == "dcsi":
        from skyline.edgeless.dcsi import load_model
        from skyline.segment.dcsi_dp import segment_dcsi

        model, _ = load_model(model_path)
        return lambda image: segment_dcsi(image, model, delta=settings["delta"],
                                          link_weight=settings["link_weight"],
                                          score_norm=settings["score_norm"])
    if method == "ale":
        import skops.io as sio

        from skyline.segment import ale

        untrusted = set(sio.get_untrusted_types(file=model_path)) - set(ALE_TRUSTED)
        if untrusted:
            raise BadInputError(model_path, f"unexpected types in the model file: {sorted(untrusted)}")
        clf = sio.load(model_path, trusted=ALE_TRUSTED)
        params = ale.ALEParams(**settings, seed=seed)
        return lambda image: ale.segment_ale(clf, image, params)
    if method in ("fcn8s", "fcn16s", "fcn32s", "segnet"):
        import torch

        from skyline.segment.training import load_network, predict_sky

        torch.set_num_threads(n_threads)
        net, blob = load_network(model_path)
        width = blob["extra"].get("work_width")

        def run(image):
            sky = predict_sky(net, image, work_width=width)
            return sky, rows_from_sky(sky)
        return run
    raise ValueError(f"unknown segmentation method {method!r}")


with script_logging(snakemake) as log:
    n = threads(snakemake)
    method = snakemake.params.method
    manifest = read_manifest(snakemake.input.manifest)
    test = manifest[manifest["split"] == "test"]
    segment = _segmenter(method, snakemake.input.model, dict(snakemake.params.settings),
                         int(snakemake.params.seed), n)
    masks, recs = {}, []
    for rec in test.itertuples(index=False):
        image = load_image(rec.path)
        t0 = time.perf_counter()
        sky, rows = segment(image)
        seconds = time.perf_counter() - t0
        if sky.shape != image.shape[:2]:
            raise AssertionError(f"{method} returned a {sky.shape} mask for a {image.shape[:2]} image")
        masks[rec.image_id] = sky
        w = sky.shape[1]
        rows = np.where(np.asarray(rows) >= sky.shape[0], np.nan, rows).astype(np.float32)
        recs.append(dict(image_id=rec.image_id, method=f"segment_{method}", rows=rows,
                         start_col=0, end_col=w - 1, cost_mean=np.nan, cost_std=np.nan,
                         seconds=seconds))
    write_rasters(masks, snakemake.output.masks, method=method, convention="True = sky")
    paths, timings = split_timings(pd.DataFrame.from_records(
        recs, columns=["image_id", "method", "rows", "start_col", "end_col", "cost_mean", "cost_std",
                       "seconds"]), ("image_id", "method"))
    write_paths(paths, snakemake.output.paths)
    write_timings(timings, snakemake.output.timings, title=f"seconds per image of segment_{method}")
    log.info("%s on %s: %d images, %.3f s per image", method, snakemake.wildcards.dataset,
             len(recs), float(timings["seconds"].mean()) if len(recs) else float("nan"))
