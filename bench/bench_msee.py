"""Speed of the 19-threshold MSEE (thesis eq. 3.1) of one 519x1388 image.

    OMP_NUM_THREADS=1 .venv/bin/python bench/bench_msee.py [IMAGE]

Prints, measured in this run (best of 5, after compiling):
* the fast path: smoothing, gradients and non-maximum suppression once, then the
  hysteresis of all 19 threshold pairs in one union-find pass (``skyline.edges.msee.msee``);
* the straightforward reference: 19 full Canny runs (``skyline.edges.msee.canny``), each with
  its own smoothing, NMS and connected-components hysteresis, and their sum;
* the ratio, and a check that both give the same MSEE image.
The target is <= 150 ms for the fast path. Default image: a web-dev10 photo of the
real-data folder (``SKYLINE_SHARED_DATA``, see docs/testing.md, "Development data") when present,
else a synthetic scene.
"""

import os
import sys
import time
from pathlib import Path

import numpy as np

from skyline.edges.msee import THESIS_HIGH_THRESHOLDS, canny, canny_stack, canny_sweep, msee
from skyline.data.image import load_image, to_gray

DATA = Path(
    os.environ.get(
        "SKYLINE_SHARED_DATA", Path(__file__).resolve().parent.parent.parent / "shared" / "data"
    )
)
DEFAULT = DATA / "web-dev10" / "images" / "R_GImag0001.png"


def best_ms(f, n=5):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return 1e3 * min(out)


def synthetic():
    rng = np.random.default_rng(0)
    yy, xx = np.mgrid[:519, :1388]
    sky = yy < 200 + 60 * np.sin(xx / 150.0) + 20 * np.sin(xx / 23.0)
    img = np.where(sky, 0.75, 0.3) + 0.05 * rng.standard_normal((519, 1388))
    return np.clip(img, 0, 1)


def main():
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT
    gray = to_gray(load_image(path)) if path.is_file() else synthetic()
    print(f"image: {path if path.is_file() else 'synthetic'} {gray.shape}")
    msee(gray[:64, :64])  # compile
    fast = best_ms(lambda: msee(gray))
    st = canny_stack(gray)
    t_stack = best_ms(lambda: canny_stack(gray))
    t_sweep = best_ms(lambda: canny_sweep(gray, stack=st))

    def reference():
        count = np.zeros(gray.shape, np.uint8)
        for h in THESIS_HIGH_THRESHOLDS:
            count += canny(gray, sigma=2.0, high=h, low=0.4 * h)
        return count > 3

    ref = best_ms(reference, n=2)
    same = np.array_equal(reference(), msee(gray))
    print(
        f"MSEE fast path (19 thresholds): {fast:8.1f} ms (target <= 150 ms) "
        f"= gradients + NMS {t_stack:.1f} ms + all hystereses {t_sweep:.1f} ms"
    )
    print(
        f"19 separate Canny runs:         {ref:8.1f} ms; ratio {ref / fast:.1f}x; identical MSEE: "
        f"{same}"
    )


if __name__ == "__main__":
    main()
