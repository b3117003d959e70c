"""The context network's nodal cost and evidence (ours, beyond the thesis).

The network's use in the thesis's multi-stage graph (3.5.3) is a nodal cost. For a
candidate skyline row ``r`` of column ``j`` the segmentation it implies (rows above ``r``
sky, rows from ``r`` ground) has the negative log-likelihood

    S(r, j) = - sum_{i < r} log p_sky(i, j) - sum_{i >= r} log (1 - p_sky(i, j))

(the column-split cost, as the ALE-style boundary cost of chapter 6,
:func:`skyline.segment.ale.boundary_cost`). :func:`context_cost` turns it into a band
cost in [0, 1], ``clip((S - min_r S - margin) / tau, 0, 1)`` in units of work-resolution pixels: 0
at the network's best split, 1 where the split is ``tau`` nats worse. Added to the DCSI /
edge fusion cost (4.5.5) it keeps the DP on the ridge the whole image supports (with a flat
``margin`` around the best split), while the DCSI and edges place it to the pixel inside that band
(:func:`skyline.detection.detect` with a method ``ctx+...``). :func:`evidence_region`
says where that fine evidence is worth computing.

The network's map also gives evidence for the verdict (:func:`column_evidence`): a
column whose pixels are all sky (or all ground) to the network has no skyline.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numba
import numpy as np

__all__ = [
    "split_cost",
    "relative_split_cost",
    "band_cost",
    "context_cost",
    "evidence_region",
    "ColumnEvidence",
    "column_evidence",
]

_EPS = 1e-4


def split_cost(p_sky):
    """Column-split negative log-likelihood ``S`` (H, W) of every candidate skyline row.

    ``S[r, j] = -sum_{i<r} log p[i, j] - sum_{i>=r} log(1 - p[i, j])``: the cost of the
    segmentation "rows above ``r`` sky, row ``r`` and below ground" of column ``j``.

    Parameters
    ----------
    p_sky : ndarray (H, W)
        Sky probabilities in [0, 1].

    Returns
    -------
    S : ndarray of float64 (H, W)
    """
    p = np.clip(np.asarray(p_sky, dtype=np.float64), _EPS, 1.0 - _EPS)
    ls = -np.log(p)
    lg = -np.log1p(-p)
    above = np.cumsum(ls, axis=0) - ls  # sum_{i<r}
    below = np.cumsum(lg[::-1], axis=0)[::-1]  # sum_{i>=r}
    return above + below


def relative_split_cost(p_sky, rows_per_unit=1.0):
    """Column-split cost above each column's best split, in work-resolution nats.

    Parameters
    ----------
    p_sky : ndarray (H, W)
        Sky probabilities at the photo's size.
    rows_per_unit : float
        Photo rows per work-resolution row (``H / h``): the split cost of the upsampled
        map is divided by it so that costs do not depend on the photo's size.

    Returns
    -------
    s : ndarray of float64 (H, W)
        ``(S - min_r S) / rows_per_unit`` (:func:`split_cost`), 0 at each column's most
        likely split.
    """
    p = np.array(p_sky, dtype=np.float64)  # a copy: clipped and logged in place below
    np.clip(p, _EPS, 1.0 - _EPS, out=p)
    log_sky = np.log(p)
    log_ground = np.log1p(np.negative(p, out=p), out=p)
    # the logs as split_cost takes them (negated inside: a - b equals a + (-b) exactly);
    # the sums, the scaling and the column minimum in one compiled pass, written over
    # log_sky (the same additions in the same order: equal to split_cost bit for bit)
    return _relative_split(log_sky, log_ground, float(rows_per_unit))


@numba.njit(cache=True, nogil=True)
def _relative_split(log_sky, log_ground, rows_per_unit):
    # log_sky = log p, log_ground = log(1 - p): split_cost's ls and lg negated; the result
    # overwrites log_sky (each cell is read before it is written)
    h, w = log_sky.shape
    s = log_sky
    acc = np.zeros(w)
    for r in range(h):  # sum_{i<r} ls: the running sum minus its last term, as cumsum - ls
        for j in range(w):
            acc[j] -= log_sky[r, j]
            s[r, j] = acc[j] + log_sky[r, j]
    acc[:] = 0.0
    low = np.full(w, np.inf)
    for r in range(h - 1, -1, -1):  # + sum_{i>=r} lg, then / rows_per_unit
        for j in range(w):
            acc[j] -= log_ground[r, j]
            v = (s[r, j] + acc[j]) / rows_per_unit
            s[r, j] = v
            if v < low[j]:
                low[j] = v
    for r in range(h):
        for j in range(w):
            s[r, j] -= low[j]
    return s


def band_cost(split, tau=8.0, margin=0.0):
    """Band nodal cost ``clip((s - margin) / tau, 0, 1)`` of a :func:`relative_split_cost` (ours).

    Parameters
    ----------
    split : array_like (H, W)
        Split cost above each column's best split (nats).
    tau : float
        Nats at which the cost saturates.
    margin : float
        Split cost (nats) up to which the band costs 0.

    Returns
    -------
    ndarray of float64 (H, W)
        In [0, 1].
    """
    out = np.subtract(np.asarray(split, dtype=np.float64), float(margin))  # one new array,
    out /= float(tau)  # scaled and clipped
    return np.clip(out, 0.0, 1.0, out=out)  # in place


def context_cost(p_sky, tau=8.0, rows_per_unit=1.0, margin=0.0):
    """Band nodal cost in [0, 1] from the network's sky probabilities (module docstring).

    Parameters
    ----------
    p_sky : ndarray (H, W)
        Sky probabilities at the photo's size.
    tau : float
        Nats (in work-resolution pixels) above the column's best split at which the cost
        reaches 1.
    rows_per_unit : float
        Photo rows per work-resolution row (``H / h``): the split cost of the upsampled
        map is divided by it so that ``tau`` does not depend on the photo's size.
    margin : float
        Nats above the best split that still cost 0: inside this band the base cost
        (DCSI, edges) alone places the skyline, so the network's coarse localization does
        not pull it off the exact edge.

    Returns
    -------
    cost : ndarray of float64 (H, W)
        ``clip((S - min S - margin) / tau, 0, 1)``: 0 near each column's most likely
        split, rising to 1.
    """
    return band_cost(relative_split_cost(p_sky, rows_per_unit), tau, margin)


def evidence_region(split, nats=64.0, block=64, pad=8, basin_nats=None):
    """Where the fine evidence (DCSI, MSEE) is worth computing: a block-wise row hull.

    Far from the network's best split the band cost is saturated (1) and the thesis
    cost alone decides nothing there unless it is extreme, so the DCSI and the MSEE sweep
    are computed only on the rows whose split cost is within ``nats`` of the best split
    (``nats`` well above ``margin + tau``), widened to the row span of every ``block``
    columns and by ``pad`` rows. Measured on the out-of-fold maps of the largest
    cross-validation fold (52 CH1 photos): 18.5 % of the pixels, mean error 8.517 px
    against 8.508 px with the full images, median 1.92 against 1.95 px.

    The network's *second* split counts too (``basin_nats``, ours): rows within
    ``basin_nats`` of the lowest split cost within ``H / 16`` rows of them (the basin of
    a local minimum of the column's split cost), when that cost is within ``8 * nats`` of
    the best split. A network that takes hazy foreground slopes for sky puts its best
    split at the bottom of the photo and the true ridge in such a basin; with the band
    weight low enough for the DCSI and the edges to win there, they must be computed
    there. On the 111 cross-validated real photos: the CH1 mean of the full-width path
    8.5 px with ``nats = 128`` alone, 7.0 px with ``basin_nats = 8`` (as with 256 nats or
    the whole photo), at 36 % of a CH1 photo's pixels and 46 % of a Web photo's (256 nats:
    49 % and 66 %).

    Parameters
    ----------
    split : ndarray (H, W)
        :func:`relative_split_cost`.
    nats : float
        Split cost (work-resolution nats above the best split) up to which rows count;
        ``inf`` keeps the whole image.
    block : int
        Columns per block sharing one row span.
    pad : int
        Rows added above and below each span.
    basin_nats : float, optional
        Also the rows within this many nats of a local minimum of the split cost (see
        above; looked for in every 4th column); None or 0: the best split's band only.

    Returns
    -------
    region : ndarray of bool (H, W)
    """
    split = np.asarray(split)
    H, W = split.shape
    if not np.isfinite(nats):
        return np.ones((H, W), dtype=bool)
    inside = split < float(nats)
    if basin_nats:
        # every 4th column: the hull below takes the rows of a whole block, and the split
        # of an upsampled network map varies slowly along the row (4x less work)
        k = max(3, H // 16)
        sub = split[:, ::4]
        # the running minimum over 2k + 1 rows: an erosion by a column of ones, whose
        # border (outside: +inf) gives the minimum of the rows inside, as scipy's
        # minimum_filter1d(mode="nearest") does; OpenCV's spares a scipy.ndimage import
        # (0.1-0.2 s of a one-photo command)
        low = cv2.erode(np.ascontiguousarray(sub), np.ones((2 * k + 1, 1), np.uint8))
        inside[:, ::4] |= (sub - low < float(basin_nats)) & (sub < 8.0 * float(nats))
    region = np.zeros((H, W), dtype=bool)
    for c0 in range(0, W, int(block)):
        rows = np.flatnonzero(inside[:, c0 : c0 + int(block)].any(axis=1))
        if rows.size:
            region[max(0, rows[0] - int(pad)) : rows[-1] + int(pad) + 1, c0 : c0 + int(block)] = (
                True
            )
    return region


@dataclass(frozen=True)
class ColumnEvidence:
    """What the network says of each column: ``sky_col`` / ``ground_col`` True where the
    column is all sky / all ground (no skyline in it), ``skyline_col`` True where it holds
    both confident sky and confident ground (a skyline in it, :func:`column_evidence`),
    and the share of pixels on the path's side that agree with the network
    (``agreement``, NaN without a path). ``weak_col`` True where the column holds
    confident ground and sky the skyline bounds above the path, but not confident sky:
    a thin band of sky, where the network stays between 0.5 and ``confident``
    (:func:`skyline.confidence.assess.assess_context` accepts it on the path's own
    evidence); None without a path or ``confident``."""

    sky_col: np.ndarray
    ground_col: np.ndarray
    agreement: np.ndarray
    skyline_col: np.ndarray
    weak_col: np.ndarray | None = None


def _threshold(dtype, value, op):
    """The threshold in ``dtype`` for which ``p <op> t`` equals ``p <op> value`` in float64.

    A float32 map compared with the float64 ``value`` directly would be converted pixel by
    pixel. For float32 ``p``: ``p > v`` and ``p <= v`` hold exactly when they hold for the
    largest float32 not above ``v``, ``p >= v`` for the smallest not below it.
    """
    v = np.float64(value)
    if dtype != np.float32:
        return v
    t = np.float32(v)
    if op == "ge":
        return t if np.float64(t) >= v else np.nextafter(t, np.float32(np.inf))
    return t if np.float64(t) <= v else np.nextafter(t, np.float32(-np.inf))  # "gt", "le"


def _top_sky_counts(sky, k):
    """Per column, the pixels of ``sky`` connected (4-neighbours) to a sky pixel of the top
    row: how many lie in the first ``k[j]`` rows of column ``j``, and how many in all."""
    n, labels = cv2.connectedComponents(sky.view(np.uint8), connectivity=4)
    keep = np.zeros(n, dtype=np.bool_)  # by label: the components that reach the top row
    keep[labels[0][sky[0]]] = True  # (label 0 is the background, never sky)
    return _count_kept(labels, keep, np.asarray(k, dtype=np.int64))


@numba.njit(cache=True, nogil=True)
def _count_kept(labels, keep, k):
    h, w = labels.shape
    above = np.zeros(w, dtype=np.int64)
    total = np.zeros(w, dtype=np.int64)
    for i in range(h):
        for j in range(w):
            if keep[labels[i, j]]:
                total[j] += 1
                if i < k[j]:
                    above[j] += 1
    return above, total


def column_evidence(p_sky, rows=None, level=0.5, share=0.97, confident=None):
    """Per-column evidence of the network for the verdict and the visible extent.

    A column is all sky (all ground) when at least ``share`` of its pixels are above
    (below) ``level``: the strong evidence that cuts the extent. Whether a column holds a
    skyline at all (``skyline_col``, for the ``no_horizon`` verdict) asks more of the
    network: at least ``1 - share`` of its pixels must be *confident* sky
    (``p_sky >= confident``) and as many confident ground (``p_sky <= 1 - confident``).
    A photo without a horizon is where the network errs towards the middle: bright snow
    at the top of a ground-only photo, dark cloud at the bottom of a sky-only one, both
    at probabilities between 0.5 and 0.9, while a real skyline has both sides at
    0.99 (ours; sky-only and ground-only crops of the largest real fold, docs/experiments.md).

    Parameters
    ----------
    p_sky : ndarray (H, W)
    rows : ndarray (W,), optional
        A skyline (NaN where none): ``agreement`` is the share of the column's pixels
        whose network label agrees with the side of the path. The label is the sky the
        skyline bounds: pixels above ``level`` connected (4-neighbours) to the sky of the
        image's top row. Sky-like blobs that the ground encloses (bright snow in the
        foreground, a lake) lie below any skyline and do not count against a right path:
        on the cross-validated real photos the confidence's AUC of paths within 5 px rose
        from 0.81 to 0.86 and correct paths answered ``horizon`` from 94 to 99 %
        (docs/experiments.md).
    level : float
        Sky above this probability.
    share : float
        A column is all sky (all ground) when at least this share of its pixels is.
    confident : float, optional
        Probability of confident sky (``1 - confident``: of confident ground) for
        ``skyline_col``; None: ``level``, a column holds a skyline when it is neither all
        sky nor all ground. With ``rows``, ``weak_col`` marks the columns with as much
        confident ground and at least one pixel of the sky the skyline bounds (above
        ``level``) above the path: a band of sky too thin for the network to be sure
        of, a few of its rows at the photo's top (docs/context-detector.md, "Thin skies").

    Returns
    -------
    ColumnEvidence
    """
    p = np.asarray(p_sky)
    if p.dtype != np.float32:  # a network map is float32: compared as it is (below)
        p = p.astype(np.float64)
    H, W = p.shape
    # shares as counts / H: the same values as the means of the boolean maps, fewer passes
    sky = p > _threshold(p.dtype, level, "gt")
    frac = np.count_nonzero(sky, axis=0) / H
    agreement = np.full(W, np.nan)
    above_sky = None
    if rows is not None:
        r = np.asarray(rows, dtype=np.float64)
        ok = np.isfinite(r)
        # pixel i is above the path when i < r, i.e. the first ceil(r) rows of the column;
        # agreement = (sky among them + not-sky below them) / H, from one cumulative count
        k = np.clip(np.ceil(np.where(ok, r, 0.0)), 0, H).astype(np.int64)
        above_sky, all_sky = _top_sky_counts(sky, k)
        agreement = np.where(ok, (2 * above_sky + (H - k) - all_sky) / H, np.nan)
    sky_col, ground_col = frac >= share, frac <= 1.0 - share
    weak_col = None
    if confident is None:
        skyline_col = ~(sky_col | ground_col)
    else:
        if not 0.5 <= float(confident) < 1.0:
            raise ValueError(f"confident must be in [0.5, 1), got {confident}")
        need = 1.0 - share
        n_sky = np.count_nonzero(p >= _threshold(p.dtype, confident, "ge"), axis=0)
        n_ground = np.count_nonzero(p <= _threshold(p.dtype, 1.0 - confident, "le"), axis=0)
        skyline_col = (n_sky / H >= need) & (n_ground / H >= need)
        if above_sky is not None:
            weak_col = ~skyline_col & (above_sky > 0) & (n_ground / H >= need)
    return ColumnEvidence(
        sky_col=sky_col,
        ground_col=ground_col,
        agreement=agreement,
        skyline_col=skyline_col,
        weak_col=weak_col,
    )
