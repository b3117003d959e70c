"""Cost curve of ``skyline.detect``: seconds and peak memory per photo against its size.

    .venv/bin/python bench/bench_cost.py [PHOTO] [--sizes 0.25,0.5,1,2,4,16] [--out DIR]

One real photo (default: the first of ``web-dev10`` in the real-data folder
``SKYLINE_SHARED_DATA``, see docs/testing.md, "Development data") is resized (area
averaging down, bicubic up; aspect kept) to each size in megapixels and detected with the
shipped default method in a fresh Python process per size and mode, so that the peak
resident memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``: numpy, OpenCV and torch
buffers included, which ``tracemalloc`` misses) belongs to that size alone. Each child
first detects a 0.05 MP copy (imports, numba, torch warm-up) and records its peak there,
then detects the photo once; it reports the wall and CPU seconds of that detection, the
peak memory and the peak above the warm-up's.

Two modes: ``full`` (``DetectParams(max_work_pixels=None)``: the photo's own size) and
``bounded`` (the shipped default working resolution,
:data:`skyline.detection.DEFAULT_MAX_WORK_PIXELS`). The exponent ``k`` of ``cost ~
pixels^k`` is fitted by least squares on log-log over the ``full`` sizes and printed;
the curve goes to ``DIR/cost_curve.csv`` and ``DIR/cost_curve.png`` (default
``bench/results/``). torch threads: ``OMP_NUM_THREADS`` (default 2).
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _resized(image, megapixels):
    import cv2

    h, w = image.shape[:2]
    s = np.sqrt(megapixels * 1e6 / (h * w))
    size = (max(32, int(round(w * s))), max(32, int(round(h * s))))
    return cv2.resize(image, size, interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_CUBIC)


def child(photo, megapixels, mode):
    """Detect ``photo`` resized to ``megapixels`` in this process; print one JSON line."""
    import torch

    torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "2")))
    from skyline.detection import DetectParams, detect
    from skyline.data.image import load_image

    image = load_image(photo)
    params = DetectParams(max_work_pixels=None) if mode == "full" else DetectParams()
    detect(_resized(image, 0.05), params=params)  # warm-up: imports, numba, torch, the models
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    big = _resized(image, megapixels)
    del image
    t, c = time.perf_counter(), time.process_time()
    det = detect(big, params=params)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    print(
        json.dumps(
            dict(
                mode=mode,
                megapixels=megapixels,
                height=big.shape[0],
                width=big.shape[1],
                wall_s=wall,
                cpu_s=cpu,
                peak_mb=peak / 1024.0,
                peak_above_warmup_mb=(peak - base) / 1024.0,
                found=bool(np.isfinite(det.rows).any()),
            )
        )
    )


def exponent(pixels, values):
    """Least-squares slope of ``log(values)`` against ``log(pixels)``."""
    return float(np.polyfit(np.log(pixels), np.log(values), 1)[0])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("photo", nargs="?")
    ap.add_argument("--sizes", default="0.25,0.5,1,2,4,16")
    ap.add_argument("--modes", default="full,bounded")
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--child", nargs=2, metavar=("MP", "MODE"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    photo = args.photo
    if photo is None:
        web = Path(os.environ.get("SKYLINE_SHARED_DATA", HERE.parent.parent / "shared" / "data"))
        web = web / "web-dev10" / "images"
        found = sorted(web.glob("*.png"))
        if not found:
            sys.exit(f"no photo given and {web} is absent")
        photo = str(found[0])
    if args.child:
        return child(photo, float(args.child[0]), args.child[1])

    import pandas as pd

    sizes = [float(s) for s in args.sizes.split(",")]
    rows = []
    print(f"{photo}; load average {os.getloadavg()[0]:.1f}")
    print(
        f"{'mode':<8} {'MP':>6} {'size':>11} {'wall s':>8} {'CPU s':>8} {'peak MB':>8} {'+MB':>7}"
    )
    for mode in args.modes.split(","):
        for mp in sizes:
            out = subprocess.run(
                [sys.executable, __file__, photo, "--child", str(mp), mode],
                capture_output=True,
                text=True,
                env=os.environ,
            )
            if out.returncode:
                sys.exit(f"{mode} {mp} MP failed:\n{out.stderr[-2000:]}")
            r = json.loads(out.stdout.strip().splitlines()[-1])
            rows.append(r)
            print(
                f"{mode:<8} {mp:6.2f} {r['height']:>5}x{r['width']:<5} {r['wall_s']:8.3f} "
                f"{r['cpu_s']:8.3f} "
                f"{r['peak_mb']:8.0f} {r['peak_above_warmup_mb']:7.0f}"
            )
    df = pd.DataFrame(rows)
    df["pixels"] = df["height"] * df["width"]
    full = df[df["mode"] == "full"]
    if len(full) >= 2:
        print(
            f"\nfull size: cost ~ pixels^k, k = {exponent(full.pixels, full.cpu_s):.2f} (CPU s), "
            f"{exponent(full.pixels, full.wall_s):.2f} (wall s), "
            f"{exponent(full.pixels, full.peak_above_warmup_mb.clip(lower=1.0)):.2f} (memory above "
            "warm-up)"
        )
        per_mp = full.cpu_s / (full.pixels / 1e6)
        print(f"CPU s per megapixel: {per_mp.min():.3f} - {per_mp.max():.3f}")
    args.out.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out / "cost_curve.csv", index=False)
    _figure(df, args.out / "cost_curve.png")
    print(f"wrote {args.out / 'cost_curve.csv'} and {args.out / 'cost_curve.png'}")


def _figure(df, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for mode, g in df.groupby("mode"):
        mp = g.pixels / 1e6
        axes[0].loglog(mp, g.cpu_s, "o-", label=f"{mode} (CPU)")
        axes[0].loglog(mp, g.wall_s, "x--", label=f"{mode} (wall)")
        axes[1].loglog(mp, g.peak_mb, "o-", label=mode)
    axes[0].set(xlabel="megapixels", ylabel="seconds per photo", title="skyline.detect: time")
    axes[1].set(xlabel="megapixels", ylabel="peak resident MB", title="peak memory")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
