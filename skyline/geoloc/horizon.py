"""Terrain horizons of every point of a regular grid at once (ours, for ``skyline locate``).

:func:`skyline.geoloc.panorama.camera_panorama` renders one camera's horizon finely (7200
azimuths, a resampled tangent-plane patch) in about 0.1 s: right for one position, far too
slow for the thousands of candidate positions a search of the camera's *position* scores.
:func:`grid_profiles` computes, for every point of a grid over a geographic DEM, the
horizon elevation angle per azimuth (every ``360 / n_azimuths`` degrees) in one compiled
pass (numba, parallel over the points):

- the observer stands ``eye_height_m`` above the bilinear ground at the point;
- each bearing is marched from ``min_distance_m`` to ``max_distance_m`` in steps of one
  DEM cell, growing by ``relative_step`` of the distance beyond (far terrain needs no
  finer sampling than its angular size);
- a sample at distance ``d`` along azimuth ``a`` lies on the great circle of that initial
  bearing, on the sphere of the Gaussian mean radius at the point's latitude (within
  about 0.3 % of the WGS84 geodesic over 40 km); its height drops by the earth's curvature
  with refraction, ``(1 - k) d^2 / (2 R)`` (:func:`skyline.geoloc.camera.curvature_drop`);
- the elevation angle is ``atan((h - z0 - drop) / d)``, the horizon its maximum along the
  bearing (NaN where the bearing meets no terrain).

The offsets of the samples from a point depend only on its latitude, so they are computed
once per grid row. ``bench/bench_locate.py`` measures the points per second against the
per-camera panorama engine; ``tests/test_locate.py`` checks the agreement with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from skyline.geoloc.camera import EYE_HEIGHT_M, REFRACTION, curvature_drop
from skyline.geoloc.dem import DEM, degree_lengths

__all__ = ["HorizonGrid", "grid_positions", "grid_profiles", "march_distances"]

#: WGS84 semi-major axis (m) and first eccentricity squared: the local radii of curvature
_A = 6_378_137.0
_E2 = 6.694_379_990_14e-3


@dataclass(frozen=True)
class HorizonGrid:
    """Horizon profiles of the points of a grid (:func:`grid_profiles`).

    ``lat`` / ``lon`` (N,) float64 the points (degrees); ``ground_m`` (N,) float32 the
    ground height there; ``elevation_deg`` (N, n_azimuths) float32 the horizon elevation
    angle per azimuth ``k * 360 / n_azimuths`` (clockwise from north), NaN where no terrain;
    ``spacing_m`` the grid spacing; ``eye_height_m``, ``refraction``, ``max_distance_m`` how
    they were computed.
    """

    lat: np.ndarray
    lon: np.ndarray
    ground_m: np.ndarray
    elevation_deg: np.ndarray
    spacing_m: float
    eye_height_m: float = EYE_HEIGHT_M
    refraction: float = REFRACTION
    max_distance_m: float = 40_000.0

    @property
    def n_azimuths(self):
        return self.elevation_deg.shape[1]


def grid_positions(lat0, lon0, radius_m, spacing_m):
    """The points of a regular grid of spacing ``spacing_m`` (north-south and east-west, in
    metres at the centre's latitude) within ``radius_m`` of ``(lat0, lon0)``, one of them at
    the centre.

    Parameters
    ----------
    lat0, lon0 : float
        The centre (degrees).
    radius_m : float
        The search radius (m).
    spacing_m : float
        The grid spacing (m).

    Returns
    -------
    lat, lon : ndarray of float64
        Row by row from the north, west to east.

    Examples
    --------
    >>> lat, lon = grid_positions(46.5, 8.5, 1000.0, 500.0)
    >>> len(lat)   # the 3 x 3 points of the 1 km square within the circle, and the 4 axis ends
    13
    """
    m_lat, m_lon = degree_lengths(lat0)
    n = int(math.floor(radius_m / spacing_m))
    k = np.arange(-n, n + 1, dtype=np.float64)
    north, east = np.meshgrid(-k * spacing_m, k * spacing_m, indexing="ij")
    keep = np.hypot(north, east) <= radius_m + 1e-6
    return (lat0 + north[keep] / m_lat).astype(np.float64), (lon0 + east[keep] / m_lon).astype(
        np.float64
    )


def march_distances(cell_m, max_distance_m, min_distance_m=300.0, relative_step=0.01):
    """The distances a bearing is sampled at: one DEM cell apart, then ``relative_step`` of
    the distance once that is larger.

    Parameters
    ----------
    cell_m : float
        The DEM's cell size (m).
    max_distance_m, min_distance_m : float
        The farthest and the nearest sample (m).
    relative_step : float
        The step as a share of the distance, beyond ``cell_m / relative_step``.

    Returns
    -------
    ndarray of float64
        Increasing distances (m).
    """
    out = [float(min_distance_m)]
    while out[-1] < max_distance_m:
        out.append(out[-1] + max(float(cell_m), relative_step * out[-1]))
    return np.asarray(out[:-1] + [float(max_distance_m)], np.float64)


def _row_offsets(lat_deg, azimuths_rad, distances):
    """Latitude and longitude offsets (degrees) of the samples of every bearing from a point
    at ``lat_deg``: the great circle of the initial bearing on the sphere of the local
    Gaussian mean radius."""
    phi = math.radians(lat_deg)
    s2 = math.sin(phi) ** 2
    m = _A * (1 - _E2) / (1 - _E2 * s2) ** 1.5
    n = _A / math.sqrt(1 - _E2 * s2)
    delta = distances[None, :] / math.sqrt(m * n)
    a = azimuths_rad[:, None]
    sin_lat2 = math.sin(phi) * np.cos(delta) + math.cos(phi) * np.sin(delta) * np.cos(a)
    lat2 = np.arcsin(np.clip(sin_lat2, -1.0, 1.0))
    dlon = np.arctan2(
        np.sin(a) * np.sin(delta) * math.cos(phi), np.cos(delta) - math.sin(phi) * sin_lat2
    )
    return np.degrees(lat2) - lat_deg, np.degrees(dlon)


@njit(cache=True, nogil=True)
def _bilinear(elev, r, c):
    h, w = elev.shape
    if not (r >= 0.0 and c >= 0.0 and r <= h - 1 and c <= w - 1):
        return np.nan
    i = min(int(r), h - 2)
    j = min(int(c), w - 2)
    fr = r - i
    fc = c - j
    return (
        elev[i, j] * (1 - fr) * (1 - fc)
        + elev[i, j + 1] * (1 - fr) * fc
        + elev[i + 1, j] * fr * (1 - fc)
        + elev[i + 1, j + 1] * fr * fc
    )


@njit(cache=True, parallel=True)
def _profiles(elev, y0, x0, dy, dx, lat, lon, z0, row_of, dlat, dlon, dist, drop, out):
    n_az = dlat.shape[1]
    n_d = dist.size
    for p in prange(lat.size):
        g = row_of[p]
        for k in range(n_az):
            best = -np.inf
            for j in range(n_d):
                h = _bilinear(
                    elev, (lat[p] + dlat[g, k, j] - y0) / dy, (lon[p] + dlon[g, k, j] - x0) / dx
                )
                if h == h:  # not NaN
                    e = (h - z0[p] - drop[j]) / dist[j]
                    if e > best:
                        best = e
            out[p, k] = np.degrees(np.arctan(best)) if best > -np.inf else np.nan


def grid_profiles(
    dem: DEM,
    lat,
    lon,
    n_azimuths=360,
    max_distance_m=40_000.0,
    min_distance_m=300.0,
    eye_height_m=EYE_HEIGHT_M,
    refraction=REFRACTION,
    relative_step=0.01,
    cell_step=1.0,
    spacing_m=float("nan"),
):
    """The horizon profile of every point ``(lat[i], lon[i])`` of a geographic DEM (module
    docstring).

    Parameters
    ----------
    dem : skyline.geoloc.dem.DEM
        Geographic (``EPSG:4326``), stitched and void-filled as needed
        (:func:`skyline.geoloc.dem.load_tiles`); NaN cells are no terrain.
    lat, lon : array_like
        The points (degrees); a point off the DEM gets an all-NaN profile.
    n_azimuths : int
        Azimuths over the circle.
    max_distance_m, min_distance_m : float
        The reach of each bearing (m).
    eye_height_m : float
        The observer's height above the ground (m).
    refraction : float
        The refraction coefficient of the curvature drop.
    relative_step : float
        :func:`march_distances`.
    cell_step : float
        The near step in DEM cells (:func:`march_distances`).
    spacing_m : float
        Recorded in the result (the grid's spacing).

    Returns
    -------
    HorizonGrid
    """
    lat = np.asarray(lat, np.float64).ravel()
    lon = np.asarray(lon, np.float64).ravel()
    if dem.crs != "EPSG:4326":
        raise ValueError(f"grid_profiles needs a geographic DEM, got {dem.crs}")
    elev = np.ascontiguousarray(dem.elevation, np.float32)
    ground = dem.elevation_at(lon, lat).astype(np.float32)
    m_lat, m_lon = degree_lengths(float(np.mean(lat)) if lat.size else 0.0)
    cell_m = min(abs(dem.dy) * m_lat, abs(dem.dx) * m_lon)
    dist = march_distances(cell_m * cell_step, max_distance_m, min_distance_m, relative_step)
    drop = curvature_drop(dist, refraction)
    az = np.radians(np.arange(n_azimuths) * (360.0 / n_azimuths))
    rows, row_of = np.unique(np.round(lat, 9), return_inverse=True)
    dlat = np.empty((rows.size, n_azimuths, dist.size))
    dlon = np.empty_like(dlat)
    for g, la in enumerate(rows):
        dlat[g], dlon[g] = _row_offsets(float(la), az, dist)
    out = np.full((lat.size, n_azimuths), np.nan, np.float32)
    z0 = ground.astype(np.float64) + float(eye_height_m)
    _profiles(
        elev,
        dem.y0,
        dem.x0,
        dem.dy,
        dem.dx,
        lat,
        lon,
        z0,
        row_of.astype(np.int64),
        dlat,
        dlon,
        dist,
        drop,
        out,
    )
    out[~np.isfinite(ground)] = np.nan
    return HorizonGrid(
        lat,
        lon,
        ground,
        out,
        float(spacing_m),
        float(eye_height_m),
        float(refraction),
        float(max_distance_m),
    )
