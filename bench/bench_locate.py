"""Speed of the grid horizons of ``skyline locate`` (skyline.geoloc.horizon.grid_profiles)
against the per-camera panorama engine (skyline.geoloc.panorama.camera_panorama), in the same
run: seconds per position and their ratio, and one ``skyline.locate`` on a rendered skyline.

On a real SRTM tile when the development data folder is present (``SKYLINE_SHARED_DATA``, see
docs/testing.md, "Development data"), else on a constructed terrain.

    .venv/bin/python bench/bench_locate.py
"""

import os
import sys
import time
from pathlib import Path

import numpy as np

from skyline.geoloc.dem import DEM, latlon_to_local, load_tiles
from skyline.geoloc.horizon import grid_positions, grid_profiles
from skyline.geoloc.locate import locate
from skyline.geoloc.panorama import camera_height, camera_panorama
from skyline.geoloc.projection import skyline_rows

LAT, LON = 46.5, 8.5


def constructed_dem():
    """Hills and 70 Gaussian peaks around (46.5 N, 8.5 E) on a 6 arc-second grid."""
    rng = np.random.default_rng(3)
    n = 601
    lat = 47.0 - np.arange(n)[:, None] / (n - 1)
    lon = 8.0 + np.arange(n)[None, :] / (n - 1)
    e, nn = latlon_to_local(lat, lon, LAT, LON)
    z = 400.0 + 80.0 * np.sin(e / 1500.0) * np.cos(nn / 1900.0)
    for _ in range(70):
        az, d = rng.uniform(0, 2 * np.pi), rng.uniform(9_000, 28_000)
        h, s = rng.uniform(700, 1800), rng.uniform(800, 3000)
        z = z + h * np.exp(-((e - d * np.sin(az)) ** 2 + (nn - d * np.cos(az)) ** 2) / (2 * s * s))
    return DEM(np.round(z).astype(np.float32), 8.0, 47.0, 1 / (n - 1), -1 / (n - 1)), 30_000.0


def main():
    shared = Path(
        os.environ.get(
            "SKYLINE_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared" / "data"
        )
    )
    tiles = shared / "dem" / "alps"
    if tiles.is_dir():
        dem, reach = load_tiles(tiles, 46.75, 8.5, 55_000.0, missing="void"), 40_000.0
        lat0, lon0, source = 46.75, 8.5, str(tiles)
    else:
        (dem, reach), lat0, lon0, source = constructed_dem(), LAT, LON, "constructed terrain"
    print(f"DEM: {source}, reach {reach / 1000:g} km")
    la, lo = grid_positions(lat0, lon0, 10_000.0, 250.0)
    grid_profiles(dem, la[:4], lo[:4], max_distance_m=reach)  # compile
    t = time.perf_counter()
    grid_profiles(dem, la, lo, max_distance_m=reach)
    t_grid = (time.perf_counter() - t) / la.size
    t = time.perf_counter()
    for i in range(0, la.size, la.size // 8):
        z = camera_height(dem, la[i], lo[i])
        camera_panorama(dem, la[i], lo[i], z, radius_m=reach, n_azimuths=3600, min_distance_m=300.0)
    t_pano = (time.perf_counter() - t) / len(range(0, la.size, la.size // 8))
    print(
        f"{la.size} positions of a 10 km disc at 250 m: grid horizons {t_grid * 1e3:.3f} ms "
        f"a position (360 azimuths), camera_panorama {t_pano * 1e3:.1f} ms (3600 azimuths); "
        f"ratio {t_pano / t_grid:.0f}x"
    )
    i = la.size // 3
    pano = camera_panorama(
        dem,
        la[i],
        lo[i],
        camera_height(dem, la[i], lo[i]),
        radius_m=reach,
        n_azimuths=7200,
        min_distance_m=300.0,
    )
    rows = np.ceil(skyline_rows(pano, (100.0, 2.0, 0.5), 480, 640, 50.0))
    t = time.perf_counter()
    res = locate(
        np.zeros((480, 640), np.uint8),
        fov_deg=50.0,
        dem=dem,
        near=(lat0, lon0),
        radius_km=10.0,
        rows=rows,
        reach_m=reach,
    )
    print(
        f"skyline.locate, 10 km disc: {time.perf_counter() - t:.2f} s, {res.verdict}, "
        f"{res.distance_px:.2f} px"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
