"""Context-aware nodal costs: a small fully convolutional sky network (ours, beyond the thesis).

A 16x16 patch cannot tell the bright top of a cloud from a snowy ridge; the whole image
can. :class:`SkyContextNet` is a small encoder-decoder (U-Net style, with dilated
convolutions and an image-level pooled feature at the bottom, so every output pixel sees
the whole photo) that predicts the sky probability ``p_sky`` of every pixel of the photo
downscaled to ``work_width`` columns. It is trained from scratch on real photos with sky
masks (:func:`train_context_net`), with random crops, scales, flips and colour changes.

Its use in the thesis's multi-stage graph (3.5.3) is a nodal cost. For a candidate
skyline row ``r`` of column ``j`` the segmentation it implies (rows above ``r`` sky, rows
from ``r`` ground) has the negative log-likelihood

    S(r, j) = - sum_{i < r} log p_sky(i, j) - sum_{i >= r} log (1 - p_sky(i, j))

(the column-split cost, as the ALE-style boundary cost of chapter 6,
:func:`skyline.segment.ale.boundary_cost`). :func:`context_cost` turns it into a band
cost in [0, 1], ``clip((S - min_r S - margin) / tau, 0, 1)`` in units of work-resolution pixels: 0 at
the network's best split, 1 where the split is ``tau`` nats worse. Added to the DCSI /
edge fusion cost (4.5.5) it keeps the DP on the ridge the whole image supports (with a flat ``margin`` around the best split), while
the DCSI and edges place it to the pixel inside that band
(:func:`skyline.detection.detect` with a method ``ctx+...``).

The network's map also gives evidence for the verdict (:func:`column_evidence`): a
column whose pixels are all sky (or all ground) to the network has no skyline.

Models are saved as a ``state_dict`` with a JSON header (:func:`save` / :func:`load`,
loaded with ``weights_only=True``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import cv2
import numba
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from skyline.data.image import to_rgb8
from skyline.data.masks import rows_from_sky

__all__ = ["SkyContextNet", "ContextTrainParams", "work_shape", "sky_probability",
           "split_cost", "relative_split_cost", "band_cost", "context_cost", "evidence_region", "column_evidence", "train_context_net", "paint_clouds", "paint_haze", "save",
           "load", "to_bytes", "from_bytes"]

_EPS = 1e-4
_STRIDE = 32          # the network downsamples 5 times: inputs are padded to a multiple


def _block(cin, cout, stride=1, dilation=1):
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride=stride, padding=dilation, dilation=dilation, bias=False),
        nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class SkyContextNet(nn.Module):
    """Encoder-decoder sky segmenter: one sky logit per pixel of the input.

    The first convolution has stride 2 and the decoder stops at half the input
    resolution (its logits are upsampled bilinearly): the band cost needs the right
    ridge, not the exact pixel, which the DCSI and the edges give; this costs a third of
    a full-resolution decoder.

    Parameters
    ----------
    widths : tuple of 5 int
        Channels at strides 2, 4, 8, 16 and 32.
    work_width : int, optional
        The photo width it was trained at and is to be run at (``ContextTrainParams.
        work_width``; :func:`train_context_net` sets it). It travels in the file's header,
        so :func:`skyline.detection.detect` runs a network of one's own at its width;
        None for a file written before it was stored (the shipped card gives that width).
    """

    def __init__(self, widths=(12, 24, 32, 48, 64), work_width=None):
        super().__init__()
        w = tuple(int(v) for v in widths)
        if len(w) != 5:
            raise ValueError(f"widths must have 5 entries, got {w}")
        if work_width is not None and int(work_width) < 32:
            raise ValueError(f"work_width must be at least 32, got {work_width}")
        self.work_width = None if work_width is None else int(work_width)
        self.config = dict(widths=list(w), **({} if work_width is None else {"work_width": self.work_width}))
        self.enc0 = nn.Sequential(_block(3, w[0], 2), _block(w[0], w[0]))
        self.enc1 = nn.Sequential(_block(w[0], w[1], 2), _block(w[1], w[1]))
        self.enc2 = nn.Sequential(_block(w[1], w[2], 2), _block(w[2], w[2]))
        self.enc3 = nn.Sequential(_block(w[2], w[3], 2), _block(w[3], w[3]))
        self.enc4 = nn.Sequential(_block(w[3], w[4], 2), _block(w[4], w[4], dilation=2),
                                  _block(w[4], w[4], dilation=4))
        self.glob = nn.Linear(w[4], w[4])   # image-level context, added to every position
        self.dec3 = _block(w[4] + w[3], w[3])
        self.dec2 = _block(w[3] + w[2], w[2])
        self.dec1 = _block(w[2] + w[1], w[1])
        self.dec0 = _block(w[1] + w[0], w[0])
        self.head = nn.Conv2d(w[0], 1, 1)

    @staticmethod
    def _up(x, ref):
        return F.interpolate(x, size=ref.shape[-2:], mode="bilinear", align_corners=False)

    def forward(self, x):
        """Sky logits of a batch of photos.

        Parameters
        ----------
        x : torch.Tensor (n, 3, h, w)
            Photos at the work resolution (:func:`work_shape`), normalized as in training.

        Returns
        -------
        torch.Tensor (n, h, w)
            One sky logit per pixel.
        """
        e0 = self.enc0(x)
        e1 = self.enc1(e0)
        e2 = self.enc2(e1)
        e3 = self.enc3(e2)
        e4 = self.enc4(e3)
        e4 = e4 + torch.relu(self.glob(e4.mean(dim=(2, 3))))[:, :, None, None]
        d = self.dec3(torch.cat([self._up(e4, e3), e3], 1))
        d = self.dec2(torch.cat([self._up(d, e2), e2], 1))
        d = self.dec1(torch.cat([self._up(d, e1), e1], 1))
        d = self.dec0(torch.cat([self._up(d, e0), e0], 1))
        return F.interpolate(self.head(d), size=x.shape[-2:], mode="bilinear", align_corners=False)[:, 0]


def work_shape(shape, work_width=320):
    """The size a photo is classified at by the context network: width ``work_width``, aspect
    kept (at least 16 rows).

    Parameters
    ----------
    shape : tuple of int
        ``(H, W[, C])`` of the photo.
    work_width : int

    Returns
    -------
    h, w : int
    """
    H, W = int(shape[0]), int(shape[1])
    w = int(work_width)
    h = max(16, int(round(H * w / float(W))))
    return h, w


def _normalize(rgb_float):
    """Network input: RGB in [0, 1] -> roughly zero mean, unit spread."""
    return (rgb_float - 0.45) / 0.25


def _to_input(rgb_small):
    x = torch.from_numpy(_normalize(rgb_small.astype(np.float32) / 255.0)).permute(2, 0, 1)[None]
    h, w = x.shape[-2:]
    ph, pw = (-h) % _STRIDE, (-w) % _STRIDE
    if ph or pw:
        x = F.pad(x, (0, pw, 0, ph), mode="replicate")
    return x, h, w


def sky_probability(image, model, work_width=320, full_size=True, flip=False):
    """``p_sky`` of every pixel of ``image``.

    Parameters
    ----------
    image : ndarray
        A photo of any layout and dtype (:func:`skyline.data.image.to_rgb8`).
    model : SkyContextNet
    work_width : int
        The photo is resized to this width (aspect kept) before the network.
    full_size : bool
        True: the map is resized back bilinearly to the photo's size; False: the map at
        the working size.
    flip : bool
        Also classify the mirrored photo and average the two maps (test-time
        augmentation; measured on the largest cross-validation fold: mean error 8.5 ->
        8.0 px).

    Returns
    -------
    p_sky : ndarray of float32, (H, W) or the working size
    """
    rgb = to_rgb8(image)
    H, W = rgb.shape[:2]
    h, w = work_shape((H, W), work_width)
    small = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
    x, h, w = _to_input(small)
    model.eval()
    with torch.no_grad():
        p = torch.sigmoid(model(x))[0, :h, :w].numpy().astype(np.float32)
        if flip:
            xf, _, _ = _to_input(np.ascontiguousarray(small[:, ::-1]))
            pf = torch.sigmoid(model(xf))[0, :h, :w].numpy().astype(np.float32)
            p = 0.5 * (p + pf[:, ::-1])
    if full_size and p.shape != (H, W):
        p = cv2.resize(p, (W, H), interpolation=cv2.INTER_LINEAR)
    return p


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
    above = np.cumsum(ls, axis=0) - ls                 # sum_{i<r}
    below = np.cumsum(lg[::-1], axis=0)[::-1]          # sum_{i>=r}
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
    p = np.array(p_sky, dtype=np.float64)   # a copy: clipped and logged in place below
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
    out = np.subtract(np.asarray(split, dtype=np.float64), float(margin))   # one new array,
    out /= float(tau)                                                     # scaled and clipped
    return np.clip(out, 0.0, 1.0, out=out)                                # in place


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
    from scipy.ndimage import minimum_filter1d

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
        low = minimum_filter1d(sub, size=2 * k + 1, axis=0, mode="nearest")
        inside[:, ::4] |= (sub - low < float(basin_nats)) & (sub < 8.0 * float(nats))
    region = np.zeros((H, W), dtype=bool)
    for c0 in range(0, W, int(block)):
        rows = np.flatnonzero(inside[:, c0:c0 + int(block)].any(axis=1))
        if rows.size:
            region[max(0, rows[0] - int(pad)):rows[-1] + int(pad) + 1, c0:c0 + int(block)] = True
    return region


@dataclass(frozen=True)
class ColumnEvidence:
    """What the network says of each column: ``sky_col`` / ``ground_col`` True where the
    column is all sky / all ground (no skyline in it), ``skyline_col`` True where it holds
    both confident sky and confident ground (a skyline in it, :func:`column_evidence`),
    and the share of pixels on the path's side that agree with the network
    (``agreement``, NaN without a path)."""

    sky_col: np.ndarray
    ground_col: np.ndarray
    agreement: np.ndarray
    skyline_col: np.ndarray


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
    return t if np.float64(t) <= v else np.nextafter(t, np.float32(-np.inf))   # "gt", "le"


def _top_sky_counts(sky, k):
    """Per column, the pixels of ``sky`` connected (4-neighbours) to a sky pixel of the top
    row: how many lie in the first ``k[j]`` rows of column ``j``, and how many in all."""
    n, labels = cv2.connectedComponents(sky.view(np.uint8), connectivity=4)
    keep = np.zeros(n, dtype=np.bool_)   # by label: the components that reach the top row
    keep[labels[0][sky[0]]] = True       # (label 0 is the background, never sky)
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
    0.99 (ours; sky-only and ground-only crops of the largest real fold, README).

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
        from 0.81 to 0.86 and correct paths answered ``horizon`` from 94 to 99 % (README).
    level : float
        Sky above this probability.
    share : float
        A column is all sky (all ground) when at least this share of its pixels is.
    confident : float, optional
        Probability of confident sky (``1 - confident``: of confident ground) for
        ``skyline_col``; None: ``level``, a column holds a skyline when it is neither all
        sky nor all ground.

    Returns
    -------
    ColumnEvidence
    """
    p = np.asarray(p_sky)
    if p.dtype != np.float32:   # a network map is float32: compared as it is (below)
        p = p.astype(np.float64)
    H, W = p.shape
    # shares as counts / H: the same values as the means of the boolean maps, fewer passes
    sky = p > _threshold(p.dtype, level, "gt")
    frac = np.count_nonzero(sky, axis=0) / H
    agreement = np.full(W, np.nan)
    if rows is not None:
        r = np.asarray(rows, dtype=np.float64)
        ok = np.isfinite(r)
        # pixel i is above the path when i < r, i.e. the first ceil(r) rows of the column;
        # agreement = (sky among them + not-sky below them) / H, from one cumulative count
        k = np.clip(np.ceil(np.where(ok, r, 0.0)), 0, H).astype(np.int64)
        above_sky, all_sky = _top_sky_counts(sky, k)
        agreement = np.where(ok, (2 * above_sky + (H - k) - all_sky) / H, np.nan)
    sky_col, ground_col = frac >= share, frac <= 1.0 - share
    if confident is None:
        skyline_col = ~(sky_col | ground_col)
    else:
        if not 0.5 <= float(confident) < 1.0:
            raise ValueError(f"confident must be in [0.5, 1), got {confident}")
        need = 1.0 - share
        n_sky = np.count_nonzero(p >= _threshold(p.dtype, confident, "ge"), axis=0)
        n_ground = np.count_nonzero(p <= _threshold(p.dtype, 1.0 - confident, "le"), axis=0)
        skyline_col = (n_sky / H >= need) & (n_ground / H >= need)
    return ColumnEvidence(sky_col=sky_col, ground_col=ground_col, agreement=agreement, skyline_col=skyline_col)


