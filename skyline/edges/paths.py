"""The skylines of the edge-based methods on one image (thesis 2.1.1 and 3.3).

Lie et al.'s path through Canny edges with gap filling and the eq. 2.4 top bias
(:func:`skyline.edges.lie.lie_path`), and the shortest paths (:func:`skyline.dp.shortest_path`)
through the nodal costs of chapter 3.3 (:mod:`skyline.edges.costs`): ``gr`` (G_r, eqs.
3.6-3.9, dense), ``cls_edges`` (the classified edges E_+, 3.3.2), ``cls_scores`` (their
scores S, eq. 3.10) and ``cls_scores_gr`` (S with G_r, eq. 3.11).
"""

from __future__ import annotations

import time

import numpy as np

from skyline.dp import shortest_path
from skyline.edges.costs import classified_edge_cost, gradient_cost, score_cost, score_gradient_cost
from skyline.edges.lie import lie_path
from skyline.edges.msee import canny

__all__ = ["EDGE_METHODS", "edge_method_paths"]

#: The methods of :func:`edge_method_paths`, in their order.
EDGE_METHODS = ("lie", "gr", "cls_edges", "cls_scores", "cls_scores_gr")


def edge_method_paths(image, edges_plus, scores, lie, costs, dp):
    """The path of every method of :data:`EDGE_METHODS` on one image.

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        The photo.
    edges_plus : ndarray of bool (H, W)
        The edges classified as skyline edges, E_+ (3.3.2).
    scores : ndarray of float (H, W)
        Their normalized classifier scores S (eq. 3.10).
    lie : dict
        Lie et al.'s settings: ``canny_sigma``, ``canny_percent_not_edges``, ``delta``,
        ``tog``, ``edge_cost``, ``dummy_cost``, ``fallback_cost`` (the cost of crossing a
        non-edge where no edge path exists; also used by the ``cls_*`` methods then).
    costs : dict
        The nodal costs' settings: ``w1``, ``gradient_sigma`` (eqs. 3.6-3.9), ``tog``,
        ``dummy_cost``, ``edge_cost``, ``w2`` (eq. 3.11).
    dp : dict
        ``delta``, ``link_weight`` and ``intra_stage`` of the DP (2.1.1).

    Returns
    -------
    dict
        Method -> ``(DPResult, seconds, fallback)``: the path, its wall-clock seconds
        (``cls_scores_gr`` includes the G_r map's; not a result) and whether no finite path
        existed and non-nodes were crossed at ``lie["fallback_cost"]``.
    """
    out = {}
    t0 = time.perf_counter()
    edges = canny(image, sigma=lie["canny_sigma"], percent_not_edges=lie["canny_percent_not_edges"])
    res = lie_path(
        edges,
        delta=lie["delta"],
        tog=lie["tog"],
        edge_cost=lie["edge_cost"],
        dummy_cost=lie["dummy_cost"],
        top_bias=True,
        link_weight=dp["link_weight"],
        fallback_cost=lie["fallback_cost"],
    )
    out["lie"] = (res, time.perf_counter() - t0, bool(res.total_cost >= lie["fallback_cost"]))
    t0 = time.perf_counter()
    gr = gradient_cost(image, w1=costs["w1"], sigma=costs["gradient_sigma"])
    t_gr = time.perf_counter() - t0
    t0 = time.perf_counter()
    out["gr"] = (
        shortest_path(
            gr, delta=dp["delta"], link_weight=dp["link_weight"], intra_stage=dp["intra_stage"]
        ),
        t_gr + time.perf_counter() - t0,
        False,
    )
    kw = dict(delta=dp["delta"], tog=costs["tog"], dummy_cost=costs["dummy_cost"])
    variants = {
        "cls_edges": lambda: classified_edge_cost(edges_plus, edge_cost=costs["edge_cost"], **kw),
        "cls_scores": lambda: score_cost(edges_plus, scores, **kw),
        "cls_scores_gr": lambda: score_gradient_cost(edges_plus, scores, gr, w2=costs["w2"], **kw),
    }
    for name, make in variants.items():
        t0 = time.perf_counter()
        cost = make()
        r = shortest_path(cost, delta=dp["delta"], link_weight=dp["link_weight"])
        fell_back = not r.found
        if fell_back:  # no classified edge path: cross the gaps at the fallback cost
            cost = np.where(np.isinf(cost), lie["fallback_cost"], cost)
            r = shortest_path(cost, delta=dp["delta"], link_weight=dp["link_weight"])
        out[name] = (
            r,
            time.perf_counter() - t0 + (t_gr if name == "cls_scores_gr" else 0.0),
            fell_back,
        )
    return out
