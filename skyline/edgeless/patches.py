"""16x16 intensity patches for the edge-less classifiers (thesis 3.4.1, 3.5.1).

"We take a 16x16 normalized image patch around each sampled point and the resulted
256-D vector is used for training the classifiers ... We normalize pixel intensities
between -1 and 1."

Conventions (shared by the per-patch reference and the dense fast paths of
:mod:`skyline.edgeless.dcsi`, and tested there):

* **Geometry.** The patch *around* pixel ``(r, c)`` covers rows ``r-8 .. r+7`` and
  columns ``c-8 .. c+7`` (16 is even, so the pixel sits at index ``(8, 8)`` of its
  patch, just below and right of the geometric centre). Flattening is row-major, so a
  256-vector ``v`` is ``patch.ravel()``.
* **Border.** Every pixel of the image has a patch: the grey image is padded by
  *edge replication* (``numpy.pad(mode="edge")``) by :data:`PAD_BEFORE` = 8 rows/columns
  on the top/left and :data:`PAD_AFTER` = 7 on the bottom/right (:func:`pad`).
  Replication (rather than mirroring) avoids creating a mirrored skyline when the
  horizon is close to the top of the frame, and works for any image size, even 1x1.
* **Normalization** (``normalization=``):

  - ``"global"`` (thesis default, 3.4.1): grey levels in [0, 1] (``to_gray``) mapped
    linearly to [-1, 1], ``x' = 2 x - 1``. The same affine map for every patch, so a
    linear SVM is a single correlation and the CNN runs fully convolutionally. It is the
    one normalization both classifiers share, as the thesis requires ("for a fair
    comparison ... normalized pixel intensities are used as features for both").
  - ``"minmax"`` (variant): each patch stretched to exactly [-1, 1],
    ``x' = 2 (x - min) / (max - min) - 1`` (a flat patch becomes all zeros). Invariant to
    exposure and contrast; the SVM fast path needs running min / max filters.
  - ``"zscore"`` (variant): each patch centred and scaled by its standard deviation,
    ``x' = (x - mean) / std`` (a flat patch becomes all zeros); the SVM fast path needs
    two box filters (mean and mean of squares).
"""

from __future__ import annotations

import numpy as np

from skyline.data.image import clahe, to_gray

__all__ = [
    "PATCH_SIZE",
    "PAD_BEFORE",
    "PAD_AFTER",
    "NORMALIZATIONS",
    "pad",
    "normalize_patches",
    "extract_patches",
    "patches_at_row",
    "keypoint_patches",
]

PATCH_SIZE = 16
PAD_BEFORE = PATCH_SIZE // 2  # 8 rows/cols above/left of the pixel
PAD_AFTER = PATCH_SIZE - PAD_BEFORE - 1  # 7 rows/cols below/right of the pixel
NORMALIZATIONS = ("global", "minmax", "zscore")
# a patch whose range (or std) is below this (grey levels) is treated as flat (all zeros);
# real 8-bit images have steps of 1/255, so only truly flat patches fall below it
FLAT_EPS = 1e-6


def pad(gray):
    """Pad a grey image by edge replication so every pixel has a 16x16 patch (3.5.1).

    The patch of pixel ``(r, c)`` is ``padded[r:r+16, c:c+16]``.

    Parameters
    ----------
    gray : array_like (H, W)

    Returns
    -------
    ndarray of float64 (H + 15, W + 15)

    Raises
    ------
    ValueError
        When the image is not 2-D.
    """
    gray = np.asarray(gray, dtype=np.float64)
    if gray.ndim != 2:
        raise ValueError(f"expected a 2-D grey image, got shape {gray.shape}")
    return np.pad(gray, ((PAD_BEFORE, PAD_AFTER), (PAD_BEFORE, PAD_AFTER)), mode="edge")


def normalize_patches(patches, normalization="global"):
    """Normalize raw patches (``(n, 256)`` grey levels in [0, 1]); returns a new array.

    See the module docstring for the three normalizations (thesis 3.4.1: "We normalize
    pixel intensities between -1 and 1").

    Parameters
    ----------
    patches : array_like (n, 256)
    normalization : {"global", "minmax", "zscore"}

    Returns
    -------
    ndarray of float64 (n, 256)
    """
    x = np.array(patches, dtype=np.float64)  # copy: inputs are never modified
    if normalization == "global":
        return 2.0 * x - 1.0
    if normalization == "minmax":
        lo = x.min(axis=1, keepdims=True)
        rng = x.max(axis=1, keepdims=True) - lo
        flat = rng[:, 0] <= FLAT_EPS
        out = 2.0 * (x - lo) / np.where(rng > FLAT_EPS, rng, 1.0) - 1.0
        out[flat] = 0.0
        return out
    if normalization == "zscore":
        mean = x.mean(axis=1, keepdims=True)
        std = np.sqrt(np.maximum((x * x).mean(axis=1, keepdims=True) - mean * mean, 0.0))
        flat = std[:, 0] <= FLAT_EPS
        out = (x - mean) / np.where(std > FLAT_EPS, std, 1.0)
        out[flat] = 0.0
        return out
    raise ValueError(f"normalization must be one of {NORMALIZATIONS}, got {normalization!r}")