# --------------------------------------------------------------------------- training
@dataclass(frozen=True)
class ContextTrainParams:
    """Training of :class:`SkyContextNet` (all ours).

    ``steps`` Adam steps of ``batch_size`` random crops of ``crop`` (h, w) pixels, taken
    from the photo resized to a random width in ``work_widths`` (so the network sees the
    scale of :func:`sky_probability` and some zoom); horizontal flips, brightness /
    contrast / gamma / saturation changes, grey photos and blur at random. A share
    ``pure_share`` of the crops is cut from the band of a photo above its highest or
    below its lowest skyline row (all sky or all ground) and stretched to the crop size,
    so that the network also learns photos without a horizon (5.1), as thin crops look
    at the working width.

    Weather, painted on the photo's own sky and ground so that the labels stay exact
    (:func:`paint_clouds`, :func:`paint_haze`): a share ``cloud_share`` of the crops gets
    bright fractal clouds in its sky, often banked on the ridge, and a share
    ``haze_share`` gets aerial haze that fades the ground below the skyline towards the
    sky's colour. They teach the network what the real-photo failures were made of: the
    bright top of a cloud bank is not a ridge, and a pale far ridge is ground (grouped
    cross-validation on the largest real fold in the README).

    ``precision``: ``"float32"``, or ``"bfloat16"`` to run the forward pass under CPU
    autocast (the weights, the loss and the optimizer stay float32): 1.8x faster steps
    on a CPU with bfloat16 matrix units (AMX / AVX512-BF16), and still deterministic.
    """

    work_width: int = 320
    pure_share: float = 0.2
    scale_range: tuple = (0.8, 1.25)
    crop: tuple = (160, 256)
    batch_size: int = 12
    steps: int = 1500
    learning_rate: float = 3e-3
    weight_decay: float = 1e-4
    widths: tuple = (12, 24, 32, 48, 64)
    cloud_share: float = 0.0
    haze_share: float = 0.0
    seed: int = 0
    threads: int = 0
    precision: str = "float32"
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.precision not in ("float32", "bfloat16"):
            raise ValueError(f"precision must be 'float32' or 'bfloat16', got {self.precision!r}")



