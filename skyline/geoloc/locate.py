"""Camera position from the skyline alone: ``skyline.locate`` (visual geo-localization, ours;
Baatz et al. 2012 and Saurer et al. 2016 locate CH1 photos the same way from hand-corrected
skylines).

1. **Retrieval.** The photo's skyline becomes an elevation angle per degree of azimuth
   offset through its focal length (:func:`photo_profile`, pitch and roll left to the
   match). Every candidate position's horizon (:func:`skyline.geoloc.horizon.grid_profiles`)
   is scored against it at every yaw at once (:func:`profile_scores`: circular
   correlations by FFT): the residual after the best offset (the pitch) and the best
   slope (the roll) is the score, the RMS in degrees.
2. **Verification.** The best distinct candidates (:data:`SHORTLIST`, non-maximum
   suppressed over :data:`SUPPRESS_M`) get the full camera panorama
   (:func:`skyline.geoloc.panorama.camera_panorama`) and the orientation search of
   ``skyline localize`` in a window around the retrieved yaw
   (:func:`skyline.geoloc.orient.orient_to_skyline`): the eq. 7.3 distance in pixels
   ranks them; the focal length is fitted within :data:`FOCAL_RANGE`.
3. **Refinement.** Around the best, a grid of half the spacing is verified likewise, twice.

The answer is ``unsure`` when a verified candidate at least :data:`UNSURE_DISTANCE_M`
away lies within :data:`UNSURE_RATIO` of the best distance (a confident wrong answer is
the worst outcome), or when the best distance exceeds :data:`MAX_DISTANCE_PX`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from skyline.errors import BadInputError
from skyline.geoloc.camera import EYE_HEIGHT_M, fov_from_focal
from skyline.geoloc.dem import degree_lengths, geod, ground_height
from skyline.geoloc.horizon import grid_positions, grid_profiles
from skyline.geoloc.index import HorizonIndex, folder_index, load_index
from skyline.geoloc.orient import boundary_rows, orient_to_skyline, pixel_angles
from skyline.geoloc.panorama import camera_panorama

__all__ = [
    "PhotoLocation",
    "photo_profile",
    "profile_scores",
    "locate",
    "SHORTLIST",
    "SUPPRESS_M",
    "UNSURE_DISTANCE_M",
    "UNSURE_RATIO",
    "MAX_DISTANCE_PX",
    "FOCAL_RANGE",
    "search_dem",
]

#: Candidates verified by the full panorama and orientation search (30 against 12 on CH1:
#: within 1 km 63 -> 66 %, 1.5 s more a photo; docs/geolocalization.md).
SHORTLIST = 30
#: Two shortlisted candidates lie at least this far apart (m).
SUPPRESS_M = 600.0
#: A rival this far from the answer (m) that scores nearly as well makes it ``unsure``.
UNSURE_DISTANCE_M = 2000.0
#: ``nearly as well``: the rival's distance is below this multiple of the best one.
UNSURE_RATIO = 1.25
#: A best eq. 7.3 distance above this (pixels) is ``unsure`` whatever the rivals.
MAX_DISTANCE_PX = 8.0
#: The verification fits the focal length within this relative change: on CH1 it lowers the
#: render floor (docs/geolocalization.md) and halves the wrong-but-located answers.
FOCAL_RANGE = 0.1


@dataclass(frozen=True)
class PhotoLocation:
    """Result of :func:`locate` for one photo.

    ``lat`` / ``lon`` (degrees) and ``alt_m`` the camera (the DEM's ground plus the eye
    height); ``yaw_deg`` / ``pitch_deg`` / ``roll_deg`` its orientation there
    (:mod:`skyline.geoloc.camera` conventions); ``distance_px`` the eq. 7.3 distance between
    the photo's skyline and the DEM's at the answer; ``verdict`` ``located`` or ``unsure``;
    ``confidence`` ``1 - best / rival`` (the best verified candidate at least
    :data:`UNSURE_DISTANCE_M` away; 0 when there is none); ``candidates`` (k, 3) the best
    verified candidates (lat, lon, distance_px), best first; ``n_retrieved`` the positions
    scored; ``seconds``.
    """

    lat: float
    lon: float
    alt_m: float
    yaw_deg: float
    pitch_deg: float
    roll_deg: float
    distance_px: float
    verdict: str
    confidence: float
    rows: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    rendered_rows: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    candidates: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 3)))
    n_retrieved: int = 0
    seconds: float = 0.0
    image_id: str = ""

    def as_record(self):
        """The result as one row of ``skyline locate --out``.

        Returns
        -------
        dict
        """
        return dict(
            image_id=self.image_id,
            lat=self.lat,
            lon=self.lon,
            alt_m=self.alt_m,
            yaw_deg=self.yaw_deg,
            pitch_deg=self.pitch_deg,
            roll_deg=self.roll_deg,
            distance_px=self.distance_px,
            verdict=self.verdict,
            confidence=self.confidence,
            candidates=[[float(v) for v in c] for c in self.candidates[:10]],
            n_retrieved=self.n_retrieved,
            seconds=self.seconds,
        )


def photo_profile(rows, height, width, fov_deg, n_azimuths=360):
    """The photo's skyline as an elevation angle per azimuth step of a horizon profile.

    Parameters
    ----------
    rows : (W,) array_like
        The continuous sky / ground boundary per column (NaN where none; the first ground
        row minus 0.5, :func:`skyline.geoloc.orient.boundary_rows`).
    height, width : int
        The photo's size.
    fov_deg : float
        Its horizontal field of view.
    n_azimuths : int
        Azimuth steps over the circle, as the profiles it is compared with.

    Returns
    -------
    offsets : ndarray of int64
        Azimuth steps from the camera's yaw (negative to the left).
    elevation_deg : ndarray of float64
        The skyline's elevation angle at those offsets (pitch 0), NaN where the photo has
        no skyline.
    """
    rows = np.asarray(rows, np.float64)
    cols = np.arange(width, dtype=np.float64)
    az, _ = pixel_angles(
        cols, np.zeros(width), height, width, fov_deg, 0.0
    )  # pitch 0: rows do not move it
    _, el = pixel_angles(cols, rows, height, width, fov_deg, 0.0)
    step = 360.0 / n_azimuths
    az_deg, el_deg = np.degrees(az), np.degrees(el)
    lo, hi = math.ceil(az_deg[0] / step), math.floor(az_deg[-1] / step)
    offsets = np.arange(lo, hi + 1, dtype=np.int64)
    at = offsets * step
    ok = np.isfinite(el_deg)
    if ok.sum() < 2:
        return offsets, np.full(offsets.size, np.nan)
    out = np.interp(at, az_deg[ok], el_deg[ok], left=np.nan, right=np.nan)
    # no value where the photo's own skyline has a gap wider than a step
    near = np.interp(at, az_deg, np.arange(width))
    covered = ok[np.clip(np.round(near).astype(int), 0, width - 1)]
    out[~covered] = np.nan
    return offsets, out


def profile_scores(profiles, offsets, elevation_deg, dtype=np.float64):
    """The residual of the photo's profile against every candidate horizon at every yaw,
    after the best pitch offset and roll slope (least squares), by FFT correlation.

    Parameters
    ----------
    profiles : (N, A) array_like
        Horizon elevation angles (degrees) of N candidates over A azimuths; NaN (no
        terrain) counts as 2 degrees below the candidate's lowest horizon.
    offsets : (K,) int array
        Azimuth steps of the photo's samples from its yaw (:func:`photo_profile`).
    elevation_deg : (K,) array_like
        The photo's elevation angles there (NaN: no skyline, left out).
    dtype : numpy dtype
        The arithmetic: float64 (exact to 1e-9 deg), or float32 for a whole region's
        retrieval (4-6x faster; the residuals within about 0.01 deg).

    Returns
    -------
    rms_deg : (N, A) ndarray of ``dtype``
        The RMS residual (degrees) of candidate ``n`` at yaw step ``a``.
    """
    import scipy.fft as sfft

    dtype = np.dtype(dtype)
    q = np.array(profiles, dtype=dtype)  # a copy: the input is never modified
    bad = ~np.isfinite(q)
    if bad.any():
        low = np.min(np.where(bad, np.inf, q), axis=1, keepdims=True) - 2.0
        low[~np.isfinite(low)] = 0.0  # a candidate without any terrain
        np.copyto(q, np.broadcast_to(low, q.shape).astype(dtype), where=bad)
    n_az = q.shape[1]
    e = np.asarray(elevation_deg, np.float64)
    ok = np.isfinite(e)
    k = int(ok.sum())
    if k < 3:
        raise ValueError("the photo's skyline spans fewer than 3 azimuth steps")
    j = np.asarray(offsets)[ok]
    p = e[ok]
    # the photo's mean elevation is removed from both sides (the pitch offset absorbs it):
    # smaller sums, so float32 loses less to cancellation
    centre = float(p.mean())
    p = p - centre
    q -= dtype.type(centre)
    jc = j - j.mean()
    w = np.zeros(n_az)
    pw = np.zeros(n_az)
    jw = np.zeros(n_az)
    np.add.at(w, j % n_az, 1.0)
    np.add.at(pw, j % n_az, p)
    np.add.at(jw, j % n_az, jc)
    cdtype = np.result_type(dtype, np.complex64)

    def corr(a, f_profiles):  # sum_j a_j x_{s + j} for every shift s, f_profiles = rfft(x)
        fa = np.conj(sfft.rfft(a)).astype(cdtype)
        return sfft.irfft(fa[None, :] * f_profiles, n=n_az, axis=1, workers=-1)

    fq = sfft.rfft(q, axis=1, workers=-1)
    s_pq, s_q, s_jq = corr(pw, fq), corr(w, fq), corr(jw, fq)
    del fq
    np.multiply(q, q, out=q)
    s_qq = corr(w, sfft.rfft(q, axis=1, workers=-1))
    del q
    # residual r = p - q_shift over the photo's samples; remove its mean and its slope in j
    ssd = s_qq
    ssd -= 2.0 * s_pq
    ssd += dtype.type((p * p).sum())
    sum_r = dtype.type(p.sum()) - s_q
    sum_jr = dtype.type((jc * p).sum()) - s_jq
    ssd -= sum_r * sum_r / dtype.type(k)
    ssd -= sum_jr * sum_jr / dtype.type((jc * jc).sum())
    np.maximum(ssd, 0.0, out=ssd)
    ssd /= dtype.type(k)
    return np.sqrt(ssd, out=ssd)


def _best_scores(elevation_of, n, offsets, elevation_deg, chunk=16384):
    """The best score of each of ``n`` candidates over every yaw, and that yaw's step:
    :func:`profile_scores` over chunks of ``chunk`` candidates (``elevation_of(slice)`` their
    horizons), so that a whole region's index is scored in bounded memory."""
    best = np.empty(n, np.float64)
    yaw = np.empty(n, np.int64)
    for a in range(0, n, chunk):
        part = slice(a, min(a + chunk, n))
        scores = profile_scores(elevation_of(part), offsets, elevation_deg, np.float32)
        yaw[part] = scores.argmin(axis=1)
        best[part] = scores[np.arange(scores.shape[0]), yaw[part]]
    return best, yaw


