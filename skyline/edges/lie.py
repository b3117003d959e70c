"""Lie et al. [3]: horizon detection on a binary edge map (thesis 2.1.1).

The edge map ``E`` (eq. 2.1) becomes a multi-stage graph whose nodes are the edge pixels,
each with a low cost ``l`` (eq. 2.2); non-edge pixels are forbidden. Links join nodes of
consecutive stages within ``delta`` rows at cost ``|i - k|`` (eq. 2.3). Edge gaps are
bridged by *dummy nodes* of high cost (gap filling), and the nodes of the first and last
stage get the cost ``(i + 1)^2`` (eq. 2.4), which biases the solution to the top of the
image. The shortest source-to-sink path (:func:`skyline.dp.shortest_path`) is the
horizon.

Gap filling (thesis 2.1.1, Figure 2.1 b-d), as implemented here: an edge node ``(i, j)``
with no edge node within ``delta`` rows in stage ``j + 1`` opens a search window over the
stages ``j + g``, ``g = 2 .. tog`` (tolerance of gap), restricted to the rows reachable
with ``delta``-steps, ``|k - i| <= delta * g``. The nearest stage of the window that holds
edge nodes is taken and *every* edge node ``k`` found there is joined to ``(i, j)`` by
dummy nodes on the straight line between them, at rows ``round(i + (k - i) t / g)`` of the
stages ``j + t``, ``t = 1 .. g - 1`` (each step then moves at most ``delta`` rows, so the
chain is a valid path). Dummy nodes already being edge nodes keep their edge cost.

The thesis's edge-based method (3.2.2, 3.3.2-3.3.4) reuses the same gap filling on the
horizon-classified edges, without the bias of eq. 2.4 (``top_bias=False``).

Row indices ``i`` are 0-based (row 0 is the top of the image), so eq. 2.4 gives the top
row the cost 1.
"""

from __future__ import annotations

import numba
import numpy as np

from skyline.dp import shortest_path

__all__ = ["fill_gaps", "lie_cost", "lie_path"]


@numba.njit(cache=True)
def _fill_gaps(edges, delta, tog):
    h, w = edges.shape
    dummy = np.zeros((h, w), np.bool_)
    for j in range(w - 1):
        for i in range(h):
            if not edges[i, j]:
                continue
            lo = max(0, i - delta)
            hi = min(h - 1, i + delta)
            linked = False
            for k in range(lo, hi + 1):
                if edges[k, j + 1]:
                    linked = True
                    break
            if linked:
                continue
            for g in range(2, tog + 1):
                jg = j + g
                if jg >= w:
                    break
                lo = max(0, i - delta * g)
                hi = min(h - 1, i + delta * g)
                found = False
                for k in range(lo, hi + 1):
                    if not edges[k, jg]:
                        continue
                    found = True
                    for t in range(1, g):
                        r = int(np.floor(i + (k - i) * t / g + 0.5))
                        if not edges[r, j + t]:
                            dummy[r, j + t] = True
                if found:
                    break
    return dummy


def fill_gaps(edges, delta=1, tog=4):
    """Dummy nodes of the gap-filling step of Lie et al. (thesis 2.1.1).

    Parameters
    ----------
    edges : bool (H, W)
        Binary edge map ``E`` (eq. 2.1).
    delta : int
        Link neighbourhood of the DP (eq. 2.3).
    tog : int
        Tolerance of gap: the search window spans stages ``j + 2 .. j + tog``.

    Returns
    -------
    bool (H, W)
        The dummy nodes (never an edge pixel). See the module docstring for the rule.
    """
    edges = np.ascontiguousarray(edges, dtype=bool)
    if edges.ndim != 2:
        raise ValueError(f"edges must be (H, W), got shape {edges.shape}")
    if int(delta) < 0 or int(tog) < 0:
        raise ValueError("delta and tog must be >= 0")
    return _fill_gaps(edges, int(delta), int(tog))


