"""Conversions between sky masks and per-column skylines (thesis 6.3.2, 6.3.6).

Mask convention
---------------
Every function of :mod:`skyline.segment` takes and returns a **boolean sky mask**
``sky`` of shape ``(H, W)``: ``True`` = sky, ``False`` = non-sky (ground, mountain,
water). Label images in the CH1 / GeoPose3K convention (``0`` = sky, anything else =
ground) are converted with :func:`sky_from_labels` and back with :func:`labels_from_sky`.

Skyline convention
------------------
``rows`` is float32 ``(W,)``: the skyline row of column ``j`` is the **first non-sky
pixel from the top** (thesis 6.3.6, "first non-sky pixel in a column from the top
defines the horizon"). A column that is entirely non-sky has row ``0``; a column that
is entirely sky has no skyline, ``NaN`` (or ``all_sky`` if given, e.g. ``H`` to score
it as a skyline at the bottom edge). The inverse, :func:`sky_from_rows`, labels pixel
``(i, j)`` sky iff ``i < rows[j]`` (fractional rows are rounded half up first), so
``sky_from_rows(rows_from_sky(sky), H) == sky`` for every column-monotone mask (sky
above, non-sky below) and ``rows_from_sky(sky_from_rows(rows, H)) == round(rows)`` for
rows in ``[0, H)``.
"""

import numpy as np

__all__ = [
    "sky_from_labels",
    "labels_from_sky",
    "rows_from_sky",
    "sky_from_rows",
    "resize_sky",
    "truth_sky",
    "as_mask",
]


def sky_from_labels(labels, sky_value=0):
    """Boolean sky mask from a label image where ``sky_value`` (CH1: ``0``) means sky.

    RGB(A) label images count as sky where every colour channel equals ``sky_value``.

    Parameters
    ----------
    labels : array_like (H, W) or (H, W, C)
    sky_value : int

    Returns
    -------
    ndarray of bool (H, W)
        True = sky.

    Raises
    ------
    ValueError
        When ``labels`` is neither 2-D nor 3-D.
    """
    labels = np.asarray(labels)
    if labels.ndim == 3:
        return np.all(labels[..., :3] == sky_value, axis=2)
    if labels.ndim != 2:
        raise ValueError(f"expected an (H, W) label image, got shape {labels.shape}")
    return labels == sky_value


def labels_from_sky(sky, sky_value=0, ground_value=255):
    """uint8 label image in the CH1 convention (``0`` = sky, ``255`` = ground).

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.
    sky_value, ground_value : int

    Returns
    -------
    ndarray of uint8 (H, W)
    """
    sky = as_mask(sky)
    return np.where(sky, np.uint8(sky_value), np.uint8(ground_value))


def rows_from_sky(sky, all_sky=np.nan):
    """Per-column skyline of a sky mask: the first non-sky row from the top (6.3.6).

    Parameters
    ----------
    sky : bool (H, W), True = sky.
    all_sky : value for columns without any non-sky pixel (default NaN: no skyline).

    Returns
    -------
    rows : float32 (W,).
    """
    sky = as_mask(sky)
    ground = ~sky
    has_ground = ground.any(axis=0)
    first = np.argmax(ground, axis=0).astype(np.float32)
    return np.where(has_ground, first, np.float32(all_sky)).astype(np.float32)


def sky_from_rows(rows, height, nan_as="sky"):
    """Sky mask of a per-column skyline: pixel ``(i, j)`` is sky iff ``i < rows[j]``.

    Parameters
    ----------
    rows : float (W,), skyline row per column (the first non-sky row); rows are rounded
        half up and clipped to ``[0, height]``.
    height : int, mask height H.
    nan_as : "sky" | "ground", what a column without a skyline (NaN) becomes. "sky"
        is the inverse of :func:`rows_from_sky`'s NaN.

    Returns
    -------
    ndarray of bool (height, W)
    """
    rows = np.asarray(rows, dtype=np.float64)
    if rows.ndim != 1:
        raise ValueError(f"rows must be 1-D, got shape {rows.shape}")
    if nan_as not in ("sky", "ground"):
        raise ValueError(f"nan_as must be 'sky' or 'ground', got {nan_as!r}")
    height = int(height)
    fill = height if nan_as == "sky" else 0
    finite = np.isfinite(rows)
    r = np.full(rows.shape, fill, dtype=np.int64)
    r[finite] = np.clip(np.floor(rows[finite] + 0.5), 0, height).astype(np.int64)
    return np.arange(height)[:, None] < r[None, :]


def resize_sky(sky, shape):
    """Resize a sky mask by nearest-neighbour sampling of pixel centres.

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.
    shape : (int, int)
        ``(H', W')``.

    Returns
    -------
    ndarray of bool (H', W')
        A copy.
    """
    sky = as_mask(sky)
    h, w = sky.shape
    H, W = int(shape[0]), int(shape[1])
    if (h, w) == (H, W):
        return sky.copy()
    ri = np.minimum(((np.arange(H) + 0.5) * h / H).astype(np.int64), h - 1)
    ci = np.minimum(((np.arange(W) + 0.5) * w / W).astype(np.int64), w - 1)
    return sky[ri[:, None], ci[None, :]]


def as_mask(sky):
    """A sky mask as a 2-D bool array (no copy when it already is one; chapter 6 masks:
    True = sky).

    Parameters
    ----------
    sky : array_like (H, W)
        Any dtype; non-zero is sky.

    Returns
    -------
    ndarray of bool (H, W)
        May share memory with ``sky``: copy before modifying it.

    Raises
    ------
    ValueError
        When ``sky`` is not 2-D.
    """
    sky = np.asarray(sky)
    if sky.ndim != 2:
        raise ValueError(f"a sky mask must be 2-D (H, W), got shape {sky.shape}")
    return sky.astype(bool, copy=False)


def truth_sky(gt_rows, height, has_horizon=True, mask=None):
    """The true sky mask of a manifest row: its sky mask if it has one, else from its skyline.

    Parameters
    ----------
    gt_rows : float (W,), the true skyline (first non-sky row; NaN where none).
    height : int.
    has_horizon : bool; a column without a skyline is sky when the image has a horizon
        (the skyline left the frame at the bottom) and non-sky when it has none.
    mask : optional bool (H, W) sky mask (e.g. read from ``sky_mask_path``); returned as
        a copy when given.

    Returns
    -------
    ndarray of bool (height, W)
    """
    if mask is not None:
        mask = as_mask(mask)
        if mask.shape != (int(height), len(gt_rows)):
            raise ValueError(f"sky mask {mask.shape} does not match {(int(height), len(gt_rows))}")
        return mask.copy()
    return sky_from_rows(gt_rows, height, nan_as="sky" if has_horizon else "ground")