def _fractal_noise(shape, rng, base=3, octaves=5, persistence=0.55):
    """Value noise in [0, 1] of ``shape``: ``octaves`` bicubic-upsampled random grids,
    the coarsest ``base`` cells tall, each octave twice as fine and ``persistence`` as
    strong."""
    h, w = shape
    f = np.zeros((h, w), np.float32)
    amp = 1.0
    for o in range(octaves):
        gh = base * 2 ** o
        gw = int(gh * w / h) + 1
        grid = rng.random((gh + 1, gw + 1)).astype(np.float32)
        f += amp * cv2.resize(grid, (w, h), interpolation=cv2.INTER_CUBIC)
        amp *= persistence
    lo, hi = float(f.min()), float(f.max())
    return (f - lo) / (hi - lo + 1e-6)


def paint_clouds(rgb, sky, rng):
    """Paint random clouds into the sky of a photo (training augmentation, ours).

    A fractal noise field thresholded at a random cover gives the cloud opacity; half
    the time it is made denser towards the skyline, so that clouds bank on the ridge as
    in the real failures. The cloud is a shaded near-white (bright cumulus to grey
    overcast). The opacity is multiplied by the sky fraction of each pixel, so ground
    pixels stay as they are and the sky mask remains the truth.

    Parameters
    ----------
    rgb : ndarray of float32, (H, W, 3)
        Photo in [0, 1].
    sky : ndarray of float, (H, W)
        Sky fraction of each pixel (1 sky, 0 ground; a resized mask).
    rng : numpy.random.Generator

    Returns
    -------
    out : ndarray of float32, (H, W, 3)
        The photo with clouds, in [0, 1]; ``rgb`` is not modified.
    """
    x = np.asarray(rgb, dtype=np.float32)
    s = np.clip(np.asarray(sky, dtype=np.float32), 0.0, 1.0)
    h, w = s.shape
    field_ = _fractal_noise((h, w), rng, base=int(rng.integers(2, 5)))
    cover, soft = rng.uniform(0.25, 0.7), rng.uniform(0.03, 0.3)
    alpha = np.clip((field_ - cover) / soft, 0.0, 1.0) * rng.uniform(0.6, 1.0)
    if rng.random() < 0.5:
        # denser low in the sky: within 20-80 rows above the skyline
        above = rows_from_sky(s >= 0.5, all_sky=h)[None] - np.arange(h, dtype=np.float32)[:, None]
        alpha = alpha * np.clip(1.0 - above / rng.uniform(20.0, 80.0), 0.2, 1.0)
    shade = 0.75 + 0.25 * _fractal_noise((h, w), rng, base=4)
    colour = rng.uniform(0.72, 1.0) * np.array([1.0, rng.uniform(0.985, 1.0), rng.uniform(0.99, 1.04)],
                                                np.float32)
    cloud = np.clip(shade[..., None] * colour[None, None], 0.0, 1.0)
    a = (alpha * s)[..., None].astype(np.float32)
    return np.clip(x * (1.0 - a) + cloud * a, 0.0, 1.0).astype(np.float32)


