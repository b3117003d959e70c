"""Texture descriptors on 16x16 windows around key points (thesis 3.1.3).

The thesis computes SIFT (128-D), LBP (58-D) and HOG (31-D) with the vlfeat toolbox on a
16x16 window around each key point, and their concatenations SIFT-LBP (186), SIFT-HOG
(159), LBP-HOG (89) and SIFT-LBP-HOG (217). Here:

* **SIFT** is OpenCV's SIFT descriptor computed at the given key points, upright
  (angle 0), with the key point size chosen so that the 4x4 spatial bins of the
  descriptor cover 16x16 pixels (OpenCV's window side is ``6 * size``; vlfeat's
  ``vl_sift`` would use scale 4/3 with magnification 3 for the same window).
* **LBP** is vlfeat's ``vl_lbp`` (uniform variant, 58 patterns), written in numpy: for
  every pixel of the window that has all eight neighbours, the 8-bit string of
  "neighbour brighter than centre" (bit 0 east, then anti-clockwise in the image seen
  with rows downwards: 1 south-east, 2 south, 3 south-west, 4 west, 5 north-west, 6
  north, 7 north-east) is quantized into 58 classes: ``i * 7 + (j - 1)`` for the
  uniform strings of ``j = 1..7`` consecutive ones starting at bit ``i`` (cyclically),
  56 for the constant strings 0x00 / 0xff, 57 for all others. Counts are accumulated
  into cells of ``cell_size`` pixels with bilinear weights of the pixel centre to the
  cell centres; each cell histogram ``h`` becomes ``sqrt(h) / (sqrt(sum h) + 1e-10)``.
  With one 16-pixel cell, a 16x16 window gives 58 values.
* **HOG** is vlfeat's ``vl_hog`` (UoCTTI variant, 9 orientations, 31-D), written in
  numpy: central-difference gradients on the inner pixels, each assigned to the nearest
  of 18 directed orientations ``k pi / 9`` (hard assignment, vlfeat's default) and
  accumulated with its magnitude into cells with bilinear spatial weights; cells are
  normalized by the four 2x2 blocks around them (neighbours clamped at the border,
  ``1 / sqrt(block energy + 1e-4)``, block energy from the folded 9-bin histograms),
  truncated at 0.2 and summed (times 0.5) into 18 directed + 9 undirected values, plus
  four texture values (the sums of the truncated undirected histograms per block,
  divided by sqrt(18)). With one 16-pixel cell: 31 values. Layout per cell:
  ``[directed 0..17, undirected 0..8, texture 0..3]``.

``points`` are ``(row, col)``; the window of a point spans rows ``row - 8 .. row + 7``
and columns ``col - 8 .. col + 7``; windows reaching past the border are padded by
replicating the border pixels.
"""

from __future__ import annotations

import cv2
import numba
import numpy as np

from skyline.data.image import to_gray

__all__ = [
    "DESCRIPTORS",
    "DIMENSIONS",
    "windows",
    "lbp_mapping",
    "lbp_descriptor",
    "hog_descriptor",
    "sift_descriptor",
    "descriptor",
    "parse_kind",
]

DESCRIPTORS = ("sift", "lbp", "hog")
#: Dimension of each descriptor and of the thesis's concatenations (3.1.3).
DIMENSIONS = {
    "sift": 128,
    "lbp": 58,
    "hog": 31,
    "sift-lbp": 186,
    "sift-hog": 159,
    "lbp-hog": 89,
    "sift-lbp-hog": 217,
}

WINDOW = 16


def parse_kind(kind):
    """The descriptors of a descriptor name, in the order SIFT, LBP, HOG (thesis 3.1.3).

    Parameters
    ----------
    kind : str
        Names of :data:`DESCRIPTORS` joined by ``-`` (or ``+``), e.g. ``"sift-hog"``.

    Returns
    -------
    tuple of str
        E.g. ``("sift", "hog")``.

    Raises
    ------
    ValueError
        An unknown or repeated name.
    """
    parts = [p.strip().lower() for p in str(kind).replace("+", "-").split("-") if p.strip()]
    if not parts or any(p not in DESCRIPTORS for p in parts) or len(set(parts)) != len(parts):
        raise ValueError(f"unknown descriptor {kind!r}; use names of {DESCRIPTORS} joined by '-'")
    return tuple(p for p in DESCRIPTORS if p in parts)


