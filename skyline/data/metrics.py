"""Accuracy measures of the thesis (eqs. 4.1, 6.3) and their companions."""

import numpy as np

__all__ = ["mean_abs_error", "abs_errors", "pixel_accuracy", "dice", "share_below"]


def abs_errors(rows, gt_rows):
    """Per-column absolute row differences of two skylines (the terms of eq. 4.1).

    Parameters
    ----------
    rows, gt_rows : array_like (W,)
        Detected and true skyline rows; NaN where a skyline has no row.

    Returns
    -------
    ndarray of float64 (W,)
        ``|rows - gt_rows|``; NaN where either is NaN.
    """
    rows = np.asarray(rows, dtype=np.float64)
    gt_rows = np.asarray(gt_rows, dtype=np.float64)
    if rows.shape != gt_rows.shape or rows.ndim != 1:
        raise ValueError(f"rows {rows.shape} and gt_rows {gt_rows.shape} must be equal 1-D shapes")
    return np.abs(rows - gt_rows)


def mean_abs_error(rows, gt_rows):
    """Average absolute error of a detected skyline (thesis eq. 4.1).

    ``S = 1/N sum_j |P_d(j) - P_g(j)|`` over the N columns where both the detected and
    the true skyline have a row. Columns that are NaN in either (a partial extent, or a
    column with no skyline) are excluded, so a partial horizon is scored on its visible
    extent; a column detected where the truth has none is not an error of position and
    is scored by :func:`extent_errors` instead.

    Parameters
    ----------
    rows, gt_rows : array_like (W,)
        Detected and true skyline rows (NaN: no row).

    Returns
    -------
    float
        The error in pixels; NaN when no column is left.
    """
    err = abs_errors(rows, gt_rows)
    valid = np.isfinite(err)
    return float(err[valid].mean()) if valid.any() else float("nan")


def extent_errors(rows, gt_rows):
    """Columns detected where there is no truth, and true columns left undetected (the
    extent's errors beside eq. 4.1's).

    Parameters
    ----------
    rows, gt_rows : array_like (W,)
        Detected and true skylines (NaN = none).

    Returns
    -------
    extra, missed : int
    """
    rows = np.asarray(rows, dtype=np.float64)
    gt_rows = np.asarray(gt_rows, dtype=np.float64)
    return (
        int(np.sum(np.isfinite(rows) & ~np.isfinite(gt_rows))),
        int(np.sum(~np.isfinite(rows) & np.isfinite(gt_rows))),
    )


def pixel_accuracy(pred_mask, gt_mask):
    """Share of pixels whose sky / non-sky label is right (thesis eq. 6.3).

    ``accuracy = (TP + TN) / (TP + TN + FP + FN)`` with sky as the positive class.

    Parameters
    ----------
    pred_mask, gt_mask : array_like (H, W)
        Boolean (True = sky) or any arrays where non-zero means sky; equal shapes.

    Returns
    -------
    float
        In [0, 1].
    """
    pred_mask = np.asarray(pred_mask).astype(bool)
    gt_mask = np.asarray(gt_mask).astype(bool)
    if pred_mask.shape != gt_mask.shape:
        raise ValueError(f"mask shapes differ: {pred_mask.shape} vs {gt_mask.shape}")
    return float(np.mean(pred_mask == gt_mask))


def dice(pred_mask, gt_mask):
    """Dice coefficient ``2|A & B| / (|A| + |B|)`` of two sky masks (chapter 6 companion of
    eq. 6.3).

    Parameters
    ----------
    pred_mask, gt_mask : array_like (H, W)
        Non-zero means sky; equal shapes.

    Returns
    -------
    float
        In [0, 1]; 1.0 when both masks are empty.
    """
    a = np.asarray(pred_mask).astype(bool)
    b = np.asarray(gt_mask).astype(bool)
    if a.shape != b.shape:
        raise ValueError(f"mask shapes differ: {a.shape} vs {b.shape}")
    total = a.sum() + b.sum()
    return 1.0 if total == 0 else float(2.0 * np.sum(a & b) / total)


def share_below(errors, threshold, inclusive=False):
    """Share of images whose error is below ``threshold`` (the "within N px" figures of
    chapters 4 and 7).

    Parameters
    ----------
    errors : array_like
        One error per image; NaN counts as a failure.
    threshold : float
    inclusive : bool
        Count ``error == threshold`` as below.

    Returns
    -------
    float
        In [0, 1]; NaN for no image.
    """
    errors = np.asarray(errors, dtype=np.float64)
    if errors.size == 0:
        return float("nan")
    ok = errors <= threshold if inclusive else errors < threshold
    return float(np.mean(ok & np.isfinite(errors)))
