"""Camera orientation from a photo's skyline and a panorama of the terrain horizon (ours,
for photos without a compass: the yaw search covers the full circle).

1. :func:`coarse_orientations`: the photo's skyline, subsampled to ~128 columns, becomes
   (azimuth offset, elevation) pairs for each pitch of a coarse grid; for every yaw of a
   fine grid the panorama's elevation at those azimuths is compared with the photo's, the
   residual is fitted robustly by an offset (the pitch's fine part) and a slope (the
   roll), and the trimmed mean absolute residual is the cost (numba, about 10^5 yaw x
   pitch cells in a fraction of a second).
2. :func:`refine_orientation`: the best distinct yaw basins are polished by a pattern
   search on the exact projected skyline (eq. 7.2) minimizing
   :func:`skyline.geoloc.fitness.trimmed_distance`; :func:`refine_focal` also fits the
   focal length.
3. :func:`orient_to_skyline` runs both and returns a :class:`PhotoLocalization` with the
   eq. 7.3 distance and a confidence; with ``distortion`` it also fits a radial lens
   distortion (:func:`undistort_rows`, :func:`distort_rows`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from skyline.geoloc.camera import fov_from_focal
from skyline.geoloc.fitness import CAP_PX, TRIM, mean_row_distance, trimmed_distance
from skyline.geoloc.projection import ProfileProjector

__all__ = [
    "PhotoLocalization",
    "azimuth_samples",
    "coarse_orientations",
    "refine_orientation",
    "refine_focal",
    "orient_to_skyline",
    "DISTORTION_GRID",
    "undistort_rows",
    "distort_rows",
    "boundary_rows",
    "pixel_angles",
]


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
        return dict(
            image_id=self.image_id,
            yaw_deg=self.yaw_deg,
            pitch_deg=self.pitch_deg,
            roll_deg=self.roll_deg,
            rows=self.rows.astype(np.float32),
            rendered_rows=self.rendered_rows.astype(np.float32),
            distance_px=self.distance_px,
            confidence=self.confidence,
            seconds=self.seconds,
            trimmed_px=self.trimmed_px,
            coverage=self.coverage,
            fov_deg=self.fov_deg,
            alt_m=self.alt_m,
            k1=self.k1,
            focal_scale=self.focal_scale,
        )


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


# --------------------------------------------------------------------------- coarse search
@njit(cache=True, nogil=True)
def _select(a, m, k):
    """The ``k``-th smallest (0-based) of ``a[:m]``, by quickselect (Hoare's partition,
    the middle element as the pivot); reorders ``a[:m]``."""
    lo, hi = 0, m - 1
    while lo < hi:
        pivot = a[(lo + hi) // 2]
        i, j = lo, hi
        while i <= j:
            while a[i] < pivot:
                i += 1
            while a[j] > pivot:
                j -= 1
            if i <= j:
                a[i], a[j] = a[j], a[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            return a[k]
    return a[k]


@njit(cache=True, nogil=True, parallel=True)  # the yaws on every core, each its own scratch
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
    for t in prange(n_y):
        res = np.empty(k)
        xs = np.empty(k)
        absr = np.empty(k)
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
                # the k-th smallest by selection in the scratch, not a sorted copy: an
                # allocation and a sort per yaw were most of the sweep
                thr = _select(absr, m, max(int(math.ceil((1.0 - trim) * m)) - 1, 0))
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


def pixel_angles(cols, rows, height, width, fov_deg, pitch_deg=0.0):
    """Azimuth offset from the yaw and elevation (radians) of pixels seen by a camera of
    pitch ``pitch_deg`` and no roll (:mod:`skyline.geoloc.camera` conventions).

    Parameters
    ----------
    cols, rows : array_like
        Pixel positions (continuous; the image centre is ``((W - 1) / 2, (H - 1) / 2)``).
    height, width : int
        The image size.
    fov_deg : float
        Horizontal field of view.
    pitch_deg : float
        Camera pitch (up positive).

    Returns
    -------
    azimuth_offset, elevation : ndarray of float64
        Radians; the offset is clockwise from the camera's yaw.
    """
    f = 0.5 * width / math.tan(math.radians(fov_deg) / 2.0)
    cx, cy = (width - 1) / 2.0, (height - 1) / 2.0
    x = (np.asarray(cols, np.float64) - cx) / f
    y = (np.asarray(rows, np.float64) - cy) / f
    p = math.radians(pitch_deg)
    fwd = y * math.sin(p) + math.cos(p)  # horizontal component along the yaw
    up = math.sin(p) - y * math.cos(p)
    return np.arctan2(x, fwd), np.arctan2(up, np.hypot(x, fwd))


def coarse_orientations(
    pano,
    rows,
    height,
    width,
    fov_deg,
    yaw_range=None,
    pitch_range=(-30.0, 30.0),
    pitch_step_deg=4.0,
    yaw_step_deg=None,
    n_columns=96,
    trim=TRIM,
    max_roll_deg=10.0,
    keep=4,
    separation_deg=3.0,
    cap_px=None,
):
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
    sel = cols[
        np.unique(np.linspace(0, cols.size - 1, min(int(n_columns), cols.size)).round().astype(int))
    ]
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
        az_off, el = pixel_angles(sel, rows[sel], height, width, fov_deg, p)
        cost, off, slope = _coarse_kernel(
            prof,
            float(n_az),
            np.degrees(az_off) / step,
            el,
            yaws / step,
            float(trim),
            max_slope,
            max(8, sel.size // 2),
            float(cap_px) / f if cap_px else np.inf,
        )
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
        if all(
            abs(((y - yaws[u]) + 180.0) % 360.0 - 180.0 if circular else y - yaws[u])
            >= separation_deg
            for u in picked
        ):
            picked.append(t)
        if len(picked) >= keep:
            break
    cand = np.array(
        [[yaws[t] % 360.0 if circular else yaws[t], best_p[t], best_r[t]] for t in picked]
    )
    return cand.reshape(-1, 3), cost_px[picked]


# --------------------------------------------------------------------------- refinement
def refine_orientation(
    projector,
    rows,
    start,
    trim=TRIM,
    step=(0.4, 0.4, 1.2),
    bounds=None,
    min_step=(0.002, 0.002, 0.01),
    max_iterations=60,
    cap_px=None,
):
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
    offsets = np.stack(np.meshgrid(*([[-1.0, 0.0, 1.0]] * n), indexing="ij"), axis=-1).reshape(
        -1, n
    )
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


def refine_focal(
    projector,
    rows,
    start,
    focal_range=0.1,
    trim=TRIM,
    step=(0.1, 0.1, 0.3, 0.02),
    bounds=None,
    min_step=(0.002, 0.002, 0.01, 0.0002),
    max_iterations=60,
    cap_px=None,
):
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
        return trimmed_distance(projector.rows(pts[:, :3], pts[:, 3]), rows, trim, cap_px=cap_px)[0]

    x, d, n = _pattern_search(
        cost,
        np.r_[np.asarray(start, np.float64)[:3], 1.0],
        step,
        min_step,
        (lo, hi),
        max_iterations,
    )
    return x[:3], float(x[3]), d, n


def boundary_rows(rows):
    """A skyline in the ``gt_rows`` convention (the first ground row of each column, as
    the truth and every detector give it) as the continuous sky / ground boundary the
    rendered skyline is: half a row above.

    Parameters
    ----------
    rows : (W,) array_like
        First ground row per column, NaN where none.

    Returns
    -------
    (W,) float64 ndarray
    """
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
    gap = (
        np.interp(cols[inside], x[o][:-1], np.diff(x[o])) if o.size > 1 else np.zeros(inside.sum())
    )
    out[np.flatnonzero(inside)[gap > 3.0]] = np.nan
    return out


def orient_to_skyline(
    pano,
    rows,
    height,
    width,
    fov_deg,
    prior=None,
    window_deg=None,
    pitch_range=(-30.0, 30.0),
    max_roll_deg=10.0,
    trim=TRIM,
    keep=4,
    image_id="",
    distortion=False,
    cap_px=CAP_PX,
    focal_range=None,
):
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
        the stated one (1 without ``focal_range``); ``candidates`` the refined basins (yaw, pitch,
        roll, distance), best first.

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
        win = np.broadcast_to(
            np.asarray(window_deg if window_deg is not None else (15.0, 6.0, 6.0), np.float64), (3,)
        )
        bounds = (prior - win, prior + win)
        cand, costs = coarse_orientations(
            pano,
            rows,
            height,
            width,
            fov_deg,
            yaw_range=(prior[0] - win[0], prior[0] + win[0]),
            pitch_range=(prior[1] - win[1], prior[1] + win[1]),
            trim=trim,
            max_roll_deg=max(abs(prior[2]) + win[2], 1e-3),
            keep=keep,
            cap_px=cap_px,
        )
    else:
        bounds = (
            np.array([-np.inf, pitch_range[0], -max_roll_deg]),
            np.array([np.inf, pitch_range[1], max_roll_deg]),
        )
        cand, costs = coarse_orientations(
            pano,
            rows,
            height,
            width,
            fov_deg,
            pitch_range=pitch_range,
            trim=trim,
            max_roll_deg=max_roll_deg,
            keep=keep,
            cap_px=cap_px,
        )
    if cand.shape[0] == 0:
        raise ValueError(
            "the DEM renders no skyline where the photo has one (no terrain in view for any yaw)"
        )
    refined, evals = [], 0
    for c in cand:
        x, d, n = refine_orientation(proj, rows, c, trim=trim, bounds=bounds, cap_px=cap_px)
        refined.append((d, x))
        evals += n
    order = sorted(range(len(refined)), key=lambda i: refined[i][0])
    best_d, best_x = refined[order[0]]
    # the best other basin (refined candidates that fell into the best one do not count)
    others = [
        refined[i][0]
        for i in order[1:]
        if abs((refined[i][1][0] - best_x[0] + 180.0) % 360.0 - 180.0) >= 1.0
    ]
    second = others[0] if others else float("nan")
    best_x = best_x.copy()
    scale = 1.0
    if focal_range:
        x, sc, d, n = refine_focal(
            proj, rows, best_x, float(focal_range), trim=trim, bounds=bounds, cap_px=cap_px
        )
        evals += n
        if d < best_d - 1e-6:
            best_d, best_x, scale = d, x.copy(), sc
            fov_deg = fov_from_focal(scale * proj.f, width)
            proj = ProfileProjector(pano, height, width, fov_deg)
    k1 = 0.0
    if distortion:
        for k in DISTORTION_GRID:
            u = undistort_rows(rows, height, width, fov_deg, k)
            x, d, n = refine_orientation(
                proj, u, best_x, trim=trim, bounds=bounds, step=(0.1, 0.1, 0.3), cap_px=cap_px
            )
            evals += n
            if d < best_d - 1e-6:
                best_d, best_x, k1 = d, x.copy(), float(k)
    best_x[0] = best_x[0] % 360.0
    rendered = distort_rows(proj.rows(best_x[None])[0], height, width, fov_deg, k1).astype(
        np.float32
    )
    _, cov = trimmed_distance(rendered, rows, trim)
    cov = float(cov[0])
    if np.isfinite(second) and second > 0:
        uniq = float(np.clip(1.0 - best_d / second, 0.0, 1.0))
    else:
        uniq = 1.0 if np.isfinite(best_d) else 0.0
    table = np.array(
        [
            [refined[i][1][0] % 360.0, refined[i][1][1], refined[i][1][2], refined[i][0]]
            for i in order
        ]
    )
    return PhotoLocalization(
        yaw_deg=float(best_x[0]),
        pitch_deg=float(best_x[1]),
        roll_deg=float(best_x[2]),
        rows=rows.astype(np.float32),
        rendered_rows=rendered,
        distance_px=mean_row_distance(rendered, rows),
        trimmed_px=float(best_d),
        coverage=cov,
        confidence=uniq * min(cov, 1.0),
        second_px=float(second),
        seconds_search=time.perf_counter() - t0,
        n_evaluations=int(evals),
        fov_deg=float(fov_deg),
        image_id=str(image_id),
        candidates=table,
        k1=k1,
        focal_scale=float(scale),
    )
