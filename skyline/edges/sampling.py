"""Training key points: positives on the ground truth, negatives on other edges (thesis 3.1.2, 4.1).

Per training image the thesis takes 343 positive and 343 negative key points: the
positives uniformly along the ground-truth skyline, the negatives at random among the
non-horizon edge locations (MSEE edges, in the sky from clouds or below the skyline).
Here a negative must lie more than ``margin`` rows away from the ground truth of its
column (chapter 6.2.1: "not in a close vicinity of the ground truth").

Pipeline file ``results/samples/{dataset}/keypoints.parquet`` (written by
``scripts/edges_keypoints.py``): one row per key point with columns ``image_id`` str,
``row`` int32, ``col`` int32, ``label`` bool (True = horizon).
"""

from __future__ import annotations

import numpy as np

__all__ = ["sample_keypoints", "positive_points", "negative_candidates"]


def positive_points(gt_rows, n_pos=343):
    """``n_pos`` points spread uniformly along the ground truth (thesis 4.1).

    Columns are ``n_pos`` evenly spaced positions over the columns that have a skyline
    (NaN columns are skipped); rows are the rounded ground truth. Fewer points are
    returned when the skyline spans fewer than ``n_pos`` columns.

    Parameters
    ----------
    gt_rows : array_like (W,)
        True skyline rows (NaN = none).
    n_pos : int
        How many points.

    Returns
    -------
    ndarray of int64 (n, 2)
        ``(row, col)`` points, ``n <= n_pos``.
    """
    gt = np.asarray(gt_rows, dtype=np.float64)
    cols = np.flatnonzero(np.isfinite(gt))
    if cols.size == 0 or n_pos <= 0:
        return np.zeros((0, 2), dtype=np.int64)
    idx = np.unique(np.round(np.linspace(0, cols.size - 1, min(n_pos, cols.size))).astype(np.int64))
    c = cols[idx]
    return np.stack([np.round(gt[c]).astype(np.int64), c], axis=1)


def negative_candidates(gt_rows, edges, margin):
    """Edge pixels farther than ``margin`` rows from the ground truth of their column: the
    pool of non-horizon training points (thesis 4.1).

    Parameters
    ----------
    gt_rows : array_like (W,)
        True skyline rows (NaN = none: every edge of the column qualifies).
    edges : ndarray of bool (H, W)
        The MSEE map.
    margin : float
        Least row distance to the truth.

    Returns
    -------
    ndarray of int64 (n, 2)
        ``(row, col)`` points in row-major order.
    """
    edges = np.asarray(edges, dtype=bool)
    gt = np.asarray(gt_rows, dtype=np.float64)
    if gt.shape != (edges.shape[1],):
        raise ValueError(f"gt_rows has {gt.shape[0]} values for an edge map {edges.shape[1]} wide")
    r, c = np.nonzero(edges)
    g = gt[c]
    keep = ~np.isfinite(g) | (np.abs(r - g) > margin)
    return np.stack([r[keep], c[keep]], axis=1).astype(np.int64)


def sample_keypoints(gt_rows, edges, n_pos=343, n_neg=343, margin=5, seed=0):
    """Positive and negative key points of one training image (thesis 3.1.2).

    Parameters
    ----------
    gt_rows : float (W,)
        Ground-truth skyline row per column, NaN where none.
    edges : bool (H, W)
        Candidate negatives (the MSEE image, eq. 3.1).
    n_pos, n_neg : int
        Numbers of key points (343 + 343, thesis 4.1). When fewer candidates exist, all
        of them are taken.
    margin : float
        Negatives are more than ``margin`` rows from the ground truth of their column.
    seed : int
        Seed of the random choice of negatives.

    Returns
    -------
    points : int (n, 2)
        ``(row, col)``; positives first, then negatives (negatives sorted by row, col).
    labels : bool (n,)
        True for horizon key points.
    """
    edges = np.asarray(edges, dtype=bool)
    pos = positive_points(gt_rows, n_pos)
    pos[:, 0] = np.clip(pos[:, 0], 0, edges.shape[0] - 1)
    cand = negative_candidates(gt_rows, edges, margin)
    rng = np.random.default_rng(seed)
    k = min(int(n_neg), len(cand))
    neg = cand[np.sort(rng.choice(len(cand), size=k, replace=False))] if k else cand[:0]
    points = np.concatenate([pos, neg]).astype(np.int64)
    labels = np.concatenate([np.ones(len(pos), bool), np.zeros(len(neg), bool)])
    return points, labels
