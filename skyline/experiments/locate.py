"""Chapter 7 on real photos, position (ours): :func:`skyline.geoloc.locate.locate` on the
photos of a manifest with GPS, the search area a seeded prior around the truth.

Nothing is trained on the photos, but the grid spacing, the shortlist and the ``unsure``
rule are tuned on the photos this is measured on (``ch1-dev``): the figures are
development figures until they are repeated on photos nobody tuned on.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

from skyline.errors import SkylineError
from skyline.geoloc.dem import degree_lengths, geod, load_tiles
from skyline.geoloc.locate import FOCAL_RANGE, SHORTLIST, locate, search_dem

__all__ = ["prior_centre", "locate_photos", "position_table", "RESULT_COLUMNS"]

#: Columns of :func:`locate_photos`' table.
RESULT_COLUMNS = [
    "image_id",
    "true_lat",
    "true_lon",
    "prior_lat",
    "prior_lon",
    "lat",
    "lon",
    "error_m",
    "top10_error_m",
    "yaw_deg",
    "pitch_deg",
    "roll_deg",
    "distance_px",
    "verdict",
    "confidence",
    "n_retrieved",
    "reason",
]


def prior_centre(lat, lon, max_offset_km, seed, image_id):
    """The centre of a photo's search area: up to ``max_offset_km`` from its truth, in a
    direction and at a distance drawn from a generator seeded by ``seed`` and the photo's
    name (uniform over the disc).

    Parameters
    ----------
    lat, lon : float
        The truth (degrees).
    max_offset_km : float
        The largest offset.
    seed : int
        The master seed.
    image_id : str
        The photo (each its own draw, whatever the order of the photos).

    Returns
    -------
    (float, float)
        Latitude and longitude (degrees).
    """
    key = int.from_bytes(str(image_id).encode()[:16].ljust(16, b"\0"), "little") % (2**32)
    rng = np.random.default_rng([int(seed), key])
    r = float(max_offset_km) * 1000.0 * math.sqrt(rng.uniform())
    a = rng.uniform(0.0, 2.0 * math.pi)
    m_lat, m_lon = degree_lengths(lat)
    return float(lat + r * math.cos(a) / m_lat), float(lon + r * math.sin(a) / m_lon)


def _lens(rec):
    """The photo's focal length in pixels, or its field of view when it has none."""
    focal = float(getattr(rec, "focal_px", np.nan))
    if np.isfinite(focal):
        return dict(focal_px=focal)
    return dict(fov_deg=float(rec.fov_deg))


