"""Speed of the DCSI fast paths against the per-patch reference, on a 519x1388 image.

    .venv/bin/python bench/bench_dcsi.py [IMAGE]

Prints, measured in this run, the seconds of
* the fast path (SVM: correlation + window filters; CNN: fully convolutional, dilated),
* the per-patch reference of thesis 3.5.1 batched by image row (all patches of a row are
  extracted, normalized and classified in one call: ``decision_reference``),
* the literal per-pixel reference (one patch sliced from the once-padded image,
  normalized and classified per pixel), timed on a random sample of pixels and scaled to the whole
  image,
and the speed ratios. Threads: OMP / torch as set by the environment (default 2 here).
Default image: a web-dev10 photo of the real-data folder (``SKYLINE_SHARED_DATA``, see
docs/testing.md, "Development data") when present, else a textured random image.
"""

import os
import sys
import time
from pathlib import Path

import numpy as np
import torch

from skyline.edgeless import cnn, dcsi
from skyline.data.image import load_image, to_gray
from skyline.edgeless.patches import normalize_patches, pad

torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "2")))
DATA = Path(
    os.environ.get(
        "SKYLINE_SHARED_DATA", Path(__file__).resolve().parent.parent.parent / "shared" / "data"
    )
)
DEFAULT = DATA / "web-dev10" / "images" / "R_GImag0001.png"


def best(f, n=3):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main(path=None):
    path = path or DEFAULT
    if os.path.exists(path):
        gray = to_gray(load_image(path))
    else:  # no real photo: a textured random image of the thesis's size
        gray = np.random.default_rng(0).random((519, 1388))
    h, w = gray.shape
    rng = np.random.default_rng(0)
    svm = {
        norm: dcsi.SVMModel(coef=rng.normal(size=256) / 16, intercept=0.1, normalization=norm)
        for norm in ("global", "minmax")
    }
    torch.manual_seed(0)
    net = cnn.PatchCNN()
    sample = np.stack([rng.integers(0, h, 2000), rng.integers(0, w, 2000)], axis=1)
    print(
        f"image {h}x{w} ({path if os.path.exists(path) else 'random'}), torch threads "
        f"{torch.get_num_threads()}"
    )
    print(
        f"{'classifier':<14}{'fast s':>9}{'row-ref s':>11}{'pixel-ref s':>13}"
        f"{'x row-ref':>11}{'x pixel-ref':>13}"
    )
    for name, model, n_pix in [
        ("svm global", svm["global"], 2000),
        ("svm minmax", svm["minmax"], 2000),
        ("cnn", net, 500),
    ]:
        dcsi.decision_values(gray, model)  # warm-up
        fast = best(lambda: dcsi.decision_values(gray, model))
        row = best(lambda: dcsi.decision_reference(gray, model), n=1)
        pts = sample[:n_pix]
        norm = "global" if name == "cnn" else model.normalization

        padded = pad(gray)  # padded once; per pixel: slice, normalize, classify

        def per_pixel():
            for r, c in pts:
                x = normalize_patches(padded[r : r + 16, c : c + 16].reshape(1, 256), norm)
                if name == "cnn":
                    cnn.patch_logits(net, x)
                else:
                    model.decision(x)

        pix = best(per_pixel, n=1) / len(pts) * h * w
        print(
            f"{name:<14}{fast:>9.4f}{row:>11.3f}{pix:>13.1f}{row / fast:>11.1f}{pix / fast:>13.0f}"
        )


if __name__ == "__main__":
    main(*sys.argv[1:2])
