"""The experiment loops of thesis chapter 7: orientation by PSO on the synthetic data set
(Tables 7.1, 7.2, the search ablation) and on real photos with GPS (ours).

The library's pieces are in :mod:`skyline.geoloc`; this module runs them over a data set
the way the workflow's rules ``geoloc_localize``, ``geoloc_ablation`` and ``geoloc_real``
do, and returns the records the report's tables are built from
(:mod:`skyline.experiments.report.geoloc`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from skyline.geoloc.camera import ANGLES, EYE_HEIGHT_M, REFRACTION, angle_errors, fov_from_focal
from skyline.geoloc.fitness import CAP_PX, TRIM, mean_row_distance, orientation_fitness
from skyline.geoloc.localize import MIN_DISTANCE_M, RADIUS_M
from skyline.geoloc.orient import azimuth_samples, boundary_rows, orient_to_skyline
from skyline.geoloc.panorama import camera_height, camera_panorama, photo_panorama
from skyline.geoloc.projection import pixel_rows, skyline_rows
from skyline.geoloc.search import Localization, pso_orientation, pso_orientation_reaches

__all__ = [
    "SCORES",
    "gaussian_band_score",
    "oracle_score",
    "experiment_setup",
    "experiment_record",
    "localize_photo",
    "real_photo_record",
    "localize_real_photos",
    "real_timings",
]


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

    ``search`` holds the :func:`skyline.geoloc.search.pso_orientation` keywords; ``pano`` a list of
    panoramas (ours): :func:`skyline.geoloc.search.pso_orientation_reaches` over them (``search``
    then also takes its ``fitness``, ``cap_px``, ``polish_deg``), ``pixel_error``, ``rows`` and
    ``render_floor_px`` from the first (the full reach) at the estimate and the truth,
    ``reach_index`` the winner. Returns a flat dict: the estimated, true and prior angles
    (``yaw_deg`` ... ``prior_roll_deg``), their absolute errors (``yaw_err`` ...), ``pixel_error``
    (eq. 7.3 between the PSO skyline, as pixels like the truth:
    :func:`skyline.geoloc.projection.pixel_rows`, and ``gt_rows``; columns where either has no
    skyline are left out), ``render_floor_px`` (eq. 7.3 for the skyline rendered at the *true*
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
        :func:`skyline.geoloc.search.pso_orientation` (or
        :func:`skyline.geoloc.search.pso_orientation_reaches`) keywords.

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
        res, reach = pso_orientation_reaches(score, pano, fov_deg, prior, seed=seed, **search)
        floor_pano, pano = pano[0], pano[reach]
        polished = search.get("polish_deg") is not None
        search = {**search, "fitness": "thesis" if polished else search.get("fitness", "capped")}
    else:
        res = pso_orientation(score, pano, fov_deg, prior, seed=seed, **search)
        floor_pano = pano
    err = angle_errors(res.orientation, truth)
    if floor_pano is not pano:
        # eq. 7.3 of the full reach's skyline at the estimate, as for a single panorama
        res = Localization(
            orientation=res.orientation,
            fitness=res.fitness,
            rows=skyline_rows(floor_pano, res.orientation, h, w, fov_deg),
            pso=res.pso,
            n_evaluations=res.n_evaluations,
            seconds=res.seconds,
        )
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
        fitness_truth=float(
            orientation_fitness(
                score,
                pano,
                fov_deg,
                search.get("fitness", "thesis"),
                search.get("contrast_px", 8.0),
                search.get("cap_px", CAP_PX),
            )(truth[None])[0]
        ),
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
        The :func:`skyline.geoloc.search.pso_orientation` keywords of the swarm (``n_particles``,
        ``n_iterations`` ...).
    contrast_px : float
        The contrast band of ``"dcsi_contrast"`` (:func:`orientation_fitness`).
    max_distance_m : float
        The reach of the rendered horizon (7.1.3).
    reaches : dict
        ``max_distance_m`` (the shorter reaches searched by ``"dcsi_reaches"``; longer ones
        are dropped), ``cap_px`` and ``polish_deg``
        (:func:`skyline.geoloc.search.pso_orientation_reaches`).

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
    method = {
        "dcsi": f"{model}-dcsi",
        "dcsi_contrast": f"{model}-dcsi-contrast",
        "dcsi_reaches": f"{model}-dcsi-reaches",
        "oracle": "oracle",
    }[score]
    search = dict(window_deg=tuple(window_deg), **pso)
    if score == "dcsi_contrast":
        search.update(fitness="contrast", contrast_px=float(contrast_px))
    reach_m = [float(max_distance_m)]
    if score == "dcsi_reaches":
        reach_m += [float(r) for r in reaches["max_distance_m"] if float(r) < float(max_distance_m)]
        polish = reaches["polish_deg"]
        search.update(
            fitness="capped",
            cap_px=float(reaches["cap_px"]),
            polish_deg=tuple(polish) if polish is not None else None,
        )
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
        Search every reach (:func:`skyline.geoloc.search.pso_orientation_reaches`) rather than the
        first only.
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
    rec = experiment_record(
        score,
        panos if several else panos[0],
        row.fov_deg,
        prior,
        truth,
        row.gt_rows,
        seed=seed,
        **search,
    )
    rec["seconds_panorama"] = t_pano
    return rec


# --------------------------------------------------------------------------- chapter 7 on real
# photos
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
    d, a = np.meshgrid(
        np.arange(step_m, radius_m + 1.0, step_m), np.asarray(azimuths_deg, np.float64)
    )
    lo, la, _ = geod().fwd(np.full(d.shape, float(lon)), np.full(d.shape, float(lat)), a, d)
    return any(tile_name(x, y) in names for x, y in zip(np.ravel(la), np.ravel(lo)))


def real_photo_record(
    pano,
    truth_rows,
    detected_rows,
    height,
    width,
    fov_deg,
    prior_noise,
    window_deg=(15.0, 6.0, 6.0),
    reference_max_px=3.0,
    trim=TRIM,
    missing_tiles=(),
    lat=None,
    lon=None,
    radius_m=RADIUS_M,
    distortion=False,
    score=None,
    pso=None,
    seed=0,
    cap_px=CAP_PX,
    focal_range=None,
):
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
       eq. 7.1 in the same window around the same prior
       (:func:`skyline.geoloc.search.pso_orientation` with the ``pso`` keywords and ``seed``):
       search ``dcsi``.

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
        :func:`skyline.geoloc.search.pso_orientation` keywords.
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
    ref = orient_to_skyline(
        pano,
        truth_rows,
        height,
        width,
        fov_deg,
        trim=trim,
        distortion=distortion,
        cap_px=None,
        focal_range=focal_range,
    )
    near = float(np.nan)
    az = ref.yaw_deg + np.degrees(
        np.arctan(
            (np.arange(width) - (width - 1) / 2.0)
            / (0.5 * width / math.tan(math.radians(fov_deg) / 2.0))
        )
    )
    idx = (
        np.round(np.mod(az, 360.0) / (360.0 / pano.azimuth_deg.size)).astype(int)
        % pano.azimuth_deg.size
    )
    dist = pano.distance_m[idx]
    if np.isfinite(dist).any():
        near = float(np.nanmedian(dist))
    reason = ""
    if not (ref.trimmed_px <= reference_max_px and ref.coverage >= 0.8):
        if (
            missing_tiles
            and lat is not None
            and _view_crosses(lat, lon, az[::16], radius_m, missing_tiles)
        ):
            reason = "terrain outside the tiles"
        elif ref.coverage < 0.8:
            reason = "no terrain in view"
        elif np.isfinite(near) and near < 3000.0:
            reason = "near terrain: DEM too coarse"
        else:
            reason = "skyline unlike the DEM"
    kept = reason == ""
    rec.update(
        ref_yaw_deg=ref.yaw_deg,
        ref_pitch_deg=ref.pitch_deg,
        ref_roll_deg=ref.roll_deg,
        ref_px=ref.trimmed_px,
        ref_mean_px=ref.distance_px,
        ref_coverage=ref.coverage,
        ref_confidence=ref.confidence,
        ref_seconds=ref.seconds_search,
        ref_k1=ref.k1,
        horizon_distance_m=near,
        reference=kept,
        reason=reason,
        missing_tiles=";".join(missing_tiles),
        ref_rows=ref.rendered_rows,
        ref_focal_scale=ref.focal_scale,
    )
    detected = int(np.isfinite(detected_rows).sum()) >= 8
    rec["detected"] = detected
    prior = ref.orientation + np.asarray(prior_noise, np.float64)
    rec.update(
        prior_yaw_deg=float(prior[0]),
        prior_pitch_deg=float(prior[1]),
        prior_roll_deg=float(prior[2]),
    )
    for name, kw in (("full", {}), ("window", dict(prior=prior, window_deg=window_deg))):
        if detected:
            try:
                res = orient_to_skyline(
                    pano,
                    detected_rows,
                    height,
                    width,
                    fov_deg,
                    trim=trim,
                    distortion=distortion,
                    cap_px=cap_px,
                    focal_range=focal_range,
                    **kw,
                )
            except ValueError:
                res = None
        else:
            res = None
        if res is None:
            _no_result(rec, name, width)
            continue
        _search_columns(
            rec,
            name,
            res.orientation,
            res.rendered_rows,
            ref.orientation,
            kept,
            truth_rows,
            detected_rows,
            res.confidence,
            res.seconds_search,
            res.k1,
            res.focal_scale,
        )
    if score is not None:
        sol = pso_orientation(
            np.asarray(score, np.float64),
            pano,
            fov_deg,
            prior,
            seed=int(seed),
            **{"window_deg": window_deg, **(pso or {})},
        )
        _search_columns(
            rec,
            "dcsi",
            sol.orientation,
            sol.rows,
            ref.orientation,
            kept,
            truth_rows,
            detected_rows,
            float(sol.fitness),
            sol.seconds,
            0.0,
            1.0,
        )
    return rec


def localize_real_photos(
    manifest,
    crossval,
    method,
    dem_dir,
    *,
    dataset="",
    source="manifest",
    radius_m=RADIUS_M,
    missing_tiles="error",
    eye_height_m=EYE_HEIGHT_M,
    refraction=REFRACTION,
    min_distance_m=MIN_DISTANCE_M,
    prior_sigma_deg=(0.0, 0.0, 0.0),
    seed=0,
    window_deg=(15.0, 6.0, 6.0),
    reference_max_px=3.0,
    trim=TRIM,
    distortion=False,
    cap_px=CAP_PX,
    score_of=None,
    pso=None,
    focal_range=None,
):
    """Chapter 7 on the real photos of a data set with GPS and focal length (thesis 7.2):
    :func:`real_photo_record` of every photo against the DEM tiles of ``dem_dir``.

    Per photo: the field of view from ``focal_px`` (else ``fov_deg``), the tiles of its
    reach (:func:`skyline.geoloc.dem.load_tiles`, read once per set of tiles), the
    camera ``eye_height_m`` above the DEM and its panorama
    (:func:`skyline.geoloc.panorama.camera_panorama`, one sample per image pixel of
    azimuth: :func:`azimuth_samples`; rendered once per position), the truth skyline
    as the continuous boundary (first ground row - 0.5), the photo's detected skyline
    from ``crossval`` (the detector's rows, in the ``gt_rows`` convention, likewise - 0.5; out of
    fold, so no photo is localized by a detector trained on it; all NaN when the photo has no record
    there) and the sensor noise of the prior, ``normal(0, prior_sigma_deg)`` drawn from
    ``default_rng([seed, k])`` for the photo's manifest position ``k``; the PSO's seed is ``seed *
    100003 + k``. Photos without a GPS position are skipped (logged). Deterministic: same inputs,
    same rows.

    Parameters
    ----------
    manifest : pandas.DataFrame
        The data set's manifest (:func:`skyline.data.io.read_manifest`): ``image_id``,
        ``path``, ``height``, ``width``, ``gt_rows``, ``lat`` / ``lon`` (degrees WGS84),
        ``focal_px`` (pixels) or ``fov_deg`` (degrees).
    crossval : pandas.DataFrame
        Records of :func:`skyline.experiments.crossval.context_crossval`: ``dataset``, ``method``,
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
    from skyline.geoloc.dem import find_tiles, load_tiles

    log = logging.getLogger(__name__)
    for col in ("lat", "lon"):
        if col not in manifest.columns or manifest[col].isna().all():
            raise BadInputError(source, f"chapter 7 on real photos needs GPS column {col!r}")
    cv = crossval[(crossval["dataset"] == dataset) & (crossval["method"] == method)].set_index(
        "image_id"
    )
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
            z = camera_height(dem, row.lat, row.lon, eye_height_m)
            panos[pkey] = (
                z,
                camera_panorama(
                    dem,
                    row.lat,
                    row.lon,
                    z,
                    radius_m=radius_m,
                    n_azimuths=n_az,
                    refraction=refraction,
                    min_distance_m=min_distance_m,
                ),
            )
        z, pano = panos[pkey]
        t_pano = time.perf_counter() - t0
        truth = boundary_rows(row.gt_rows)
        known = row.image_id in cv.index
        # ch1-dev: the out-of-fold detections lie a median 0.50 px below the truth boundary
        # when left as first ground rows
        detected = (
            boundary_rows(cv.loc[row.image_id, "rows"]) if known else np.full(row.width, np.nan)
        )
        noise = np.random.default_rng([int(seed), k]).normal(0.0, sigma)
        score = None
        if score_of is not None:
            score = score_of(row)
            if np.shape(score) != (row.height, row.width):
                raise BadInputError(
                    row.path,
                    f"image is {np.shape(score)}, the manifest says {(row.height, row.width)}",
                )
        rec = real_photo_record(
            pano,
            truth,
            detected,
            row.height,
            row.width,
            fov,
            noise,
            window_deg=tuple(window_deg),
            reference_max_px=reference_max_px,
            trim=trim,
            missing_tiles=tuple(missing),
            lat=row.lat,
            lon=row.lon,
            radius_m=radius_m,
            distortion=bool(distortion),
            score=score,
            pso=dict(pso or {}),
            seed=int(seed) * 100_003 + k,
            cap_px=cap_px,
            focal_range=focal_range,
        )
        rec.update(
            image_id=row.image_id,
            dataset=dataset,
            group=str(cv.loc[row.image_id, "group"]) if known else "",
            lat=float(row.lat),
            lon=float(row.lon),
            fov_deg=fov,
            alt_m=z,
            seconds_panorama=t_pano,
            truth_rows=truth.astype(np.float32),
            detected_rows=detected.astype(np.float32),
        )
        recs.append(rec)
        log.info(
            "%s: reference %.2f px (%s); full circle %.2f px to truth, errors %.2f deg; "
            "window %.2f px, %.2f deg; DCSI window %.2f px, %.2f deg; panorama %.2f s, "
            "searches %.2f / %.2f / %.2f s",
            row.image_id,
            rec["ref_px"],
            rec["reason"] or "kept",
            rec["full_truth_px"],
            rec["full_max_err"],
            rec["window_truth_px"],
            rec["window_max_err"],
            rec.get("dcsi_truth_px", np.nan),
            rec.get("dcsi_max_err", np.nan),
            t_pano,
            rec["full_seconds"],
            rec["window_seconds"],
            rec.get("dcsi_seconds", np.nan),
        )
    if not recs:
        raise BadInputError(source, "no photo with a GPS position to localize")
    df = pd.DataFrame(recs)
    for c in [c for c in df.columns if c.endswith("_rows")]:
        df[c] = [np.asarray(v, np.float32) for v in df[c]]
    first = ["image_id", "dataset", "group"]
    df = df[first + [c for c in df.columns if c not in first]]
    log.info(
        "%s: %d photos, %d references; full circle: median %.2f px to truth, %.0f %% within 6 px",
        dataset,
        len(df),
        int(df["reference"].sum()),
        float(df["full_truth_px"].median()),
        100 * float((df["full_truth_px"] <= 6).mean()),
    )
    return df


