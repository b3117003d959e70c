"""ALE-style sky segmentation after Saurer et al. (thesis 6.1.1, 6.2.2).

The method of Saurer et al. [33], as the thesis describes it, has two parts:

1. a **pixel-wise sky / ground classifier** on colour, texture and contextual
   features. The original (ALE) uses bag-of-words over superpixels and over a random set
   of 200 rectangles around each pixel. Here every pixel gets colour features (CIE Lab,
   HSV saturation/value, chromaticity), texture features (Gaussian gradient magnitudes
   and Laplacians at several scales, local standard deviations) and *contextual*
   features: the mean of one Lab channel (drawn at random) over each of ``n_rectangles``
   random rectangles placed at random offsets around the pixel (ALE's random-rectangle
   context, with the bag-of-words histogram replaced by the rectangle's mean colour,
   computed from an integral image, so no patch is extracted). ALE learns with boosting
   over such randomized features; here an ensemble of extremely randomized trees
   (:class:`sklearn.ensemble.ExtraTreesClassifier`, fast on two cores) gives ``p_sky``.
2. a **per-column dynamic programme over the boundary row** ("a per-column highest
   foreground candidate is searched subject to minimization of data term and
   smoothness term"). Candidate ``r`` of column ``j`` (``0 <= r <= h``; ``r = h``: the
   whole column is sky) has the data term

       D(r, j) = sum_{i < r} -log p_sky(i, j) + sum_{i >= r} -log(1 - p_sky(i, j)),

   the cost of labelling the rows above the candidate sky and the rows from it down
   ground. The smoothness term has two parts: the link cost ``link_weight * |r - r'|``
   between neighbouring columns (``|r - r'| <= delta``, thesis eq. 2.3), and a nodal
   gradient term ``-grad_weight * g(r, j)`` where ``g`` is the normalized image
   gradient component orthogonal to a locally horizontal skyline (``|dI/dy|`` between
   rows ``r - 1`` and ``r``), Saurer's assumption that contour pixels have a gradient
   orthogonal to the skyline. (The shared DP, :func:`skyline.dp.shortest_path`, has
   link costs that depend on the row jump only, so the orientation part is nodal.)

The sky mask is everything above the path: pixel ``(i, j)`` is sky iff ``i < r_j``.
"""

from dataclasses import dataclass

import cv2
import numpy as np
from sklearn.ensemble import ExtraTreesClassifier

from skyline.data.image import to_rgb8
from skyline.data.masks import as_mask, resize_sky, sky_from_rows

__all__ = [
    "ALEParams",
    "pixel_features",
    "feature_names",
    "sample_pixels",
    "train_classifier",
    "sky_probability",
    "boundary_cost",
    "segment_ale",
    "work_shape",
    "resize_image",
]

_EPS = 1e-4


@dataclass(frozen=True)
class ALEParams:
    """Parameters of the ALE-style method (defaults: ours; the thesis gives 200 rectangles)."""

    work_width: int = 320  # images are resized to this width (aspect kept)
    n_rectangles: int = 200  # random context rectangles (thesis 6.2.2: 200)
    rect_max_frac: float = 0.25  # rectangle sides / offsets up to this share of the image
    sigmas: tuple = (1.0, 2.0, 4.0)
    samples_per_image: int = 1000  # training pixels per image (half sky, half ground)
    n_trees: int = 50  # trees of the pixel classifier
    max_depth: int = 16
    min_samples_leaf: int = 5
    delta: int = 12  # DP neighbourhood in working-resolution rows
    link_weight: float = 0.5  # smoothness: cost per row of jump between columns
    grad_weight: float = 5.0  # smoothness: reward for gradient orthogonal to the skyline
    seed: int = 0


def work_shape(shape, work_width):
    """Working size of an image resized to a width, aspect kept (never enlarged).

    Parameters
    ----------
    shape : tuple of int
        ``(H, W[, C])``.
    work_width : int or None
        Target width; None or 0: the image's own.

    Returns
    -------
    h, w : int
    """
    h, w = int(shape[0]), int(shape[1])
    ww = int(min(work_width, w)) if work_width else w
    hh = max(1, int(round(h * ww / w)))
    return hh, ww


