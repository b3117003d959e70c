"""Cost of the horizon index of ``skyline locate`` (skyline.geoloc.index): build time and disk
size of one tile's shard against the grid spacing, and the query time of ``skyline.locate``
against the search area (a cost curve: retrieval over the area's indexed positions, then
the verification of the shortlist, which does not grow with the area).

On a real SRTM tile (N46E007) when the development data folder is present
(``SKYLINE_SHARED_DATA``, docs/testing.md), else on the constructed two-tile folder of the
tests; the query curve uses the workflow's index (``results/locate/index``) when it exists.

    .venv/bin/python bench/bench_index.py [--spacings 2000,1000,500,250] [--out FILE.json]
"""

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from skyline.geoloc.index import build_tile_index, load_index  # noqa: E402
from skyline.geoloc.locate import locate, search_dem  # noqa: E402
from skyline.geoloc.panorama import camera_height, camera_panorama  # noqa: E402
from skyline.geoloc.projection import skyline_rows  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacings", default="2000,1000,500,250")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    shared = Path(
        os.environ.get(
            "SKYLINE_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared" / "data"
        )
    )
    tmp = Path(tempfile.mkdtemp(prefix="bench-index-"))
    if (shared / "dem" / "alps").is_dir():
        dem_dir, tile, where = shared / "dem" / "alps", "N46E007", "real SRTM3 tile N46E007"
    else:
        from constructed import write_peaks_folder

        dem_dir, tile, where = write_peaks_folder(tmp / "dem"), "N46E008", "constructed tile"
    out = dict(tile=where, build=[], query=[])
    print(f"horizon index build, one {where} (40 km reach, 360 azimuths, 2 cores):")
    build_tile_index(dem_dir, tile, spacing_m=20_000.0)  # compile the march once
    for sp in [float(s) for s in args.spacings.split(",")]:
        path = tmp / f"{int(sp)}" / f"{tile}.parquet"
        t0 = time.perf_counter()
        idx = build_tile_index(dem_dir, tile, path=path, spacing_m=sp)
        dt = time.perf_counter() - t0
        mb = path.stat().st_size / 1e6
        out["build"].append(dict(spacing_m=sp, points=len(idx), seconds=dt, megabytes=mb))
        print(
            f"  spacing {sp:6.0f} m: {len(idx):7d} positions, {dt:7.1f} s "
            f"({1e3 * dt / len(idx):.2f} ms a position), {mb:6.1f} MB "
            f"({mb * 1e6 / len(idx):.0f} bytes a position)"
        )
    region = Path("results/locate/index")
    if (region / "manifest.parquet").is_file():
        index_dir = region
    else:
        index_dir = tmp / f"{int(float(args.spacings.split(',')[-1]))}"
        from skyline.geoloc.index import write_index_manifest

        write_index_manifest(index_dir)
    t0 = time.perf_counter()
    index = load_index(index_dir)
    t_load = time.perf_counter() - t0
    dem = search_dem(dem_dir, None, None, float(index.parameters["reach_m"]), index=index)
    # a skyline rendered at the indexed position nearest the middle of the region
    mid = (float(np.median(index.lat)), float(np.median(index.lon)))
    i = int(np.argmin(np.hypot(index.lat - mid[0], index.lon - mid[1])))
    lat, lon = float(index.lat[i]), float(index.lon[i])
    pano = camera_panorama(
        dem,
        lat,
        lon,
        camera_height(dem, lat, lon),
        radius_m=40_000.0,
        n_azimuths=3600,
        min_distance_m=300.0,
    )
    rows = skyline_rows(pano, (200.0, 0.0, 0.0), 683, 1024, 50.0)
    print(
        f"query time against the search area ({len(index):,} indexed positions, "
        f"read in {t_load:.1f} s):"
    )
    for radius in (5.0, 10.0, 30.0, None):
        t0 = time.perf_counter()
        res = locate(
            np.zeros((683, 1024), np.uint8),
            fov_deg=50.0,
            dem=dem,
            index=index,
            near=None if radius is None else (lat, lon),
            radius_km=radius or 10.0,
            rows=rows,
        )
        dt = time.perf_counter() - t0
        err = float(np.hypot((res.lat - lat) * 111_200.0, (res.lon - lon) * 76_600.0))
        out["query"].append(
            dict(radius_km=radius, positions=res.n_retrieved, seconds=dt, error_m=err)
        )
        name = "whole region" if radius is None else f"{radius:4.0f} km prior"
        print(
            f"  {name:>14}: {res.n_retrieved:9,d} positions scored, {dt:6.1f} s, "
            f"answer {err:.0f} m off ({res.verdict})"
        )
    if args.out:
        args.out.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
