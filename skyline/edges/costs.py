"""Nodal costs of the edge-based method (thesis 3.3).

* :func:`gradient_cost` -- G_r (eqs. 3.6-3.9): a dense graph whose nodal cost mixes the
  difference of gradient magnitudes between horizontally adjacent nodes and one minus the
  gradient magnitude, both normalized to [0, 1], with weight ``w1 = 0.5``. The gradient
  Gamma (eq. 3.6) is the smoothed gradient magnitude of Canny (``skyline.edges.msee``), the
  thesis noting that "gradient magnitudes are used as an intermediate part of edge
  detection". The difference (eq. 3.7) is taken with the node at the same row of the
  next stage (the last stage has no next one and gets 0).
* :func:`classified_edge_cost` -- SIFT+HOG classified binary edges (3.3.2, eqs. 3.3-3.5):
  ``l`` on E_+, gap filling as Lie et al., no top bias.
* :func:`score_cost` -- classified edge scores (3.3.3, eq. 3.10): the SVM scores of the
  E_+ pixels, normalized to [0, 1] over the MSEE pixels of the image and reversed so
  that lower means more horizon-like.
* :func:`score_gradient_cost` -- scores with gradient information (3.3.4, eq. 3.11):
  ``w2 * S + (1 - w2) * G_r`` on E_+, ``w2 = 0.5``.

All return float64 ``(H, W)`` cost maps for :func:`skyline.dp.shortest_path` (``inf``
off the graph's nodes). MATLAB's Canny never marks the pixels of the first and last
column, so the sparse variants would have empty first and last stages; there every pixel
that is not a node becomes a dummy node (``dummy_cost``), which every path pays once at
each end and which therefore does not change which path is shortest.
"""

from __future__ import annotations

import numpy as np

from skyline.data.image import to_gray
from skyline.edges.lie import lie_cost
from skyline.edges.msee import gradient_magnitude

__all__ = [
    "normalize01",
    "gradient_cost",
    "normalize_scores",
    "classified_edge_cost",
    "score_cost",
    "score_gradient_cost",
    "COST_METHODS",
]

#: Method names of the nodal-cost variants (Table 4.3 rows).
COST_METHODS = ("lie", "gr", "cls_edges", "cls_scores", "cls_scores_gr")


def normalize01(a):
    """Min-max normalization to [0, 1] (NaN ignored; a constant array gives zeros).

    Parameters
    ----------
    a : array_like

    Returns
    -------
    ndarray of float64
    """
    a = np.asarray(a, dtype=np.float64)
    lo, hi = np.nanmin(a), np.nanmax(a)
    return (a - lo) / (hi - lo) if hi > lo else np.zeros_like(a)


def gradient_cost(image, w1=0.5, sigma=2.0):
    """``G_r`` of thesis eq. 3.8, the nodal cost of eq. 3.9: ``w1`` times the normalized
    horizontal gradient difference (eq. 3.7) plus ``1 - w1`` times the inverted normalized
    gradient (eq. 3.6).

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        Any image :func:`skyline.data.image.to_gray` takes.
    w1 : float
        Weight of the gradient difference.
    sigma : float
        Canny's smoothing (pixels).

    Returns
    -------
    ndarray of float64 (H, W)
        In [0, 1], lower = more horizon-like.
    """
    grad = normalize01(gradient_magnitude(to_gray(image), sigma))  # eq. 3.6
    diff = np.zeros_like(grad)
    diff[:, :-1] = np.abs(grad[:, :-1] - grad[:, 1:])  # eq. 3.7
    diff = normalize01(diff)
    return w1 * diff + (1.0 - w1) * (1.0 - grad)  # eq. 3.8