def windows(gray, points, size=WINDOW):
    """Windows of a grey image around points (border replicated).

    Parameters
    ----------
    gray : ndarray (H, W)
    points : array_like of int (n, 2)
        ``(row, col)`` centres.
    size : int
        Window side (pixels).

    Returns
    -------
    ndarray of float64 (n, size, size)
    """
    gray = np.asarray(gray, dtype=np.float64)
    points = np.asarray(points, dtype=np.int64).reshape(-1, 2)
    half = size // 2
    pad = np.pad(gray, half, mode="edge")
    off = np.arange(size) - half
    r = np.clip(points[:, 0], 0, gray.shape[0] - 1)[:, None] + off[None, :] + half
    c = np.clip(points[:, 1], 0, gray.shape[1] - 1)[:, None] + off[None, :] + half
    return pad[r[:, :, None], c[:, None, :]]


# --------------------------------------------------------------------------- LBP
def lbp_mapping():
    """The 256 -> 58 quantization of vlfeat's uniform LBP (see the module docstring).

    Returns
    -------
    ndarray of int64 (256,)
        The class of each 8-bit pattern.
    """
    mapping = np.full(256, 57, dtype=np.int64)
    mapping[0x00] = 56
    mapping[0xFF] = 56
    for i in range(8):
        for j in range(1, 8):
            s = ((1 << j) - 1) << i
            s = (s | (s >> 8)) & 0xFF
            mapping[s] = i * 7 + (j - 1)
    return mapping


_LBP_MAP = lbp_mapping()
# (drow, dcol) of bits 0..7: E, SE, S, SW, W, NW, N, NE
_LBP_NEIGHBOURS = ((0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1))


def _cell_weights(n, cell_size, n_cells):
    """Bilinear weights ``(n_cells, n)`` of pixels ``1 .. n-2`` to cells (vlfeat convention)."""
    wts = np.zeros((n_cells, n))
    for x in range(1, n - 1):
        h = (x + 0.5) / cell_size - 0.5
        c1 = int(np.floor(h))
        w2 = h - c1
        if 0 <= c1 < n_cells:
            wts[c1, x] += 1.0 - w2
        if 0 <= c1 + 1 < n_cells:
            wts[c1 + 1, x] += w2
    return wts


def _accumulate(bins, values, wy, wx, nbins):
    """Histograms ``(n, cells_y, cells_x, nbins)``: ``sum values * wy * wx`` per bin."""
    n = bins.shape[0]
    flat_bins = (np.arange(n)[:, None] * nbins + bins.reshape(n, -1)).ravel()
    out = np.zeros((n, wy.shape[0], wx.shape[0], nbins))
    for a in range(wy.shape[0]):
        for b in range(wx.shape[0]):
            wgt = (values * (wy[a][:, None] * wx[b][None, :])).reshape(n, -1).ravel()
            out[:, a, b] = np.bincount(flat_bins, weights=wgt, minlength=n * nbins).reshape(
                n, nbins
            )
    return out


def lbp_descriptor(wins, cell_size=WINDOW):
    """vlfeat uniform LBP of each window, ``(n, cells_y * cells_x * 58)`` float64.

    ``cell_size`` as in ``vl_lbp(window, cell_size)``: ``floor(size / cell_size)`` cells
    per side; the default gives one cell (58 values) for a 16x16 window.

    Parameters
    ----------
    wins : ndarray (n, h, w) or (h, w)
        Grey windows.
    cell_size : int
        Cell side (pixels).

    Returns
    -------
    ndarray of float64 (n, cells_y * cells_x * 58)
    """
    wins = np.asarray(wins, dtype=np.float64)
    if wins.ndim == 2:
        wins = wins[None]
    n, h, w = wins.shape
    cy, cx = h // cell_size, w // cell_size
    if cy < 1 or cx < 1:
        raise ValueError(f"window {h}x{w} is smaller than one {cell_size}-pixel cell")
    return _lbp_hist(_lbp_bins(wins), h, w, cell_size)


