"""Speed of ``skyline.localize``'s orientation search on real CH1 photos (chapter 7).

For a few ch1-dev photos (their truth skyline from the sky mask, so the timing is the
search's alone) against the Alpine SRTM tiles, measured in the same run:

1. the panorama (tiles read and stitched, 80 km reach, resampled, marched);
2. the full-circle search of :func:`skyline.geoloc.orient.orient_to_skyline` (no prior; the
   trimmed distance, as the reference below);
3. the reference: a brute-force grid over the whole circle -- yaw every 0.25 degree,
   pitch every degree over +-30, roll 0, each cell projected exactly and scored by the
   same trimmed distance -- then the same local refinement from its best cell; the ratio
   2 / 3 and whether both find the same orientation;
4. the search in the thesis's window (15, 6, 6 degrees) around the found orientation
   shifted by (5, 2, 1) degrees;
5. ``skyline localize`` end to end per photo (target: at most 1 s with the
   thesis's window, at most 3 s with no yaw prior, on 2 cores): the command run in this
   process (:func:`skyline.cli.main`) on one photo at a time -- tiles read and stitched,
   the photo read, its skyline detected (the shipped default), the panorama, the search,
   the Parquet row written -- with no prior and with ``--prior`` (the full-circle answer
   shifted by (5, 2, 1) degrees) ``--window 15,6,6``; after one warm-up call (model
   loading, numba's cache). Wall time (``time.perf_counter``) and CPU time of the
   process (``time.process_time``, every thread): the machine is shared, so the CPU time
   is the figure that does not depend on the other jobs' load.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/bench_localize.py [N_PHOTOS]``
(needs ``ch1-dev`` and ``dem/alps`` in the real-data folder ``SKYLINE_SHARED_DATA``,
see docs/testing.md, "Development data").
"""

import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import tempfile  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from skyline.geoloc import localize as geolocate  # noqa: E402
from skyline.geoloc.fitness import trimmed_distance
from skyline.geoloc.orient import azimuth_samples, orient_to_skyline, refine_orientation
from skyline.geoloc.panorama import camera_height, camera_panorama
from skyline.geoloc.camera import fov_from_focal  # noqa: E402
from skyline.cli import main as skyline_main  # noqa: E402
from skyline.geoloc.dem import load_tiles  # noqa: E402
from skyline.geoloc.projection import ProfileProjector  # noqa: E402

DATA = Path(os.environ.get("SKYLINE_SHARED_DATA", REPO.parent / "shared" / "data"))


def photos(n):
    import cv2

    folder = DATA / "ch1-dev"
    out = []
    for txt in sorted(folder.glob("*.png.txt"))[::7][:n]:
        lines = txt.read_text().split()
        f, lat, lon = float(lines[0]), float(lines[1]), float(lines[2])
        mask = cv2.imread(str(txt.with_name(txt.name[:-8] + "-mask.png")), cv2.IMREAD_GRAYSCALE)
        ground = mask >= 128
        rows = np.where(ground.any(axis=0), ground.argmax(axis=0), -1).astype(np.float64) - 0.5
        rows[rows < 0] = np.nan
        out.append((txt.name[:-8], f, lat, lon, mask.shape, rows))
    return out