def normalize_scores(decision, edges):
    """Reversed classification scores S in [0, 1] (thesis 3.3.3), NaN off ``edges``.

    ``decision`` holds raw SVM decision values (higher = horizon) of the MSEE pixels
    ``edges``; they are min-max normalized over those pixels without thresholding and
    reversed (``S = 1 - normalized``), so 0 is the most horizon-like pixel.

    Parameters
    ----------
    decision : ndarray (H, W)
        SVM decision values (higher = horizon).
    edges : ndarray of bool (H, W)
        The MSEE pixels.

    Returns
    -------
    ndarray of float64 (H, W)
    """
    edges = np.asarray(edges, dtype=bool)
    out = np.full(edges.shape, np.nan)
    vals = np.asarray(decision, dtype=np.float64)[edges]
    if vals.size:
        out[edges] = 1.0 - normalize01(vals)
    return out


def _border_dummies(cost, dummy_cost):
    for j in (0, -1):
        col = cost[:, j]
        col[np.isinf(col)] = dummy_cost
    return cost


def classified_edge_cost(edges_plus, delta=1, tog=4, edge_cost=1.0, dummy_cost=10.0):
    """Binary classified edges ``E_+`` as nodes (thesis 3.3.2, eqs. 3.4-3.5), gaps filled.

    Parameters
    ----------
    edges_plus : ndarray of bool (H, W)
        The classified edges (eq. 3.3).
    delta, tog : int
        DP neighbourhood and tolerance of gap (:func:`skyline.edges.lie.fill_gaps`).
    edge_cost : float
        Cost of an edge node.
    dummy_cost : float
        Cost of a gap-filling dummy node.

    Returns
    -------
    ndarray of float64 (H, W)
        ``inf`` off the nodes.
    """
    return _border_dummies(
        lie_cost(
            edges_plus,
            delta=delta,
            tog=tog,
            edge_cost=edge_cost,
            dummy_cost=dummy_cost,
            top_bias=False,
        ),
        dummy_cost,
    )


def score_cost(edges_plus, scores, delta=1, tog=4, dummy_cost=10.0):
    """Classified edge scores ``S`` on ``E_+`` as nodal costs (thesis eq. 3.10), gaps filled.

    Parameters
    ----------
    edges_plus : ndarray of bool (H, W)
        The classified edges (eq. 3.3).
    scores : ndarray (H, W)
        Reversed scores in [0, 1] (:func:`normalize_scores`; NaN counts 1).
    delta, tog : int
        DP neighbourhood and tolerance of gap.
    dummy_cost : float
        Cost of a gap-filling dummy node.

    Returns
    -------
    ndarray of float64 (H, W)
    """
    s = np.nan_to_num(np.asarray(scores, dtype=np.float64), nan=1.0)
    return _border_dummies(
        lie_cost(
            edges_plus, delta=delta, tog=tog, dummy_cost=dummy_cost, top_bias=False, node_cost=s
        ),
        dummy_cost,
    )


def score_gradient_cost(edges_plus, scores, gr, w2=0.5, delta=1, tog=4, dummy_cost=10.0):
    """``w2 * S + (1 - w2) * G_r`` on ``E_+`` (thesis eq. 3.11), gaps filled.

    Parameters
    ----------
    edges_plus : ndarray of bool (H, W)
        The classified edges (eq. 3.3).
    scores : ndarray (H, W)
        Reversed scores ``S`` in [0, 1] (NaN counts 1).
    gr : ndarray (H, W)
        ``G_r`` (:func:`gradient_cost`).
    w2 : float
        Weight of the scores.
    delta, tog : int
        DP neighbourhood and tolerance of gap.
    dummy_cost : float
        Cost of a gap-filling dummy node.

    Returns
    -------
    ndarray of float64 (H, W)
    """
    s = np.nan_to_num(np.asarray(scores, dtype=np.float64), nan=1.0)
    node = w2 * s + (1.0 - w2) * np.asarray(gr, dtype=np.float64)
    return _border_dummies(
        lie_cost(
            edges_plus, delta=delta, tog=tog, dummy_cost=dummy_cost, top_bias=False, node_cost=node
        ),
        dummy_cost,
    )