def lie_cost(
    edges,
    delta=1,
    tog=4,
    edge_cost=1.0,
    dummy_cost=10.0,
    nonedge_cost=np.inf,
    top_bias=True,
    node_cost=None,
):
    """Nodal-cost map Psi of Lie et al. (eqs. 2.2 and 2.4) with gap filling.

    Parameters
    ----------
    edges : bool (H, W)
        Edge map ``E`` (eq. 2.1) or the classified edges ``E_+`` (eq. 3.3).
    delta, tog : int
        DP neighbourhood and tolerance of gap (see :func:`fill_gaps`).
    edge_cost : float
        Cost ``l`` of an edge node (eq. 2.2 / 3.4).
    dummy_cost : float
        The high cost of a gap-filling dummy node.
    nonedge_cost : float
        Cost of every other pixel; ``inf`` (eq. 2.2) forbids it.
    top_bias : bool
        Apply eq. 2.4: every node of the first and last stage costs ``(i + 1)^2``. As in
        the equation, this holds for all pixels of those two stages, edge or not (a
        MATLAB Canny map never has edge pixels in the border columns, so reading eq. 2.4
        as "edge nodes only" would leave the first stage empty).
    node_cost : float (H, W), optional
        Per-node costs replacing ``edge_cost`` on the edge pixels (the classified edge
        scores of eq. 3.10 or their mix with G_r, eq. 3.11).

    Returns
    -------
    float64 (H, W)
    """
    edges = np.asarray(edges, dtype=bool)
    h, w = edges.shape
    cost = np.full((h, w), float(nonedge_cost), dtype=np.float64)
    cost[fill_gaps(edges, delta, tog)] = float(dummy_cost)
    if node_cost is None:
        cost[edges] = float(edge_cost)
    else:
        node_cost = np.asarray(node_cost, dtype=np.float64)
        if node_cost.shape != edges.shape:
            raise ValueError(f"node_cost shape {node_cost.shape} != edges shape {edges.shape}")
        cost[edges] = node_cost[edges]
    if top_bias:
        bias = (np.arange(h, dtype=np.float64) + 1.0) ** 2
        cost[:, 0] = bias
        cost[:, -1] = bias
    return cost


def lie_path(
    edges,
    delta=1,
    tog=4,
    edge_cost=1.0,
    dummy_cost=10.0,
    nonedge_cost=np.inf,
    top_bias=True,
    link_weight=0.0,
    fallback_cost=1e6,
    node_cost=None,
):
    """Horizon of Lie et al. [3] (thesis 2.1.1): gap filling, eq. 2.4 bias, DP.

    When no finite path exists (a gap wider than ``tog`` stages, or a stage without
    nodes), the non-edge pixels are given the finite ``fallback_cost`` and the DP is run
    again, so a path is always returned (it crosses the gap with as few non-edge nodes
    as possible); ``fallback_cost=None`` returns the empty result instead.

    Parameters
    ----------
    edges : ndarray of bool (H, W)
        The edge map (nodes of eq. 2.2).
    delta : int
        DP neighbourhood (eq. 2.3).
    tog : int
        Tolerance of gap (see :func:`fill_gaps`).
    edge_cost, dummy_cost, nonedge_cost : float
        Nodal costs of edge, dummy (gap) and other pixels (:func:`lie_cost`).
    top_bias : bool
        The eq. 2.4 bias on the first and last stage towards the top.
    link_weight : float
        Link cost per row of displacement. Lie et al. (eq. 2.3) use ``|i - k|``, i.e.
        ``link_weight = 1`` (the config's ``dp.link_weight``); the default 0 is the
        package-wide one of :func:`skyline.dp.shortest_path`.
    fallback_cost : float or None
        See above.
    node_cost : ndarray (H, W), optional
        Per-pixel costs used instead of ``edge_cost`` at the edges (:func:`lie_cost`).

    Returns
    -------
    skyline.dp.DPResult
    """
    kw = dict(
        delta=delta,
        tog=tog,
        edge_cost=edge_cost,
        dummy_cost=dummy_cost,
        top_bias=top_bias,
        node_cost=node_cost,
    )
    res = shortest_path(
        lie_cost(edges, nonedge_cost=nonedge_cost, **kw), delta=delta, link_weight=link_weight
    )
    if not res.found and fallback_cost is not None and np.isfinite(fallback_cost):
        res = shortest_path(
            lie_cost(edges, nonedge_cost=fallback_cost, **kw), delta=delta, link_weight=link_weight
        )
    return res
