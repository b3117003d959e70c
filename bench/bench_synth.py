"""Benchmark of the synthetic scene generator against its time budget.

Renders a few full-size images of every preset of config.yaml, prints seconds per image
(wall and CPU) and the extrapolated time of all data sets (the budget: ~460 images at
519x1388 within 5 minutes on 2 cores; the numba kernels use both cores, the rest of a
job runs on one, and independent data-set jobs can run side by side), and the speed ratio of the
height-field marcher to the open3d RaycastingScene reference on the same terrain and camera.

    .venv/bin/python bench/bench_synth.py [--per-preset 3]        # both cores
    NUMBA_NUM_THREADS=1 .venv/bin/python bench/bench_synth.py      # one core
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import yaml  # noqa: E402

from skyline.geoloc.camera import Camera  # noqa: E402
from skyline.synth import generate_dataset, merge_preset  # noqa: E402
from skyline.synth.raycast import HeightField, cast, raycast_open3d  # noqa: E402
from skyline.synth.terrain import make_terrain  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--per-preset", type=int, default=3)
    ap.add_argument("--cores", type=int, default=2)
    args = ap.parse_args()
    os.chdir(ROOT)
    cfg = yaml.safe_load(open(ROOT / "config.yaml"))
    syn = cfg["synth"]
    counts = {d["preset"]: d["n_images"] for d in cfg["datasets"] if d["kind"] == "synthetic"}
    h, w = syn.get("height", 519), syn.get("width", 1388)
    # warm up numba (compiled once per machine, cached on disk)
    with tempfile.TemporaryDirectory() as tmp:
        generate_dataset(
            merge_preset({"terrain": {"size": 128}}), 1, 32, 64, 0, tmp, progress=False
        )
    total = 0.0
    total_cpu = 0.0
    import numba

    print(f"numba threads: {numba.get_num_threads()}")
    print(f"{'preset':10s} {'s/image':>8s} {'cpu s/img':>9s} {'images':>7s} {'total s':>8s}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, preset in syn["presets"].items():
            n = args.per_preset
            t0 = time.perf_counter()
            c0 = time.process_time()
            generate_dataset(preset, n, h, w, seed=0, out_dir=Path(tmp) / name, progress=False)
            per = (time.perf_counter() - t0) / n
            cpu = (time.process_time() - c0) / n
            count = counts.get(name, 0)
            total += per * count
            total_cpu += cpu * count
            print(f"{name:10s} {per:8.2f} {cpu:9.2f} {count:7d} {per * count:8.1f}")
    n_all = sum(counts.values())
    print(
        f"all {n_all} images: {total:.0f} s wall as measured here (one job at a time); "
        f"{total_cpu:.0f} CPU s in all, i.e. about {total_cpu / args.cores:.0f} s on "
        f"{args.cores} otherwise idle cores; budget 300 s (load average now "
        f"{os.getloadavg()[0]:.1f})"
    )

    # fast path vs reference: the marcher against open3d's RaycastingScene
    rng = np.random.default_rng(0)
    elev = make_terrain(512, 40.0, rng, relief_m=1500.0, base_m=0.0)
    field = HeightField(elev, 40.0, -256 * 40.0, -256 * 40.0, periodic=False, outside=-1e4)
    cam = Camera(h, w, 60.0, 30.0, 0.0, 0.0, 0.0, 0.0, float(elev.max()) * 0.8)
    t0 = time.perf_counter()
    hits = cast(field, cam, max_distance=15_000.0, curvature=False)
    t_ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    t = raycast_open3d(field, cam, subdivide=1)
    t_ref = time.perf_counter() - t0
    agree = float((np.isfinite(t) == hits.terrain).mean())
    print(
        f"ray casting {h}x{w} on a 512^2 grid: marcher {t_ours:.3f} s, open3d {t_ref:.3f} s "
        f"(incl. BVH build), ratio {t_ref / t_ours:.1f}x; pixel masks agree on {agree:.4%}"
    )


if __name__ == "__main__":
    main()