def _subset(index, keep):
    return HorizonIndex(
        index.lat[keep],
        index.lon[keep],
        index.ground_m[keep],
        index.horizon_cdeg[keep],
        index.parameters,
    )


def search_dem(dem_dir, near, radius_m, reach_m, index=None, missing="error"):
    """The DEM a search verifies its candidates on: the tiles within ``radius_m`` plus the
    reach around ``near``, or (no ``near``) those of the whole indexed region (a tile the
    reach needs beyond the folder is no terrain).

    Parameters
    ----------
    dem_dir : str or Path
    near : (lat, lon) or None
    radius_m, reach_m : float
    index : HorizonIndex, optional
        The region (when ``near`` is None).
    missing : {"error", "void"}
        A tile missing within the search area and reach (:func:`skyline.geoloc.dem.load_tiles`).

    Returns
    -------
    skyline.geoloc.dem.DEM
    """
    from skyline.geoloc.dem import load_tiles

    if near is not None:
        return load_tiles(dem_dir, float(near[0]), float(near[1]), radius_m + reach_m, missing)
    lat0 = 0.5 * (float(index.lat.min()) + float(index.lat.max()))
    lon0 = 0.5 * (float(index.lon.min()) + float(index.lon.max()))
    m_lat, m_lon = degree_lengths(lat0)
    half = float(np.max(np.hypot((index.lat - lat0) * m_lat, (index.lon - lon0) * m_lon * 1.02)))
    return load_tiles(dem_dir, lat0, lon0, half + reach_m, missing="void")


