"""Partial horizon line detection (thesis 5.2).

"The problem of partial horizon detection boils down to the problem of determining where
to place the start and sink nodes in the DP formulation." The thesis's steps (Figure
5.3):

1. compute the mDCSI (eq. 3.13) of the image,
2. "compute an average classification score for each column in the mDCSI map"
   (:func:`column_profile`, Figure 5.3 c),
3. "apply smoothing (based on averaging) using a 1x3 window" (Figure 5.3 d),
4. "the start/end points of the horizon line are determined by local maxima detection"
   (:func:`local_maxima`, :func:`visible_extent`, Figure 5.3 e, f),
5. run the DP with its source attached to the start column and its sink to the end
   column (:func:`partial_path`, :func:`skyline.dp.shortest_path` ``start_col`` /
   ``end_col``).

Where the visible horizon ends, the skyline usually turns steeply down (a slope leaving
the image, an occluding foreground), so many high-scoring pixels share one column and the
column mean peaks there (Figure 5.3 e); beyond the end the mDCSI has no band and the
column means drop. The thesis gives no rule to tell the peak of an end point from the
small maxima of noise; ours (named parameters, documented defaults): a local maximum
counts when its smoothed mean reaches ``lo + rel_level * (hi - lo)``, where ``hi`` /
``lo`` are the 95th / 5th percentiles of the smoothed profile, and the start / end are the
left-most / right-most such maxima. When the profile has no contrast,
``(hi - lo) / hi < min_contrast``, no column stands out and the horizon spans the whole
width (the thesis's default assumption, 5.2).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "column_profile",
    "smooth_profile",
    "local_maxima",
    "visible_extent",
    "partial_path",
    "true_extent",
    "endpoint_errors",
    "extent_overlap",
    "evaluate_partial",
]


def column_profile(score):
    """Average classification score of every column of an (m)DCSI (thesis 5.2, Figure 5.3 c).

    Parameters
    ----------
    score : array_like (H, W)
        NaN pixels are ignored (a column of NaN gives 0).

    Returns
    -------
    ndarray of float64 (W,)

    Raises
    ------
    ValueError
        When ``score`` is not a non-empty 2-D array.
    """
    score = np.asarray(score, dtype=np.float64)
    if score.ndim != 2 or score.size == 0:
        raise ValueError(f"score must be a non-empty (H, W) array, got shape {score.shape}")
    finite = np.isfinite(score)
    n = finite.sum(axis=0)
    total = np.where(finite, score, 0.0).sum(axis=0)
    return np.divide(total, n, out=np.zeros(score.shape[1]), where=n > 0)


def smooth_profile(profile, window=3):
    """Moving average over ``window`` columns (thesis 5.2: 1x3), normalized at the borders
    (each output is the mean of the columns of its window that exist).

    Parameters
    ----------
    profile : array_like (W,)
    window : int
        Odd, positive.

    Returns
    -------
    ndarray of float64 (W,)
    """
    p = np.asarray(profile, dtype=np.float64)
    window = int(window)
    if window < 1 or window % 2 == 0:
        raise ValueError(f"window must be an odd positive integer, got {window}")
    if window == 1 or p.size == 0:
        return p.copy()
    k = np.ones(window)
    num = np.convolve(p, k, mode="same")
    den = np.convolve(np.ones_like(p), k, mode="same")
    return num / den


def local_maxima(profile):
    """Local maxima of a column profile (thesis 5.2's end-point candidates).

    A column is one where ``profile[j]`` is at least each existing neighbour; the border
    columns compare with their one neighbour, and every column of a flat top is a maximum.

    Parameters
    ----------
    profile : array_like (W,)

    Returns
    -------
    ndarray of int64
        Column indices, ascending.
    """
    p = np.asarray(profile, dtype=np.float64)
    if p.size == 0:
        return np.zeros(0, dtype=np.int64)
    left = np.concatenate(([-np.inf], p[:-1]))
    right = np.concatenate((p[1:], [-np.inf]))
    return np.flatnonzero((p >= left) & (p >= right))


def visible_extent(score, window=3, rel_level=0.5, min_contrast=0.25, snap="peak"):
    """Start and end column ``(start_col, end_col)`` (inclusive) of the visible horizon
    in an mDCSI ``score`` (thesis 5.2; rule of the module docstring).

    ``snap="peak"`` (thesis): the end points are the outermost qualifying local maxima.
    ``snap="level"`` (variant, ours): from those maxima, walk outwards while the smoothed
    profile stays at or above the level, so a noisy plateau's last small maximum inside
    the true end does not cut the extent short.

    Returns ``(0, W - 1)`` when the column profile has no contrast (a full-width
    horizon, or none at all: the verifier decides that) and ``(-1, -1)`` when the map
    is all zero.

    Parameters
    ----------
    score : array_like (H, W)
        The mDCSI.
    window : int
        Smoothing of the column profile (:func:`smooth_profile`).
    rel_level : float
        An end point's least profile level, ``lo + rel_level (hi - lo)``.
    min_contrast : float
        Least relative contrast ``(hi - lo) / hi`` of the profile (its 95th and 5th
        percentiles) for an extent to be cut.
    snap : {"peak", "level"}

    Returns
    -------
    start_col, end_col : int
    """
    score = np.asarray(score, dtype=np.float64)
    p = smooth_profile(column_profile(score), window)
    w = p.size
    hi, lo = float(np.percentile(p, 95)), float(np.percentile(p, 5))
    if not hi > 0:
        return -1, -1
    if (hi - lo) / hi < float(min_contrast):
        return 0, w - 1
    level = lo + float(rel_level) * (hi - lo)
    peaks = local_maxima(p)
    peaks = peaks[p[peaks] >= level]
    if peaks.size == 0:  # cannot happen (the maximum is a peak above level); be safe
        return 0, w - 1
    start, end = int(peaks.min()), int(peaks.max())
    if snap == "level":
        while start > 0 and p[start - 1] >= level:
            start -= 1
        while end < w - 1 and p[end + 1] >= level:
            end += 1
    elif snap != "peak":
        raise ValueError(f"snap must be 'peak' or 'level', got {snap!r}")
    return start, end


def partial_path(
    score,
    delta=1,
    link_weight=0.0,
    window=3,
    rel_level=0.5,
    min_contrast=0.25,
    snap="peak",
    cost=None,
):
    """The partial horizon of an mDCSI ``score`` (thesis 5.2): the DP shortest path
    (3.5.3) from the start to the end column of :func:`visible_extent`.

    ``cost``: the nodal cost to run the DP on (default ``1 - score``, eq. 3.14 with the
    scores reversed); ``delta`` / ``link_weight`` as in :func:`skyline.dp.shortest_path`.
    Returns :class:`skyline.dp.DPResult` (rows NaN outside the extent; all NaN and
    ``found`` False when the map is empty).

    Parameters
    ----------
    score : array_like (H, W)
        The mDCSI.
    delta : int
    link_weight : float
    window, rel_level, min_contrast, snap
        :func:`visible_extent`'s.
    cost : array_like (H, W), optional

    Returns
    -------
    skyline.dp.DPResult
    """
    from skyline.dp import DPResult, shortest_path

    score = np.asarray(score, dtype=np.float64)
    cost = 1.0 - score if cost is None else np.asarray(cost, dtype=np.float64)
    if cost.shape != score.shape:
        raise ValueError(f"cost has shape {cost.shape}, score {score.shape}")
    start, end = visible_extent(score, window, rel_level, min_contrast, snap)
    if start < 0:
        w = score.shape[1]
        return DPResult(
            np.full(w, np.nan, np.float32),
            np.full(w, np.nan),
            float("inf"),
            float("nan"),
            float("nan"),
            -1,
            -1,
            np.full((w, 2), np.nan, np.float32),
        )
    return shortest_path(cost, delta=delta, link_weight=link_weight, start_col=start, end_col=end)


def true_extent(gt_rows):
    """First and last column where a skyline has a row (the truth's extent, 5.2.1).

    Parameters
    ----------
    gt_rows : array_like (W,)

    Returns
    -------
    start, end : int
        ``(-1, -1)`` if none.
    """
    cols = np.flatnonzero(np.isfinite(np.asarray(gt_rows, dtype=np.float64)))
    return (int(cols[0]), int(cols[-1])) if cols.size else (-1, -1)


def endpoint_errors(extent, gt_extent):
    """Absolute column errors of an extent's end points (5.2.1).

    Parameters
    ----------
    extent, gt_extent : (int, int)
        Detected and true inclusive column ranges (``(-1, -1)`` = empty).

    Returns
    -------
    start_error, end_error : float
        Columns; NaN when either extent is empty.
    """
    (s, e), (gs, ge) = extent, gt_extent
    if s < 0 or gs < 0:
        return float("nan"), float("nan")
    return float(abs(s - gs)), float(abs(e - ge))


def extent_overlap(extent, gt_extent):
    """Intersection over union of two inclusive column ranges.

    Parameters
    ----------
    extent, gt_extent : (int, int)
        ``(-1, -1)`` = empty.

    Returns
    -------
    float
        In [0, 1]; 0 when either is empty.
    """
    (s, e), (gs, ge) = extent, gt_extent
    if s < 0 or gs < 0:
        return 0.0
    inter = max(0, min(e, ge) - max(s, gs) + 1)
    union = (e - s + 1) + (ge - gs + 1) - inter
    return inter / union


def evaluate_partial(rows, gt_rows, good_error_px=5.0, min_overlap=0.5):
    """Score one partial-horizon detection (5.2.1) against its truth.

    The thesis counts a partial horizon as found (35 of 40) without a rule; ours: the
    detected extent overlaps the true one by ``min_overlap`` (intersection over union of
    the column ranges) and the eq. 4.1 error on the common columns is at most
    ``good_error_px``. Returns a dict with ``found``, ``overlap``, ``error`` (px),
    ``start_error`` / ``end_error`` (columns), the extents, and ``extra_cols`` /
    ``missed_cols`` (columns detected without truth / truth left undetected).

    Parameters
    ----------
    rows, gt_rows : array_like (W,)
        Detected and true skylines (NaN outside their extents).
    good_error_px : float
    min_overlap : float

    Returns
    -------
    dict
    """
    from skyline.data.metrics import extent_errors, mean_abs_error

    rows = np.asarray(rows, dtype=np.float64)
    gt_rows = np.asarray(gt_rows, dtype=np.float64)
    ext, gt_ext = true_extent(rows), true_extent(gt_rows)
    overlap = extent_overlap(ext, gt_ext)
    err = mean_abs_error(rows, gt_rows)
    se, ee = endpoint_errors(ext, gt_ext)
    extra, missed = extent_errors(rows, gt_rows)
    found = bool(overlap >= min_overlap and np.isfinite(err) and err <= good_error_px)
    return dict(
        found=found,
        overlap=float(overlap),
        error=float(err),
        start_error=se,
        end_error=ee,
        start_col=ext[0],
        end_col=ext[1],
        gt_start_col=gt_ext[0],
        gt_end_col=gt_ext[1],
        extra_cols=extra,
        missed_cols=missed,
    )
