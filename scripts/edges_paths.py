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

import time

import numpy as np
import pandas as pd

from skyline.edges.costs import classified_edge_cost, gradient_cost, score_cost, score_gradient_cost
from skyline.dp import shortest_path
from skyline.edges.msee import canny
from skyline.data.image import load_image
from skyline.data.io import read_manifest, read_rasters, split_timings, write_paths, write_timings
from skyline.edges.lie import lie_path
from skyline.data.metrics import mean_abs_error
from skyline.workflow import script_logging

METHODS = ("lie", "gr", "cls_edges", "cls_scores", "cls_scores_gr")

with script_logging(snakemake) as log:
    p = snakemake.params
    lie, costs, dp = p.lie, p.costs, p.dp
    man = read_manifest(snakemake.input.manifest)
    eplus = read_rasters(snakemake.input.eplus)
    scores = read_rasters(snakemake.input.scores)
    out = {m: [] for m in METHODS}
    n_fallback = 0
    for rec in man.itertuples(index=False):
        image = load_image(rec.path)
        ep = eplus[rec.image_id]
        sc = scores[rec.image_id].astype(np.float64)
        results = {}
        t0 = time.perf_counter()
        edges = canny(image, sigma=lie["canny_sigma"], percent_not_edges=lie["canny_percent_not_edges"])
        res = lie_path(edges, delta=lie["delta"], tog=lie["tog"], edge_cost=lie["edge_cost"],
                       dummy_cost=lie["dummy_cost"], top_bias=True, link_weight=dp["link_weight"],
                       fallback_cost=lie["fallback_cost"])
        fell_back = {"lie": bool(res.total_cost >= lie["fallback_cost"])}
        n_fallback += int(fell_back["lie"])
        results["lie"] = (res, time.perf_counter() - t0)
        t0 = time.perf_counter()
        gr = gradient_cost(image, w1=costs["w1"], sigma=costs["gradient_sigma"])
        t_gr = time.perf_counter() - t0
        t0 = time.perf_counter()
        results["gr"] = (shortest_path(gr, delta=dp["delta"], link_weight=dp["link_weight"],
                                       intra_stage=dp["intra_stage"]), t_gr + time.perf_counter() - t0)
        kw = dict(delta=dp["delta"], tog=costs["tog"], dummy_cost=costs["dummy_cost"])
        variants = {
            "cls_edges": lambda: classified_edge_cost(ep, edge_cost=costs["edge_cost"], **kw),
            "cls_scores": lambda: score_cost(ep, sc, **kw),
            "cls_scores_gr": lambda: score_gradient_cost(ep, sc, gr, w2=costs["w2"], **kw),
        }
        for name, make in variants.items():
            t0 = time.perf_counter()
            cost = make()
            r = shortest_path(cost, delta=dp["delta"], link_weight=dp["link_weight"])
            fell_back[name] = not r.found
            if not r.found:      # no classified edge path: cross the gaps at the fallback cost
                cost = np.where(np.isinf(cost), lie["fallback_cost"], cost)
                r = shortest_path(cost, delta=dp["delta"], link_weight=dp["link_weight"])
            results[name] = (r, time.perf_counter() - t0 + (t_gr if name == "cls_scores_gr" else 0.0))
        for name, (r, sec) in results.items():
            out[name].append(dict(image_id=rec.image_id, method=name, rows=r.rows,
                                  start_col=r.start_col, end_col=r.end_col, cost_mean=r.cost_mean,
                                  cost_std=r.cost_std, seconds=sec,
                                  error=mean_abs_error(r.rows, rec.gt_rows),
                                  fallback=bool(fell_back.get(name, False))))
    log.info("%d images; Lie et al. needed the fallback cost on %d", len(man), n_fallback)
    timings = []
    for name in METHODS:
        df, t = split_timings(pd.DataFrame(out[name]), ("image_id", "method"))
        log.info("%-14s mean error %.3f", name, df["error"].mean() if len(df) else float("nan"))
        write_paths(df, getattr(snakemake.output, name))
        timings.append(t)
    write_timings(pd.concat(timings, ignore_index=True), snakemake.output.timings,
                  title="seconds per image and method of rule edges_paths")