def paint_haze(rgb, sky, rng):
    """Fade the ground below the skyline towards the sky's colour (aerial haze; training
    augmentation, ours).

    The haze weight is ``A exp(-d / L)`` at ``d`` rows below the column's skyline, with a
    random strength ``A`` in [0.3, 0.85] and depth ``L`` in [8, 60] rows, times the ground
    fraction of each pixel: sky pixels stay as they are and the far ridge becomes pale, as
    in the hazy real photos whose ridges were taken for sky.

    Parameters
    ----------
    rgb : ndarray of float32, (H, W, 3)
        Photo in [0, 1].
    sky : ndarray of float, (H, W)
        Sky fraction of each pixel.
    rng : numpy.random.Generator

    Returns
    -------
    out : ndarray of float32, (H, W, 3)
        The hazy photo, in [0, 1]; ``rgb`` is not modified.
    """
    x = np.asarray(rgb, dtype=np.float32)
    s = np.clip(np.asarray(sky, dtype=np.float32), 0.0, 1.0)
    h, w = s.shape
    is_sky = s >= 0.5
    if is_sky.sum() > 20:
        colour = x[is_sky].mean(axis=0)
    else:
        colour = np.array([0.8, 0.85, 0.9], np.float32) * rng.uniform(0.8, 1.1)
    below = np.clip(np.arange(h, dtype=np.float32)[:, None] - rows_from_sky(is_sky, all_sky=h)[None], 0.0, None)
    haze = rng.uniform(0.3, 0.85) * np.exp(-below / rng.uniform(8.0, 60.0)) * (1.0 - s)
    a = haze[..., None].astype(np.float32)
    return np.clip(x * (1.0 - a) + colour[None, None] * a, 0.0, 1.0).astype(np.float32)