def brute_force(pano, rows, h, w, fov):
    proj = ProfileProjector(pano, h, w, fov)
    yaws = np.arange(0.0, 360.0, 0.25)
    pitches = np.arange(-30.0, 30.0 + 1e-9, 1.0)
    gy, gp = np.meshgrid(yaws, pitches, indexing="ij")
    grid = np.stack([gy.ravel(), gp.ravel(), np.zeros(gy.size)], axis=1)
    best, best_x = np.inf, None
    for chunk in np.array_split(grid, max(1, len(grid) // 512)):
        d, _ = trimmed_distance(proj.rows(chunk), rows)
        k = int(np.argmin(d))
        if d[k] < best:
            best, best_x = float(d[k]), chunk[k]
    x, d, _ = refine_orientation(proj, rows, best_x)
    return x, d


def cli_seconds(name, f, lat, lon, prior=None):
    """``(wall seconds, CPU seconds, output row)`` of one ``skyline localize`` call on one
    ch1-dev photo."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "pose.parquet"
        argv = [
            "localize",
            str(DATA / "ch1-dev" / f"{name}.png"),
            "--lat",
            repr(lat),
            "--lon",
            repr(lon),
            "--focal-px",
            repr(f),
            "--dem-dir",
            str(DATA / "dem" / "alps"),
            "--missing-tiles",
            "void",
            "--quiet",
            "--out",
            str(out),
        ]
        if prior is not None:
            argv += ["--prior", ",".join(f"{v:.4f}" for v in prior), "--window", "15,6,6"]
        w0, c0 = time.perf_counter(), time.process_time()
        status = skyline_main(argv)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        if status not in (0, None):
            raise SystemExit(f"skyline localize failed on {name} (status {status})")
        row = pd.read_parquet(out).iloc[0]
    return wall, cpu, row


def main():
    if not (DATA / "ch1-dev").is_dir() or not (DATA / "dem" / "alps").is_dir():
        sys.exit(f"needs {DATA}/ch1-dev and {DATA}/dem/alps")
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 4
    t_pano, t_fast, t_brute, t_win, same = [], [], [], [], []
    for name, f, lat, lon, (h, w), rows in photos(n):
        fov = fov_from_focal(f, w)
        t0 = time.perf_counter()
        dem = load_tiles(DATA / "dem" / "alps", lat, lon, geolocate.RADIUS_M, missing="void")
        z = camera_height(dem, lat, lon)
        pano = camera_panorama(
            dem,
            lat,
            lon,
            z,
            radius_m=geolocate.RADIUS_M,
            n_azimuths=azimuth_samples(f),
            min_distance_m=geolocate.MIN_DISTANCE_M,
        )
        t_pano.append(time.perf_counter() - t0)
        orient_to_skyline(pano, rows, h, w, fov, cap_px=None)  # compile once
        t0 = time.perf_counter()
        fast = orient_to_skyline(pano, rows, h, w, fov, cap_px=None)
        t_fast.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        bx, bd = brute_force(pano, rows, h, w, fov)
        t_brute.append(time.perf_counter() - t0)
        dyaw = abs((bx[0] - fast.yaw_deg + 180) % 360 - 180)
        same.append(dyaw < 0.1 or fast.trimmed_px <= bd + 1e-6)
        prior = fast.orientation + np.array([5.0, 2.0, 1.0])
        t0 = time.perf_counter()
        win = orient_to_skyline(
            pano, rows, h, w, fov, prior=prior, window_deg=(15.0, 6.0, 6.0), cap_px=None
        )
        t_win.append(time.perf_counter() - t0)
        print(
            f"{name}: panorama {t_pano[-1]:.2f} s; full circle {t_fast[-1]:.2f} s "
            f"({fast.trimmed_px:.2f} px at yaw {fast.yaw_deg:.2f}); brute force {t_brute[-1]:.1f} "
            "s "
            f"({bd:.2f} px at yaw {bx[0]:.2f}); window {t_win[-1]:.2f} s "
            f"(yaw {win.yaw_deg:.2f})"
        )
    print(
        f"\nmean over {len(t_fast)} photos: panorama {np.mean(t_pano):.2f} s, full-circle search "
        f"{np.mean(t_fast):.2f} s, brute force {np.mean(t_brute):.1f} s "
        f"(ratio {np.mean(t_brute) / np.mean(t_fast):.0f}x), thesis-window search "
        f"{np.mean(t_win):.2f} s; same answer as brute force (or better): {sum(same)}/{len(same)}"
    )

    # 5. the command end to end, one photo per call
    sample = photos(n)
    cli_seconds(*sample[0][:4])  # warm-up: models loaded, numba cache read
    full, window = [], []
    for name, f, lat, lon, _, _ in sample:
        wall, cpu, row = cli_seconds(name, f, lat, lon)
        full.append((wall, cpu))
        prior = (row["yaw_deg"] + 5.0, row["pitch_deg"] + 2.0, row["roll_deg"] + 1.0)
        window.append(cli_seconds(name, f, lat, lon, prior)[:2])
        print(
            f"{name}: skyline localize no prior {full[-1][0]:.2f} s wall / {full[-1][1]:.2f} s "
            "CPU; "
            f"window {window[-1][0]:.2f} s wall / {window[-1][1]:.2f} s CPU"
        )
    full, window = np.array(full), np.array(window)
    print(
        f"\nskyline localize per photo over {len(full)} photos (targets: window <= 1 s, no prior "
        f"<= 3 s): no prior {full[:, 0].mean():.2f} s wall / {full[:, 1].mean():.2f} s CPU, "
        f"thesis window {window[:, 0].mean():.2f} s wall / {window[:, 1].mean():.2f} s CPU "
        f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)"
    )


if __name__ == "__main__":
    main()
