"""Rule `edges_msee`: Canny sweep count, MSEE image (thesis eq. 3.1) and edge counts of
every image of a data set.

Outputs: ``msee.parquet`` (bool rasters E_m), ``canny_count.parquet`` (uint8 rasters: in
how many of the sweep's Canny maps each pixel is an edge, so MSEE for any k is
``count > k``), ``edge_counts.parquet`` (image_id str, n_canny int64 -- MATLAB default
``edge(I, 'canny')``, n_canny_first int64 -- Canny at the sweep's lowest thresholds,
n_msee int64) and ``timings`` (image_id, seconds float64 -- the 19-threshold MSEE time;
:func:`skyline.data.io.write_timings`).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import time

import numpy as np
import pandas as pd

from skyline.edges.msee import canny, canny_stack, canny_sweep, msee_from_count, sweep_highs
from skyline.data.image import load_image
from skyline.data.io import atomic_path, read_manifest, split_timings, write_rasters, write_timings

with script_logging(snakemake) as log:
    e = snakemake.params.edges
    highs = sweep_highs(e["high_min"], e["high_max"], e["high_step"])
    man = read_manifest(snakemake.input.manifest)
    msee_maps, counts, stats = {}, {}, []
    for rec in man.itertuples(index=False):
        image = load_image(rec.path)
        t0 = time.perf_counter()
        stack = canny_stack(image, e["sigma"])
        count = canny_sweep(image, highs=highs, ratio=e["low_ratio"], stack=stack)
        m = msee_from_count(count, e["k"], e.get("msee_variant", "thesis"))
        seconds = time.perf_counter() - t0
        plain = canny(
            image,
            sigma=e["baseline_sigma"],
            ratio=e["low_ratio"],
            percent_not_edges=e["baseline_percent_not_edges"],
        )
        msee_maps[rec.image_id] = m
        counts[rec.image_id] = count
        stats.append(
            dict(
                image_id=rec.image_id,
                n_canny=int(plain.sum()),
                n_canny_first=int((count > 0).sum()),
                n_msee=int(m.sum()),
                seconds=seconds,
            )
        )
    log.info(
        "MSEE of %d images, %.1f ms each",
        len(stats),
        1e3 * np.mean([s["seconds"] for s in stats]) if stats else 0.0,
    )
    meta = dict(
        sigma=e["sigma"],
        highs=highs,
        low_ratio=e["low_ratio"],
        k=e["k"],
        variant=e.get("msee_variant", "thesis"),
    )
    write_rasters(msee_maps, snakemake.output.msee, **meta)
    write_rasters(counts, snakemake.output.sweep, **meta)
    df, timings = split_timings(
        pd.DataFrame(stats, columns=["image_id", "n_canny", "n_canny_first", "n_msee", "seconds"])
    )
    with atomic_path(snakemake.output.stats) as tmp:
        df.to_parquet(tmp, index=False)
    write_timings(timings, snakemake.output.timings, title="seconds of the MSEE sweep per image")
