"""Camera orientation of a real photo from its skyline and a DEM: ``skyline.localize``
(thesis chapter 7 on anyone's photo).

The thesis (7.1) searches yaw, pitch and roll with a particle swarm inside a window
around the phone's sensor reading, scoring each candidate by the mean DCSI along the
rendered skyline (eq. 7.1). A photo without a usable compass has no such window. Here
the yaw search covers the full circle and is driven by the photo's *detected* skyline
(:func:`skyline.detection.detect`):

1. **Panorama** -- the terrain horizon around the GPS position, once
   (:func:`skyline.geoloc.search.camera_panorama`: DEM tiles stitched around the camera by
   :func:`skyline.geoloc.dem.load_tiles`, WGS84 tangent-plane frame, earth curvature with
   refraction ``k = 0.13``, terrain nearer than ``min_distance_m`` ignored).
2. **Coarse search over the whole circle** (:func:`coarse_orientations`): the detected
   skyline, subsampled to ~128 columns, is turned into (azimuth offset, elevation) pairs
   for each pitch of a coarse grid; for every yaw of a fine grid (a few pixels apart)
   the profile's elevation at those azimuths is compared with the photo's, the residual
   is fitted robustly by an offset (the pitch's fine part) and a slope (the roll), and
   the trimmed mean absolute residual is the cost. Compiled (numba), about 10^5 yaw x
   pitch cells in a fraction of a second.
3. **Refinement** (:func:`refine_orientation`): the best few distinct yaw basins are
   polished by a Nelder-Mead search on the exact projected skyline
   (:class:`skyline.geoloc.projection.ProfileProjector`, eq. 7.2) minimizing the trimmed row
   distance (:func:`trimmed_distance`) over the columns where both the photo and the DEM
   have a skyline -- columns without terrain in the DEM (holes, beyond the tiles) do not
   count (the thesis's future work, 8.2), and the trimming keeps a foreground object or
   a wrong detection segment from pulling the answer (7.2.3). By default the distance is
   *capped* instead (:data:`CAP_PX`): each column counts at most the cap, so a wrong
   segment costs a bounded amount whatever its share of the view.

The answer carries the eq. 7.3 distance between the rendered and the detected skyline
and a confidence: how much better the best basin is than the next distinct one
(``1 - best / second``), times the share of the photo's skyline columns the DEM renders.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from skyline.geoloc.camera import EYE_HEIGHT_M, REFRACTION, fov_from_focal
from skyline.geoloc.projection import ProfileProjector

__all__ = [
    "PhotoLocalization",
    "trimmed_distance",
    "coarse_orientations",
    "refine_orientation",
    "refine_focal",
    "orient_to_skyline",
    "localize",
    "azimuth_samples",
    "RADIUS_M",
    "MIN_DISTANCE_M",
    "TRIM",
    "CAP_PX",
    "DISTORTION_GRID",
    "undistort_rows",
    "distort_rows",
    "real_photo_record",
    "localize_real_photos",
    "real_timings",
]

#: DEM reach around the camera (m): CH1 skylines lie up to ~80 km away.
RADIUS_M = 80_000.0
#: Terrain nearer than this is ignored (m): a coarse DEM cell next to a camera on a
#: slope stands too high and hides the view (found when checking real CH1 photos).
MIN_DISTANCE_M = 300.0
#: Share of the worst columns left out of the skyline distance.
TRIM = 0.2
#: The cap of the capped skyline distance (pixels) the searches use by default
#: (:func:`trimmed_distance`). Chosen on ch1-dev by grouped cross-validation among
#: none (the trimmed distance) / 10 / 15 / 25 px: every fold picked 25; out of fold the
#: no-prior search then lies a median 4.76 px from the truth skyline (trimmed: 4.97 px).
CAP_PX = 25.0


@dataclass(frozen=True)
class PhotoLocalization:
    """Result of :func:`localize` / :func:`orient_to_skyline` for one photo.

    ``yaw_deg`` / ``pitch_deg`` / ``roll_deg`` (:mod:`skyline.geoloc.camera` conventions);
    ``rows`` float32 (W,) the photo's skyline used (detected, NaN where none);
    ``rendered_rows`` float32 (W,) the DEM skyline at the orientation (NaN where the DEM
    shows no terrain; rows outside the image are kept); ``distance_px`` eq. 7.3 (mean
    absolute row distance over the columns where both exist); ``trimmed_px`` the
    trimmed distance the search minimized; ``coverage`` share of the photo's skyline
    columns the DEM renders; ``confidence`` in [0, 1]; ``second_px`` the trimmed
    distance of the best other yaw basin (NaN if none); ``seconds`` total wall time,
    ``seconds_panorama`` / ``seconds_search`` / ``seconds_detect`` its parts;
    ``n_evaluations`` exact projections in the refinement; ``k1`` the radial lens
    distortion found (0 without the ``distortion`` step, :func:`undistort_rows`);
    ``focal_scale`` the focal length found as a multiple of the stated one (1 without
    the focal step, :func:`refine_focal`; ``fov_deg`` is then the field of view of the
    focal length found).
    """

    yaw_deg: float
    pitch_deg: float
    roll_deg: float
    rows: np.ndarray
    rendered_rows: np.ndarray
    distance_px: float
    trimmed_px: float
    coverage: float
    confidence: float
    second_px: float = float("nan")
    seconds: float = 0.0
    seconds_panorama: float = 0.0
    seconds_search: float = 0.0
    seconds_detect: float = 0.0
    n_evaluations: int = 0
    fov_deg: float = float("nan")
    alt_m: float = float("nan")
    image_id: str = ""
    candidates: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    k1: float = 0.0
    focal_scale: float = 1.0

    @property
    def orientation(self):
        return np.array([self.yaw_deg, self.pitch_deg, self.roll_deg])

    def as_record(self):
        """One output row of ``skyline localize`` (see :mod:`skyline.cli.localize`).

        Returns
        -------
        dict
            ``image_id``, the angles (degrees), ``rows`` / ``rendered_rows`` float32 (W,),
            ``distance_px``, ``confidence``, ``seconds``, ``trimmed_px``, ``coverage``,
            ``fov_deg``, ``alt_m``, ``k1`` and ``focal_scale``.
        """
        return dict(image_id=self.image_id, yaw_deg=self.yaw_deg, pitch_deg=self.pitch_deg,
                    roll_deg=self.roll_deg, rows=self.rows.astype(np.float32),
                    rendered_rows=self.rendered_rows.astype(np.float32),
                    distance_px=self.distance_px, confidence=self.confidence,
                    seconds=self.seconds, trimmed_px=self.trimmed_px, coverage=self.coverage,
                    fov_deg=self.fov_deg, alt_m=self.alt_m, k1=self.k1,
                    focal_scale=self.focal_scale)


def azimuth_samples(focal_px):
    """Panorama samples over the circle for a focal length: one per image pixel of azimuth
    (``2 pi f``), at least 7200 (0.05 degree), at most 36000.

    Parameters
    ----------
    focal_px : float
        Focal length in pixels.

    Returns
    -------
    int
    """
    return int(max(7200, min(36000, math.ceil(2.0 * math.pi * float(focal_px)))))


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


def _mean_abs(a, b):
    d = np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64))
    d = d[np.isfinite(d)]
    return float(d.mean()) if d.size else float("nan")


# --------------------------------------------------------------------------- coarse search
@njit(cache=True, nogil=True)
def _coarse_kernel(prof, n_az, az_off, el_obs, yaws_idx_f, trim, max_slope, min_valid, cap):
    """For every yaw (as a fractional profile index of the image centre) the robust
    offset + slope fit of ``el_obs - profile(yaw + az_off)``; returns cost, offset,
    slope per yaw (radians). ``cap`` (radians) finite: the capped cost of
    :func:`trimmed_distance` (a residual counts at most ``cap``, a column without
    terrain counts ``cap``; the fit is redone on the residuals below ``cap``); ``inf``:
    the trimmed mean."""
    n_y = yaws_idx_f.size
    k = az_off.size
    cost = np.full(n_y, np.inf)
    off = np.zeros(n_y)
    slope = np.zeros(n_y)
    res = np.empty(k)
    xs = np.empty(k)
    absr = np.empty(k)
    for t in range(n_y):
        m = 0
        for q in range(k):
            f = yaws_idx_f[t] + az_off[q]
            f = f - math.floor(f / n_az) * n_az
            i0 = int(f)
            if i0 >= n_az:
                i0 = 0
            i1 = i0 + 1
            if i1 >= n_az:
                i1 = 0
            u = f - i0
            e0 = prof[i0]
            e1 = prof[i1]
            if e0 != e0 or e1 != e1:
                continue
            res[m] = el_obs[q] - (e0 * (1.0 - u) + e1 * u)
            xs[m] = az_off[q]
            m += 1
        if m < min_valid:
            continue
        # least squares a + b x, then once more on the (1 - trim) best residuals (and,
        # capped, once more on the residuals within the cap)
        a = 0.0
        b = 0.0
        n_it = 3 if cap < np.inf else 2
        for it in range(n_it):
            sx = 0.0
            sy = 0.0
            sxx = 0.0
            sxy = 0.0
            cnt = 0.0
            if it == 0:
                thr = np.inf
            elif it == 1:
                for q in range(m):
                    absr[q] = abs(res[q] - a - b * xs[q])
                srt = np.sort(absr[:m])
                thr = srt[max(int(math.ceil((1.0 - trim) * m)) - 1, 0)]
            else:
                thr = cap
                n_in = 0
                for q in range(m):
                    if abs(res[q] - a - b * xs[q]) <= thr:
                        n_in += 1
                if n_in < 2:
                    break
            for q in range(m):
                if it > 0 and abs(res[q] - a - b * xs[q]) > thr:
                    continue
                sx += xs[q]
                sy += res[q]
                sxx += xs[q] * xs[q]
                sxy += xs[q] * res[q]
                cnt += 1.0
            den = cnt * sxx - sx * sx
            if den > 1e-12:
                b = (cnt * sxy - sx * sy) / den
            else:
                b = 0.0
            if b > max_slope:
                b = max_slope
            elif b < -max_slope:
                b = -max_slope
            a = (sy - b * sx) / cnt
        for q in range(m):
            absr[q] = abs(res[q] - a - b * xs[q])
        if cap < np.inf:
            s = cap * (k - m)
            for q in range(m):
                s += min(absr[q], cap)
            cost[t] = s / k
        else:
            srt = np.sort(absr[:m])
            keep = max(int(math.ceil((1.0 - trim) * m)), 1)
            s = 0.0
            for q in range(keep):
                s += srt[q]
            cost[t] = s / keep
        off[t] = a
        slope[t] = b
    return cost, off, slope


def _angles_of_pixels(cols, rows, height, width, fov_deg, pitch_deg):
    """Azimuth offset from the yaw and elevation (radians) of pixels seen by a camera of
    pitch ``pitch_deg`` and no roll (:mod:`skyline.geoloc.camera` conventions)."""
    f = 0.5 * width / math.tan(math.radians(fov_deg) / 2.0)
    cx, cy = (width - 1) / 2.0, (height - 1) / 2.0
    x = (np.asarray(cols, np.float64) - cx) / f
    y = (np.asarray(rows, np.float64) - cy) / f
    p = math.radians(pitch_deg)
    fwd = y * math.sin(p) + math.cos(p)  # horizontal component along the yaw
    up = math.sin(p) - y * math.cos(p)
    return np.arctan2(x, fwd), np.arctan2(up, np.hypot(x, fwd))


def coarse_orientations(pano, rows, height, width, fov_deg, yaw_range=None,
                        pitch_range=(-30.0, 30.0), pitch_step_deg=4.0, yaw_step_deg=None,
                        n_columns=96, trim=TRIM, max_roll_deg=10.0, keep=4,
                        separation_deg=3.0, cap_px=None):
    """Best distinct yaw basins of the whole circle (or of ``yaw_range``) for a photo's
    skyline ``rows`` (module docstring, step 2).

    Returns ``(candidates (k, 3) yaw/pitch/roll degrees, costs (k,) pixels)``, best
    first; basins are at least ``separation_deg`` of yaw apart. ``yaw_step_deg``
    default: 3 pixels of the image (0.05 to 0.25 degree). Pitch comes from the pitch
    grid plus the fitted offset, roll from the fitted slope (clipped to
    ``max_roll_deg``). ``cap_px``: the capped cost instead of the trimmed one
    (:func:`trimmed_distance`).

    Parameters
    ----------
    pano : skyline.geoloc.panorama.Panorama
    rows : array_like (W,)
        The photo's skyline (continuous rows, NaN = none; at least 8 columns).
    height, width : int
        Image size.
    fov_deg : float
        Horizontal field of view.
    yaw_range : (float, float), optional
        Yaw interval (degrees); default the full circle.
    pitch_range : (float, float)
        Pitch interval (degrees) of the coarse pitch grid.
    pitch_step_deg, yaw_step_deg : float
        Grid steps (degrees).
    n_columns : int
        The skyline is subsampled to about this many columns.
    trim : float
        Share of worst columns left out of the trimmed cost.
    max_roll_deg : float
        Bound of the fitted roll (degrees).
    keep : int
        How many basins.
    separation_deg : float
        Least yaw distance between two basins (degrees).
    cap_px : float, optional
        The capped cost's cap (pixels).

    Returns
    -------
    candidates : ndarray of float64 (k, 3)
        Yaw, pitch, roll (degrees) of the ``k <= keep`` basins, best first.
    costs : ndarray of float64 (k,)
        Their costs in pixels.

    Raises
    ------
    ValueError
        When the skyline has fewer than 8 columns.
    """
    rows = np.asarray(rows, np.float64)
    cols = np.flatnonzero(np.isfinite(rows))
    if cols.size < 8:
        raise ValueError("the photo's skyline has fewer than 8 columns: nothing to align")
    sel = cols[np.unique(np.linspace(0, cols.size - 1, min(int(n_columns), cols.size)).round().astype(int))]
    f = 0.5 * width / math.tan(math.radians(fov_deg) / 2.0)
    if yaw_step_deg is None:
        yaw_step_deg = float(np.clip(math.degrees(3.0 / f), 0.05, 0.25))
    if yaw_range is None:
        yaws = np.arange(0.0, 360.0, yaw_step_deg)
        circular = True
    else:
        yaws = np.arange(yaw_range[0], yaw_range[1] + 1e-9, yaw_step_deg)
        circular = False
    n_az = pano.azimuth_deg.size
    step = 360.0 / n_az
    prof = np.radians(pano.elevation_deg)
    pitches = np.arange(pitch_range[0], pitch_range[1] + 1e-9, pitch_step_deg)
    max_slope = math.tan(math.radians(max_roll_deg))
    best = np.full(yaws.size, np.inf)
    best_p = np.zeros(yaws.size)
    best_r = np.zeros(yaws.size)
    for p in pitches:
        az_off, el = _angles_of_pixels(sel, rows[sel], height, width, fov_deg, p)
        cost, off, slope = _coarse_kernel(prof, float(n_az), np.degrees(az_off) / step,
                                          el, yaws / step, float(trim), max_slope,
                                          max(8, sel.size // 2),
                                          float(cap_px) / f if cap_px else np.inf)
        better = cost < best
        best[better] = cost[better]
        # the offset lifts the profile: the camera looks higher by it
        best_p[better] = p + np.degrees(-off[better])
        # a slope of the residual across the view is the roll (camera right side down
        # = terrain on the right appears higher)
        best_r[better] = np.degrees(np.arctan(slope[better]))
    # pixels: angle x focal length
    cost_px = best * f
    order = np.argsort(cost_px, kind="stable")
    picked = []
    for t in order:
        if not np.isfinite(cost_px[t]):
            break
        y = yaws[t]
        if all(abs(((y - yaws[u]) + 180.0) % 360.0 - 180.0 if circular else y - yaws[u]) >= separation_deg
               for u in picked):
            picked.append(t)
        if len(picked) >= keep:
            break
    cand = np.array([[yaws[t] % 360.0 if circular else yaws[t], best_p[t], best_r[t]] for t in picked])
    return cand.reshape(-1, 3), cost_px[picked]


# --------------------------------------------------------------------------- refinement
def refine_orientation(projector, rows, start, trim=TRIM, step=(0.4, 0.4, 1.2), bounds=None,
                       min_step=(0.002, 0.002, 0.01), max_iterations=60, cap_px=None):
    """Pattern search from ``start`` (yaw, pitch, roll) minimizing
    :func:`trimmed_distance` of the exact projection
    (:class:`skyline.geoloc.projection.ProfileProjector`, eq. 7.2) to ``rows``.

    Each iteration projects the 27 points ``x + {-s, 0, s}^3`` in one batch and moves to
    the best; when the centre stays best the step halves, down to ``min_step``.
    Deterministic; ``bounds`` ``(lower, upper)`` clip the search (a thesis window).
    Returns ``(orientation (3,), trimmed distance, evaluations)``.

    Parameters
    ----------
    projector : skyline.geoloc.projection.ProfileProjector
    rows : array_like (W,)
        The photo's skyline.
    start : array_like (3,)
        Yaw, pitch, roll (degrees) to start from.
    trim : float
        As :func:`trimmed_distance`.
    step, min_step : sequence of 3 float
        First and smallest steps (degrees).
    bounds : (array_like (3,), array_like (3,)), optional
        Lower and upper bounds.
    max_iterations : int
    cap_px : float, optional
        As :func:`trimmed_distance`.

    Returns
    -------
    orientation : ndarray of float64 (3,)
    distance : float
        Its :func:`trimmed_distance` (pixels).
    evaluations : int
        Projections computed.
    """
    rows = np.asarray(rows, np.float64)

    def cost(pts):
        return trimmed_distance(projector.rows(pts), rows, trim, cap_px=cap_px)[0]

    return _pattern_search(cost, start, step, min_step, bounds, max_iterations)


def _pattern_search(cost, start, step, min_step, bounds, max_iterations):
    """The batched pattern search of :func:`refine_orientation` in any dimension ``n``:
    ``cost`` of the ``3^n`` points ``x + {-s, 0, s}^n`` at once, move to the best, halve
    the step when the centre stays best."""
    n = len(start)
    lo = hi = None
    if bounds is not None:
        lo, hi = (np.asarray(b, np.float64) for b in bounds)
    offsets = np.stack(np.meshgrid(*([[-1.0, 0.0, 1.0]] * n), indexing="ij"),
                       axis=-1).reshape(-1, n)
    centre = int(np.flatnonzero((offsets == 0).all(axis=1))[0])
    x = np.asarray(start, np.float64).copy()
    if lo is not None:
        x = np.clip(x, lo, hi)
    s = np.asarray(step, np.float64).copy()
    s_min = np.asarray(min_step, np.float64)
    best = np.inf
    evals = 0
    for _ in range(int(max_iterations)):
        pts = x[None, :] + offsets * s[None, :]
        if lo is not None:
            pts = np.clip(pts, lo, hi)
        d = cost(pts)
        evals += len(pts)
        k = int(np.argmin(d))
        if d[k] < best - 1e-9 and k != centre:
            x, best = pts[k].copy(), float(d[k])
        else:
            best = min(best, float(d[centre]))
            s = s * 0.5
            if np.all(s < s_min):
                break
    return x, best, evals


def refine_focal(projector, rows, start, focal_range=0.1, trim=TRIM, step=(0.1, 0.1, 0.3, 0.02),
                 bounds=None, min_step=(0.002, 0.002, 0.01, 0.0002), max_iterations=60,
                 cap_px=None):
    """:func:`refine_orientation` with the focal length as a fourth unknown (ours): the
    pattern search over yaw, pitch, roll and the focal length's multiple ``s`` of the
    projector's, ``|s - 1| <= focal_range``.

    The thesis's camera has a known focal length (7.2.1). A photo's stated focal length is
    often only roughly right: 53 of the 98 ch1-dev photos carry the same 943 px (a 57-degree
    field of view) whatever the camera, and their truth skylines align with the DEM best at
    a focal length a median 4 % longer. A wrong focal length stretches the rendered skyline
    about the image centre, which no orientation can undo: a column ``c`` from the centre
    is off by ``(s - 1) c`` pixels (20 px at the side of a 1024 px photo for 4 %).

    Parameters
    ----------
    projector : skyline.geoloc.projection.ProfileProjector
        With the stated focal length.
    rows : array_like (W,)
        The photo's skyline.
    start : array_like (3,)
        Yaw, pitch, roll (degrees) to start from (the focal length starts at the stated one).
    focal_range : float
        The largest relative change of the focal length.
    trim : float
        As :func:`trimmed_distance`.
    step, min_step : sequence of 4 float
        First and smallest steps (degrees, and the focal multiple).
    bounds : (array_like (3,), array_like (3,)), optional
        Bounds of the orientation.
    max_iterations : int
    cap_px : float, optional
        As :func:`trimmed_distance`.

    Returns
    -------
    orientation : ndarray of float64 (3,)
    focal_scale : float
        The focal length found, as a multiple of the projector's.
    distance : float
        Its :func:`trimmed_distance` (pixels).
    evaluations : int
        Projections computed.
    """
    rows = np.asarray(rows, np.float64)
    r = float(focal_range)
    lo = np.r_[bounds[0], 1.0 - r] if bounds is not None else np.array([-np.inf] * 3 + [1.0 - r])
    hi = np.r_[bounds[1], 1.0 + r] if bounds is not None else np.array([np.inf] * 3 + [1.0 + r])

    def cost(pts):
        return trimmed_distance(projector.rows(pts[:, :3], pts[:, 3]), rows, trim,
                                cap_px=cap_px)[0]

    x, d, n = _pattern_search(cost, np.r_[np.asarray(start, np.float64)[:3], 1.0], step,
                              min_step, (lo, hi), max_iterations)
    return x[:3], float(x[3]), d, n


def _boundary_rows(rows):
    """A skyline in the ``gt_rows`` convention (the first ground row of each column, as
    the truth and every detector give it) as the continuous sky / ground boundary the
    rendered skyline is: half a row above."""
    return np.asarray(rows, np.float64) - 0.5


#: Radial distortion coefficients tried by :func:`orient_to_skyline` (division model).
DISTORTION_GRID = (-0.2, -0.1, -0.05, 0.05, 0.1, 0.2)


def undistort_rows(rows, height, width, fov_deg, k1):
    """A skyline of a photo with radial lens distortion ``k1`` (division model: an
    undistorted point is ``p_u = p_d / (1 + k1 |p_d|^2)`` in focal-length units about the
    image centre) as the rows of the distortion-free pinhole image, on its integer
    columns (NaN outside the span of the photo's skyline).

    Parameters
    ----------
    rows : array_like (W,)
        The photo's skyline rows (NaN = none).
    height, width : int
        Image size.
    fov_deg : float
        Horizontal field of view.
    k1 : float
        Radial distortion coefficient (0: the rows unchanged).

    Returns
    -------
    ndarray of float64 (W,)
    """
    rows = np.asarray(rows, np.float64)
    out = np.full(rows.shape, np.nan)
    ok = np.isfinite(rows)
    if k1 == 0.0 or ok.sum() < 2:
        return rows.copy() if k1 == 0.0 else out
    f = 0.5 * width / math.tan(math.radians(fov_deg) / 2.0)
    cx, cy = (width - 1) / 2.0, (height - 1) / 2.0
    x = (np.flatnonzero(ok) - cx) / f
    y = (rows[ok] - cy) / f
    s = 1.0 / (1.0 + k1 * (x * x + y * y))
    xu, yu = x * s * f + cx, y * s * f + cy
    # a run of NaN columns stays NaN: interpolate only across neighbouring columns
    return _resample_columns(xu, yu, out)


def distort_rows(rows_u, height, width, fov_deg, k1):
    """Inverse of :func:`undistort_rows`: pinhole rows -> the photo's rows with radial
    distortion ``k1`` (the division model solved by fixed-point iteration).

    Parameters
    ----------
    rows_u : array_like (W,)
        Skyline rows of the pinhole image (NaN = none).
    height, width : int
        Image size.
    fov_deg : float
        Horizontal field of view.
    k1 : float
        Radial distortion coefficient (0: the rows unchanged).

    Returns
    -------
    ndarray of float64 (W,)
        The photo's rows on its integer columns (NaN outside the span).
    """
    rows_u = np.asarray(rows_u, np.float64)
    if k1 == 0.0:
        return rows_u.copy()
    out = np.full(rows_u.shape, np.nan)
    ok = np.isfinite(rows_u)
    if ok.sum() < 2:
        return out
    f = 0.5 * width / math.tan(math.radians(fov_deg) / 2.0)
    cx, cy = (width - 1) / 2.0, (height - 1) / 2.0
    xu = (np.flatnonzero(ok) - cx) / f
    yu = (rows_u[ok] - cy) / f
    xd, yd = xu.copy(), yu.copy()
    for _ in range(20):  # p_d = p_u (1 + k1 |p_d|^2)
        g = 1.0 + k1 * (xd * xd + yd * yd)
        xd, yd = xu * g, yu * g
    xd, yd = xd * f + cx, yd * f + cy
    return _resample_columns(xd, yd, out)


def _resample_columns(x, y, out):
    """Rows ``y`` at moved column positions ``x`` interpolated back onto the integer columns
    of ``out`` (filled in place and returned); columns across a gap of more than 3 columns
    stay NaN, so a run of NaN columns is not bridged."""
    cols = np.arange(out.size, dtype=np.float64)
    o = np.argsort(x, kind="stable")
    inside = (cols >= x.min()) & (cols <= x.max())
    out[inside] = np.interp(cols[inside], x[o], y[o])
    gap = np.interp(cols[inside], x[o][:-1], np.diff(x[o])) if o.size > 1 else np.zeros(inside.sum())
    out[np.flatnonzero(inside)[gap > 3.0]] = np.nan
    return out


def orient_to_skyline(pano, rows, height, width, fov_deg, prior=None, window_deg=None,
                      pitch_range=(-30.0, 30.0), max_roll_deg=10.0, trim=TRIM, keep=4,
                      image_id="", distortion=False, cap_px=CAP_PX, focal_range=None):
    """Orientation at which the panorama's skyline best matches the photo's ``rows``.

    Without ``prior`` the yaw search covers the full circle, pitch ``pitch_range``,
    roll +-``max_roll_deg``. With ``prior`` (yaw, pitch, roll) and ``window_deg``
    (half-widths, the thesis's search window of 7.1.2) the search stays in that window.
    With ``distortion`` (ours) the found orientation is refined again for each radial
    distortion ``k1`` of :data:`DISTORTION_GRID` (:func:`undistort_rows`: consumer
    lenses bend a skyline by a few pixels at the image sides) and the best ``k1`` kept
    (0 when none fits better); the rendered skyline is then given in the photo's
    (distorted) pixels. ``cap_px`` (ours, default :data:`CAP_PX`): the capped distance
    of :func:`trimmed_distance` in the coarse search and the refinement; ``None``: the
    trimmed one (``trim``). With ``focal_range`` (ours) the best basin is refined once more
    with the focal length as a fourth unknown within ``1 +- focal_range`` of the stated one
    (:func:`refine_focal`), before the distortion step. Returns a
    :class:`PhotoLocalization` (``seconds_search`` set; no panorama time).

    Parameters
    ----------
    pano : skyline.geoloc.panorama.Panorama
        From the camera's position.
    rows : array_like (W,)
        The photo's skyline (continuous rows, NaN = none).
    height, width : int
        Image size.
    fov_deg : float
        Horizontal field of view.
    prior : array_like (3,), optional
        Yaw, pitch, roll (degrees) of the window's centre.
    window_deg : array_like (3,), optional
        The window's half-widths (default (15, 6, 6) degrees with ``prior``).
    pitch_range : (float, float)
        Pitch interval without a prior (degrees).
    max_roll_deg : float
        Roll bound without a prior (degrees).
    trim : float
        Share of worst columns left out of the trimmed distance.
    keep : int
        Yaw basins refined.
    image_id : str
        Carried into the result.
    distortion : bool
        Also fit a radial lens distortion (ours).
    cap_px : float, optional
        As :func:`trimmed_distance`.
    focal_range : float, optional
        Fit the focal length too, within this relative change (ours, :func:`refine_focal`);
        None: the stated focal length (the thesis's camera).

    Returns
    -------
    PhotoLocalization
        ``seconds_search`` set; ``focal_scale`` the focal length found as a multiple of
        the stated one (1 without ``focal_range``); ``candidates`` the refined basins (yaw, pitch, roll,
        distance), best first.

    Raises
    ------
    ValueError
        When the DEM renders no skyline where the photo has one.
    """
    t0 = time.perf_counter()
    rows = np.asarray(rows, np.float64)
    proj = ProfileProjector(pano, height, width, fov_deg)
    bounds = None
    if prior is not None:
        prior = np.asarray(prior, np.float64)
        win = np.broadcast_to(np.asarray(window_deg if window_deg is not None else (15.0, 6.0, 6.0),
                                         np.float64), (3,))
        bounds = (prior - win, prior + win)
        cand, costs = coarse_orientations(
            pano, rows, height, width, fov_deg, yaw_range=(prior[0] - win[0], prior[0] + win[0]),
            pitch_range=(prior[1] - win[1], prior[1] + win[1]), trim=trim,
            max_roll_deg=max(abs(prior[2]) + win[2], 1e-3), keep=keep, cap_px=cap_px)
    else:
        bounds = (np.array([-np.inf, pitch_range[0], -max_roll_deg]),
                  np.array([np.inf, pitch_range[1], max_roll_deg]))
        cand, costs = coarse_orientations(pano, rows, height, width, fov_deg,
                                          pitch_range=pitch_range, trim=trim,
                                          max_roll_deg=max_roll_deg, keep=keep, cap_px=cap_px)
    if cand.shape[0] == 0:
        raise ValueError("the DEM renders no skyline where the photo has one (no terrain "
                         "in view for any yaw)")
    refined, evals = [], 0
    for c in cand:
        x, d, n = refine_orientation(proj, rows, c, trim=trim, bounds=bounds, cap_px=cap_px)
        refined.append((d, x))
        evals += n
    order = sorted(range(len(refined)), key=lambda i: refined[i][0])
    best_d, best_x = refined[order[0]]
    # the best other basin (refined candidates that fell into the best one do not count)
    others = [refined[i][0] for i in order[1:]
              if abs((refined[i][1][0] - best_x[0] + 180.0) % 360.0 - 180.0) >= 1.0]
    second = others[0] if others else float("nan")
    best_x = best_x.copy()
    scale = 1.0
    if focal_range:
        x, sc, d, n = refine_focal(proj, rows, best_x, float(focal_range), trim=trim,
                                   bounds=bounds, cap_px=cap_px)
        evals += n
        if d < best_d - 1e-6:
            best_d, best_x, scale = d, x.copy(), sc
            fov_deg = fov_from_focal(scale * proj.f, width)
            proj = ProfileProjector(pano, height, width, fov_deg)
    k1 = 0.0
    if distortion:
        for k in DISTORTION_GRID:
            u = undistort_rows(rows, height, width, fov_deg, k)
            x, d, n = refine_orientation(proj, u, best_x, trim=trim, bounds=bounds,
                                         step=(0.1, 0.1, 0.3), cap_px=cap_px)
            evals += n
            if d < best_d - 1e-6:
                best_d, best_x, k1 = d, x.copy(), float(k)
    best_x[0] = best_x[0] % 360.0
    rendered = distort_rows(proj.rows(best_x[None])[0], height, width, fov_deg, k1).astype(np.float32)
    _, cov = trimmed_distance(rendered, rows, trim)
    cov = float(cov[0])
    if np.isfinite(second) and second > 0:
        uniq = float(np.clip(1.0 - best_d / second, 0.0, 1.0))
    else:
        uniq = 1.0 if np.isfinite(best_d) else 0.0
    table = np.array([[refined[i][1][0] % 360.0, refined[i][1][1], refined[i][1][2], refined[i][0]]
                      for i in order])
    return PhotoLocalization(
        yaw_deg=float(best_x[0]), pitch_deg=float(best_x[1]), roll_deg=float(best_x[2]),
        rows=rows.astype(np.float32), rendered_rows=rendered,
        distance_px=_mean_abs(rendered, rows), trimmed_px=float(best_d), coverage=cov,
        confidence=uniq * min(cov, 1.0), second_px=float(second),
        seconds_search=time.perf_counter() - t0, n_evaluations=int(evals),
        fov_deg=float(fov_deg), image_id=str(image_id), candidates=table, k1=k1,
        focal_scale=float(scale))


# --------------------------------------------------------------------------- the photo
def localize(image, lat, lon, *, focal_px=None, fov_deg=None, dem_dir=None, dem=None,
             height_m=EYE_HEIGHT_M, alt_m=None, prior=None, window_deg=(15.0, 6.0, 6.0),
             rows=None, method="default", radius_m=RADIUS_M, min_distance_m=MIN_DISTANCE_M,
             refraction=REFRACTION, n_azimuths=None, missing="error", trim=TRIM,
             distortion=False, image_id=None, cap_px=CAP_PX, focal_range=None):
    """Camera orientation of a photo from its GPS position and the DEM (thesis ch. 7).

    Parameters
    ----------
    image : (H, W[, C]) array or an image file path
    lat, lon : camera position (degrees WGS84)
    focal_px, fov_deg : the focal length in pixels or the horizontal field of view
        (one of them; :func:`skyline.geoloc.camera.fov_from_focal`)
    dem_dir : folder of DEM rasters (``.hgt``, ``.hgt.zip``, GeoTIFF in any CRS, VRT;
        :func:`skyline.geoloc.dem.load_tiles`
        picks and stitches what the reach ``radius_m`` needs; a missing tile raises
        :class:`~skyline.errors.BadInputError` naming it, or with ``missing="void"`` is
        no terrain), or ``dem`` a ready :class:`skyline.geoloc.dem.DEM`
    height_m : camera height above the DEM's ground at the GPS position (default 1.7 m);
        ``alt_m`` an absolute camera height instead
    prior, window_deg : optional (yaw, pitch, roll) and the search window half-widths
        around it (default (15, 6, 6) degrees); without ``prior`` the yaw search covers
        the full circle (pitch +-30, roll +-10 degrees)
    rows : the photo's skyline per column as continuous boundary rows (default:
        :func:`skyline.detection.detect` with ``method``, whose first-ground-row output is
        moved half a row up to the boundary; the result's ``rows`` are these)
    radius_m, min_distance_m, refraction, n_azimuths : the panorama
        (:func:`skyline.geoloc.search.camera_panorama`); ``n_azimuths`` default: one sample
        per image pixel of azimuth, at least 7200
    trim : share of worst columns left out of the distance when ``cap_px`` is None
    cap_px : cap of the capped distance (default :data:`CAP_PX`, ours; None: trimmed;
        :func:`trimmed_distance`)
    distortion : also fit a radial lens distortion (ours, off by default: on CH1 it
        lowers the median distance to the truth 4.97 -> 4.75 px but not the share within
        6 px, and costs 2x the search; :func:`orient_to_skyline`)
    image_id : str, optional
        The photo's name in the result (default the file's stem when ``image`` is a path).
    focal_range : float, optional
        Also fit the focal length within this relative change of the stated one (ours,
        :func:`refine_focal`; for a focal length known only roughly, e.g. from EXIF).

    Returns
    -------
    PhotoLocalization
    """
    from skyline.geoloc import search as geoloc
    from skyline.geoloc.dem import load_tiles
    from skyline.data.image import load_image

    t0 = time.perf_counter()
    if isinstance(image, (str, Path)):
        if image_id is None:
            image_id = Path(image).stem
        image = load_image(image)
    image = np.asarray(image)
    h, w = image.shape[:2]
    if (focal_px is None) == (fov_deg is None):
        raise ValueError("give exactly one of focal_px and fov_deg")
    fov = fov_from_focal(focal_px, w) if focal_px is not None else float(fov_deg)
    t_det = 0.0
    if rows is None:
        from skyline.detection import detect

        det = detect(image, method=method)
        rows, t_det = _boundary_rows(det.rows), det.seconds
    rows = np.asarray(rows, np.float64)
    if rows.shape != (w,):
        raise ValueError(f"rows have {rows.shape} entries, the image {w} columns")
    t1 = time.perf_counter()
    if dem is None:
        if dem_dir is None:
            raise ValueError("give dem_dir (a folder of DEM tiles) or dem")
        dem = load_tiles(dem_dir, lat, lon, radius_m, missing=missing)
    z = float(alt_m) if alt_m is not None else geoloc.camera_height(dem, lat, lon, height_m)
    f = 0.5 * w / math.tan(math.radians(fov) / 2.0)
    if n_azimuths is None:
        n_azimuths = azimuth_samples(f)
    pano = geoloc.camera_panorama(dem, lat, lon, z, radius_m=radius_m, n_azimuths=n_azimuths,
                                  refraction=refraction, min_distance_m=min_distance_m)
    t_pano = time.perf_counter() - t1
    res = orient_to_skyline(pano, rows, h, w, fov, prior=prior,
                            window_deg=window_deg if prior is not None else None, trim=trim,
                            cap_px=cap_px,
                            image_id=image_id or "", distortion=distortion,
                            focal_range=focal_range)
    from dataclasses import replace

    return replace(res, seconds=time.perf_counter() - t0, seconds_panorama=t_pano,
                   seconds_detect=t_det, alt_m=z)


# --------------------------------------------------------------------------- chapter 7 on real photos
def _angle_err(a, b):
    d = (np.asarray(a, np.float64) - np.asarray(b, np.float64) + 180.0) % 360.0 - 180.0
    return np.abs(d)


def _view_crosses(lat, lon, azimuths_deg, radius_m, tiles, step_m=1000.0):
    """Whether any bearing of ``azimuths_deg`` passes over one of the tile names ``tiles``
    (``N45E008.hgt``) within ``radius_m`` of the camera: points every ``step_m`` along
    the geodesics of those azimuths on WGS84 (:meth:`pyproj.Geod.fwd`)."""
    from skyline.geoloc.dem import geod, tile_name

    names = {t.split(".")[0].upper() for t in tiles}
    if not names:
        return False
    d, a = np.meshgrid(np.arange(step_m, radius_m + 1.0, step_m),
                       np.asarray(azimuths_deg, np.float64))
    lo, la, _ = geod().fwd(np.full(d.shape, float(lon)), np.full(d.shape, float(lat)), a, d)
    return any(tile_name(x, y) in names for x, y in zip(np.ravel(la), np.ravel(lo)))


def real_photo_record(pano, truth_rows, detected_rows, height, width, fov_deg, prior_noise,
                      window_deg=(15.0, 6.0, 6.0), reference_max_px=3.0, trim=TRIM,
                      missing_tiles=(), lat=None, lon=None, radius_m=RADIUS_M, distortion=False,
                      score=None, pso=None, seed=0, cap_px=CAP_PX, focal_range=None):
    """Chapter 7 on one real photo (7.2): reference orientation, then localization
    from the photo alone.

    1. **Reference** (the thesis aligned photo and DEM by hand, 7.2.1): the truth skyline
       of the sky mask ``truth_rows`` (continuous rows: first ground row - 0.5) aligned
       with the DEM skyline over the whole circle (:func:`orient_to_skyline`). It is kept
       when its trimmed residual is at most ``reference_max_px`` and the DEM renders at
       least 80 % of its columns; otherwise ``reason`` says why (a heuristic reading of
       the evidence): ``"terrain outside the tiles"`` (the view's bearings cross a
       tile of ``missing_tiles`` within ``radius_m`` of ``lat``, ``lon``),
       ``"no terrain in view"`` (coverage below 80 %), ``"near terrain: DEM too coarse"``
       (half the rendered skyline within 3 km: 90 m cells smooth cliffs and ridges a few
       km away), else ``"skyline unlike the DEM"`` (foreground objects, clouds on the
       ridge, a wrong GPS position).
    With ``distortion`` every alignment also fits a radial lens distortion
    (:func:`orient_to_skyline`; ``ref_k1``, ``{s}_k1``), with ``focal_range`` the focal
    length (:func:`refine_focal`; ``ref_focal_scale``, ``{s}_focal_scale``: the focal
    length found as a multiple of the stated one).
    2. **From the photo alone**: the ``detected_rows`` aligned (a) with no prior on
       the orientation (full circle) and (b) in the thesis's window ``window_deg`` around
       a prior = reference + ``prior_noise`` (sensor noise, 7.1.2); ``cap_px`` the
       capped distance of :func:`trimmed_distance` for both.
    3. **The thesis's fitness** (with ``score``, the photo's DCSI (H, W)): (c) the PSO on
       eq. 7.1 in the same window around the same prior (:func:`skyline.geoloc.search.localize`
       with the ``pso`` keywords and ``seed``): search ``dcsi``.

    Returns a flat dict: ``ref_{yaw,pitch,roll}_deg``, ``ref_px`` (trimmed), ``ref_mean_px``
    (eq. 7.3), ``ref_coverage``, ``ref_confidence``, ``reference`` (bool), ``reason``; per
    search ``s`` in (``full``, ``window``): ``{s}_{yaw,pitch,roll}_deg``, ``{s}_px``
    (eq. 7.3 between its rendered skyline and the detected one), ``{s}_truth_px`` (eq.
    7.3 against the truth skyline: Table 7.1), ``{s}_{yaw,pitch,roll}_err`` (against the
    reference; NaN without one), ``{s}_max_err``, ``{s}_confidence``, ``{s}_seconds``,
    ``{s}_rows`` (rendered skyline); ``detected`` (bool: the detector gave a skyline); with
    ``score`` the same ``dcsi_*`` columns (``dcsi_px``: eq. 7.3 to the detected skyline;
    ``dcsi_confidence``: the eq. 7.1 fitness reached).

    Parameters
    ----------
    pano : skyline.geoloc.panorama.Panorama
        From the photo's GPS position.
    truth_rows, detected_rows : array_like (W,)
        The truth (continuous) and the detected skyline (NaN = none).
    height, width : int
        Image size.
    fov_deg : float
        Horizontal field of view.
    prior_noise : array_like (3,)
        The sensor noise (degrees) added to the reference to make the prior.
    window_deg : sequence of 3 float
        The thesis's search window half-widths (degrees).
    reference_max_px : float
        Largest trimmed residual of a kept reference (pixels).
    trim : float
        Share of worst columns left out of the trimmed distance.
    missing_tiles : sequence of str
        DEM tiles absent from the folder (for the rejection reason).
    lat, lon : float, optional
        The camera (degrees), to tell whether the view crosses a missing tile.
    radius_m : float
        The DEM reach (m).
    distortion : bool
        Fit a radial lens distortion in every alignment.
    score : ndarray (H, W), optional
        The photo's DCSI for the PSO search ``dcsi``.
    pso : dict, optional
        :func:`skyline.geoloc.search.localize` keywords.
    seed : int
        The PSO's seed.
    cap_px : float, optional
        The capped distance of the two detected-skyline searches.
    focal_range : float, optional
        Fit the focal length in every alignment, within this relative change (ours).

    Returns
    -------
    dict
        The flat record described above.
    """
    truth_rows = np.asarray(truth_rows, np.float64)
    detected_rows = np.asarray(detected_rows, np.float64)
    rec = {}
    # the reference criterion is the trimmed residual (``reference_max_px``), so trimmed
    ref = orient_to_skyline(pano, truth_rows, height, width, fov_deg, trim=trim, distortion=distortion,
                            cap_px=None, focal_range=focal_range)
    near = float(np.nan)
    az = (ref.yaw_deg + np.degrees(np.arctan((np.arange(width) - (width - 1) / 2.0)
                                             / (0.5 * width / math.tan(math.radians(fov_deg) / 2.0)))))
    idx = np.round(np.mod(az, 360.0) / (360.0 / pano.azimuth_deg.size)).astype(int) % pano.azimuth_deg.size
    dist = pano.distance_m[idx]
    if np.isfinite(dist).any():
        near = float(np.nanmedian(dist))
    reason = ""
    if not (ref.trimmed_px <= reference_max_px and ref.coverage >= 0.8):
        if missing_tiles and lat is not None and _view_crosses(lat, lon, az[::16], radius_m,
                                                               missing_tiles):
            reason = "terrain outside the tiles"
        elif ref.coverage < 0.8:
            reason = "no terrain in view"
        elif np.isfinite(near) and near < 3000.0:
            reason = "near terrain: DEM too coarse"
        else:
            reason = "skyline unlike the DEM"
    kept = reason == ""
    rec.update(ref_yaw_deg=ref.yaw_deg, ref_pitch_deg=ref.pitch_deg, ref_roll_deg=ref.roll_deg,
               ref_px=ref.trimmed_px, ref_mean_px=ref.distance_px, ref_coverage=ref.coverage,
               ref_confidence=ref.confidence, ref_seconds=ref.seconds_search, ref_k1=ref.k1,
               horizon_distance_m=near, reference=kept, reason=reason,
               missing_tiles=";".join(missing_tiles), ref_rows=ref.rendered_rows,
               ref_focal_scale=ref.focal_scale)
    detected = int(np.isfinite(detected_rows).sum()) >= 8
    rec["detected"] = detected
    prior = ref.orientation + np.asarray(prior_noise, np.float64)
    rec.update(prior_yaw_deg=float(prior[0]), prior_pitch_deg=float(prior[1]),
               prior_roll_deg=float(prior[2]))
    for name, kw in (("full", {}), ("window", dict(prior=prior, window_deg=window_deg))):
        if detected:
            try:
                res = orient_to_skyline(pano, detected_rows, height, width, fov_deg, trim=trim,
                                        distortion=distortion, cap_px=cap_px,
                                        focal_range=focal_range, **kw)
            except ValueError:
                res = None
        else:
            res = None
        if res is None:
            _no_result(rec, name, width)
            continue
        _search_columns(rec, name, res.orientation, res.rendered_rows, ref.orientation, kept,
                        truth_rows, detected_rows, res.confidence, res.seconds_search, res.k1,
                        res.focal_scale)
    if score is not None:
        from skyline.geoloc.search import localize as pso_localize

        sol = pso_localize(np.asarray(score, np.float64), pano, fov_deg, prior, seed=int(seed),
                           **{"window_deg": window_deg, **(pso or {})})
        _search_columns(rec, "dcsi", sol.orientation, sol.rows, ref.orientation, kept, truth_rows,
                        detected_rows, float(sol.fitness), sol.seconds, 0.0, 1.0)
    return rec


def localize_real_photos(manifest, crossval, method, dem_dir, *, dataset="", source="manifest",
                         radius_m=RADIUS_M, missing_tiles="error", eye_height_m=EYE_HEIGHT_M,
                         refraction=REFRACTION, min_distance_m=MIN_DISTANCE_M,
                         prior_sigma_deg=(0.0, 0.0, 0.0), seed=0, window_deg=(15.0, 6.0, 6.0),
                         reference_max_px=3.0, trim=TRIM, distortion=False, cap_px=CAP_PX,
                         score_of=None, pso=None, focal_range=None):
    """Chapter 7 on the real photos of a data set with GPS and focal length (thesis 7.2):
    :func:`real_photo_record` of every photo against the DEM tiles of ``dem_dir``.

    Per photo: the field of view from ``focal_px`` (else ``fov_deg``), the tiles of its
    reach (:func:`skyline.geoloc.dem.load_tiles`, read once per set of tiles), the
    camera ``eye_height_m`` above the DEM and its panorama
    (:func:`skyline.geoloc.search.camera_panorama`, one sample per image pixel of
    azimuth: :func:`azimuth_samples`; rendered once per position), the truth skyline
    as the continuous boundary (first ground row - 0.5), the photo's detected skyline
    from ``crossval`` (the detector's rows, in the ``gt_rows`` convention, likewise - 0.5; out of fold, so no photo is localized by a detector trained on
    it; all NaN when the photo has no record there) and the sensor noise of the prior,
    ``normal(0, prior_sigma_deg)`` drawn from ``default_rng([seed, k])`` for the photo's
    manifest position ``k``; the PSO's seed is ``seed * 100003 + k``. Photos without a
    GPS position are skipped (logged). Deterministic: same inputs, same rows.

    Parameters
    ----------
    manifest : pandas.DataFrame
        The data set's manifest (:func:`skyline.data.io.read_manifest`): ``image_id``,
        ``path``, ``height``, ``width``, ``gt_rows``, ``lat`` / ``lon`` (degrees WGS84),
        ``focal_px`` (pixels) or ``fov_deg`` (degrees).
    crossval : pandas.DataFrame
        Records of :func:`skyline.crossval.crossval`: ``dataset``, ``method``,
        ``image_id``, ``group`` (camera place) and ``rows`` (the detected skyline, one row
        per column, as a detector gives it: the first ground row, ``gt_rows``'s convention).
    method : str
        The detection method of ``crossval`` whose skylines are aligned.
    dem_dir : str or Path
        Folder of DEM rasters (``.hgt``, ``.hgt.zip``, GeoTIFF, VRT).
    dataset : str
        The data set's name (the ``dataset`` of ``crossval`` and of the rows).
    source : str or Path
        What an error names when the manifest has no GPS (its file).
    radius_m, min_distance_m, refraction : float
        The panorama's reach and nearest terrain (m) and the refraction coefficient.
    missing_tiles : {"error", "void"}
        A tile of the reach missing from ``dem_dir``: an error naming it, or no terrain.
    eye_height_m : float
        The camera's height above the DEM at its GPS position (m).
    prior_sigma_deg : sequence of 3 float
        The standard deviations (degrees) of the prior's yaw, pitch and roll noise.
    seed : int
        The seed of the prior noise and the PSO.
    window_deg, reference_max_px, trim, distortion, cap_px, pso, focal_range
        :func:`real_photo_record`'s.
    score_of : callable, optional
        ``score_of(row) -> (H, W)`` the photo's DCSI for a manifest row (a namedtuple),
        for the thesis's fitness (search ``dcsi``); None: that search is left out.

    Returns
    -------
    pandas.DataFrame
        One row per photo with a GPS position, in manifest order: ``image_id``,
        ``dataset``, ``group`` ("" without a crossval record), then the columns of
        :func:`real_photo_record`, ``lat``, ``lon``, ``fov_deg``, ``alt_m`` (camera height,
        m), ``seconds_panorama``, ``truth_rows`` and ``detected_rows``; every ``*_rows``
        float32 (W,). The wall-clock columns come apart with :func:`real_timings`.

    Raises
    ------
    BadInputError
        Naming ``source`` when the manifest has no GPS column or no photo a GPS position;
        naming a photo whose DCSI is not of the manifest's size; naming a missing tile.
    """
    import logging

    import pandas as pd

    from skyline.errors import BadInputError
    from skyline.geoloc import search as geoloc
    from skyline.geoloc.dem import find_tiles, load_tiles

    log = logging.getLogger(__name__)
    for col in ("lat", "lon"):
        if col not in manifest.columns or manifest[col].isna().all():
            raise BadInputError(source, f"chapter 7 on real photos needs GPS column {col!r}")
    cv = crossval[(crossval["dataset"] == dataset) & (crossval["method"] == method)].set_index("image_id")
    sigma = np.asarray(prior_sigma_deg, np.float64)
    dems, panos, recs = {}, {}, []
    for k, row in enumerate(manifest.itertuples(index=False)):
        if not (np.isfinite(row.lat) and np.isfinite(row.lon)):
            log.warning("%s: no GPS position, skipped", row.image_id)
            continue
        focal = getattr(row, "focal_px", np.nan)
        fov = fov_from_focal(focal, row.width) if np.isfinite(focal) else float(row.fov_deg)
        f = 0.5 * row.width / np.tan(np.radians(fov) / 2.0)
        paths, missing = find_tiles(dem_dir, row.lat, row.lon, radius_m)
        t0 = time.perf_counter()
        key = tuple(sorted(str(x) for x in paths))
        if key not in dems:
            dems[key] = load_tiles(dem_dir, row.lat, row.lon, radius_m, missing=missing_tiles)
        dem = dems[key]
        n_az = azimuth_samples(f)
        pkey = (round(float(row.lat), 7), round(float(row.lon), 7), n_az)
        if pkey not in panos:
            z = geoloc.camera_height(dem, row.lat, row.lon, eye_height_m)
            panos[pkey] = (z, geoloc.camera_panorama(dem, row.lat, row.lon, z, radius_m=radius_m,
                                                     n_azimuths=n_az, refraction=refraction,
                                                     min_distance_m=min_distance_m))
        z, pano = panos[pkey]
        t_pano = time.perf_counter() - t0
        truth = _boundary_rows(row.gt_rows)
        known = row.image_id in cv.index
        # ch1-dev: the out-of-fold detections lie a median 0.50 px below the truth boundary
        # when left as first ground rows
        detected = (_boundary_rows(cv.loc[row.image_id, "rows"]) if known
                    else np.full(row.width, np.nan))
        noise = np.random.default_rng([int(seed), k]).normal(0.0, sigma)
        score = None
        if score_of is not None:
            score = score_of(row)
            if np.shape(score) != (row.height, row.width):
                raise BadInputError(row.path, f"image is {np.shape(score)}, the manifest says "
                                              f"{(row.height, row.width)}")
        rec = real_photo_record(pano, truth, detected, row.height, row.width, fov, noise,
                                window_deg=tuple(window_deg), reference_max_px=reference_max_px,
                                trim=trim, missing_tiles=tuple(missing), lat=row.lat, lon=row.lon,
                                radius_m=radius_m, distortion=bool(distortion), score=score,
                                pso=dict(pso or {}), seed=int(seed) * 100_003 + k, cap_px=cap_px,
                                focal_range=focal_range)
        rec.update(image_id=row.image_id, dataset=dataset,
                   group=str(cv.loc[row.image_id, "group"]) if known else "",
                   lat=float(row.lat), lon=float(row.lon), fov_deg=fov, alt_m=z,
                   seconds_panorama=t_pano, truth_rows=truth.astype(np.float32),
                   detected_rows=detected.astype(np.float32))
        recs.append(rec)
        log.info("%s: reference %.2f px (%s); full circle %.2f px to truth, errors %.2f deg; "
                 "window %.2f px, %.2f deg; DCSI window %.2f px, %.2f deg; panorama %.2f s, "
                 "searches %.2f / %.2f / %.2f s",
                 row.image_id, rec["ref_px"], rec["reason"] or "kept", rec["full_truth_px"],
                 rec["full_max_err"], rec["window_truth_px"], rec["window_max_err"],
                 rec.get("dcsi_truth_px", np.nan), rec.get("dcsi_max_err", np.nan), t_pano,
                 rec["full_seconds"], rec["window_seconds"], rec.get("dcsi_seconds", np.nan))
    if not recs:
        raise BadInputError(source, "no photo with a GPS position to localize")
    df = pd.DataFrame(recs)
    for c in [c for c in df.columns if c.endswith("_rows")]:
        df[c] = [np.asarray(v, np.float32) for v in df[c]]
    first = ["image_id", "dataset", "group"]
    df = df[first + [c for c in df.columns if c not in first]]
    log.info("%s: %d photos, %d references; full circle: median %.2f px to truth, %.0f %% within 6 px",
             dataset, len(df), int(df["reference"].sum()), float(df["full_truth_px"].median()),
             100 * float((df["full_truth_px"] <= 6).mean()))
    return df


def _no_result(rec, name, width):
    """The columns of a search that found nothing (no detected skyline)."""
    for k in ("yaw", "pitch", "roll"):
        rec[f"{name}_{k}_deg"] = np.nan
        rec[f"{name}_{k}_err"] = np.nan
    rec.update({f"{name}_px": np.nan, f"{name}_truth_px": np.nan, f"{name}_max_err": np.nan,
                f"{name}_k1": np.nan, f"{name}_focal_scale": np.nan, f"{name}_confidence": 0.0, f"{name}_seconds": 0.0,
                f"{name}_rows": np.full(width, np.nan, np.float32)})


def _search_columns(rec, name, orientation, rendered, reference, kept, truth_rows, detected_rows,
                    confidence, seconds, k1, focal_scale):
    """The columns of one search of :func:`real_photo_record` (``{name}_*``)."""
    err = _angle_err(orientation, reference)
    for k, key in enumerate(("yaw", "pitch", "roll")):
        rec[f"{name}_{key}_deg"] = float(orientation[k])
        rec[f"{name}_{key}_err"] = float(err[k]) if kept else np.nan
    rendered = np.asarray(rendered, np.float32)
    rec.update({f"{name}_px": _mean_abs(rendered, detected_rows),
                f"{name}_truth_px": _mean_abs(rendered, truth_rows),
                f"{name}_max_err": float(err.max()) if kept else np.nan,
                f"{name}_confidence": float(confidence), f"{name}_seconds": float(seconds),
                f"{name}_k1": float(k1), f"{name}_focal_scale": float(focal_scale),
                f"{name}_rows": rendered})


def real_timings(solutions):
    """Split the wall-clock columns off :func:`real_photo_record` rows: timings differ from
    run to run, results must not (:func:`skyline.data.io.write_timings`).

    Parameters
    ----------
    solutions : pandas.DataFrame
        Rows of :func:`real_photo_record` (or :func:`localize_real_photos`); not modified.

    Returns
    -------
    solutions : pandas.DataFrame
        Without ``seconds_panorama`` and every ``*_seconds`` column.
    timings : pandas.DataFrame
        Those columns keyed by ``image_id`` (and ``dataset`` when present); merge the two
        back on the keys for :func:`skyline.report.geoloc.real_tables`.
    """
    timing = [c for c in solutions.columns if c == "seconds_panorama" or c.endswith("_seconds")]
    keys = [c for c in ("image_id", "dataset") if c in solutions.columns]
    return solutions.drop(columns=timing), solutions[keys + timing].reset_index(drop=True)