def _lbp_bins(a):
    """Quantized LBP class of the inner pixels of ``a`` (..., h, w) -> (..., h-2, w-2)."""
    h, w = a.shape[-2:]
    centre = a[..., 1:-1, 1:-1]
    code = np.zeros(centre.shape, dtype=np.int64)
    for bit, (dr, dc) in enumerate(_LBP_NEIGHBOURS):
        nb = a[..., 1 + dr : h - 1 + dr, 1 + dc : w - 1 + dc]
        code |= (nb > centre).astype(np.int64) << bit
    return _LBP_MAP[code]


def _lbp_hist(bins, h, w, cell_size):
    n = bins.shape[0]
    cy, cx = h // cell_size, w // cell_size
    wy = _cell_weights(h, cell_size, cy)[:, 1:-1]  # (cy, h-2)
    wx = _cell_weights(w, cell_size, cx)[:, 1:-1]
    hist = _accumulate(bins, np.ones(bins.shape), wy, wx, 58)  # (n, cy, cx, 58)
    norm = np.sqrt(hist.sum(axis=-1, keepdims=True)) + 1e-10
    return (np.sqrt(hist) / norm).reshape(n, -1)


# --------------------------------------------------------------------------- HOG
def hog_descriptor(wins, cell_size=WINDOW, num_orientations=9):
    """vlfeat UoCTTI HOG of each window, ``(n, cells_y * cells_x * (3 * O + 4))``.

    ``cell_size`` as in ``vl_hog(window, cell_size)``: ``(size + cell_size // 2) //
    cell_size`` cells per side; the default gives one cell (31 values) for 16x16.

    Parameters
    ----------
    wins : ndarray (n, h, w) or (h, w)
        Grey windows (at least 4x4).
    cell_size : int
        Cell side (pixels).
    num_orientations : int
        Orientation bins ``O``.

    Returns
    -------
    ndarray of float64 (n, cells_y * cells_x * (3 O + 4))
    """
    wins = np.asarray(wins, dtype=np.float64)
    if wins.ndim == 2:
        wins = wins[None]
    n, h, w = wins.shape
    no = int(num_orientations)
    hh, hw = (h + cell_size // 2) // cell_size, (w + cell_size // 2) // cell_size
    if hh < 1 or hw < 1 or h < 4 or w < 4:
        raise ValueError(f"window {h}x{w} too small for {cell_size}-pixel HOG cells")
    obin, grad = _hog_bins(wins, no)
    return _hog_cells(obin, grad, h, w, cell_size, no)


def _hog_bins(a, no):
    """Directed orientation bin and gradient magnitude of the inner pixels of ``a``.

    Central differences; the bin is the orientation ``k pi / no`` with the largest
    ``|g . u_k|`` (the first one on ties, as vlfeat), ``+ no`` when the dot product is
    negative.
    """
    a = np.asarray(a, dtype=np.float64)
    shape = a.shape
    flat = np.ascontiguousarray(a.reshape((-1,) + shape[-2:]))
    ang = np.arange(no) * np.pi / no
    ob, gr = _hog_bins_kernel(flat, np.cos(ang), np.sin(ang))
    out_shape = shape[:-2] + (shape[-2] - 2, shape[-1] - 2)
    return ob.reshape(out_shape), gr.reshape(out_shape)


@numba.njit(cache=True)
def _hog_bins_kernel(a, cos_t, sin_t):
    n, h, w = a.shape
    no = cos_t.shape[0]
    ob = np.zeros((n, h - 2, w - 2), np.int64)
    gr = np.zeros((n, h - 2, w - 2))
    for k in range(n):
        for y in range(1, h - 1):
            for x in range(1, w - 1):
                gx = a[k, y, x + 1] - a[k, y, x - 1]
                gy = a[k, y + 1, x] - a[k, y - 1, x]
                best = 0.0
                b = 0
                for o in range(no):
                    sc = gx * cos_t[o] + gy * sin_t[o]
                    m = abs(sc)
                    if m > best:
                        best = m
                        b = o + no if sc < 0 else o
                ob[k, y - 1, x - 1] = b
                gr[k, y - 1, x - 1] = np.sqrt(gx * gx + gy * gy)
    return ob, gr


def _hog_cells(obin, grad, h, w, cell_size, no):
    n = obin.shape[0]
    hh, hw = (h + cell_size // 2) // cell_size, (w + cell_size // 2) // cell_size
    wy = _cell_weights(h, cell_size, hh)[:, 1:-1]
    wx = _cell_weights(w, cell_size, hw)[:, 1:-1]
    hist = _accumulate(obin, grad, wy, wx, 2 * no)  # (n, hh, hw, 2O)
    return _hog_cells_from_hist(hist, no).reshape(n, -1)


def _hog_cells_from_hist(hist, no, one_cell_shortcut=True):
    """UoCTTI block normalization of cell histograms ``(n, hh, hw, 2 O)``."""
    hh, hw = hist.shape[1], hist.shape[2]
    if hh == 1 and hw == 1 and one_cell_shortcut:
        # one cell: the four blocks are the cell itself, all factors are equal
        h = hist[:, 0, 0]
        und = h[:, :no] + h[:, no:]
        f = (1.0 / np.sqrt(4.0 * (und**2).sum(axis=-1) + 1e-4))[:, None]
        hc = np.minimum(0.2, f * und)
        out = np.concatenate(
            [
                2.0 * np.minimum(0.2, f * h[:, :no]),
                2.0 * np.minimum(0.2, f * h[:, no:]),
                2.0 * hc,
                np.repeat(hc.sum(axis=-1, keepdims=True), 4, axis=1) / np.sqrt(18.0),
            ],
            axis=-1,
        )
        return out[:, None, None, :]
    und = hist[..., :no] + hist[..., no:]
    energy = (und**2).sum(axis=-1)  # (n, hh, hw)
    ym = np.maximum(np.arange(hh) - 1, 0)
    yp = np.minimum(np.arange(hh) + 1, hh - 1)
    xm = np.maximum(np.arange(hw) - 1, 0)
    xp = np.minimum(np.arange(hw) + 1, hw - 1)
    y0, x0 = np.arange(hh), np.arange(hw)

    def e(ys, xs):
        return energy[:, ys][:, :, xs]

    factors = [
        1.0 / np.sqrt(e(ym, xm) + e(ym, x0) + e(y0, xm) + e(y0, x0) + 1e-4),
        1.0 / np.sqrt(e(ym, x0) + e(ym, xp) + e(y0, x0) + e(y0, xp) + 1e-4),
        1.0 / np.sqrt(e(y0, xm) + e(y0, x0) + e(yp, xm) + e(yp, x0) + 1e-4),
        1.0 / np.sqrt(e(y0, x0) + e(y0, xp) + e(yp, x0) + e(yp, xp) + 1e-4),
    ]
    ha = hist[..., :no]
    hb = hist[..., no:]
    out_a = np.zeros_like(ha)
    out_b = np.zeros_like(hb)
    out_c = np.zeros_like(ha)
    texture = []
    for f in factors:
        f = f[..., None]
        out_a += np.minimum(0.2, f * ha)
        out_b += np.minimum(0.2, f * hb)
        hc = np.minimum(0.2, f * (ha + hb))
        out_c += hc
        texture.append(hc.sum(axis=-1))
    return np.concatenate(
        [0.5 * out_a, 0.5 * out_b, 0.5 * out_c, np.stack(texture, axis=-1) / np.sqrt(18.0)], axis=-1
    )


# --------------------------------------------------------------------------- SIFT
def sift_descriptor(gray, points, window=WINDOW):
    """OpenCV SIFT descriptors at points, upright, covering ``window`` pixels.

    Parameters
    ----------
    gray : ndarray (H, W)
        Grey image in [0, 1].
    points : array_like of int (n, 2)
        ``(row, col)`` key points.
    window : int
        Side (pixels) the descriptor covers.

    Returns
    -------
    ndarray of float64 (n, 128)
    """
    gray = np.asarray(gray, dtype=np.float64)
    points = np.asarray(points, dtype=np.int64).reshape(-1, 2)
    if len(points) == 0:
        return np.zeros((0, 128))
    img8 = np.clip(np.round(gray * 255.0), 0, 255).astype(np.uint8)
    size = window / 6.0  # OpenCV: descriptor side = 4 bins * 3 * size / 2
    kps = [cv2.KeyPoint(float(c), float(r), size, 0.0) for r, c in points]
    sift = cv2.SIFT_create()
    out_kps, desc = sift.compute(img8, kps)
    if desc is None or len(out_kps) != len(kps):
        raise RuntimeError(
            f"SIFT returned {0 if desc is None else len(out_kps)} of {len(kps)} descriptors"
        )
    return desc.astype(np.float64)


def descriptor(image, points, kind="sift-hog"):
    """Descriptor ``kind`` of the 16x16 windows at points (thesis 3.1.3).

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        Any image :func:`skyline.data.image.to_gray` takes.
    points : array_like of int (n, 2)
        ``(row, col)`` key points.
    kind : str
        ``"sift"``, ``"lbp"``, ``"hog"`` or a ``-`` joined concatenation
        (:func:`parse_kind`).

    Returns
    -------
    ndarray of float32 (n, d)
        ``d`` the sum of the parts' :data:`DIMENSIONS`.
    """
    parts = parse_kind(kind)
    gray = to_gray(image)
    points = np.asarray(points, dtype=np.int64).reshape(-1, 2)
    dim = sum(DIMENSIONS[p] for p in parts)
    out = np.zeros((len(points), dim), dtype=np.float32)
    if len(points) == 0:
        return out
    # LBP classes and HOG gradients depend only on a pixel and its 8 neighbours, so they
    # are computed once on the border-padded image and each window's one-cell histogram
    # is gathered from them (equal to computing them inside every window, as
    # lbp_descriptor / hog_descriptor do; tests/test_features.py checks it)
    half = WINDOW // 2
    pad = np.pad(gray, half, mode="edge")
    maps = {}
    if "lbp" in parts:
        maps["lbp"] = (np.pad(_lbp_bins(pad), 1),)
    if "hog" in parts:
        ob, gr = _hog_bins(pad, 9)
        maps["hog"] = (np.pad(ob, 1), np.pad(gr, 1))
    r = np.clip(points[:, 0], 0, gray.shape[0] - 1) + half
    c = np.clip(points[:, 1], 0, gray.shape[1] - 1) + half
    w = _cell_weights(WINDOW, WINDOW, 1)[0]
    col = 0
    for p in parts:
        d = DIMENSIONS[p]
        if p == "sift":
            out[:, col : col + d] = sift_descriptor(gray, points)
        elif p == "lbp":
            bins = maps["lbp"][0].astype(np.int16)
            hist = _gather_hist(bins, np.ones(bins.shape, np.float32), r, c, w, 58)
            norm = np.sqrt(hist.sum(axis=-1, keepdims=True)) + 1e-10
            out[:, col : col + d] = np.sqrt(hist) / norm
        else:
            hist = _gather_hist(maps["hog"][0].astype(np.int16), maps["hog"][1], r, c, w, 18)
            out[:, col : col + d] = _hog_cells_from_hist(hist[:, None, None, :], 9).reshape(
                len(points), -1
            )
        col += d
    return out


@numba.njit(cache=True)
def _gather_hist(bins, values, r, c, w, nbins):
    """One-cell histograms of the 16x16 windows at padded positions ``(r, c)``:
    ``sum w[y] w[x] values`` per bin over the inner pixels (vlfeat bilinear weights)."""
    n = r.shape[0]
    half = w.shape[0] // 2
    out = np.zeros((n, nbins))
    for k in range(n):
        r0 = r[k] - half
        c0 = c[k] - half
        for y in range(1, w.shape[0] - 1):
            wy = w[y]
            for x in range(1, w.shape[0] - 1):
                out[k, bins[r0 + y, c0 + x]] += wy * w[x] * values[r0 + y, c0 + x]
    return out