def _suppressed(order, lat, lon, n, radius_m):
    """The first ``n`` of ``order`` at least ``radius_m`` apart (greedy)."""
    m_lat, m_lon = degree_lengths(float(np.mean(lat)))
    keep = []
    for i in order:
        if all(
            math.hypot((lat[i] - lat[t]) * m_lat, (lon[i] - lon[t]) * m_lon) >= radius_m
            for t in keep
        ):
            keep.append(int(i))
            if len(keep) == n:
                break
    return keep


def locate(
    image,
    *,
    focal_px=None,
    fov_deg=None,
    dem_dir=None,
    dem=None,
    near=None,
    radius_km=10.0,
    index=None,
    rows=None,
    method="default",
    spacing_m=250.0,
    reach_m=40_000.0,
    missing="error",
    shortlist=SHORTLIST,
    focal_range=FOCAL_RANGE,
    image_id=None,
):
    """The camera position and orientation of a photo from its skyline and a DEM (module
    docstring).

    Parameters
    ----------
    image : (H, W[, C]) array or an image file path
    focal_px, fov_deg : float
        The focal length in pixels or the horizontal field of view (one of them).
    dem_dir : folder of DEM rasters (:func:`skyline.geoloc.dem.load_tiles` picks what the
        search area and the reach need), or ``dem`` a ready geographic
        :class:`skyline.geoloc.dem.DEM` covering them.
    near : (lat, lon), optional
        The centre of the search area (degrees); None: the whole region of ``index`` (or,
        without one, of ``dem_dir``, whose horizons are then computed first:
        :func:`skyline.geoloc.index.folder_index`, minutes a tile).
    radius_km : float
        Its radius.
    index : str, Path or HorizonIndex, optional
        The horizon index (:mod:`skyline.geoloc.index`): its positions are the candidates,
        its spacing and reach the search's. Without one the horizons of a grid over the
        search area are computed (about 1 ms a position).
    rows : (W,) array_like, optional
        The photo's skyline as first ground rows per column (default:
        :func:`skyline.detection.detect` with ``method``).
    spacing_m : float
        The retrieval grid's spacing (m); the refinement goes to a quarter of it.
    reach_m : float
        How far the horizons are marched (m).
    missing : {"error", "void"}
        A DEM tile the reach needs but the folder lacks: raise naming it, or no terrain.
    shortlist : int
        Retrieved candidates verified (:data:`SHORTLIST`).
    focal_range : float or None
        The verification also fits the focal length within this relative change
        (:func:`skyline.geoloc.orient.refine_focal`; :data:`FOCAL_RANGE`; None: as given).
    image_id : str, optional
        The photo's name in the result.

    Returns
    -------
    PhotoLocation

    Raises
    ------
    BadInputError
        A centre outside the DEM, a missing tile, or a photo with no skyline.
    """
    t0 = time.perf_counter()
    if isinstance(image, (str, Path)):
        from skyline.data.image import load_image

        image_id = Path(image).stem if image_id is None else image_id
        image = load_image(image)
    image = np.asarray(image)
    h, w = image.shape[:2]
    if (focal_px is None) == (fov_deg is None):
        raise ValueError("give exactly one of focal_px and fov_deg")
    if near is None and index is None and dem_dir is None:
        raise ValueError("give near=(lat, lon), an index or dem_dir: the search area")
    fov = fov_from_focal(focal_px, w) if focal_px is not None else float(fov_deg)
    if rows is None:
        from skyline.detection import detect

        det = detect(image, method=method)
        if det.verdict == "no_horizon":
            raise BadInputError(
                image_id or "photo", "no skyline detected (verdict no_horizon): nothing to locate"
            )
        rows = det.rows
    rows = np.asarray(rows, np.float64)
    radius_m = float(radius_km) * 1000.0 if near is not None else None
    b_rows = boundary_rows(rows)
    offsets, elev = photo_profile(b_rows, h, w, fov)
    if np.isfinite(elev).sum() < 3:
        raise BadInputError(image_id or "photo", "the skyline is too short to locate the photo")
    if isinstance(index, (str, Path)):
        index = load_index(index, near, radius_m)
    elif index is None and near is None:
        index = folder_index(dem_dir, spacing_m=spacing_m, reach_m=reach_m)
    if index is not None:
        reach_m = float(index.parameters["reach_m"])
        spacing_m = float(index.parameters["spacing_m"])
        if int(index.parameters["n_azimuths"]) != 360:
            offsets, elev = photo_profile(b_rows, h, w, fov, int(index.parameters["n_azimuths"]))
    if dem is None:
        if dem_dir is None:
            raise ValueError("give dem_dir (a folder of DEM tiles) or dem")
        dem = search_dem(dem_dir, near, radius_m, reach_m, index=index, missing=missing)
    if near is not None:
        ground_height(dem, float(near[0]), float(near[1]))  # the centre must lie on the DEM
    if index is None:
        la, lo = grid_positions(float(near[0]), float(near[1]), radius_m, spacing_m)
        grid = grid_profiles(dem, la, lo, max_distance_m=reach_m, spacing_m=spacing_m)
        valid = np.isfinite(grid.ground_m)
        la, lo = la[valid], lo[valid]
        best, best_yaw = _best_scores(
            lambda r: grid.elevation_deg[valid][r], la.size, offsets, elev
        )
        n_az = grid.n_azimuths
    else:
        if near is not None:
            m_lat, m_lon = degree_lengths(float(near[0]))
            d = np.hypot((index.lat - near[0]) * m_lat, (index.lon - near[1]) * m_lon)
            index = _subset(index, d <= radius_m)
            if len(index) == 0:
                raise BadInputError(
                    "index", f"no indexed position within {radius_km:g} km of {near}"
                )
        la, lo = index.lat, index.lon
        best, best_yaw = _best_scores(index.elevation_deg, la.size, offsets, elev)
        n_az = int(index.parameters["n_azimuths"])
    short = _suppressed(np.argsort(best, kind="stable"), la, lo, int(shortlist), SUPPRESS_M)
    step = 360.0 / n_az
    verified = {}

    def verify(lat, lon, yaw):
        key = (round(lat, 7), round(lon, 7))
        if key in verified or key in unusable:
            return
        try:
            z = ground_height(dem, lat, lon) + EYE_HEIGHT_M
            pano = camera_panorama(
                dem, lat, lon, z, radius_m=reach_m, n_azimuths=3600, min_distance_m=300.0
            )
            res = orient_to_skyline(
                pano,
                b_rows,
                h,
                w,
                fov,
                prior=(yaw, 0.0, 0.0),
                window_deg=(8.0, 15.0, 10.0),
                focal_range=focal_range,
            )
        except (BadInputError, ValueError):
            # off the DEM, or no terrain in view at any yaw (a coast, the region's edge):
            # not this candidate, whatever the others show
            unusable.add(key)
            return
        verified[key] = (res, z)

    unusable = set()
    for i in short:
        verify(float(la[i]), float(lo[i]), float(best_yaw[i]) * step)
    if not verified:
        raise BadInputError(
            image_id or "photo",
            f"none of the {len(short)} best retrieved positions shows terrain where the photo "
            "has a skyline",
        )
    s = spacing_m
    for _ in range(2):  # refine: the neighbours at half the spacing around the best
        s /= 2.0
        (blat, blon), (bres, _) = min(verified.items(), key=lambda kv: kv[1][0].distance_px)
        m_lat, m_lon = degree_lengths(blat)
        for dn in (-s, 0.0, s):
            for de in (-s, 0.0, s):
                if dn or de:
                    verify(blat + dn / m_lat, blon + de / m_lon, bres.yaw_deg)
    items = sorted(verified.items(), key=lambda kv: kv[1][0].distance_px)
    (blat, blon), (bres, bz) = items[0]
    _, _, far = geod().inv(
        np.full(len(items), blon),
        np.full(len(items), blat),
        np.array([k[1] for k, _ in items]),
        np.array([k[0] for k, _ in items]),
    )
    rivals = [v[0].distance_px for (k, v), d in zip(items, far) if d >= UNSURE_DISTANCE_M]
    rival = min(rivals) if rivals else math.inf
    confidence = (
        float(1.0 - bres.distance_px / rival) if math.isfinite(rival) and rival > 0 else 0.0
    )
    unsure = bres.distance_px > MAX_DISTANCE_PX or rival <= UNSURE_RATIO * bres.distance_px
    cands = np.array([(k[0], k[1], v[0].distance_px) for k, v in items[:10]], np.float64)
    return PhotoLocation(
        lat=blat,
        lon=blon,
        alt_m=float(bz),
        yaw_deg=float(bres.yaw_deg),
        pitch_deg=float(bres.pitch_deg),
        roll_deg=float(bres.roll_deg),
        distance_px=float(bres.distance_px),
        verdict="unsure" if unsure else "located",
        confidence=max(confidence, 0.0),
        rows=rows.astype(np.float32),
        rendered_rows=np.asarray(bres.rendered_rows, np.float32),
        candidates=cands,
        n_retrieved=int(la.size),
        seconds=time.perf_counter() - t0,
        image_id=image_id or "",
    )
