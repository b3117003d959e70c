"""Rule `edges_paths`: skylines of Lie et al. (2.1.1) and of the edge-based method's
nodal costs (3.3) for every image of a data set.

Outputs ``results/paths/{dataset}/{method}.parquet`` (paths contract plus ``error``, the
eq. 4.1 mean absolute error against the truth, and ``fallback``, True where no finite
path existed and non-nodes were crossed at ``lie.fallback_cost``) for the methods
``lie`` (Canny edges, gap filling, eq. 2.4 bias), ``gr`` (G_r, eqs. 3.6-3.9, dense),
``cls_edges`` (SIFT+HOG classified edges E_+, 3.3.2), ``cls_scores`` (their scores S,
eq. 3.10) and ``cls_scores_gr`` (S with G_r, eq. 3.11). The seconds of each path go to
``timings`` (image_id, method, seconds; :func:`skyline.data.io.write_timings`).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np
import pandas as pd

from skyline.data.image import load_image
from skyline.data.io import read_manifest, read_rasters, split_timings, write_paths, write_timings
from skyline.data.metrics import mean_abs_error
from skyline.edges.paths import EDGE_METHODS, edge_method_paths

with script_logging(snakemake) as log:
    p = snakemake.params
    man = read_manifest(snakemake.input.manifest)
    eplus = read_rasters(snakemake.input.eplus)
    scores = read_rasters(snakemake.input.scores)
    out = {m: [] for m in EDGE_METHODS}
    n_fallback = 0
    for rec in man.itertuples(index=False):
        image = load_image(rec.path)
        results = edge_method_paths(
            image,
            eplus[rec.image_id],
            scores[rec.image_id].astype(np.float64),
            p.lie,
            p.costs,
            p.dp,
        )
        n_fallback += int(results["lie"][2])
        for name, (r, sec, fell_back) in results.items():
            out[name].append(
                dict(
                    image_id=rec.image_id,
                    method=name,
                    rows=r.rows,
                    start_col=r.start_col,
                    end_col=r.end_col,
                    cost_mean=r.cost_mean,
                    cost_std=r.cost_std,
                    seconds=sec,
                    error=mean_abs_error(r.rows, rec.gt_rows),
                    fallback=bool(fell_back),
                )
            )
    log.info("%d images; Lie et al. needed the fallback cost on %d", len(man), n_fallback)
    timings = []
    for name in EDGE_METHODS:
        df, t = split_timings(pd.DataFrame(out[name]), ("image_id", "method"))
        log.info("%-14s mean error %.3f", name, df["error"].mean() if len(df) else float("nan"))
        write_paths(df, getattr(snakemake.output, name))
        timings.append(t)
    write_timings(
        pd.concat(timings, ignore_index=True),
        snakemake.output.timings,
        title="seconds per image and method of rule edges_paths",
    )