def locate_photos(
    manifest,
    dem_dir,
    rows_of,
    radius_km=10.0,
    max_offset_km=5.0,
    seed=0,
    spacing_m=250.0,
    reach_m=40_000.0,
    shortlist=SHORTLIST,
    focal_range=FOCAL_RANGE,
    index=None,
    progress=None,
):
    """Locate every photo of ``manifest`` with a GPS position in a prior around its truth,
    or over the whole region of an index.

    Parameters
    ----------
    manifest : pandas.DataFrame
        ``image_id``, ``lat``, ``lon``, ``focal_px``, ``height``, ``width``.
    dem_dir : str or Path
        The DEM tiles.
    rows_of : dict of str to (W,) array
        The skyline of each photo (first ground rows; detected, or the truth).
    radius_km, max_offset_km, seed : float or None, float, int
        The search area (:func:`prior_centre`); ``radius_km`` None: the whole region of
        ``index``.
    spacing_m, reach_m, shortlist, focal_range : float, float, int, float or None
        :func:`skyline.geoloc.locate.locate`.
    index : skyline.geoloc.index.HorizonIndex, optional
        The horizon index: its positions are the candidates (and its spacing and reach
        the search's), and the region's DEM is read once for every photo.
    progress : callable, optional
        Called with a message after each photo.

    Returns
    -------
    pandas.DataFrame
        One row per photo (:data:`RESULT_COLUMNS`; ``reason`` says why a photo has no
        answer), plus ``seconds``.
    """
    out = []
    tiles = {}
    region = radius_km is None
    if region and index is None:
        raise ValueError("a search of the whole region needs its index")
    if index is not None:
        reach_m = float(index.parameters["reach_m"])
        tiles["region"] = search_dem(dem_dir, None, None, reach_m, index=index)
    for rec in manifest.itertuples():
        name = str(rec.image_id)
        if region:
            plat, plon = float("nan"), float("nan")
        else:
            plat, plon = prior_centre(float(rec.lat), float(rec.lon), max_offset_km, seed, name)
        row = dict(
            image_id=name,
            true_lat=float(rec.lat),
            true_lon=float(rec.lon),
            prior_lat=plat,
            prior_lon=plon,
            reason="",
        )
        t0 = time.perf_counter()
        try:
            key = "region" if index is not None else (round(plat, 1), round(plon, 1))
            if key not in tiles:
                tiles.clear()
                tiles[key] = load_tiles(
                    dem_dir, plat, plon, radius_km * 1000.0 + reach_m + 15_000.0, missing="void"
                )
            res = locate(
                np.zeros((int(rec.height), int(rec.width)), np.uint8),
                **_lens(rec),
                dem=tiles[key],
                near=None if region else (plat, plon),
                radius_km=radius_km,
                index=index,
                rows=rows_of[name],
                spacing_m=spacing_m,
                reach_m=reach_m,
                shortlist=shortlist,
                focal_range=focal_range,
                image_id=name,
            )
        except (SkylineError, ValueError) as exc:
            row.update(reason=str(exc), seconds=time.perf_counter() - t0)
            out.append(row)
            continue
        g = geod()
        _, _, err = g.inv(res.lon, res.lat, float(rec.lon), float(rec.lat))
        c = res.candidates
        _, _, errs = g.inv(
            c[:, 1], c[:, 0], np.full(len(c), float(rec.lon)), np.full(len(c), float(rec.lat))
        )
        row.update(
            lat=res.lat,
            lon=res.lon,
            error_m=float(err),
            top10_error_m=float(np.min(errs)),
            yaw_deg=res.yaw_deg,
            pitch_deg=res.pitch_deg,
            roll_deg=res.roll_deg,
            distance_px=res.distance_px,
            verdict=res.verdict,
            confidence=res.confidence,
            n_retrieved=res.n_retrieved,
            seconds=time.perf_counter() - t0,
        )
        out.append(row)
        if progress is not None:
            progress(f"{name}: {err:.0f} m, {res.verdict}, {row['seconds']:.1f} s")
    return pd.DataFrame(out, columns=RESULT_COLUMNS + ["seconds"])


def position_table(results, area):
    """One row of ``table_7_position``: the shares within 250 m / 1 km / 5 km (top-1), within
    1 km among the top 10, the median error, the wrong-but-located and unsure shares, and
    the seconds per photo.

    Parameters
    ----------
    results : pandas.DataFrame
        :func:`locate_photos`' table.
    area : str
        The search area's name.

    Returns
    -------
    dict
    """
    n = len(results)
    # a photo with no answer (its prior off the tiles, no skyline) is a miss at any distance
    err = np.nan_to_num(results["error_m"].to_numpy(np.float64), nan=np.inf)
    top10 = np.nan_to_num(results["top10_error_m"].to_numpy(np.float64), nan=np.inf)
    located = (results["verdict"] == "located").to_numpy()
    return dict(
        area=area,
        photos=n,
        within_250m=float(np.mean(err <= 250.0)),
        within_1km=float(np.mean(err <= 1000.0)),
        within_5km=float(np.mean(err <= 5000.0)),
        top10_within_1km=float(np.mean(top10 <= 1000.0)),
        median_error_m=float(np.median(err)) if n else float("nan"),
        wrong_but_located=float(np.mean(located & ~(err <= 1000.0))),
        unsure=float(np.mean(results["verdict"] == "unsure")),
        seconds_per_photo=float(results["seconds"].mean()) if n else float("nan"),
    )