def _augment_weather(rgb8, sky, params, rng):
    """Haze then clouds on a uint8 crop, each with its share; no draw from ``rng`` when
    both shares are 0 (the crops of the plain training stay as they were)."""
    if not (params.cloud_share or params.haze_share) or not (sky > 0.5).any():
        return rgb8
    x = rgb8.astype(np.float32) / 255.0
    if rng.random() < params.haze_share and (sky < 0.5).any():
        x = paint_haze(x, sky, rng)
    if rng.random() < params.cloud_share:
        x = paint_clouds(x, sky, rng)
    return np.clip(x * 255.0, 0.0, 255.0).astype(np.uint8)


def _augment_colour(rgb, rng):
    x = rgb.astype(np.float32) / 255.0
    if rng.random() < 0.15:
        x = np.repeat(x.mean(axis=2, keepdims=True), 3, axis=2)
    else:
        grey = x.mean(axis=2, keepdims=True)
        x = grey + (x - grey) * rng.uniform(0.5, 1.5)
    x = (x - 0.5) * rng.uniform(0.7, 1.3) + 0.5 + rng.uniform(-0.15, 0.15)
    x = np.clip(x, 0.0, 1.0) ** rng.uniform(0.7, 1.4)
    if rng.random() < 0.2:
        k = int(rng.choice([3, 5]))
        x = cv2.GaussianBlur(x, (k, k), 0)
    if rng.random() < 0.2:
        x = x + rng.normal(0.0, 0.02, x.shape).astype(np.float32)
    return np.clip(x, 0.0, 1.0)


