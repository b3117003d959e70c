"""Canny edges with MATLAB's semantics and Maximally Stable Extremal Edges (thesis 3.1.1).

Canny (MATLAB ``edge(I, 'canny', [low high], sigma)``, which the thesis used):

1. smoothing and gradient (:func:`smoothed_gradient`): a 1-D Gaussian of standard
   deviation ``sigma`` on ``-ceil(4 sigma) .. ceil(4 sigma)``, normalized to sum 1, and
   its numerical derivative (MATLAB ``gradient``, positive and negative lobes each
   normalized to sum 1 in absolute value), applied separably by convolution with
   replicated borders;
2. the gradient magnitude divided by its maximum, so thresholds are fractions of the
   image's gradient range (:func:`gradient_magnitude`);
3. non-maximum suppression along the gradient direction, quantized into four sectors
   with linear interpolation between the two neighbours of each side; pixels on the
   image border are never edges (:func:`local_maxima`);
4. hysteresis: the 8-connected components of the local maxima with magnitude above
   ``low`` that contain a pixel with magnitude above ``high`` (:func:`hysteresis`).
   Without thresholds, MATLAB's automatic choice is used: ``high`` is the upper edge
   of the 64-bin histogram bin at which 70 % of the pixels are reached, ``low = 0.4
   high`` (:func:`auto_thresholds`).

MSEE (eq. 3.1): with ``N`` Canny maps ``E_1 .. E_N`` for the high thresholds
``0.05, 0.10, .., 0.95`` (low = 0.4 high) at ``sigma = 2``, a pixel is an MSEE if it is
an edge in more than ``k = 3`` of them. Steps 1-3 do not depend on the thresholds, so
:func:`canny_sweep` computes them once and repeats only the hysteresis. The maps are
nested (a higher threshold pair can only remove edges), so ``sum_n E_n > k`` is the same
as being an edge in the first ``k + 1`` maps.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numba
import numpy as np

from skyline.data.image import to_gray

__all__ = [
    "THESIS_HIGH_THRESHOLDS",
    "gaussian_kernels",
    "smoothed_gradient",
    "gradient_magnitude",
    "canny_gradients",
    "local_maxima",
    "hysteresis",
    "auto_thresholds",
    "canny",
    "CannyStack",
    "canny_stack",
    "canny_sweep",
    "msee",
    "msee_from_count",
    "sweep_highs",
    "msee_kwargs",
]

#: High thresholds of the MSEE sweep (thesis 3.1.1): 0.05 .. 0.95 in steps of 0.05.
THESIS_HIGH_THRESHOLDS = tuple(round(0.05 * i, 2) for i in range(1, 20))


def sweep_highs(high_min=0.05, high_max=0.95, high_step=0.05):
    """The high thresholds of the MSEE sweep, ``high_min`` to ``high_max`` in steps of
    ``high_step`` (thesis 3.1.1: :data:`THESIS_HIGH_THRESHOLDS`).

    Parameters
    ----------
    high_min, high_max, high_step : float

    Returns
    -------
    list of float
    """
    n = int(round((high_max - high_min) / high_step)) + 1
    return [round(high_min + i * high_step, 10) for i in range(n)]


def msee_kwargs(edges):
    """The keyword arguments of :func:`msee` from the config section ``edges`` (``sigma``,
    ``high_min`` / ``high_max`` / ``high_step``, ``low_ratio``, ``k``, ``msee_variant``).

    Parameters
    ----------
    edges : dict

    Returns
    -------
    dict
    """
    return dict(
        sigma=float(edges["sigma"]),
        k=int(edges["k"]),
        highs=tuple(sweep_highs(edges["high_min"], edges["high_max"], edges["high_step"])),
        ratio=float(edges["low_ratio"]),
        variant=edges.get("msee_variant", "thesis"),
    )


def gaussian_kernels(sigma):
    """MATLAB's 1-D Gaussian and derivative-of-Gaussian kernels of ``edge(..., 'canny')``.

    Parameters
    ----------
    sigma : float
        Standard deviation (pixels, > 0); the kernels reach ``ceil(4 sigma)`` each side.

    Returns
    -------
    g, dg : ndarray of float64 (2 ceil(4 sigma) + 1,)
        The Gaussian (sums to 1) and its derivative (positive and negative parts each
        normalized to 1, as MATLAB does).

    Raises
    ------
    ValueError
        When ``sigma`` is not positive.
    """
    sigma = float(sigma)
    if not sigma > 0:
        raise ValueError(f"sigma must be > 0, got {sigma}")
    ext = int(np.ceil(4 * sigma))
    x = np.arange(-ext, ext + 1, dtype=np.float64)
    g = np.exp(-(x**2) / (2 * sigma**2)) / (np.sqrt(2 * np.pi) * sigma)
    g /= g.sum()
    dg = np.gradient(g)  # MATLAB gradient(): central, one-sided at ends
    pos, neg = dg > 0, dg < 0
    dg[pos] /= dg[pos].sum()
    dg[neg] /= abs(dg[neg].sum())
    return g, dg


def smoothed_gradient(gray, sigma=2.0):
    """Smoothed gradients ``(dx, dy)`` of a grey image (MATLAB ``smoothGradient``).

    ``dx`` is the derivative along columns (to the right), ``dy`` along rows (down).
    Convolution with replicated borders, as ``imfilter(..., 'conv', 'replicate')``.

    Parameters
    ----------
    gray : ndarray (H, W)
        Float grey image (:func:`skyline.data.image.to_gray`).
    sigma : float
        The Gaussian's standard deviation (pixels).

    Returns
    -------
    dx, dy : ndarray of float64 (H, W)
    """
    gray = np.ascontiguousarray(gray, dtype=np.float64)
    g, dg = gaussian_kernels(sigma)
    # cv2.sepFilter2D correlates; convolution flips the kernel (g is symmetric, dg odd)
    dgc = dg[::-1].copy()
    border = cv2.BORDER_REPLICATE
    dx = cv2.sepFilter2D(gray, cv2.CV_64F, dgc, g, borderType=border)
    dy = cv2.sepFilter2D(gray, cv2.CV_64F, g, dgc, borderType=border)
    return dx, dy


def gradient_magnitude(gray, sigma=2.0):
    """Gradient magnitude normalized by its maximum (MATLAB Canny; thesis eq. 3.6's
    gradient).

    Parameters
    ----------
    gray : ndarray (H, W)
        Float grey image (:func:`skyline.data.image.to_gray`).
    sigma : float
        The smoothing Gaussian's standard deviation (pixels).

    Returns
    -------
    ndarray of float64 (H, W)
        In [0, 1].
    """
    return _magnitude(*smoothed_gradient(gray, sigma))


def _magnitude(dx, dy):
    mag, m = _hypot_max(
        np.ascontiguousarray(dx, dtype=np.float64), np.ascontiguousarray(dy, dtype=np.float64)
    )
    if m > 0:
        mag /= m
    return mag


@numba.njit(cache=True, nogil=True)
def _hypot_max(dx, dy):
    # sqrt(dx * dx + dy * dy) and its maximum in one pass (IEEE sqrt of the same sum: equal
    # to the numpy expression bit for bit), instead of three temporaries and a reduction
    h, w = dx.shape
    mag = np.empty((h, w))
    m = -np.inf
    for r in range(h):
        for c in range(w):
            v = np.sqrt(dx[r, c] * dx[r, c] + dy[r, c] * dy[r, c])
            mag[r, c] = v
            if v > m:
                m = v
    return mag, m


@numba.njit(cache=True, nogil=True)
def _local_maxima(dx, dy, mag, region):
    h, w = mag.shape
    out = np.zeros((h, w), np.bool_)
    for r in range(1, h - 1):
        for c in range(1, w - 1):
            if not region[r, c]:
                continue
            ix = dx[r, c]
            iy = dy[r, c]
            m = mag[r, c]
            # the four sectors of MATLAB's cannyFindLocalMaxima (they may overlap on
            # their boundaries; a pixel is a maximum if it is one in any sector)
            if (iy <= 0 and ix > -iy) or (iy >= 0 and ix < -iy):
                d = abs(iy / ix)
                g1 = mag[r, c + 1] * (1 - d) + mag[r - 1, c + 1] * d
                g2 = mag[r, c - 1] * (1 - d) + mag[r + 1, c - 1] * d
                if m >= g1 and m >= g2:
                    out[r, c] = True
                    continue
            if (ix > 0 and -iy >= ix) or (ix < 0 and -iy <= ix):
                d = abs(ix / iy)
                g1 = mag[r - 1, c] * (1 - d) + mag[r - 1, c + 1] * d
                g2 = mag[r + 1, c] * (1 - d) + mag[r + 1, c - 1] * d
                if m >= g1 and m >= g2:
                    out[r, c] = True
                    continue
            if (ix <= 0 and ix > iy) or (ix >= 0 and ix < iy):
                d = abs(ix / iy)
                g1 = mag[r - 1, c] * (1 - d) + mag[r - 1, c - 1] * d
                g2 = mag[r + 1, c] * (1 - d) + mag[r + 1, c + 1] * d
                if m >= g1 and m >= g2:
                    out[r, c] = True
                    continue
            if (iy < 0 and ix <= iy) or (iy > 0 and ix >= iy):
                d = abs(iy / ix)
                g1 = mag[r, c - 1] * (1 - d) + mag[r - 1, c - 1] * d
                g2 = mag[r, c + 1] * (1 - d) + mag[r + 1, c + 1] * d
                if m >= g1 and m >= g2:
                    out[r, c] = True
    return out


def local_maxima(dx, dy, mag, region=None):
    """Non-maximum suppression of MATLAB Canny (``cannyFindLocalMaxima``), bool (H, W).

    The gradient direction is put in one of four sectors; the magnitude is compared
    with the linear interpolation of the two neighbours on each side (sector 1, mostly
    horizontal gradients: ``(r, c+1)``/``(r-1, c+1)`` against ``(r, c-1)``/``(r+1,
    c-1)`` with weight ``|dy/dx|``; the others likewise). Border pixels are excluded.
    Pixels with a zero gradient are never maxima (they fall in no sector). ``region``
    (bool (H, W), optional): only its pixels are tested (the others are not maxima).

    Parameters
    ----------
    dx, dy : ndarray (H, W)
        The smoothed gradients (:func:`smoothed_gradient`).
    mag : ndarray (H, W)
        The gradient magnitude.
    region : ndarray of bool (H, W), optional
        Pixels to test.

    Returns
    -------
    ndarray of bool (H, W)
    """
    dx = np.ascontiguousarray(dx, dtype=np.float64)
    dy = np.ascontiguousarray(dy, dtype=np.float64)
    mag = np.ascontiguousarray(mag, dtype=np.float64)
    if region is None:
        region = np.ones(mag.shape, dtype=bool)
    elif np.shape(region) != mag.shape:
        raise ValueError(f"region has shape {np.shape(region)}, the image {mag.shape}")
    return _local_maxima(dx, dy, mag, np.ascontiguousarray(region, dtype=bool))


def hysteresis(mag, maxima, low, high):
    """Canny's hysteresis: the 8-connected components of ``maxima & (mag > low)`` holding a
    pixel ``> high``.

    Parameters
    ----------
    mag : ndarray (H, W)
        Normalized gradient magnitude.
    maxima : ndarray of bool (H, W)
        Local maxima (:func:`local_maxima`).
    low, high : float
        Thresholds (fractions of the maximum magnitude).

    Returns
    -------
    ndarray of bool (H, W)
        The edges.
    """
    weak = maxima & (mag > low)
    if not weak.any():
        return weak
    n, labels = cv2.connectedComponents(weak.view(np.uint8), connectivity=8, ltype=cv2.CV_32S)
    strong = weak & (mag > high)
    keep = np.zeros(n, dtype=bool)
    keep[labels[strong]] = True
    keep[0] = False
    return keep[labels]


def auto_thresholds(mag, percent_not_edges=0.7, ratio=0.4):
    """MATLAB's automatic Canny thresholds (``selectThresholds``) on a normalized magnitude.

    Parameters
    ----------
    mag : ndarray (H, W)
        Gradient magnitude in [0, 1].
    percent_not_edges : float
        Share of pixels below the high threshold (MATLAB's 0.7).
    ratio : float
        The low threshold as a share of the high one.

    Returns
    -------
    low, high : float
    """
    counts = np.bincount(np.round(mag.ravel() * 63).astype(np.int64), minlength=64)
    high = (np.flatnonzero(np.cumsum(counts) > percent_not_edges * mag.size)[0] + 1) / 64.0
    return ratio * high, high


def canny(image, sigma=2.0, high=None, low=None, ratio=0.4, percent_not_edges=0.7):
    """Canny edge map with MATLAB semantics (see the module docstring), bool (H, W).

    ``high`` / ``low`` are fractions of the maximum gradient magnitude; ``low`` defaults
    to ``ratio * high``; with ``high=None`` both are chosen automatically as MATLAB does.
    MATLAB's default call ``edge(I, 'canny')`` is ``canny(I, sigma=sqrt(2))``.

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        Any image :func:`skyline.data.image.to_gray` takes.
    sigma : float
        The smoothing Gaussian's standard deviation (pixels).
    high, low : float, optional
        Hysteresis thresholds (fractions of the maximum magnitude).
    ratio : float
        ``low / high`` when ``low`` is not given.
    percent_not_edges : float
        Of the automatic thresholds (:func:`auto_thresholds`).

    Returns
    -------
    ndarray of bool (H, W)
        The edge map ``E`` (eq. 2.1).

    Raises
    ------
    ValueError
        Unless ``0 <= low < high <= 1``.
    """
    dx, dy, mag = canny_gradients(image, sigma)
    if high is None:
        low, high = auto_thresholds(mag, percent_not_edges, ratio)
    elif low is None:
        low = ratio * high
    if not 0 <= low < high <= 1:
        raise ValueError(f"need 0 <= low < high <= 1, got low={low}, high={high}")
    return hysteresis(mag, local_maxima(dx, dy, mag), low, high)


@dataclass(frozen=True)
class CannyStack:
    """The threshold-independent part of Canny: normalized magnitude and local maxima."""

    magnitude: np.ndarray
    maxima: np.ndarray
    dx: np.ndarray
    dy: np.ndarray


def canny_gradients(image, sigma=2.0):
    """Smoothed gradients and their normalized magnitude: the part of :func:`canny_stack`
    that does not depend on a region.

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        Any image :func:`skyline.data.image.to_gray` takes.
    sigma : float
        The smoothing Gaussian's standard deviation (pixels).

    Returns
    -------
    dx, dy, magnitude : ndarray of float64 (H, W)
        :func:`smoothed_gradient` and :func:`gradient_magnitude`.
    """
    dx, dy = smoothed_gradient(to_gray(image), sigma)
    return dx, dy, _magnitude(dx, dy)


def canny_stack(image, sigma=2.0, region=None, gradients=None):
    """Smoothing, gradients and non-maximum suppression, computed once per image for a
    threshold sweep.

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        Any image :func:`skyline.data.image.to_gray` takes (unused with ``gradients``).
    sigma : float
        The smoothing Gaussian's standard deviation (pixels).
    region : ndarray of bool (H, W), optional
        Suppression only inside it.
    gradients : tuple of ndarray, optional
        Precomputed :func:`canny_gradients` of ``image`` at ``sigma``.

    Returns
    -------
    CannyStack
    """
    dx, dy, mag = canny_gradients(image, sigma) if gradients is None else gradients
    return CannyStack(mag, local_maxima(dx, dy, mag, region), dx, dy)


@numba.njit(cache=True, nogil=True)
def _find(parent, p):
    root = p
    while parent[root] != root:
        root = parent[root]
    while parent[p] != root:
        nxt = parent[p]
        parent[p] = root
        p = nxt
    return root


@numba.njit(cache=True, nogil=True)
def _sweep_count(mag, maxima, lows, highs):
    """Hysteresis at every threshold pair at once (pairs sorted in decreasing order).

    Local maxima enter a union-find forest level by level; after all pixels above
    ``lows[n]`` have entered, the forest's trees are the 8-connected
    components of the weak set of threshold ``n``, and a pixel is an edge when the
    maximum magnitude of its tree exceeds ``highs[n]``.
    """
    h, w = mag.shape
    flat = mag.ravel()
    mx = maxima.ravel()
    levels = lows.shape[0]
    # bucket the local maxima by the first (highest) level whose low threshold they pass:
    # within a level the order of insertion does not matter (a counting sort, O(n))
    level_of = np.full(h * w, levels, np.int64)
    sizes = np.zeros(levels + 1, np.int64)
    for p in range(h * w):
        if mx[p]:
            v = flat[p]
            for n in range(levels):
                if v > lows[n]:
                    level_of[p] = n
                    break
            sizes[level_of[p]] += 1
    starts = np.zeros(levels + 2, np.int64)
    for n in range(levels + 1):
        starts[n + 1] = starts[n] + sizes[n]
    fill = starts[:-1].copy()
    order = np.empty(starts[levels], np.int64)
    for p in range(h * w):
        if mx[p]:
            n = level_of[p]
            if n < levels:
                order[fill[n]] = p
                fill[n] += 1
    parent = np.full(h * w, -1, np.int64)
    compmax = np.zeros(h * w)
    count = np.zeros(h * w, np.uint8)
    pending = np.empty(order.shape[0], np.int64)  # added pixels that are not edges yet
    n_pend = 0
    for n in range(levels):
        for ptr in range(starts[n], starts[n + 1]):
            p = order[ptr]
            pending[n_pend] = p
            n_pend += 1
            parent[p] = p
            compmax[p] = flat[p]
            r = p // w
            c = p - r * w
            for dr in range(-1, 2):
                rr = r + dr
                if rr < 0 or rr >= h:
                    continue
                for dc in range(-1, 2):
                    cc = c + dc
                    if (dr == 0 and dc == 0) or cc < 0 or cc >= w:
                        continue
                    q = rr * w + cc
                    if parent[q] < 0:
                        continue
                    a = _find(parent, p)
                    b = _find(parent, q)
                    if a != b:
                        parent[b] = a
                        if compmax[b] > compmax[a]:
                            compmax[a] = compmax[b]
        # maps are nested: a pixel that is an edge at this (higher) threshold pair stays
        # one at every lower pair, so it counts levels - n maps
        high = highs[n]
        keep = 0
        for t in range(n_pend):
            p = pending[t]
            if compmax[_find(parent, p)] > high:
                count[p] = levels - n
            else:
                pending[keep] = p
                keep += 1
        n_pend = keep
    return count.reshape(h, w)


def canny_sweep(image, sigma=2.0, highs=THESIS_HIGH_THRESHOLDS, ratio=0.4, stack=None, region=None):
    """Number of Canny maps of the sweep in which each pixel is an edge, uint8 (H, W).

    ``sum_n E_n`` of eq. 3.1, over the high thresholds ``highs`` with low ``ratio *
    high``. Smoothing, gradients and non-maximum suppression are computed once (pass a
    precomputed :class:`CannyStack` to reuse it); the hysteresis of all thresholds is
    done in one union-find pass (equal to :func:`hysteresis` at each threshold).
    ``region`` (bool (H, W), optional): only local maxima inside it take part (edges
    are the Canny edges of the image restricted to the region; the magnitude is still
    normalized by the whole image's maximum, so thresholds mean the same).

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        Any image :func:`skyline.data.image.to_gray` takes (unused with ``stack``).
    sigma : float
        The smoothing Gaussian's standard deviation (pixels).
    highs : sequence of float
        High thresholds of the sweep (at most 255; default the thesis's).
    ratio : float
        Low threshold as a share of each high one.
    stack : CannyStack, optional
        Precomputed :func:`canny_stack`.
    region : ndarray of bool (H, W), optional

    Returns
    -------
    ndarray of uint8 (H, W)
        ``sum_n E_n`` per pixel.
    """
    if stack is None:
        stack = canny_stack(image, sigma, region)
    highs = np.asarray([float(h) for h in highs], dtype=np.float64)
    if highs.size == 0:
        return np.zeros(stack.magnitude.shape, dtype=np.uint8)
    if highs.size > 255:
        raise ValueError("at most 255 thresholds")
    if not ratio >= 0:
        raise ValueError(f"ratio must be >= 0, got {ratio}")
    lows = ratio * highs
    order = np.argsort(-highs, kind="stable")
    maxima = stack.maxima
    if region is not None:
        region = np.asarray(region, dtype=bool)
        if region.shape != maxima.shape:
            raise ValueError(f"region has shape {region.shape}, the image {maxima.shape}")
        maxima = maxima & region
    return _sweep_count(
        np.ascontiguousarray(stack.magnitude),
        np.ascontiguousarray(maxima),
        lows[order],
        highs[order],
    )


def msee_from_count(count, k=3, variant="thesis"):
    """MSEE image from the sweep count (thesis eq. 3.1).

    ``variant="thesis"``: ``sum_n E_n > k`` as eq. 3.1 writes it (the default);
    ``"consecutive"``: an edge for ``k`` consecutive thresholds, as the text of 3.1.1
    words it, i.e. ``sum_n E_n >= k`` (the maps are nested, so the surviving thresholds
    are always consecutive).

    Parameters
    ----------
    count : array_like of int (H, W)
        The sweep count (:func:`canny_sweep`).
    k : int
        The stability threshold of eq. 3.1.
    variant : {"thesis", "consecutive"}

    Returns
    -------
    ndarray of bool (H, W)
    """
    if variant == "thesis":
        return np.asarray(count) > int(k)
    if variant == "consecutive":
        return np.asarray(count) >= int(k)
    raise ValueError(f"variant must be 'thesis' or 'consecutive', got {variant!r}")


def msee(
    image,
    sigma=2.0,
    k=3,
    highs=THESIS_HIGH_THRESHOLDS,
    ratio=0.4,
    variant="thesis",
    region=None,
    gradients=None,
):
    """Maximally Stable Extremal Edges of an image (thesis eq. 3.1), bool (H, W).

    ``region``: restrict the sweep to these pixels (:func:`canny_sweep`).

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        Any image :func:`skyline.data.image.to_gray` takes.
    sigma : float
        Canny's smoothing (pixels).
    k : int
        The stability threshold of eq. 3.1.
    highs : sequence of float
        High thresholds of the sweep.
    ratio : float
        Low threshold as a share of each high one.
    variant : {"thesis", "consecutive"}
        :func:`msee_from_count`.
    region : ndarray of bool (H, W), optional
    gradients : tuple of ndarray, optional
        Precomputed :func:`canny_gradients` of ``image`` at ``sigma`` (they do not depend
        on ``region``: :mod:`skyline.detection` computes them while the band cost is).

    Returns
    -------
    ndarray of bool (H, W)
        The MSEE map.
    """
    stack = None if gradients is None else canny_stack(image, sigma, region, gradients)
    return msee_from_count(
        canny_sweep(image, sigma, highs, ratio, stack=stack, region=region), k, variant
    )