def resize_image(image, shape):
    """An image as uint8 RGB of a given size (area interpolation when shrinking).

    Parameters
    ----------
    image : ndarray (H, W[, C])
        Any image :func:`skyline.data.image.to_rgb8` takes.
    shape : (int, int)
        ``(h, w)``.

    Returns
    -------
    ndarray of uint8 (h, w, 3)
        A copy.
    """
    rgb = to_rgb8(image)
    h, w = shape
    if rgb.shape[:2] == (h, w):
        return rgb.copy()
    interp = cv2.INTER_AREA if h < rgb.shape[0] else cv2.INTER_LINEAR
    return cv2.resize(rgb, (w, h), interpolation=interp)


def _rectangles(n, frac, seed):
    """Seeded random rectangles: (dy, dx, half_h, half_w) in units of the image size, channel."""
    rng = np.random.default_rng(seed)
    dy = rng.uniform(-frac, frac, n)
    dx = rng.uniform(-frac, frac, n)
    hh = rng.uniform(0.01, frac / 2, n)
    hw = rng.uniform(0.01, frac / 2, n)
    channel = rng.integers(0, 3, n)
    return np.stack([dy, dx, hh, hw, channel], axis=1)


def feature_names(params=ALEParams()):
    """Names of the per-pixel features of :func:`pixel_features` (6.2.2: colour, texture and
    the context rectangles), in their order.

    Parameters
    ----------
    params : ALEParams
        The method's parameters.

    Returns
    -------
    list of str
    """
    names = ["L", "a", "b", "sat", "val", "r_chroma", "g_chroma", "b_minus_r", "row"]
    for s in params.sigmas:
        names += [f"gradmag_s{s:g}", f"dy_s{s:g}", f"log_s{s:g}", f"std_s{s:g}"]
    rects = _rectangles(params.n_rectangles, params.rect_max_frac, params.seed)
    names += [f"rect{k}_{'Lab'[int(c)]}" for k, c in enumerate(rects[:, 4])]
    return names


def pixel_features(image, params=ALEParams()):
    """Per-pixel colour, texture and contextual features of a working-size image.

    Parameters
    ----------
    image : (h, w) or (h, w, C) image, already at working resolution.
    params : ALEParams
        Its ``sigmas``, ``n_rectangles``, ``rect_max_frac`` and ``seed``.

    Returns
    -------
    float32 (h, w, F) with ``F = len(feature_names(params))``.
    """
    rgb = to_rgb8(image)
    h, w = rgb.shape[:2]
    f = rgb.astype(np.float32) / 255.0
    lab = cv2.cvtColor(f, cv2.COLOR_RGB2Lab) / np.float32([100.0, 128.0, 128.0])
    hsv = cv2.cvtColor(f, cv2.COLOR_RGB2HSV)
    total = f.sum(axis=2) + 1e-3
    gray = lab[..., 0]
    feats = [
        lab[..., 0],
        lab[..., 1],
        lab[..., 2],
        hsv[..., 1],
        hsv[..., 2],
        f[..., 0] / total,
        f[..., 1] / total,
        f[..., 2] - f[..., 0],
        np.broadcast_to(((np.arange(h, dtype=np.float32) + 0.5) / h)[:, None], (h, w)),
    ]
    for s in params.sigmas:
        g = cv2.GaussianBlur(gray, (0, 0), s)
        gx = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=3) / 8.0
        gy = cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3) / 8.0
        lap = cv2.Laplacian(g, cv2.CV_32F, ksize=3)
        k = max(3, int(2 * round(2 * s) + 1))
        mean = cv2.blur(gray, (k, k))
        var = np.maximum(cv2.blur(gray * gray, (k, k)) - mean * mean, 0.0)
        feats += [np.hypot(gx, gy) * s, gy * s, lap * s * s, np.sqrt(var)]
    # ALE-style context: mean colour in random rectangles around each pixel, via an
    # integral image (box sums with replicated borders), never by patch extraction.
    rects = _rectangles(params.n_rectangles, params.rect_max_frac, params.seed)
    pad_y, pad_x = (
        int(np.ceil(1.5 * params.rect_max_frac * h)) + 2,
        int(np.ceil(1.5 * params.rect_max_frac * w)) + 2,
    )
    padded = cv2.copyMakeBorder(lab, pad_y, pad_y, pad_x, pad_x, cv2.BORDER_REPLICATE)
    integral = cv2.integral(padded, sdepth=cv2.CV_64F)  # (h+2py+1, w+2px+1, 3)
    ii = np.arange(h)[:, None] + pad_y
    jj = np.arange(w)[None, :] + pad_x
    for dy, dx, hh, hw, ch in rects:
        cy, cx = int(round(dy * h)), int(round(dx * w))
        ry, rx = max(1, int(round(hh * h))), max(1, int(round(hw * w)))
        y0, y1 = ii + cy - ry, ii + cy + ry + 1
        x0, x1 = jj + cx - rx, jj + cx + rx + 1
        c = int(ch)
        s = (
            integral[y1, x1, c] - integral[y0, x1, c] - integral[y1, x0, c] + integral[y0, x0, c]
        ) / float((2 * ry + 1) * (2 * rx + 1))
        feats.append(s)
    return np.stack([np.asarray(x, dtype=np.float32) for x in feats], axis=2)


