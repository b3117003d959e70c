"""Distances and fitness functions between a rendered and a photo's skyline (thesis 7.1,
eq. 7.1, and ours).

- :func:`skyline_fitness`: the thesis's fitness, the mean DCSI score along the rendered
  skyline (eq. 7.1); :func:`orientation_fitness` makes it a function of the orientation
  (and its variants: the contrast of the score across the skyline, and the capped
  distance to the DCSI's own DP skyline, :func:`dcsi_skyline`).
- :func:`trimmed_distance`: the row distance between the rendered and the detected
  skyline over the columns where both exist, trimmed of its worst share (:data:`TRIM`)
  or capped per column (:data:`CAP_PX`, ours), which :mod:`skyline.geoloc.orient`
  minimizes.
"""

from __future__ import annotations

import numpy as np

from skyline.dp import shortest_path
from skyline.edgeless.dcsi import score_to_cost
from skyline.geoloc.constants import CAP_PX
from skyline.geoloc.projection import ProfileProjector

__all__ = [
    "TRIM",
    "CAP_PX",
    "trimmed_distance",
    "mean_row_distance",
    "skyline_fitness",
    "orientation_fitness",
    "dcsi_skyline",
]


#: Share of the worst columns left out of the skyline distance.
TRIM = 0.2


# --------------------------------------------------------------------------- distance
def trimmed_distance(rendered, observed, trim=TRIM, min_coverage=0.5, cap_px=None):
    """Trimmed mean absolute row distance between rendered and observed skylines.

    Over the columns where both are finite, the ``trim`` share of largest distances is
    left out and the rest averaged. Returns ``(distance (P,), coverage (P,))``, coverage
    being the share of the observed columns the rendering reaches; a candidate covering
    less than ``min_coverage`` gets ``inf``. ``rendered`` (W,) or (P, W).

    ``cap_px`` (ours, a robust loss of 8.2's kind): instead of trimming a fixed share,
    every observed column counts ``min(|rendered - observed|, cap_px)``, a column the
    rendering does not reach counts ``cap_px``, averaged over the observed columns. A
    wrong detection segment then costs at most the cap whatever its share of the view,
    while the trimmed mean lets more than ``trim`` of wrong columns pull the answer.

    Parameters
    ----------
    rendered : array_like (W,) or (P, W)
        Rendered skyline rows of one or ``P`` candidates (NaN = no terrain).
    observed : array_like (W,)
        The photo's skyline rows (NaN = none).
    trim : float
        Share of the largest column distances left out (ignored with ``cap_px``).
    min_coverage : float
        Least share of the observed columns a candidate must reach.
    cap_px : float, optional
        The cap (pixels) of the capped distance; None: the trimmed mean.

    Returns
    -------
    distance : ndarray of float64 (P,)
        Pixels; ``inf`` for a candidate covering less than ``min_coverage``.
    coverage : ndarray of float64 (P,)
        Share of the observed columns the rendering reaches.
    """
    r = np.atleast_2d(np.asarray(rendered, np.float64))
    o = np.asarray(observed, np.float64)
    n_obs = max(int(np.isfinite(o).sum()), 1)
    d = np.abs(r - o[None, :])
    ok = np.isfinite(d)
    n = ok.sum(axis=1)
    if cap_px:
        cap = float(cap_px)
        cov = n / n_obs
        dist = (np.where(ok, np.minimum(d, cap), 0.0).sum(axis=1) + cap * (n_obs - n)) / n_obs
        return np.where((n > 0) & (cov >= float(min_coverage)), dist, np.inf), cov
    d = np.sort(np.where(ok, d, np.inf), axis=1)
    keep = np.maximum(np.ceil((1.0 - float(trim)) * n).astype(np.int64), 1)
    csum = np.cumsum(np.where(np.isfinite(d), d, 0.0), axis=1)
    idx = np.clip(keep - 1, 0, d.shape[1] - 1)
    dist = csum[np.arange(len(r)), idx] / keep
    cov = n / n_obs
    dist = np.where((n > 0) & (cov >= float(min_coverage)), dist, np.inf)
    return dist, cov


def mean_row_distance(a, b):
    """Mean absolute row distance between two skylines over the columns where both are
    finite (eq. 7.3); NaN when there is none.

    Parameters
    ----------
    a, b : (W,) array_like
        Rows per column, NaN where a skyline has none.

    Returns
    -------
    float

    Examples
    --------
    >>> mean_row_distance([1.0, 2.0, float("nan")], [2.0, 4.0, 3.0])
    1.5
    """
    d = np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64))
    d = d[np.isfinite(d)]
    return float(d.mean()) if d.size else float("nan")