def _no_result(rec, name, width):
    """The columns of a search that found nothing (no detected skyline)."""
    for k in ("yaw", "pitch", "roll"):
        rec[f"{name}_{k}_deg"] = np.nan
        rec[f"{name}_{k}_err"] = np.nan
    rec.update(
        {
            f"{name}_px": np.nan,
            f"{name}_truth_px": np.nan,
            f"{name}_max_err": np.nan,
            f"{name}_k1": np.nan,
            f"{name}_focal_scale": np.nan,
            f"{name}_confidence": 0.0,
            f"{name}_seconds": 0.0,
            f"{name}_rows": np.full(width, np.nan, np.float32),
        }
    )


def _search_columns(
    rec,
    name,
    orientation,
    rendered,
    reference,
    kept,
    truth_rows,
    detected_rows,
    confidence,
    seconds,
    k1,
    focal_scale,
):
    """The columns of one search of :func:`real_photo_record` (``{name}_*``)."""
    err = _angle_err(orientation, reference)
    for k, key in enumerate(("yaw", "pitch", "roll")):
        rec[f"{name}_{key}_deg"] = float(orientation[k])
        rec[f"{name}_{key}_err"] = float(err[k]) if kept else np.nan
    rendered = np.asarray(rendered, np.float32)
    rec.update(
        {
            f"{name}_px": mean_row_distance(rendered, detected_rows),
            f"{name}_truth_px": mean_row_distance(rendered, truth_rows),
            f"{name}_max_err": float(err.max()) if kept else np.nan,
            f"{name}_confidence": float(confidence),
            f"{name}_seconds": float(seconds),
            f"{name}_k1": float(k1),
            f"{name}_focal_scale": float(focal_scale),
            f"{name}_rows": rendered,
        }
    )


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
        back on the keys for :func:`skyline.experiments.report.geoloc.real_tables`.
    """
    timing = [c for c in solutions.columns if c == "seconds_panorama" or c.endswith("_seconds")]
    keys = [c for c in ("image_id", "dataset") if c in solutions.columns]
    return solutions.drop(columns=timing), solutions[keys + timing].reset_index(drop=True)
