"""Wall time of the ``skyline`` command from a cold process, as a user meets it: ``skyline
--help``, ``skyline detect ONE_PHOTO`` and ``skyline localize ONE_PHOTO ...`` (the shipped
default method), each in a new interpreter, against another checkout in the same run.

Photos: a 480x640 photo of the constructed peaks DEM of ``tests/constructed.py`` (its skyline
rendered at a known orientation; the DEM written as a GeoTIFF tile into a temporary folder)
and, when the real-data folder is there (``SKYLINE_SHARED_DATA``, see docs/testing.md,
"Development data"), the CH1 photo ``DSCF3452_01024.png`` of the README with its GPS, focal
length and the Alpine SRTM tiles.

Each command runs ``--repeat`` times per checkout, the checkouts taking turns (the machine
is shared: both see the same load), after one warm-up run each (disk cache, numba's cache of
a fresh checkout). Printed per command and checkout: the least and the median wall time and
the median CPU time (user + system of the child, every thread), and whether both checkouts
gave the same answer (detect: the printed line without its seconds; localize: the written
orientation, distance and skyline rows).

Run: ``.venv/bin/python bench/bench_startup.py [--before DIR] [--repeat 5]``, where DIR is a
checkout of an earlier commit, e.g. ``git worktree add --detach /tmp/before COMMIT``; the
same interpreter runs both (``python -c 'from skyline.cli import main; ...'`` with the
checkout first on ``PYTHONPATH``, as the installed ``skyline`` script does).
"""

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DATA = Path(os.environ.get("SKYLINE_SHARED_DATA", REPO.parent / "shared" / "data"))
CH1 = "DSCF3452_01024"
ENTRY = "import sys; from skyline.cli import main; sys.exit(main())"


def synthetic_scene(folder):
    """The peaks DEM tile and a photo of its skyline; returns (photo, tiles, lat, lon, focal)."""
    sys.path.insert(0, str(REPO))
    sys.path.insert(0, str(REPO / "tests"))
    import cv2
    import numpy as np
    from constructed import peaks_dem

    from skyline.geoloc.camera import fov_from_focal
    from skyline.geoloc.dem import load_tiles, write_geotiff
    from skyline.geoloc.panorama import camera_height, camera_panorama
    from skyline.geoloc.projection import skyline_rows

    lat, lon, h, w, focal = 46.5, 8.5, 480, 640, 700.0
    tiles = folder / "tiles"
    write_geotiff(peaks_dem(lat, lon), tiles / "N46E008.tif")
    dem = load_tiles(tiles, lat, lon, 30_000)
    pan = camera_panorama(dem, lat, lon, camera_height(dem, lat, lon), radius_m=30_000)
    rows = skyline_rows(pan, (120.0, 8.0, 0.0), h, w, fov_from_focal(focal, w))
    sky = np.arange(h)[:, None] < np.asarray(rows, float)[None, :]
    img = np.where(sky[..., None], np.uint8([235, 215, 200]), np.uint8([50, 75, 60]))
    photo = folder / "peaks.png"
    cv2.imwrite(str(photo), img.astype(np.uint8))
    return photo, tiles, lat, lon, focal


def ch1_photo():
    """The README's CH1 photo with (lat, lon, focal_px) and the Alpine tiles, or None."""
    photo = DATA / "ch1-dev" / f"{CH1}.png"
    meta = photo.with_name(photo.name + ".txt")
    tiles = DATA / "dem" / "alps"
    if not (photo.is_file() and meta.is_file() and tiles.is_dir()):
        return None
    focal, lat, lon = (float(v) for v in meta.read_text().split()[:3])
    return photo, tiles, lat, lon, focal


def run_once(tree, args):
    """One cold ``skyline ARGS`` in checkout ``tree``: (wall s, CPU s, stdout, status)."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", ENTRY, *map(str, args)],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if out.returncode != 0:
        raise SystemExit(f"skyline {' '.join(map(str, args))} in {tree} failed:\n{out.stderr}")
    return wall, cpu, out.stdout, out.returncode


def answer(kind, stdout, out_file):
    """What must not change between checkouts."""
    if kind == "detect":
        return re.sub(r", [0-9.]+ s$", "", stdout.strip())
    if kind == "localize":
        import numpy as np
        import pandas as pd

        r = pd.read_parquet(out_file).iloc[0]
        return (
            tuple(
                round(float(r[k]), 6) for k in ("yaw_deg", "pitch_deg", "roll_deg", "distance_px")
            ),
            np.asarray(r["rows"], np.float32).tobytes(),
        )
    return None  # --help: its text is what changes


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--before", type=Path, help="an earlier checkout to compare with")
    ap.add_argument("--repeat", type=int, default=5)
    opts = ap.parse_args()
    trees = {"after": REPO}
    if opts.before is not None:
        trees = {"before": opts.before.resolve(), "after": REPO}
    work = Path(tempfile.mkdtemp(prefix="bench-startup-"))
    photo, tiles, lat, lon, focal = synthetic_scene(work)
    out = work / "pose.parquet"
    lens = ["--lat", lat, "--lon", lon, "--focal-px", focal, "--dem-dir", tiles]
    cases = [
        ("--help", "help", ["--help"]),
        ("detect, constructed 480x640", "detect", ["detect", photo]),
        (
            "localize, constructed 480x640",
            "localize",
            ["localize", photo, *lens, "--radius-km", 30, "--out", out, "--quiet"],
        ),
    ]
    real = ch1_photo()
    if real is not None:
        rphoto, rtiles, rlat, rlon, rfocal = real
        rlens = ["--lat", rlat, "--lon", rlon, "--focal-px", rfocal, "--dem-dir", rtiles]
        cases.insert(2, (f"detect, CH1 {CH1}", "detect", ["detect", rphoto]))
        cases.append(
            (
                f"localize, CH1 {CH1}",
                "localize",
                ["localize", rphoto, *rlens, "--out", out, "--quiet"],
            )
        )
    print(
        f"cold `skyline` processes, {opts.repeat} runs each after a warm-up, "
        f"{os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f} at the start"
    )
    print(f"{'command':34s} {'checkout':8s} {'min wall':>9s} {'median':>9s} {'median CPU':>11s}")
    for label, kind, args in cases:
        times = {name: [] for name in trees}
        answers = {}
        for name, tree in trees.items():  # warm-up, and the answer
            _, _, stdout, _ = run_once(tree, args)
            answers[name] = answer(kind, stdout, out)
        for _ in range(opts.repeat):
            for name, tree in trees.items():
                wall, cpu, _, _ = run_once(tree, args)
                times[name].append((wall, cpu))
        for name in trees:
            walls = [w for w, _ in times[name]]
            cpus = [c for _, c in times[name]]
            print(
                f"{label:34s} {name:8s} {min(walls):8.2f}s {statistics.median(walls):8.2f}s "
                f"{statistics.median(cpus):10.2f}s"
            )
        if len(answers) > 1 and kind != "help":
            same = len({repr(a) for a in answers.values()}) == 1
            print(f"{'':34s} same answer in both checkouts: {same}")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
