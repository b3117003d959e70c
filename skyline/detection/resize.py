"""The bounded working size of a detection: a photo larger than ``max_work_pixels`` is
detected at fewer pixels (aspect kept) and its skyline mapped back to the photo (ours;
the thesis's photos are all below it)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

__all__ = ["DEFAULT_MAX_WORK_PIXELS", "working_shape", "to_work_size", "to_photo_size"]

#: Default bound of the working resolution (pixels): a larger photo is detected at this
#: many pixels (aspect kept) and its rows are mapped back to its own size. 4 MP leaves
#: every photo of the real sets (CH1 ~0.75 MP, Web 0.72 MP, the Alps photos up to
#: 3.1 MP) at its own size; the cost curve is in bench/bench_cost.py and docs/performance.md.
DEFAULT_MAX_WORK_PIXELS = 4_000_000


def working_shape(shape, max_pixels=DEFAULT_MAX_WORK_PIXELS):
    """``(h, w)`` a photo of ``shape`` is detected at: its own when it has at most
    ``max_pixels`` pixels (or ``max_pixels`` is None), else scaled by
    ``sqrt(max_pixels / (H W))`` (aspect kept, at least 32x32).

    Parameters
    ----------
    shape : tuple of int
        ``(H, W[, C])`` of the photo.
    max_pixels : int or None

    Returns
    -------
    h, w : int
    """
    H, W = int(shape[0]), int(shape[1])
    if max_pixels is None or H * W <= int(max_pixels):
        return H, W
    s = math.sqrt(int(max_pixels) / float(H * W))
    return max(32, int(H * s)), max(32, int(W * s))


def to_work_size(image, small):
    """The photo area-averaged to the working size (:func:`working_shape`).

    Parameters
    ----------
    image : ndarray (H, W[, C])
    small : tuple of int
        ``(h, w)``.

    Returns
    -------
    ndarray (h, w[, C])
        ``image`` itself when it has that size already.
    """
    if image.shape[:2] == tuple(small):
        return image
    import cv2

    return cv2.resize(image, (small[1], small[0]), interpolation=cv2.INTER_AREA)


def to_photo_size(det, small_shape, shape):
    """A detection on the working image mapped to the photo: each photo column takes the
    path linearly interpolated at its centre, rows scaled pixel centre to pixel centre.

    Parameters
    ----------
    det : skyline.detection.Detection
        Found on the working image of ``small_shape``.
    small_shape, shape : tuple of int
        ``(h, w)`` of the working image and ``(H, W)`` of the photo.

    Returns
    -------
    skyline.detection.Detection
        ``det`` with ``rows`` (W,) and the extent in photo columns (the path statistics
        stay those of the working-size path).
    """
    (h, w), (H, W) = small_shape, shape
    rows = np.full(W, np.nan, dtype=np.float32)
    if det.start_col < 0:
        return replace(det, rows=rows)
    u = (np.arange(W) + 0.5) * (w / W) - 0.5  # working column of each photo column's centre
    keep = (u >= det.start_col - 0.5) & (u <= det.end_col + 0.5)
    cols = np.arange(det.start_col, det.end_col + 1)
    r = np.asarray(det.rows, np.float64)[cols]
    ok = np.isfinite(r)
    if ok.any():
        uu = np.clip(u[keep], det.start_col, det.end_col)
        full = (np.interp(uu, cols[ok], r[ok]) + 0.5) * (H / h) - 0.5
        full[~np.isfinite(det.rows[np.clip(np.rint(uu).astype(np.int64), 0, w - 1)])] = np.nan
        rows[keep] = full
    idx = np.flatnonzero(keep)
    return replace(det, rows=rows, start_col=int(idx[0]), end_col=int(idx[-1]))