def skyline_fitness(score, rows):
    """Mean classification score along rendered skylines (thesis eq. 7.1).

    ``F(r) = 1/N sum_k S(i_r(k), j_r(k))`` over the N columns of the rendered skyline
    ``r``. The score is interpolated linearly between the two rows around the
    sub-pixel skyline row (a smooth fitness lets the swarm converge below a pixel).
    Columns where the rendered skyline exists but lies outside the image count as
    score 0 (so a candidate cannot win by pushing most of its skyline out of view);
    columns it does not reach at all are not counted.

    Parameters
    ----------
    score : (H, W) float DCSI, higher = more horizon-like
    rows : (W,) or (P, W) rendered skyline rows (NaN = no skyline in that column)

    Returns
    -------
    float for one skyline, (P,) float64 for many (0 where no column is rendered).
    """
    score = np.asarray(score, dtype=np.float64)
    r = np.asarray(rows, dtype=np.float64)
    single = r.ndim == 1
    r = np.atleast_2d(r)
    h, w = score.shape
    if r.shape[1] != w:
        raise ValueError(f"rows have {r.shape[1]} columns, the score map {w}")
    exists = np.isfinite(r)
    inside = exists & (r >= 0) & (r <= h - 1)
    rr = np.where(inside, r, 0.0)
    r0 = np.minimum(np.floor(rr).astype(np.int64), max(h - 2, 0))
    r1 = np.minimum(r0 + 1, h - 1)
    u = rr - r0
    cols = np.arange(w)[None, :]
    s = score[r0, cols] * (1.0 - u) + score[r1, cols] * u
    s = np.where(inside, s, 0.0)
    n = exists.sum(axis=1)
    f = np.where(n > 0, s.sum(axis=1) / np.maximum(n, 1), 0.0)
    return float(f[0]) if single else f


def dcsi_skyline(score, delta=1, link_weight=0.0):
    """The DCSI's own skyline: the thesis's shortest path through ``1 - S`` (3.5.3,
    :func:`skyline.dp.shortest_path`).

    Parameters
    ----------
    score : ndarray (H, W)
        The DCSI in [0, 1].
    delta : int
        DP neighbourhood (rows).
    link_weight : float
        DP link cost per row of displacement.

    Returns
    -------
    ndarray of float64 (W,)
        One pixel row per column.
    """
    res = shortest_path(score_to_cost(score), delta=int(delta), link_weight=float(link_weight))
    return np.asarray(res.rows, dtype=np.float64)


def orientation_fitness(
    score, pano, fov_deg, variant="thesis", contrast_px=8.0, cap_px=CAP_PX, detected=None
):
    """The fitness of orientations ``(P, 3)`` -> ``(P,)`` for one image (eqs. 7.1, 7.2).

    ``variant="thesis"``: eq. 7.1, the mean score along the rendered skyline.
    ``variant="contrast"`` (ours): the mean of ``S(r) - S(r + contrast_px)``, the score on
    the skyline minus the score ``contrast_px`` rows below it (on the terrain side). A
    classifier that scores the whole sky high makes eq. 7.1 flat wherever the skyline
    is put in the sky (every such candidate scores 1, thesis 7.2.3's poorly classified
    maps); the contrast is high only near the sky's lower boundary (on such a map, on a
    plateau reaching ``contrast_px`` rows above it; on a narrow band, at the band).
    ``variant="capped"`` (ours, for 7.2.3's wrong-but-confident segments and DEM holes,
    8.2): minus the capped distance (pixels) between the rendered skyline and the
    DCSI's skyline ``detected`` (default :func:`dcsi_skyline` of ``score``): every
    column counts ``min(|rendered - detected|, cap_px)`` and a column where the DEM
    renders no terrain counts ``cap_px``
    (:func:`skyline.geoloc.fitness.trimmed_distance`). Eq. 7.1 lets a bright wrong segment
    pull the skyline by as much as it gains there; here it can cost at most
    ``cap_px`` per column, so the orientation follows the columns that agree.
    The panorama's directions are computed once; each call only projects and scores.

    Parameters
    ----------
    score : ndarray (H, W)
        The photo's DCSI, higher = more horizon-like.
    pano : skyline.geoloc.panorama.Panorama
        From the camera's position.
    fov_deg : float
        Horizontal field of view.
    variant : {"thesis", "contrast", "capped"}
    contrast_px : float
        Rows below the skyline of the contrast variant.
    cap_px : float
        The cap (pixels) of the capped variant.
    detected : array_like (W,), optional
        The skyline of the capped variant (default the DCSI's DP skyline).

    Returns
    -------
    callable
        ``fitness(orientations (P, 3) degrees) -> (P,)`` float64, higher is better.

    Raises
    ------
    ValueError
        An unknown variant, or a capped one without a positive cap.
    """
    if variant not in ("thesis", "contrast", "capped"):
        raise ValueError(
            f"fitness variant must be 'thesis', 'contrast' or 'capped', got {variant!r}"
        )
    score = np.ascontiguousarray(score, dtype=np.float64)
    h, w = score.shape
    proj = ProfileProjector(pano, h, w, fov_deg)
    if variant == "capped":
        if not cap_px or cap_px <= 0:
            raise ValueError(f"the capped fitness needs cap_px > 0, got {cap_px!r}")
        det = dcsi_skyline(score) if detected is None else np.asarray(detected, np.float64)
        cap = float(cap_px)

        def capped(orientations):
            d, _ = trimmed_distance(
                proj.rows(np.atleast_2d(orientations)), det, cap_px=cap, min_coverage=0.0
            )
            return -d

        return capped
    below = float(contrast_px) if variant == "contrast" else 0.0

    def fitness(orientations):
        return proj.fitness(np.atleast_2d(orientations), score, below)

    return fitness