def extract_patches(image, points, normalization="global"):
    """The normalized 256-D patch vectors around ``points`` (thesis 3.4.1 / 3.5.1).

    ``image``: any image (grey or colour, any dtype; converted with ``to_gray``) or a
    float grey image in [0, 1]. ``points``: int ``(n, 2)`` as ``(row, col)`` inside the
    image. Returns float64 ``(n, 256)``, row-major patches (see the module docstring for
    the geometry and the border handling).

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
    points : array_like of int (n, 2)
    normalization : {"global", "minmax", "zscore"}
        :func:`normalize_patches`.

    Returns
    -------
    ndarray of float64 (n, 256)
    """
    gray = to_gray(image)
    points = np.asarray(points, dtype=np.int64).reshape(-1, 2)
    h, w = gray.shape
    if len(points) and (
        points[:, 0].min() < 0
        or points[:, 0].max() >= h
        or points[:, 1].min() < 0
        or points[:, 1].max() >= w
    ):
        raise ValueError(f"points must lie inside the {h}x{w} image")
    padded = pad(gray)
    offs = np.arange(PATCH_SIZE)
    rr = points[:, 0, None, None] + offs[None, :, None]
    cc = points[:, 1, None, None] + offs[None, None, :]
    raw = padded[rr, cc].reshape(len(points), PATCH_SIZE * PATCH_SIZE)
    return normalize_patches(raw, normalization)


def patches_at_row(padded, row, normalization="global"):
    """All normalized patches of one image row, from a :func:`pad`-ded image.

    Returns ``(W, 256)``; used by the per-patch reference DCSI (one classifier call per
    image row).

    Parameters
    ----------
    padded : ndarray (H + 15, W + 15)
        A :func:`pad`-ded grey image.
    row : int
        The image row.
    normalization : {"global", "minmax", "zscore"}

    Returns
    -------
    ndarray of float64 (W, 256)
    """
    band = padded[row : row + PATCH_SIZE]
    width = padded.shape[1] - PATCH_SIZE + 1
    win = np.lib.stride_tricks.sliding_window_view(band, (PATCH_SIZE, PATCH_SIZE))[0]
    return normalize_patches(win.reshape(width, PATCH_SIZE * PATCH_SIZE), normalization)


def keypoint_patches(
    images,
    gt_rows,
    *,
    n_pos=343,
    n_neg=343,
    margin=5,
    normalization="global",
    msee_params=None,
    seed=0,
    clahe_clip=None,
):
    """The training patches of photos with a known skyline (thesis 3.1.2, 3.4.1).

    For photo ``i``: ``n_pos`` positives uniformly along its truth and ``n_neg`` negatives
    among its MSEE edges (eq. 3.1) more than ``margin`` rows from the truth
    (:func:`skyline.edges.sampling.sample_keypoints`, seeded with ``seed * 1000003 + i``
    as the workflow's key points), each cut as a 16x16 patch (:func:`extract_patches`).
    On real photos the negatives are the edges that fool a patch classifier there: cloud
    tops, snow lines, cable-car wires.

    Parameters
    ----------
    images : sequence of ndarray (H, W[, C])
    gt_rows : sequence of array_like (W,)
        The true skyline of each photo (NaN = no truth in that column).
    n_pos, n_neg : int
        Key points per photo (343 + 343, thesis 4.1).
    margin : float
        Negatives lie more than this many rows from the truth.
    normalization : {"global", "minmax", "zscore"}
    msee_params : dict, optional
        Keyword arguments of :func:`skyline.edges.msee.msee` (default: the thesis's).
    seed : int
    clahe_clip : float, optional
        Cut the patches from the photo's grey equalized by
        :func:`skyline.data.image.clahe` with this clip limit (ours); the key points
        stay those of the photo itself (its MSEE edges). None: the photo as it is.

    Returns
    -------
    patches : ndarray of float64 (n, 256)
    labels : ndarray of bool (n,)
        True for horizon key points.

    Raises
    ------
    ValueError
        When ``images`` and ``gt_rows`` differ in length or hold no photo.
    """
    from skyline.edges.msee import msee
    from skyline.edges.sampling import sample_keypoints

    if len(images) != len(gt_rows) or len(images) == 0:
        raise ValueError(
            f"{len(images)} images and {len(gt_rows)} truths: need as many, at least one"
        )
    xs, ys = [], []
    for i, (image, gt) in enumerate(zip(images, gt_rows)):
        edges = msee(image, **(msee_params or {}))
        pts, lab = sample_keypoints(
            gt, edges, n_pos=n_pos, n_neg=n_neg, margin=margin, seed=int(seed) * 1000003 + i
        )
        if clahe_clip is not None:
            image = clahe(to_gray(image), clahe_clip)
        xs.append(extract_patches(image, pts, normalization))
        ys.append(lab)
    return np.concatenate(xs), np.concatenate(ys)
