"""End-to-end speed of ``skyline.detect`` per image, and where the time goes.

    .venv/bin/python bench/bench_detect.py [IMAGES...]

Default images: the 519x1388 photos of ../shared/data/web-dev10. Prints the seconds per
image (best of 3 passes, load included) of the default and of every method with the
shipped models, then a breakdown of the default method by stage (load, grey, context
network, DCSI, edges, DP, verdict), each measured on its own. The target of the default
is <= 0.15 s per 519x1388 photo on 2 cores.
"""

import glob
import os
import sys
import time

import cv2
import numpy as np
import torch

from skyline import context as _context
from skyline import dcsi as _dcsi
from skyline import fusion as _fusion
from skyline.detection import (METHODS, default_context_model, default_model, detect, shipped_parameters,
                            parse_context, parse_method)
from skyline.dp import shortest_path
from skyline.image import load_image, to_gray

torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "2")))


def _best(fn, paths, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for p in paths:
            fn(p)
        best = min(best, (time.perf_counter() - t) / len(paths))
    return best


def breakdown(paths, method):
    """Seconds per image of each stage of ``method`` (a ``ctx+`` or a thesis method)."""
    p = shipped_parameters()
    use_ctx, base = parse_context(method)
    images = [load_image(q) for q in paths]
    grays = [to_gray(im) for im in images]
    stages = {"load": _best(load_image, paths), "grey": _best(to_gray, images)}
    if use_ctx:
        net = default_context_model()[0]
        ww = int(p.get("context", {}).get("work_width", 256))
        stages["context network"] = _best(lambda im: _context.sky_probability(im, net, ww, full_size=False,
                                                                          flip=True), images)
    fusion = base.split("+")[-1] if "+" in base else None
    regions = [None] * len(grays)
    nats = p.get("context", {}).get("evidence_nats") if use_ctx else None
    if nats is not None:  # the fine evidence only inside the network's band (as detect does)
        net = default_context_model()[0]
        ww = int(p.get("context", {}).get("work_width", 256))
        regions = []
        for im, g in zip(images, grays):
            ps = _context.sky_probability(im, net, ww, full_size=False, flip=True)
            split = _context.relative_split_cost(cv2.resize(ps, g.shape[::-1]), g.shape[0] / ps.shape[0])
            regions.append(_context.evidence_region(split, nats))
        print(f"evidence region: {100 * np.mean([r.mean() for r in regions]):.0f} % of the pixels")
    pairs = list(zip(grays, regions))
    if not base.startswith("bnd+"):
        clf, _, fusion = parse_method(base)
        model = default_model(clf)
        norm = p.get("score_norm", "minmax")
        norm = norm.get(clf, "minmax") if isinstance(norm, dict) else norm
        stages["DCSI"] = _best(lambda gr: _dcsi.dcsi(gr[0], model, norm, region=gr[1]), pairs)
    if fusion in ("canny", "msee"):
        stages[f"edges ({fusion})"] = _best(lambda gr: _fusion.edge_map(gr[0], fusion, p, region=gr[1]), pairs)
    cost = np.random.default_rng(0).random(grays[0].shape)
    stages["DP"] = _best(lambda _: shortest_path(cost, 1, 0.0), paths[:3])
    if use_ctx:
        h, w = grays[0].shape
        ps = np.random.default_rng(0).random((h, w)).astype(np.float32)
        stages["band cost + verdict"] = _best(
            lambda _: (_context.band_cost(_context.relative_split_cost(cv2.resize(ps, (w, h))), 8.0),
                       _context.column_evidence(ps, cost[0])), paths[:3])
    return stages


def main(paths):
    paths = paths or sorted(glob.glob("../shared/data/web-dev10/images/*.png"))
    if not paths:
        sys.exit("no images given and ../shared/data/web-dev10 is absent")
    default = shipped_parameters().get("method")
    for q in paths[:1]:
        detect(load_image(q))  # warm-up (numba, torch)
    print(f"{len(paths)} images, torch threads {torch.get_num_threads()}, default method {default}")
    methods = ["default"] + [m for m in METHODS if not m.endswith("+gr")]
    for method in methods:
        try:
            s = _best(lambda q: detect(load_image(q), method=method), paths)
        except ValueError as exc:  # e.g. no shipped context network
            print(f"{method:<24} skipped: {exc}")
            continue
        print(f"{method:<24} {s:.3f} s / image")
    print(f"\nbreakdown of the default ({default}), s / image:")
    for stage, s in breakdown(paths, default).items():
        print(f"  {stage:<22} {s:.4f}")


if __name__ == "__main__":
    main(sys.argv[1:])
