"""End-to-end speed of ``skyline.detect`` (load, DCSI, fusion edges, DP) per image.

    .venv/bin/python bench/bench_detect.py [IMAGES...]

Default images: the 519x1388 photos of ../shared/data/web-dev10. Prints the seconds per
image (best of 3 passes) of every method with the shipped model, load included;
the target is <= 0.3 s per 519x1388 image on 2 cores.
"""

import glob
import os
import sys
import time

import numpy as np
import torch

from skyline.detect import METHODS, detect, model_card
from skyline.image import load_image

torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "2")))


def main(paths):
    paths = paths or sorted(glob.glob("../shared/data/web-dev10/images/*.png"))
    if not paths:
        sys.exit("no images given and ../shared/data/web-dev10 is absent")
    default = model_card()["parameters"]["method"]
    methods = ["default"] + [m for m in METHODS if not m.endswith("+gr")]
    for p in paths[:1]:
        detect(load_image(p))  # warm-up (numba, torch)
    print(f"{len(paths)} images, torch threads {torch.get_num_threads()}, default method {default}")
    for method in methods:
        best = np.inf
        for _ in range(3):
            t = time.perf_counter()
            for p in paths:
                detect(load_image(p), method=method)
            best = min(best, (time.perf_counter() - t) / len(paths))
        print(f"{method:<18} {best:.3f} s / image")


if __name__ == "__main__":
    main(sys.argv[1:])
