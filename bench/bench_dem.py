"""Speed of the DEM input (rasterio / GDAL) and of the pyproj tangent-plane frame against
the terrain march they feed (the panorama of ``skyline localize``, chapter 7).

For a few CH1 camera positions against the Alpine SRTM tiles, measured in the same run
(best of 3 each):

1. ``load_tiles``: the folder indexed by extent, the tiles of the 80 km reach read
   through rasterio, void-filled and stitched;
2. ``local_dem``: the stitched DEM resampled on the camera's WGS84 tangent plane, the
   geodetic position of every eighth node through the pyproj ``cart`` + ``topocentric``
   pipeline (:func:`skyline.geoloc.dem.local_to_latlon`, also timed alone);
3. the march of the panorama (:func:`skyline.geoloc.panorama.panorama`, 7200 bearings);

and the ratios 1 / 3 and 2 / 3: what the geospatial libraries add to a panorama. A
geographic GeoTIFF and a UTM 32N GeoTIFF of the same tile are also read
(``read_dem``, the second warped onto WGS84) for the cost of a projected input.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/bench_dem.py [N_POSITIONS]``
(needs ``ch1-dev`` and ``dem/alps`` in the real-data folder ``SKYLINE_SHARED_DATA``,
see docs/testing.md, "Development data").
"""

import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from skyline.geoloc import localize as geolocate, panorama as render  # noqa: E402
from skyline.geoloc.dem import load_tiles, local_dem, local_to_latlon, read_dem, write_geotiff  # noqa: E402

DATA = Path(os.environ.get("SKYLINE_SHARED_DATA", REPO.parent / "shared" / "data"))


def best_of(fn, k=3):
    out, best = None, np.inf
    for _ in range(k):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return out, best


def main():
    tiles = DATA / "dem" / "alps"
    if not (DATA / "ch1-dev").is_dir() or not tiles.is_dir():
        sys.exit(f"needs {DATA}/ch1-dev and {tiles}")
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    positions = []
    for txt in sorted((DATA / "ch1-dev").glob("*.png.txt"))[::7][:n]:
        _, lat, lon = (float(v) for v in txt.read_text().split()[:3])
        positions.append((txt.name[:-8], lat, lon))
    r = geolocate.RADIUS_M
    ratios = []
    for name, lat, lon in positions:
        dem, t_load = best_of(lambda: load_tiles(tiles, lat, lon, r, missing="void"))
        ldem, t_frame = best_of(lambda: local_dem(dem, lat, lon, radius_m=r, fill=False))
        # the pyproj part of it: the geodetic position of every eighth node
        ce, cn = np.meshgrid(ldem.x[::8], ldem.y[::8])
        _, t_pyproj = best_of(lambda: local_to_latlon(ce, cn, lat, lon))
        elevation, transform = render.grid_of(ldem)
        z = float(dem.elevation_at(lon, lat)) + 1.7
        _, t_march = best_of(
            lambda: render.panorama(
                elevation,
                transform,
                (0.0, 0.0, z),
                n_azimuths=7200,
                refraction=0.13,
                min_distance=geolocate.MIN_DISTANCE_M,
            )
        )
        ratios.append((t_load / t_march, t_frame / t_march))
        print(
            f"{name}: {len(dem.source.split(';'))} tiles {dem.shape} read + stitched "
            f"{t_load:.3f} s; tangent plane {ldem.shape} {t_frame:.3f} s (pyproj "
            f"{t_pyproj:.3f} s); march "
            f"{t_march:.3f} s; ratios {ratios[-1][0]:.2f} / {ratios[-1][1]:.2f}"
        )
    print(
        f"mean ratio to the march: read + stitch {np.mean([a for a, _ in ratios]):.2f}, "
        f"tangent plane {np.mean([b for _, b in ratios]):.2f}"
    )
    # a projected input: the same tile as geographic and as UTM 32N GeoTIFF
    from rasterio.warp import Resampling, reproject
    import rasterio

    src = read_dem(tiles / "N46E008.hgt")
    with tempfile.TemporaryDirectory() as tmp:
        geo = Path(tmp) / "geo.tif"
        write_geotiff(src, geo)
        utm = Path(tmp) / "utm.tif"
        with rasterio.open(geo) as g:
            from rasterio.warp import calculate_default_transform

            tr, w, h = calculate_default_transform(
                g.crs, "EPSG:32632", g.width, g.height, *g.bounds
            )
            out = np.full((h, w), -32768.0, np.float32)
            reproject(
                rasterio.band(g, 1),
                out,
                dst_transform=tr,
                dst_crs="EPSG:32632",
                dst_nodata=-32768.0,
                resampling=Resampling.bilinear,
            )
        with rasterio.open(
            utm,
            "w",
            driver="GTiff",
            height=h,
            width=w,
            count=1,
            dtype="float32",
            crs="EPSG:32632",
            transform=tr,
            nodata=-32768.0,
        ) as dst:
            dst.write(out, 1)
        _, t_geo = best_of(lambda: read_dem(geo))
        _, t_utm = best_of(lambda: read_dem(utm))
    print(
        f"read_dem of one tile: geographic GeoTIFF {t_geo:.3f} s, UTM 32N GeoTIFF warped "
        f"to WGS84 {t_utm:.3f} s (ratio {t_utm / t_geo:.1f}x)"
    )


if __name__ == "__main__":
    main()