def _pure_bands(sky, valid, margin=2, min_rows=8):
    """Row ranges ``(kind, r0, r1)`` of a photo that are all sky (above its highest
    skyline row) or all ground (below its lowest), at least ``min_rows`` tall."""
    s = np.asarray(sky, dtype=np.float64) >= 0.5
    cols = np.asarray(valid).any(axis=0)
    if not cols.any():
        return []
    ground = ~s[:, cols]
    first = np.where(ground.any(axis=0), np.argmax(ground, axis=0), s.shape[0])
    top, bottom = int(first.min()) - margin, int(first.max()) + margin + 1
    out = []
    if top >= min_rows:
        out.append((True, 0, top))
    if s.shape[0] - bottom >= min_rows:
        out.append((False, bottom, s.shape[0]))
    return out


def _sample_pure(images, bands, params, rng):
    """A crop without a horizon: a band of all sky or all ground, stretched to the crop."""
    i = int(rng.choice([k for k, b in enumerate(bands) if b]))
    kind, r0, r1 = bands[i][int(rng.integers(len(bands[i])))]
    rgb = images[i][r0:r1]
    W = rgb.shape[1]
    cw = int(rng.integers(max(8, W // 3), W + 1))
    c0 = int(rng.integers(0, W - cw + 1))
    ch, cwo = params.crop
    small = cv2.resize(rgb[:, c0:c0 + cw], (cwo, ch), interpolation=cv2.INTER_AREA)
    if rng.random() < 0.5:
        small = small[:, ::-1]
    x = _normalize(_augment_colour(small, rng)).transpose(2, 0, 1)
    s = np.full((ch, cwo), 1.0 if kind else 0.0, dtype=np.float32)
    return np.ascontiguousarray(x), s, np.ones((ch, cwo), dtype=np.float32)


def _sample(images, skies, valid, params, rng, bands=None):
    """One random training crop: ``(x (3, h, w), sky (h, w), weight (h, w))``."""
    if bands is not None and any(bands) and rng.random() < params.pure_share:
        return _sample_pure(images, bands, params, rng)
    i = int(rng.integers(len(images)))
    rgb, sky, ok = images[i], skies[i], valid[i]
    H, W = rgb.shape[:2]
    ww = int(round(params.work_width * rng.uniform(*params.scale_range)))
    h, w = work_shape((H, W), ww)
    small = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
    s = cv2.resize(sky.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
    v = cv2.resize(ok.astype(np.float32), (w, h), interpolation=cv2.INTER_NEAREST)
    ch, cw = params.crop
    # pad photos smaller than the crop (replicate: a wide, short photo keeps its context)
    if h < ch or w < cw:
        ph, pw = max(0, ch - h), max(0, cw - w)
        small = cv2.copyMakeBorder(small, 0, ph, 0, pw, cv2.BORDER_REPLICATE)
        s = cv2.copyMakeBorder(s, 0, ph, 0, pw, cv2.BORDER_REPLICATE)
        v = cv2.copyMakeBorder(v, 0, ph, 0, pw, cv2.BORDER_CONSTANT, value=0.0)
        h, w = small.shape[:2]
    r0 = int(rng.integers(0, h - ch + 1))
    c0 = int(rng.integers(0, w - cw + 1))
    small = small[r0:r0 + ch, c0:c0 + cw]
    s = s[r0:r0 + ch, c0:c0 + cw]
    v = v[r0:r0 + ch, c0:c0 + cw]
    if rng.random() < 0.5:
        small, s, v = small[:, ::-1], s[:, ::-1], v[:, ::-1]
    small = _augment_weather(np.ascontiguousarray(small), np.ascontiguousarray(s), params, rng)
    x = _normalize(_augment_colour(small, rng)).transpose(2, 0, 1)
    return np.ascontiguousarray(x), np.ascontiguousarray(s), np.ascontiguousarray(v)


def train_context_net(images, skies, valid=None, params=ContextTrainParams(), log=None):
    """Train a :class:`SkyContextNet` from photos and their sky masks.

    Parameters
    ----------
    images : sequence of ndarray
        Photos (any layout / dtype).
    skies : sequence of ndarray of bool
        Sky masks (True = sky), each of its photo's size.
    valid : sequence of ndarray of bool, optional
        Pixels with truth (False: ignored by the loss, e.g. columns without ground truth).
    params : ContextTrainParams
    log : callable, optional
        Called with a progress dict every 100 steps.

    Returns
    -------
    model : SkyContextNet
    history : list of dict
        Loss per 100 steps and seconds.
    """
    if len(images) == 0 or len(images) != len(skies):
        raise ValueError("images and skies must be non-empty and of equal length")
    rgbs = [to_rgb8(im) for im in images]
    skies = [np.asarray(s, dtype=bool) for s in skies]
    valid = [np.ones(s.shape, bool) for s in skies] if valid is None else [np.asarray(v, bool) for v in valid]
    for k, (im, s, v) in enumerate(zip(rgbs, skies, valid)):
        if s.shape != im.shape[:2] or v.shape != im.shape[:2]:
            raise ValueError(f"image {k}: mask shape {s.shape} differs from the photo's {im.shape[:2]}")
    # photos are shrunk once to the largest training width (resizing full photos per crop
    # would cost more than the network's step)
    top = int(np.ceil(params.work_width * params.scale_range[1]))
    for k, im in enumerate(rgbs):
        H, W = im.shape[:2]
        if W > top:
            h, w = work_shape((H, W), top)
            rgbs[k] = cv2.resize(im, (w, h), interpolation=cv2.INTER_AREA)
            skies[k] = cv2.resize(skies[k].astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
            valid[k] = cv2.resize(valid[k].astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST) > 0
    old_threads = torch.get_num_threads()
    if params.threads:
        torch.set_num_threads(int(params.threads))
    rng = np.random.default_rng(int(params.seed))
    torch.manual_seed(int(params.seed))
    # channels-last convolutions train ~1.8x faster on the CPU than the default layout
    model = SkyContextNet(params.widths, work_width=params.work_width).to(memory_format=torch.channels_last)
    opt = torch.optim.AdamW(model.parameters(), lr=params.learning_rate, weight_decay=params.weight_decay)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=params.learning_rate, total_steps=int(params.steps),
                                                pct_start=0.15)
    bands = [_pure_bands(s, v) for s, v in zip(skies, valid)]
    bf16 = params.precision == "bfloat16"
    history, running, t0 = [], 0.0, time.perf_counter()
    try:
        model.train()
        for step in range(int(params.steps)):
            batch = [_sample(rgbs, skies, valid, params, rng, bands) for _ in range(int(params.batch_size))]
            x = torch.from_numpy(np.stack([b[0] for b in batch])).contiguous(memory_format=torch.channels_last)
            y = torch.from_numpy(np.stack([b[1] for b in batch]))
            wt = torch.from_numpy(np.stack([b[2] for b in batch]))
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                logits = model(x)
            loss = (F.binary_cross_entropy_with_logits(logits.float(), y, reduction="none") * wt).sum() / wt.sum().clamp(min=1.0)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            running += loss.item()
            if (step + 1) % 100 == 0:
                rec = dict(step=step + 1, loss=running / 100.0, seconds=time.perf_counter() - t0)
                history.append(rec)
                running = 0.0
                if log:
                    log(rec)
    finally:
        torch.set_num_threads(old_threads)
    model = model.to(memory_format=torch.contiguous_format).eval()
    return model, history


# --------------------------------------------------------------------------- files
def to_bytes(model, meta=None):
    """Serialize a context network as a ``state_dict`` file whose header holds JSON ``meta``
    (:func:`skyline.data.io.state_dict_to_bytes`).

    Parameters
    ----------
    model : SkyContextNet
    meta : dict, optional

    Returns
    -------
    bytes
    """
    from skyline.data.io import state_dict_to_bytes

    return state_dict_to_bytes(model.state_dict(), {"kind": "sky-context-net", "config": model.config,
                                                    "meta": meta or {}})


def from_bytes(data, source="<bytes>"):
    """Inverse of :func:`to_bytes`; loads with ``weights_only=True``.

    Parameters
    ----------
    data : bytes
    source : str
        What an error names (the file).

    Returns
    -------
    model : SkyContextNet
    meta : dict

    Raises
    ------
    ValueError
        Naming ``source`` when the data is not a context network's.
    """
    from skyline.errors import SchemaError
    from skyline.data.io import state_dict_from_bytes

    try:
        state, header = state_dict_from_bytes(data)
    except Exception as exc:  # noqa: BLE001 - any failure means: not a context-net file
        why = str(exc) if isinstance(exc, SchemaError) else type(exc).__name__
        raise ValueError(f"{source}: not a sky context network file ({why})") from None
    if header.get("kind") != "sky-context-net":
        raise ValueError(f"{source}: not a sky context network file (header kind {header.get('kind')!r})")
    try:
        model = SkyContextNet(**header["config"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{source}: header config is not a SkyContextNet ({exc})") from None
    try:
        model.load_state_dict(state)
    except RuntimeError:
        raise ValueError(f"{source}: weights do not fit a SkyContextNet{tuple(header['config']['widths'])}") from None
    model.eval()
    return model, header.get("meta", {})


def save(model, path, meta=None):
    """Write a context network atomically (see :func:`to_bytes`).

    Parameters
    ----------
    model : SkyContextNet
    path : str or Path
    meta : dict, optional
    """
    from skyline.data.io import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_bytes(to_bytes(model, meta))


def load(path):
    """Read a context network written by :func:`save`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    model : SkyContextNet
    meta : dict
    """
    from pathlib import Path

    return from_bytes(Path(path).read_bytes(), source=str(path))
