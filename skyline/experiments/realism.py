"""How real do the synthetic scenes look to a skyline detector?

Statistics of one image and its per-column skyline ``gt_rows`` that the thesis's
detectors are sensitive to (they classify 16x16 patches around edges, chapter 3):

* colour of the sky and of the ground in bands just above / below the skyline
  (mean RGB in [0, 1], saturation and value of HSV), and their luminance contrast;
* gradient magnitude (:func:`skyline.edges.msee.gradient_magnitude`, sigma 2 as in 3.1.1) on
  the skyline against its median elsewhere (``grad_ratio``: how much the boundary stands
  out);
* Canny edge density (MATLAB automatic thresholds, sigma sqrt 2) in the sky and in the
  ground, away from the skyline (clouds above it; texture below it);
* the fraction of pixels that survive as MSEE edges (eq. 3.1) and the fraction of
  skyline columns that has an MSEE edge within 2 px (how often the edge-based
  pipeline can find the true skyline at all);
* texture: the standard deviation of grey levels in 16x16 patches centred on the
  skyline.

:func:`compare` aggregates them per data set and scores each synthetic set against the
real photos: for each statistic, the difference of means in units of the real photos'
standard deviation (``z_*``), and their mean absolute value ``realism_gap`` (0 = as real
photos).
"""

from __future__ import annotations

import cv2
import numpy as np
import pandas as pd

from skyline.data.image import to_gray, to_rgb8
from skyline.edges.msee import canny, gradient_magnitude, msee

__all__ = ["STATS", "image_statistics", "compare"]

STATS = [
    "sky_r",
    "sky_g",
    "sky_b",
    "sky_sat",
    "sky_val",
    "ground_r",
    "ground_g",
    "ground_b",
    "ground_sat",
    "ground_val",
    "contrast",
    "grad_skyline",
    "grad_elsewhere",
    "grad_ratio",
    "edges_sky",
    "edges_ground",
    "msee_fraction",
    "msee_on_skyline",
    "patch_std",
]


def _band_masks(gt_rows, shape, gap, width):
    h, w = shape
    rows = np.arange(h)[:, None]
    g = np.asarray(gt_rows, np.float64)[None, :]
    ok = np.isfinite(g)
    gg = np.where(ok, g, -1e9)
    above = ok & (rows < gg - gap) & (rows >= gg - gap - width)
    below = ok & (rows >= gg + gap) & (rows < gg + gap + width)
    sky = ok & (rows < gg - gap)
    ground = ok & (rows >= gg + gap)
    near = ok & (np.abs(rows - gg) <= 1.0)
    return above, below, sky, ground, near


def image_statistics(image, gt_rows, band_px=12, gap_px=3, max_width=700):
    """Statistics (dict, keys :data:`STATS`) of one image with skyline ``gt_rows``.

    Images wider than ``max_width`` are resized first (and the skyline with them), so
    that photos of any size are compared at a comparable scale.

    Parameters
    ----------
    image : ndarray (H, W[, C])
    gt_rows : array_like (W,)
    band_px, gap_px : int
        The bands above and below the skyline the statistics compare, and their gap.
    max_width : int

    Returns
    -------
    dict
    """
    rgb = to_rgb8(image)
    gt = np.asarray(gt_rows, np.float64)
    h, w = rgb.shape[:2]
    if w > max_width:
        s = max_width / w
        nw, nh = max_width, max(int(round(h * s)), 8)
        rgb = cv2.resize(rgb, (nw, nh), interpolation=cv2.INTER_AREA)
        cols = (np.arange(nw) + 0.5) / s - 0.5
        gt = np.interp(cols, np.arange(w), gt) * s
        h, w = nh, nw
    out = {k: np.nan for k in STATS}
    if not np.isfinite(gt).any():
        return out
    above, below, sky, ground, near = _band_masks(gt, (h, w), gap_px, band_px)
    f = rgb.astype(np.float64) / 255.0
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV).astype(np.float64) / 255.0
    gray = to_gray(rgb)
    if above.any():
        out.update(
            sky_r=f[above, 0].mean(),
            sky_g=f[above, 1].mean(),
            sky_b=f[above, 2].mean(),
            sky_sat=hsv[above, 1].mean(),
            sky_val=hsv[above, 2].mean(),
        )
    if below.any():
        out.update(
            ground_r=f[below, 0].mean(),
            ground_g=f[below, 1].mean(),
            ground_b=f[below, 2].mean(),
            ground_sat=hsv[below, 1].mean(),
            ground_val=hsv[below, 2].mean(),
        )
    if above.any() and below.any():
        out["contrast"] = gray[above].mean() - gray[below].mean()
    mag = gradient_magnitude(gray, 2.0)
    far = ~near
    if near.any():
        out["grad_skyline"] = float(mag[near].mean())
        out["grad_elsewhere"] = float(np.median(mag[far]))
        out["grad_ratio"] = out["grad_skyline"] / max(out["grad_elsewhere"], 1e-6)
    edges = canny(gray, sigma=np.sqrt(2.0))
    skyzone = sky & ~above
    groundzone = ground & ~below
    if skyzone.any():
        out["edges_sky"] = float(edges[skyzone].mean())
    if groundzone.any():
        out["edges_ground"] = float(edges[groundzone].mean())
    m = msee(gray)
    out["msee_fraction"] = float(m.mean())
    cols = np.nonzero(np.isfinite(gt))[0]
    r = np.clip(np.round(gt[cols]).astype(int), 0, h - 1)
    dil = cv2.dilate(m.astype(np.uint8), np.ones((5, 1), np.uint8)) > 0
    out["msee_on_skyline"] = float(dil[r, cols].mean())
    stds = []
    for c in cols[8:-8:16]:
        rr = int(np.clip(round(gt[c]), 8, h - 8))
        stds.append(gray[rr - 8 : rr + 8, c - 8 : c + 8].std())
    if stds:
        out["patch_std"] = float(np.mean(stds))
    return {k: float(v) for k, v in out.items()}


def compare(per_image: pd.DataFrame) -> pd.DataFrame:
    """Aggregate :func:`image_statistics` rows (with columns ``dataset`` and ``kind`` =
    synthetic | real) per data set; add ``z_<stat>`` against the pooled real photos and
    ``realism_gap`` = mean |z| (NaN when there are no real photos).

    Parameters
    ----------
    per_image : pandas.DataFrame

    Returns
    -------
    pandas.DataFrame
        One row per data set: ``dataset``, ``kind``, ``n_images``, the mean statistics,
        ``z_<stat>`` and ``realism_gap``.
    """
    agg = per_image.groupby(["dataset", "kind"], sort=False)[STATS].mean().reset_index()
    agg.insert(2, "n_images", per_image.groupby(["dataset", "kind"], sort=False).size().values)
    real = per_image[per_image["kind"] == "real"]
    if len(real) >= 2:
        mu = real[STATS].mean()
        sd = real[STATS].std().replace(0, np.nan)
        z = (agg[STATS] - mu) / sd
        for k in STATS:
            agg[f"z_{k}"] = z[k]
        agg["realism_gap"] = z.abs().mean(axis=1)
    else:
        agg["realism_gap"] = np.nan
    return agg
