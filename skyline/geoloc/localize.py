"""Camera orientation of a real photo from its skyline and a DEM: ``skyline.localize``
(thesis chapter 7 on anyone's photo).

The thesis (7.1) searches yaw, pitch and roll with a particle swarm inside a window
around the phone's sensor reading, scoring each candidate by the mean DCSI along the
rendered skyline (eq. 7.1). A photo without a usable compass has no such window. Here
the yaw search covers the full circle and is driven by the photo's *detected* skyline
(:func:`skyline.detection.detect`):

1. **Panorama** -- the terrain horizon around the GPS position, once
   (:func:`skyline.geoloc.panorama.camera_panorama`: DEM tiles stitched around the camera by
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
from dataclasses import replace
from pathlib import Path

import numpy as np

from skyline.geoloc.camera import EYE_HEIGHT_M, REFRACTION, fov_from_focal
from skyline.geoloc.constants import MIN_DISTANCE_M, RADIUS_M
from skyline.geoloc.fitness import CAP_PX, TRIM
from skyline.geoloc.orient import (
    PhotoLocalization,
    azimuth_samples,
    boundary_rows,
    orient_to_skyline,
)
from skyline.geoloc.panorama import camera_height, camera_panorama

__all__ = ["localize", "PhotoLocalization", "RADIUS_M", "MIN_DISTANCE_M"]


# --------------------------------------------------------------------------- the photo
def localize(
    image,
    lat,
    lon,
    *,
    focal_px=None,
    fov_deg=None,
    dem_dir=None,
    dem=None,
    height_m=EYE_HEIGHT_M,
    alt_m=None,
    prior=None,
    window_deg=(15.0, 6.0, 6.0),
    rows=None,
    method="default",
    radius_m=RADIUS_M,
    min_distance_m=MIN_DISTANCE_M,
    refraction=REFRACTION,
    n_azimuths=None,
    missing="error",
    trim=TRIM,
    distortion=False,
    image_id=None,
    cap_px=CAP_PX,
    focal_range=None,
):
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
        (:func:`skyline.geoloc.panorama.camera_panorama`); ``n_azimuths`` default: one sample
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

    Examples
    --------
    A terrain of five peaks around a camera at 46.5 N, 8.5 E, and the skyline the camera
    sees at yaw 60, pitch 2 and roll 1 degrees (rendered from the same DEM, as a detector
    would give it through ``rows``): the search over the full circle finds the orientation.

    >>> import numpy as np
    >>> from skyline.geoloc.dem import DEM, latlon_to_local
    >>> from skyline.geoloc.panorama import camera_height, camera_panorama
    >>> from skyline.geoloc.projection import skyline_rows
    >>> lat, lon = np.meshgrid(47 - np.arange(301) / 300, 8 + np.arange(301) / 300, indexing="ij")
    >>> east, north = latlon_to_local(lat, lon, 46.5, 8.5)
    >>> peaks = [(9e3, 12e3, 1500), (-14e3, 3e3, 1200), (4e3, -15e3, 1800), (-6e3, -9e3, 900),
    ...          (15e3, -2e3, 1100)]
    >>> z = 500 + sum(h * np.exp(-((east - x) ** 2 + (north - y) ** 2) / (2 * 2500.0**2))
    ...               for x, y, h in peaks)
    >>> dem = DEM(z.astype(np.float32), 8.0, 47.0, 1 / 300, -1 / 300)
    >>> pano = camera_panorama(dem, 46.5, 8.5, camera_height(dem, 46.5, 8.5), radius_m=30_000)
    >>> rows = skyline_rows(pano, (60.0, 2.0, 1.0), 480, 640, 50.0)
    >>> photo = np.zeros((480, 640), np.uint8)
    >>> res = localize(photo, 46.5, 8.5, fov_deg=50.0, dem=dem, rows=rows, radius_m=30_000)
    >>> [round(float(a), 1) for a in res.orientation], bool(res.distance_px < 0.1)
    ([60.0, 2.0, 1.0], True)
    """
    from skyline.data.image import load_image
    from skyline.geoloc.dem import load_tiles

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
    detection = None
    if rows is None:
        # the photo's skyline does not need the DEM nor the DEM the skyline: the detection
        # runs in a worker thread while this one reads the tiles and computes the
        # panorama (their kernels release the GIL; the results are those of the serial
        # order), 0.3-0.5 s of a one-photo command
        from concurrent.futures import ThreadPoolExecutor

        from skyline.detection import detect

        worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="skyline-detect")
        detection = worker.submit(detect, image, method=method)
        worker.shutdown(wait=False)
    else:
        rows = np.asarray(rows, np.float64)
        if rows.shape != (w,):
            raise ValueError(f"rows have {rows.shape} entries, the image {w} columns")
    t1 = time.perf_counter()
    if dem is None:
        if dem_dir is None:
            raise ValueError("give dem_dir (a folder of DEM tiles) or dem")
        dem = load_tiles(dem_dir, lat, lon, radius_m, missing=missing)
    z = float(alt_m) if alt_m is not None else camera_height(dem, lat, lon, height_m)
    f = 0.5 * w / math.tan(math.radians(fov) / 2.0)
    if n_azimuths is None:
        n_azimuths = azimuth_samples(f)
    pano = camera_panorama(
        dem,
        lat,
        lon,
        z,
        radius_m=radius_m,
        n_azimuths=n_azimuths,
        refraction=refraction,
        min_distance_m=min_distance_m,
    )
    t_pano = time.perf_counter() - t1
    if detection is not None:
        det = detection.result()
        rows, t_det = np.asarray(boundary_rows(det.rows), np.float64), det.seconds
    res = orient_to_skyline(
        pano,
        rows,
        h,
        w,
        fov,
        prior=prior,
        window_deg=window_deg if prior is not None else None,
        trim=trim,
        cap_px=cap_px,
        image_id=image_id or "",
        distortion=distortion,
        focal_range=focal_range,
    )
    return replace(
        res,
        seconds=time.perf_counter() - t0,
        seconds_panorama=t_pano,
        seconds_detect=t_det,
        alt_m=z,
    )