def sample_pixels(sky, n, rng):
    """Training pixels of one image: up to ``n``, half sky and half ground.

    Parameters
    ----------
    sky : array_like of bool (h, w)
        True = sky.
    n : int
    rng : numpy.random.Generator

    Returns
    -------
    rows, cols : ndarray of int64
    """
    sky = as_mask(sky)
    out_r, out_c = [], []
    for cls in (True, False):
        r, c = np.nonzero(sky == cls)
        if r.size == 0:
            continue
        take = rng.choice(r.size, size=min(n // 2, r.size), replace=False)
        out_r.append(r[take])
        out_c.append(c[take])
    if not out_r:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(out_r), np.concatenate(out_c)


def train_classifier(images, skies, params=ALEParams()):
    """Train the pixel-wise sky classifier on full-size images and their sky masks.

    Each image is resized to the working width, its features computed and
    ``params.samples_per_image`` pixels (half sky, half ground) sampled.

    Returns ``(classifier, info)``; ``info`` has the training sample count and accuracy.

    Parameters
    ----------
    images : sequence of ndarray (H, W[, C])
    skies : sequence of array_like of bool (H, W)
        Their true sky masks.
    params : ALEParams
        The method's parameters.

    Returns
    -------
    classifier : sklearn.ensemble.ExtraTreesClassifier
    info : dict
    """
    rng = np.random.default_rng(params.seed)
    xs, ys = [], []
    for image, sky in zip(images, skies):
        shape = work_shape(np.asarray(sky).shape, params.work_width)
        small = resize_image(image, shape)
        sky_small = resize_sky(sky, shape)
        feats = pixel_features(small, params)
        r, c = sample_pixels(sky_small, params.samples_per_image, rng)
        xs.append(feats[r, c])
        ys.append(sky_small[r, c])
    if not xs:
        raise ValueError("no training images for the ALE classifier")
    x = np.concatenate(xs)
    y = np.concatenate(ys)
    if np.unique(y).size < 2:
        raise ValueError("the ALE classifier needs both sky and ground training pixels")
    clf = ExtraTreesClassifier(
        n_estimators=params.n_trees,
        max_depth=params.max_depth,
        min_samples_leaf=params.min_samples_leaf,
        max_features="sqrt",
        random_state=params.seed,
        n_jobs=1,
    )
    clf.fit(x, y)
    info = {
        "n_samples": int(len(y)),
        "n_features": int(x.shape[1]),
        "train_accuracy": float(clf.score(x, y)),
    }
    return clf, info


def sky_probability(classifier, image, params=ALEParams()):
    """Sky probability of every pixel of a working-size image.

    Parameters
    ----------
    classifier : sklearn classifier
        Of :func:`train_classifier`.
    image : ndarray (h, w[, C])
    params : ALEParams
        The method's parameters.

    Returns
    -------
    ndarray of float64 (h, w)
    """
    feats = pixel_features(image, params)
    h, w, f = feats.shape
    classes = list(classifier.classes_)
    p = classifier.predict_proba(feats.reshape(-1, f))[:, classes.index(True)]
    return p.reshape(h, w)


def boundary_cost(p_sky, gray=None, grad_weight=5.0):
    """DP node cost ``(h + 1, w)`` of the boundary row candidates (see module docstring).

    Row ``r`` of the result is the cost of "rows < r sky, rows >= r ground": the data
    term from cumulative sums of ``-log p`` minus ``grad_weight`` times the normalized
    vertical gradient of ``gray`` between rows ``r - 1`` and ``r`` (0 at ``r = 0, h``).

    Parameters
    ----------
    p_sky : array_like (h, w)
        Sky probabilities.
    gray : array_like (h, w), optional
        Grey image in [0, 1] for the gradient term.
    grad_weight : float

    Returns
    -------
    ndarray of float64 (h + 1, w)
    """
    p = np.clip(np.asarray(p_sky, dtype=np.float64), _EPS, 1.0 - _EPS)
    h, w = p.shape
    cost_sky = -np.log(p)
    cost_ground = -np.log1p(-p)
    above = np.vstack([np.zeros((1, w)), np.cumsum(cost_sky, axis=0)])  # sum_{i<r}
    below_total = cost_ground.sum(axis=0, keepdims=True)
    below = below_total - np.vstack(
        [np.zeros((1, w)), np.cumsum(cost_ground, axis=0)]
    )  # sum_{i>=r}
    cost = above + below
    if gray is not None and grad_weight:
        g = np.asarray(gray, dtype=np.float64)
        if g.shape != (h, w):
            raise ValueError(f"gray {g.shape} and p_sky {(h, w)} differ in shape")
        dy = np.abs(np.diff(g, axis=0))  # between rows r-1 and r, r = 1..h-1
        scale = dy.max()
        if scale > 0:
            cost[1:h] -= grad_weight * dy / scale
    return cost


def segment_ale(classifier, image, params=ALEParams()):
    """Sky mask (bool, full size) and skyline rows (float32, full size) of one image.

    Returns ``(sky, rows)`` where ``rows`` are the DP boundary rows scaled to the full
    image (``H`` where a whole column is sky).

    Parameters
    ----------
    classifier : sklearn classifier
        Of :func:`train_classifier`.
    image : ndarray (H, W[, C])
    params : ALEParams
        The method's parameters.

    Returns
    -------
    sky : ndarray of bool (H, W)
    rows : ndarray of float32 (W,)
    """
    from skyline.dp import shortest_path

    rgb = to_rgb8(image)
    H, W = rgb.shape[:2]
    shape = work_shape((H, W), params.work_width)
    small = resize_image(rgb, shape)
    p = sky_probability(classifier, small, params)
    gray = cv2.cvtColor(small, cv2.COLOR_RGB2GRAY).astype(np.float64) / 255.0
    cost = boundary_cost(p, gray, params.grad_weight)
    res = shortest_path(cost, delta=params.delta, link_weight=params.link_weight)
    rows_small = np.asarray(res.rows, dtype=np.float64)
    h, w = shape
    rows_full = _rows_to_full(rows_small, h, w, H, W)
    sky = sky_from_rows(rows_full, H, nan_as="sky")
    return sky, rows_full.astype(np.float32)


def _rows_to_full(rows_small, h, w, H, W):
    """Scale working-resolution boundary rows (0..h) to the full image (0..H)."""
    cols = (np.arange(W) + 0.5) * w / W - 0.5
    filled = np.where(np.isfinite(rows_small), rows_small, h)
    rows = np.interp(cols, np.arange(w), filled) * H / h
    return np.clip(rows, 0, H)
