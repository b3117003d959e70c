"""Visual geo-localization: camera orientation from a DCSI and a DEM (thesis chapter 7).

Given a photo's dense classification score image (DCSI, :mod:`skyline.edgeless.dcsi`), its GPS
position and field of view, and a rough orientation from the device's sensors, find
the yaw, pitch and roll at which the skyline rendered from the DEM lies on the photo's
high-scoring pixels, without extracting the skyline explicitly (section 7.1):

1. the panoramic horizon profile is rendered once from the camera position
   (:func:`camera_panorama`, :mod:`skyline.geoloc.panorama`);
2. every candidate orientation projects it into the image (eq. 7.2,
   :mod:`skyline.geoloc.projection`);
3. the candidate's fitness is the mean DCSI score along its rendered skyline (eq. 7.1,
   :func:`skyline_fitness`);
4. a particle swarm searches a window around the prior orientation (section 7.1.2,
   :mod:`skyline.geoloc.pso`), optionally seeded by a coarse yaw/pitch sweep and restarted
   (:func:`localize`).

Ours, for the failures the thesis names (7.2.3): a capped fitness (minus the capped
distance to the DCSI's own DP skyline, a column without DEM terrain counting the cap,
as :func:`skyline.geoloc.localize.trimmed_distance`) and :func:`localize_reaches`, which also
searches horizons marched only 20, 10 and 5 km far (haze hides far ridges, so the
photo's skyline is then a nearer one) and polishes the best on eq. 7.1.

Accuracy is measured by the mean absolute row distance between the rendered and the
true skyline (eq. 7.3, :func:`skyline.data.metrics.mean_abs_error`) and by the angle errors
(:func:`angle_errors`, Table 7.2).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from skyline.geoloc import panorama as render

from skyline.geoloc.camera import ANGLES, EYE_HEIGHT_M, REFRACTION, angle_errors
from skyline.edgeless.dcsi import score_to_cost
from skyline.geoloc.dem import DEM, degree_lengths, fill_voids, ground_height, local_dem, stitch
from skyline.dp import shortest_path
from skyline.geoloc.localize import CAP_PX, coarse_orientations, trimmed_distance
from skyline.geoloc.projection import ProfileProjector, pixel_rows, skyline_rows
from skyline.geoloc.pso import PSOResult, pso_maximize, window_bounds

__all__ = [
    "photo_panorama",
    "skyline_fitness",
    "orientation_fitness",
    "dcsi_skyline",
    "coarse_sweep",
    "Localization",
    "localize",
    "localize_reaches",
    "angle_errors",
    "camera_panorama",
    "camera_height",
    "native_patch",
    "prepared_dem",
    "gaussian_band_score",
    "experiment_record",
    "SCORES",
    "experiment_setup",
    "oracle_score",
    "localize_photo",
    "ANGLES",
]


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


def orientation_fitness(score, pano, fov_deg, variant="thesis", contrast_px=8.0,
                        cap_px=CAP_PX, detected=None):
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
    (:func:`skyline.geoloc.localize.trimmed_distance`). Eq. 7.1 lets a bright wrong segment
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
        raise ValueError(f"fitness variant must be 'thesis', 'contrast' or 'capped', got {variant!r}")
    score = np.ascontiguousarray(score, dtype=np.float64)
    h, w = score.shape
    proj = ProfileProjector(pano, h, w, fov_deg)
    if variant == "capped":
        if not cap_px or cap_px <= 0:
            raise ValueError(f"the capped fitness needs cap_px > 0, got {cap_px!r}")
        det = dcsi_skyline(score) if detected is None else np.asarray(detected, np.float64)
        cap = float(cap_px)

        def capped(orientations):
            d, _ = trimmed_distance(proj.rows(np.atleast_2d(orientations)), det, cap_px=cap,
                                    min_coverage=0.0)
            return -d

        return capped
    below = float(contrast_px) if variant == "contrast" else 0.0

    def fitness(orientations):
        return proj.fitness(np.atleast_2d(orientations), score, below)

    return fitness


def coarse_sweep(fitness, lower, upper, step_deg, roll=None, keep=8):
    """Grid search over yaw and pitch (roll fixed) to seed the swarm (ours, beside 7.1.2).

    Parameters
    ----------
    fitness : callable
        ``fitness(orientations (P, 3)) -> (P,)`` (:func:`orientation_fitness`).
    lower, upper : array_like (3,)
        The search window (degrees).
    step_deg : float
        Grid step in yaw and pitch (degrees, > 0).
    roll : float, optional
        The roll of the grid (default the window's centre).
    keep : int
        How many grid points to return.

    Returns
    -------
    points : ndarray of float64 (keep, 3)
        The best grid points, best first.
    n_evaluations : int
        Grid points evaluated.
    """
    lower = np.asarray(lower, dtype=np.float64)
    upper = np.asarray(upper, dtype=np.float64)
    step = float(step_deg)
    if step <= 0:
        raise ValueError(f"sweep step must be positive, got {step_deg}")
    yaws = np.arange(lower[0], upper[0] + 1e-9, step)
    pitches = np.arange(lower[1], upper[1] + 1e-9, step)
    roll = 0.5 * (lower[2] + upper[2]) if roll is None else float(roll)
    gy, gp = np.meshgrid(yaws, pitches, indexing="ij")
    grid = np.stack([gy.ravel(), gp.ravel(), np.full(gy.size, roll)], axis=1)
    f = np.concatenate([fitness(chunk) for chunk in np.array_split(grid, max(1, len(grid) // 256))])
    order = np.argsort(-f, kind="stable")[: int(keep)]
    return grid[order], len(grid)


@dataclass(frozen=True)
class Localization:
    """Result of :func:`localize` for one image.

    orientation : (3,) yaw, pitch, roll in degrees; fitness : eq. 7.1 at it;
    rows : float32 (W,) its rendered skyline; pso : the swarm's :class:`PSOResult`;
    n_evaluations : fitness evaluations including the sweep; seconds : wall time of the
    search (projection + scoring + swarm, not the panorama).
    """

    orientation: np.ndarray
    fitness: float
    rows: np.ndarray
    pso: PSOResult
    n_evaluations: int
    seconds: float


def localize(score, pano, fov_deg, prior, window_deg=(5.0, 5.0, 5.0), n_particles=30,
             n_iterations=100, inertia=0.7298, cognitive=1.49618, social=1.49618,
             max_velocity=0.2, restarts=1, sweep_step_deg=0.0, sweep_keep=8, patience=0,
             tol=0.0, seed=0, fitness="thesis", contrast_px=8.0, cap_px=CAP_PX):
    """Camera orientation maximizing the DCSI fitness (thesis 7.1: eqs. 7.1, 7.2, PSO).

    Parameters
    ----------
    score : (H, W) DCSI of the photo
    pano : :class:`skyline.geoloc.panorama.Panorama` from the camera position
    fov_deg : horizontal field of view
    prior : (3,) rough yaw, pitch, roll (degrees) from the device's sensors
    window_deg : half-widths of the search window around the prior (7.1.2)
    n_particles, n_iterations, inertia, cognitive, social, max_velocity, restarts, patience, tol
        The swarm's parameters (:func:`skyline.geoloc.pso.pso_maximize`).
    sweep_step_deg : > 0 seeds each swarm with the ``sweep_keep`` best points of a
        yaw/pitch grid of that step at the prior roll (:func:`coarse_sweep`); 0 = the
        thesis's purely random swarm
    seed : int
    fitness, contrast_px, cap_px : :func:`orientation_fitness` variant (``"thesis"`` =
        eq. 7.1). With ``"capped"`` (ours) the swarms are also seeded with the
        ``sweep_keep`` best yaw basins of the window under the same capped distance
        (:func:`skyline.geoloc.localize.coarse_orientations`, an offset + slope fit per yaw:
        a capped cost is flat beyond the cap, where a random swarm has no slope to follow)

    Returns
    -------
    Localization
    """
    t0 = time.perf_counter()
    prior = np.asarray(prior, dtype=np.float64).ravel()
    lower, upper = window_bounds(prior, window_deg)
    h, w = np.shape(score)
    detected = dcsi_skyline(score) if fitness == "capped" else None
    fit = orientation_fitness(score, pano, fov_deg, fitness, contrast_px, cap_px, detected)
    init, sweep_evals = None, 0
    if sweep_step_deg and sweep_step_deg > 0:
        init, sweep_evals = coarse_sweep(fit, lower, upper, sweep_step_deg,
                                         roll=prior[2], keep=sweep_keep)
    if fitness == "capped":
        basins, _ = coarse_orientations(
            pano, detected, h, w, fov_deg, yaw_range=(lower[0], upper[0]),
            pitch_range=(lower[1], upper[1]), keep=int(sweep_keep), cap_px=float(cap_px),
            max_roll_deg=max(abs(lower[2]), abs(upper[2]), 1e-3))
        basins = np.clip(basins, lower, upper)
        init = basins if init is None else np.concatenate([basins, init])[: int(n_particles)]
    res = pso_maximize(fit, lower, upper, n_particles=n_particles,
                       n_iterations=n_iterations, inertia=inertia, cognitive=cognitive,
                       social=social, max_velocity=max_velocity, restarts=restarts,
                       seed=seed, init=init, patience=patience, tol=tol)
    rows = skyline_rows(pano, res.x, h, w, fov_deg)
    return Localization(orientation=res.x.copy(), fitness=res.fitness, rows=rows, pso=res,
                        n_evaluations=res.n_evaluations + sweep_evals,
                        seconds=time.perf_counter() - t0)


def localize_reaches(score, panos, fov_deg, prior, fitness="capped", cap_px=CAP_PX,
                     polish_deg=None, **search):
    """Ours (thesis 7.2.3's failures): :func:`localize` against several horizons of one
    camera, the best kept; optionally polished on eq. 7.1.

    The photo's skyline is the horizon only as far as the air lets one see: in haze the
    far ridges fade and the skyline the DCSI finds is a nearer ridge, which a panorama
    of the full reach (the topmost silhouette) hides under the far one -- eq. 7.1 then
    fits the far horizon to the near ridge's columns at a wrong orientation. ``panos``
    are :class:`skyline.geoloc.panorama.Panorama` of the same camera marched to different
    farthest distances (:func:`camera_panorama` ``max_distance_m``); each is searched
    with ``fitness`` (default the capped distance to the DCSI's skyline, which scores
    every candidate horizon on the same columns, one without terrain counting the cap)
    and the highest fitness wins. ``polish_deg`` (half-widths) > 0: a second swarm on
    eq. 7.1 in that small window around the winner (the DCSI is sub-pixel where the DP
    skyline is whole pixels). ``search``: :func:`localize` keywords.

    Returns ``(Localization, index of the winning panorama)``; ``seconds`` and
    ``n_evaluations`` add up every search.

    Parameters
    ----------
    score : ndarray (H, W)
        The photo's DCSI.
    panos : sequence of skyline.geoloc.panorama.Panorama
        The same camera's horizons of different reaches, the full one first.
    fov_deg : float
        Horizontal field of view.
    prior : array_like (3,)
        Yaw, pitch, roll (degrees) of the window's centre.
    fitness : str
        The :func:`orientation_fitness` variant of the search.
    cap_px : float
        Its cap (pixels).
    polish_deg : array_like (3,), optional
        Half-widths of the polish window (degrees); None: no polish.
    **search
        :func:`localize` keywords.

    Returns
    -------
    localization : Localization
    index : int
        The winning panorama.
    """
    panos = list(panos)
    if not panos:
        raise ValueError("localize_reaches needs at least one panorama")
    runs = [localize(score, pano, fov_deg, prior, fitness=fitness, cap_px=cap_px, **search)
            for pano in panos]
    best = int(np.argmax([r.fitness for r in runs]))
    res = runs[best]
    seconds = sum(r.seconds for r in runs)
    evals = sum(r.n_evaluations for r in runs)
    if polish_deg is not None and np.any(np.asarray(polish_deg, np.float64) > 0):
        window = np.asarray(polish_deg, np.float64)
        # the polish stays inside the original search window
        lo, hi = window_bounds(np.asarray(prior, np.float64), search.get("window_deg", (5.0, 5.0, 5.0)))
        centre = np.clip(res.orientation, lo + window, hi - window)
        kw = {k: v for k, v in search.items() if k not in ("window_deg", "sweep_step_deg")}
        pol = localize(score, panos[best], fov_deg, centre, window_deg=tuple(window),
                       fitness="thesis", **kw)
        seconds += pol.seconds
        evals += pol.n_evaluations
        res = pol
    return Localization(orientation=res.orientation, fitness=res.fitness, rows=res.rows,
                        pso=res.pso, n_evaluations=int(evals), seconds=float(seconds)), best


def prepared_dem(dems):
    """One void-free DEM from the tiles covering a view (thesis 7.2.1: a mountain may span
    several DEM slices): :func:`skyline.geoloc.dem.stitch` then
    :func:`skyline.geoloc.dem.fill_voids`.

    Parameters
    ----------
    dems : iterable of skyline.geoloc.dem.DEM

    Returns
    -------
    skyline.geoloc.dem.DEM
    """
    dems = list(dems)
    d = stitch(dems) if len(dems) > 1 else dems[0]
    if d.has_voids:
        d = DEM(fill_voids(d.elevation), d.x0, d.y0, d.dx, d.dy, d.crs, d.source)
    return d


def native_patch(dem: DEM, lat, lon, radius_m):
    """The DEM's own grid around ``(lat, lon)`` as ``(elevation, transform)`` in an
    equirectangular metre frame (camera at the origin), without resampling.

    ``east = N cos(lat0) (lon - lon0)``, ``north = M (lat - lat0)`` (``M``, ``N`` the
    WGS84 radii of curvature at the camera) is an affine map of longitude and latitude,
    so a geographic grid stays a regular grid in it: only the window of half-width
    ``radius_m`` is cut out (a view, no copy). It is exact at the camera but bends
    bearings far from it (0.10 degree at 20 km, 0.42 degree at 80 km on diagonals at
    46.9 N): use it for speed on short reaches only; :func:`camera_panorama`'s default
    (``resample=True``, the tangent-plane frame of :mod:`skyline.geoloc.dem`) has true
    bearings. Projected DEMs (``crs == "projected"``) are cut the same way, with ``lat``
    / ``lon`` their northing / easting. Returns ``None`` when the window misses the DEM.

    Parameters
    ----------
    dem : skyline.geoloc.dem.DEM
    lat, lon : float
        The camera (degrees; northing / easting of a projected DEM).
    radius_m : float
        Half-width of the window (m).

    Returns
    -------
    (elevation, transform) or None
        The window (a view of ``dem.elevation``) and its ``(x0, dx, y0, dy)`` in metres.
    """
    if dem.crs == "EPSG:4326":
        sy, sx = degree_lengths(lat)
        x0, y0 = (dem.x0 - lon) * sx, (dem.y0 - lat) * sy
        dx, dy = dem.dx * sx, dem.dy * sy
    else:
        x0, y0, dx, dy = dem.x0 - lon, dem.y0 - lat, dem.dx, dem.dy
    h, w = dem.shape
    jc, ic = -x0 / dx, -y0 / dy
    rj, ri = radius_m / abs(dx) + 1, radius_m / abs(dy) + 1
    j0, j1 = max(0, int(np.floor(jc - rj))), min(w, int(np.ceil(jc + rj)) + 1)
    i0, i1 = max(0, int(np.floor(ic - ri))), min(h, int(np.ceil(ic + ri)) + 1)
    if j1 - j0 < 2 or i1 - i0 < 2:
        return None
    return dem.elevation[i0:i1, j0:j1], (x0 + j0 * dx, dx, y0 + i0 * dy, dy)


def camera_panorama(dem: DEM, lat, lon, alt_m, radius_m=40_000.0, n_azimuths=7200,
                    refraction=REFRACTION, spacing_m=None, interpolation="bilinear",
                    max_distance_m=None, resample=True, method="exact", min_distance_m=None):
    """Panoramic horizon profile seen from a GPS position (thesis 7.1.3).

    The restricted DEM patch ``P`` of 7.1.3 -- half-width ``radius_m`` around the camera
    in the tangent-plane frame of :mod:`skyline.geoloc.dem` (camera at the origin, true
    bearings) -- is marched (:func:`skyline.geoloc.panorama.panorama`) from height ``alt_m``
    (same datum as the DEM) from ``min_distance_m`` (default: from the eye; ~300 m
    ignores the one or two 90 m cells around a camera on a slope, which a coarse DEM
    puts too high and which then hide the view) up to ``max_distance_m`` (default: the
    patch's corners). Earth curvature and refraction: terrain at distance ``d`` drops
    by ``(1 - k) d^2 / (2 R)`` (:func:`skyline.geoloc.camera.curvature_drop`, ``k =
    refraction``, default 0.13). ``dem`` must be stitched and void-filled as needed
    (:func:`skyline.geoloc.dem.load_tiles`); NaN cells are no terrain. With ``resample``
    (default) the patch is :func:`skyline.geoloc.dem.local_dem` resampled at ``spacing_m`` --
    the surface the geoloc photos were rendered from, which matters next to a camera
    standing 1.7 m above it; otherwise the DEM's own grid (:func:`native_patch`:
    faster, but its bearings bend far from the camera). For a projected DEM pass the
    camera's northing / easting as ``lat`` / ``lon``.

    Parameters
    ----------
    dem : skyline.geoloc.dem.DEM
    lat, lon : float
        The camera (degrees).
    alt_m : float
        Its height (m, the DEM's datum).
    radius_m : float
        Half-width of the patch (m).
    n_azimuths : int
        Profile samples over the circle.
    refraction : float
        Refraction coefficient.
    spacing_m : float, optional
        Cell size of the resampled patch (m).
    interpolation : {"bilinear", "triangle"}
        The terrain surface between grid nodes.
    max_distance_m, min_distance_m : float, optional
        Farthest and nearest terrain marched (m).
    resample : bool
        Resample onto the tangent-plane grid (true bearings), else :func:`native_patch`.
    method : str
        The :func:`skyline.geoloc.panorama.panorama` engine.

    Returns
    -------
    skyline.geoloc.panorama.Panorama
    """
    patch = None if resample else native_patch(dem, lat, lon, radius_m)
    if patch is None:
        ldem = local_dem(dem, lat, lon, radius_m=radius_m, spacing_m=spacing_m, fill=False)
        patch = render.grid_of(ldem)
    elevation, transform = patch
    return render.panorama(elevation, transform, (0.0, 0.0, float(alt_m)),
                           n_azimuths=n_azimuths, max_distance=max_distance_m,
                           refraction=refraction, interpolation=interpolation,
                           method=method, min_distance=min_distance_m)


def camera_height(dem: DEM, lat, lon, eye_height_m=EYE_HEIGHT_M):
    """Camera height above the DEM datum: the DEM's height at the GPS position plus the eye
    height (CH1 and most phone photos give no usable altitude).

    Parameters
    ----------
    dem : skyline.geoloc.dem.DEM
    lat, lon : float
        The GPS position (degrees).
    eye_height_m : float
        Above the ground (m, default :data:`skyline.geoloc.camera.EYE_HEIGHT_M`).

    Returns
    -------
    float
        Metres.
    """
    return ground_height(dem, lat, lon) + float(eye_height_m)


def photo_panorama(row, dem: DEM, refraction=REFRACTION, **kwargs):
    """:func:`camera_panorama` at a manifest row's GPS position.

    The row's own ``refraction`` (synthetic scenes record the one they were rendered with)
    wins over ``refraction`` when it is finite.

    Parameters
    ----------
    row : namedtuple
        A manifest row with ``lat``, ``lon``, ``alt_m`` (and optionally ``refraction``).
    dem : skyline.geoloc.dem.DEM
    refraction : float
    **kwargs
        :func:`camera_panorama` keywords.

    Returns
    -------
    skyline.geoloc.panorama.Panorama
    """
    own = getattr(row, "refraction", None)
    if own is not None and np.isfinite(own):
        refraction = own
    return camera_panorama(dem, row.lat, row.lon, row.alt_m, refraction=float(refraction), **kwargs)


def gaussian_band_score(gt_rows, height, sigma=2.0):
    """A synthetic score map: a Gaussian band around a skyline, to develop and test the
    search without a classifier (and the "oracle" score of the experiment).

    Parameters
    ----------
    gt_rows : array_like (W,)
        The skyline rows (NaN = none).
    height : int
        Rows of the map.
    sigma : float
        The band's standard deviation (rows).

    Returns
    -------
    ndarray of float64 (height, W)
        In [0, 1]; columns without a skyline score 0.
    """
    g = np.asarray(gt_rows, dtype=np.float64)
    i = np.arange(int(height), dtype=np.float64)[:, None]
    s = np.exp(-0.5 * ((i - g[None, :]) / float(sigma)) ** 2)
    return np.where(np.isfinite(g)[None, :], s, 0.0)


# --------------------------------------------------------------------------- experiment
def experiment_record(score, pano, fov_deg, prior, truth, gt_rows, seed=0, **search):
    """Localize one image and measure it against its true pose (thesis 7.2.2).

    ``search`` holds the :func:`localize` keywords; ``pano`` a list of panoramas (ours):
    :func:`localize_reaches` over them (``search`` then also takes its ``fitness``,
    ``cap_px``, ``polish_deg``), ``pixel_error``, ``rows`` and ``render_floor_px`` from
    the first (the full reach) at the estimate and the truth, ``reach_index`` the winner. Returns a flat dict: the estimated,
    true and prior angles (``yaw_deg`` ... ``prior_roll_deg``), their absolute errors
    (``yaw_err`` ...), ``pixel_error`` (eq. 7.3 between the PSO skyline, as pixels
    like the truth: :func:`skyline.geoloc.projection.pixel_rows`, and ``gt_rows``; columns
    where either has no skyline are left out), ``render_floor_px`` (eq. 7.3 for the
    skyline rendered at the *true*
    orientation: what the renderer alone contributes), ``fitness`` and
    ``fitness_truth`` (eq. 7.1 at the estimate and at the truth: an estimate that beats
    the truth is a failure of the score map, not of the search), ``seconds``,
    ``n_evaluations``, ``rows`` and the convergence history (``history_fitness``,
    ``history_yaw`` ...).

    Parameters
    ----------
    score : ndarray (H, W)
        The image's score map.
    pano : Panorama or list of Panorama
        From the camera's position (a list: several reaches, the full one first).
    fov_deg : float
        Horizontal field of view.
    prior, truth : array_like (3,)
        Prior and true yaw, pitch, roll (degrees).
    gt_rows : array_like (W,)
        The true skyline as first terrain rows.
    seed : int
        The swarm's seed.
    **search
        :func:`localize` (or :func:`localize_reaches`) keywords.

    Returns
    -------
    dict
        The flat record described above.
    """
    from skyline.data.metrics import mean_abs_error

    score = np.asarray(score, dtype=np.float64)
    h, w = score.shape
    truth = np.asarray(truth, dtype=np.float64)
    prior = np.asarray(prior, dtype=np.float64)
    reach = None
    if isinstance(pano, (list, tuple)):
        res, reach = localize_reaches(score, pano, fov_deg, prior, seed=seed, **search)
        floor_pano, pano = pano[0], pano[reach]
        polished = search.get("polish_deg") is not None
        search = {**search, "fitness": "thesis" if polished else search.get("fitness", "capped")}
    else:
        res = localize(score, pano, fov_deg, prior, seed=seed, **search)
        floor_pano = pano
    err = angle_errors(res.orientation, truth)
    if floor_pano is not pano:
        # eq. 7.3 of the full reach's skyline at the estimate, as for a single panorama
        res = Localization(orientation=res.orientation, fitness=res.fitness,
                           rows=skyline_rows(floor_pano, res.orientation, h, w, fov_deg),
                           pso=res.pso, n_evaluations=res.n_evaluations, seconds=res.seconds)
    true_rows = skyline_rows(floor_pano, truth, h, w, fov_deg)
    rec = {}
    for k, name in enumerate(ANGLES):
        rec[f"{name}_deg"] = float(res.orientation[k])
        rec[f"true_{name}_deg"] = float(truth[k])
        rec[f"prior_{name}_deg"] = float(prior[k])
        rec[f"{name}_err"] = float(err[k])
    prior_err = angle_errors(prior, truth)
    rec.update(
        max_err=float(err.max()),
        prior_max_err=float(prior_err.max()),
        pixel_error=mean_abs_error(pixel_rows(res.rows, h), gt_rows),
        render_floor_px=mean_abs_error(pixel_rows(true_rows, h), gt_rows),
        fitness=float(res.fitness),
        fitness_truth=float(orientation_fitness(score, pano, fov_deg, search.get("fitness", "thesis"),
                                                search.get("contrast_px", 8.0),
                                                search.get("cap_px", CAP_PX))(truth[None])[0]),
        seconds=float(res.seconds),
        n_evaluations=int(res.n_evaluations),
        reach_index=int(reach) if reach is not None else 0,
        rows=res.rows.astype(np.float32),
        history_fitness=res.pso.history_fitness.astype(np.float64),
        history_yaw=res.pso.history_x[:, 0].astype(np.float64),
        history_pitch=res.pso.history_x[:, 1].astype(np.float64),
        history_roll=res.pso.history_x[:, 2].astype(np.float64),
    )
    return rec


#: The score maps of the experiment: eq. 7.1 on the DCSI (the thesis), on the DCSI's
#: contrast across the skyline, the capped distance over several reaches (ours) and a
#: band around the true skyline (isolates the search from the classifier).
SCORES = ("dcsi", "dcsi_contrast", "dcsi_reaches", "oracle")


def experiment_setup(score, model, window_deg, pso, contrast_px, max_distance_m, reaches):
    """The method name, the search keywords and the horizon reaches of one score map of
    the geo-localization experiment (thesis 7.2.2; ours where named).

    Parameters
    ----------
    score : str
        One of :data:`SCORES`.
    model : str
        The patch classifier of the DCSI (``"svm"`` / ``"cnn"``).
    window_deg : sequence of float
        The search window around the prior (yaw, pitch, roll; 7.1.2).
    pso : dict
        The :func:`localize` keywords of the swarm (``n_particles``, ``n_iterations`` ...).
    contrast_px : float
        The contrast band of ``"dcsi_contrast"`` (:func:`orientation_fitness`).
    max_distance_m : float
        The reach of the rendered horizon (7.1.3).
    reaches : dict
        ``max_distance_m`` (the shorter reaches searched by ``"dcsi_reaches"``; longer ones
        are dropped), ``cap_px`` and ``polish_deg`` (:func:`localize_reaches`).

    Returns
    -------
    method : str
        The method name of the results (``"<model>-dcsi"``, ``"<model>-dcsi-contrast"``,
        ``"<model>-dcsi-reaches"``, ``"oracle"``).
    search : dict
        The keywords of :func:`experiment_record`.
    reach_m : list of float
        The horizons' reaches, the full one first.
    """
    if score not in SCORES:
        raise ValueError(f"unknown geo-localization score {score!r}; choose one of {list(SCORES)}")
    method = {"dcsi": f"{model}-dcsi", "dcsi_contrast": f"{model}-dcsi-contrast",
              "dcsi_reaches": f"{model}-dcsi-reaches", "oracle": "oracle"}[score]
    search = dict(window_deg=tuple(window_deg), **pso)
    if score == "dcsi_contrast":
        search.update(fitness="contrast", contrast_px=float(contrast_px))
    reach_m = [float(max_distance_m)]
    if score == "dcsi_reaches":
        reach_m += [float(r) for r in reaches["max_distance_m"] if float(r) < float(max_distance_m)]
        polish = reaches["polish_deg"]
        search.update(fitness="capped", cap_px=float(reaches["cap_px"]),
                      polish_deg=tuple(polish) if polish is not None else None)
    return method, search, reach_m


def oracle_score(gt_rows, height, sigma):
    """The oracle score map of the experiment: :func:`gaussian_band_score` around the true
    skyline, which isolates the search (7.1.2) from the classifier.

    Parameters
    ----------
    gt_rows : array of float (W,)
        The first terrain row per column (NaN where none).
    height : int
    sigma : float
        The band's width in rows.

    Returns
    -------
    ndarray of float64 (height, W)
        Centred half a row above ``gt_rows``: the first terrain rows lie below the
        continuous skyline.
    """
    return gaussian_band_score(np.asarray(gt_rows) - 0.5, height, sigma)


def localize_photo(row, score, dem, reach_m, search, seed=0, several=False, **panorama):
    """One photo of the experiment: its panoramas rendered from the DEM (7.1.3), then
    :func:`experiment_record` (7.2.2).

    Parameters
    ----------
    row : namedtuple
        A manifest row (``lat``, ``lon``, ``alt_m``, ``fov_deg``, ``yaw_deg`` /
        ``pitch_deg`` / ``roll_deg``, ``prior_*_deg``, ``gt_rows``; ``refraction`` if
        recorded, :func:`photo_panorama`).
    score : ndarray (H, W)
        Its score map.
    dem : DEM
        The void-free DEM around it (:func:`prepared_dem`).
    reach_m : list of float
        The horizons' reaches (:func:`experiment_setup`).
    search : dict
        The keywords of :func:`experiment_record`.
    seed : int
        The swarm's seed.
    several : bool
        Search every reach (:func:`localize_reaches`) rather than the first only.
    **panorama
        The keywords of :func:`camera_panorama` (``refraction``, ``radius_m``,
        ``n_azimuths``, ``interpolation``, ``resample``).

    Returns
    -------
    dict
        :func:`experiment_record`'s, and ``seconds_panorama`` (wall clock of the
        rendering; not a result).
    """
    t0 = time.perf_counter()
    panos = [photo_panorama(row, dem, max_distance_m=reach, **panorama) for reach in reach_m]
    t_pano = time.perf_counter() - t0
    truth = (row.yaw_deg, row.pitch_deg, row.roll_deg)
    prior = (row.prior_yaw_deg, row.prior_pitch_deg, row.prior_roll_deg)
    rec = experiment_record(score, panos if several else panos[0], row.fov_deg, prior, truth, row.gt_rows,
                            seed=seed, **search)
    rec["seconds_panorama"] = t_pano
    return rec
