"""End-to-end speed of ``skyline.detect`` per image, and where the time goes.

    .venv/bin/python bench/bench_detect.py [IMAGES...]

Default images: the 519x1388 photos of ``web-dev10`` in the real-data folder
(``SKYLINE_SHARED_DATA``, see docs/testing.md, "Development data"). Prints, per image (best
of 3 passes), the wall and the CPU seconds (``time.process_time``: all threads of the
process; on a machine shared with other work the CPU time is the steadier figure) of the
default and of every method with the shipped models, load included; then the default
method stage by stage as :func:`skyline.detection.detect` runs it (load, grey, sky net,
band cost + evidence region, DCSI, edges, fusion + DP, verdict); then the fast paths of this release
against their references, measured in the same run, as ratios; the default without the edge thread
(``SKYLINE_EDGE_THREAD=0``). torch threads: ``OMP_NUM_THREADS`` (default 2). The target of the
default is <= 0.1 s per 519x1388 photo on 2 cores.
"""

import glob
import os
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import torch

from skyline.confidence import assess as _confidence
from skyline import context as _context
from skyline.edgeless import dcsi as _dcsi
from skyline.edges import msee as _edges
from skyline.edgeless import fusion as _fusion
from skyline.detection import (
    METHODS,
    DetectParams,
    default_context_model,
    default_context_patches,
    default_model,
    detect,
)
from skyline.dp import shortest_path
from skyline.data.image import clahe, load_image, to_gray

torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "2")))


def _best(fn, items, repeat=3):
    """Best-of-``repeat`` (wall, CPU) seconds per item of ``fn`` over ``items``."""
    wall = cpu = np.inf
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        for it in items:
            fn(it)
        wall = min(wall, (time.perf_counter() - t) / len(items))
        cpu = min(cpu, (time.process_time() - c) / len(items))
    return wall, cpu


def breakdown(paths, method):
    """(wall, CPU) seconds per image of each stage of ``method`` as detect runs it, with the
    parameters detect resolves for it (:meth:`skyline.detection.DetectParams.resolve`)."""
    r = DetectParams().resolve(method, verified=False)
    images = [load_image(q) for q in paths]
    grays = [to_gray(im) for im in images]
    stages = {"load": _best(load_image, paths), "grey": _best(to_gray, images)}
    regions, bands, psky = [None] * len(paths), [None] * len(paths), [None] * len(paths)
    if r.context:
        net = default_context_model()[0]
        ww, flip = r.ctx_work_width, r.ctx_flip
        stages["sky net"] = _best(
            lambda im: _context.sky_probability(im, net, ww, full_size=False, flip=flip), images
        )
        small = [_context.sky_probability(im, net, ww, full_size=False, flip=flip) for im in images]

        def band(i):
            h, w = grays[i].shape
            ps = cv2.resize(small[i], (w, h), interpolation=cv2.INTER_LINEAR)
            split = _context.relative_split_cost(ps, rows_per_unit=h / small[i].shape[0])
            region = (
                None
                if not np.isfinite(r.evidence_nats)
                else _context.evidence_region(split, r.evidence_nats, basin_nats=r.basin_nats)
            )
            return ps, _context.band_cost(split, tau=r.ctx_tau, margin=r.ctx_margin), region

        stages["band cost + region"] = _best(band, range(len(paths)))
        psky, bands, regions = zip(*[band(i) for i in range(len(paths))])
        print(
            f"evidence region: {100 * np.mean([g.mean() for g in regions if g is not None]):.0f} % "
            "of the pixels"
        )
    fusion, clf = r.fusion, r.classifier
    dgrays = grays
    if clf is not None:
        # the patch classifier detect runs: for ctx+cnn the real-photo CNN the card ships
        model = default_context_patches() if r.context and clf == "cnn" else None
        model = default_model(clf) if model is None else model
        # a ctx+cnn method's DCSI sees the CLAHE grey its patch CNN was trained on (card clahe_clip)
        clip = r.ctx_clahe_clip if r.context and clf == "cnn" else 0.0
        if clip:
            dgrays = [clahe(g, clip) for g in grays]
            stages["CLAHE"] = _best(lambda i: clahe(grays[i], clip), range(len(paths)))
        stages["DCSI"] = _best(
            lambda i: _dcsi.dcsi(dgrays[i], model, r.score_norm, region=regions[i]),
            range(len(paths)),
        )
    if fusion in ("canny", "msee"):
        stages[f"edges ({fusion})"] = _best(
            lambda i: _fusion.edge_map(grays[i], fusion, r.edge_params, region=regions[i]),
            range(len(paths)),
        )
    costs = []
    for i in range(len(paths)):
        s = (
            _dcsi.dcsi(dgrays[i], model, r.score_norm, region=regions[i])
            if "DCSI" in stages
            else np.zeros(grays[i].shape)
        )
        e = (
            _fusion.edge_map(grays[i], fusion, r.edge_params, region=regions[i])
            if fusion in ("canny", "msee")
            else None
        )
        costs.append((s, e))

    def fuse_dp(i):
        s, e = costs[i]
        cost = _fusion.boosted_cost(s, e, r.boost) if e is not None else _dcsi.score_to_cost(s)
        if bands[i] is not None:
            cost = cost + r.ctx_weight * bands[i]
        return shortest_path(
            cost,
            delta=r.delta,
            link_weight=r.link_weight,
            intra_stage=bool(r.context and r.ctx_intra_stage),
        )

    stages["fusion + DP"] = _best(fuse_dp, range(len(paths)))
    if r.context:
        results = [fuse_dp(i) for i in range(len(paths))]

        def verdict(i):
            ev = _context.column_evidence(psky[i], results[i].rows, confident=r.confident)
            a = _confidence.assess_context(
                ev,
                results[i].rows,
                grays[i].shape[0],
                threshold=r.threshold,
                no_horizon_share=r.no_horizon_share,
                min_run=r.min_run,
                agreement_floor=r.agreement_floor,
            )
            return _confidence.apply_extent(results[i].rows, a)

        stages["verdict"] = _best(verdict, range(len(paths)))
    return stages


def _split_reference(p_sky, rows_per_unit):
    # relative_split_cost before the fused pass: split_cost, divided, minus the column minimum
    s = _context.split_cost(p_sky) / float(rows_per_unit)
    s -= s.min(axis=0, keepdims=True)
    return s


def _magnitude_reference(dx, dy):
    mag = np.sqrt(dx * dx + dy * dy)
    m = mag.max()
    if m > 0:
        mag /= m
    return mag


def _score_reference(raw):
    # raw_to_score "minmax" before: normalized over the whole image, then 0 outside the region
    known = np.isfinite(raw)
    values = raw[known]
    lo, hi = float(np.min(values)), float(np.max(values))
    out = (raw - lo) / (hi - lo)
    out[~known] = 0.0
    return out


def _evidence_reference(p_sky, rows, level=0.5, share=0.97, confident=0.9):
    # column_evidence before: float64 map, means of boolean maps, np.isin of the top labels
    p = np.asarray(p_sky, dtype=np.float64)
    H, W = p.shape
    sky = p > level
    frac = sky.mean(axis=0)
    n, labels = cv2.connectedComponents(sky.astype(np.uint8), connectivity=4)
    top = np.isin(labels, np.unique(labels[0][sky[0]])) & sky
    ok = np.isfinite(rows)
    above = np.arange(H)[:, None] < np.where(ok, rows, 0)[None, :]
    agreement = np.where(ok, (top == above).mean(axis=0), np.nan)
    need = 1.0 - share
    skyline = ((p >= confident).mean(axis=0) >= need) & (
        (p <= 1.0 - confident).mean(axis=0) >= need
    )
    return frac >= share, frac <= 1 - share, agreement, skyline


def _gray_reference(gray):
    return gray.astype(np.float64)  # to_gray of a float64 grey before: a copy


def ratios(paths):
    """Fast path / reference, (wall, CPU) seconds per image, measured here."""
    images = [load_image(q) for q in paths]
    grays = [to_gray(im) for im in images]
    rng = np.random.default_rng(0)
    maps = [
        cv2.resize(rng.random((g.shape[0] // 5, 256)).astype(np.float32), g.shape[::-1])
        for g in grays
    ]
    model = default_model("cnn")
    raws = []
    for g, m in zip(grays, maps):
        region = _context.evidence_region(_context.relative_split_cost(m, 5.0), 128.0)
        raw = rng.normal(size=g.shape)
        raw[~region] = np.nan
        raws.append(raw)
    paths_rows = [
        np.argmin(_context.relative_split_cost(m, 5.0), axis=0).astype(np.float64) for m in maps
    ]
    out = {
        "DCSI normalization (region)": (
            _best(lambda r: _dcsi.raw_to_score(r, model, "minmax"), raws),
            _best(_score_reference, raws),
        ),
        "grey of a grey (view)": (_best(to_gray, grays), _best(_gray_reference, grays)),
        "split cost (fused pass)": (
            _best(lambda m: _context.relative_split_cost(m, 5.0), maps),
            _best(lambda m: _split_reference(m, 5.0), maps),
        ),
        "column evidence (counts)": (
            _best(
                lambda i: _context.column_evidence(maps[i], paths_rows[i], confident=0.9),
                range(len(maps)),
            ),
            _best(lambda i: _evidence_reference(maps[i], paths_rows[i]), range(len(maps))),
        ),
        "gradient magnitude (fused)": (
            _best(lambda g: _edges.gradient_magnitude(g), grays),
            _best(lambda g: _magnitude_reference(*_edges.smoothed_gradient(g, 2.0)), grays),
        ),
    }
    return out


def main(paths):
    web = Path(
        os.environ.get(
            "SKYLINE_SHARED_DATA", Path(__file__).resolve().parent.parent.parent / "shared" / "data"
        )
    )
    web = web / "web-dev10" / "images"
    paths = paths or sorted(glob.glob(str(web / "*.png")))
    if not paths:
        sys.exit(f"no images given and {web} is absent")
    default = DetectParams().resolve().method
    for q in paths[:1]:
        detect(load_image(q))  # warm-up (numba, torch)
    print(
        f"{len(paths)} images, torch threads {torch.get_num_threads()}, default method {default}, "
        f"load average {os.getloadavg()[0]:.1f}"
    )
    print(f"{'method':<24} {'wall s':>8} {'CPU s':>8}  per image, load included")
    methods = ["default"] + [m for m in METHODS if not m.endswith("+gr")]
    for method in methods:
        try:
            w, c = _best(lambda q: detect(load_image(q), method=method), paths)
        except ValueError as exc:  # e.g. no shipped context network
            print(f"{method:<24} skipped: {exc}")
            continue
        print(f"{method:<24} {w:8.3f} {c:8.3f}")
    # the default without the edge thread (every stage in turn)
    os.environ["SKYLINE_EDGE_THREAD"] = "0"
    w, c = _best(lambda q: detect(load_image(q)), paths)
    del os.environ["SKYLINE_EDGE_THREAD"]
    print(f"{'default, serial':<24} {w:8.3f} {c:8.3f}  (SKYLINE_EDGE_THREAD=0: no edge thread)")
    print(f"\nbreakdown of the default ({default}), s / image:")
    print(f"  {'stage':<24} {'wall':>7} {'CPU':>7}")
    for stage, (w, c) in breakdown(paths, default).items():
        print(f"  {stage:<24} {w:7.4f} {c:7.4f}")
    print("\nfast paths against their references (same run), s / image:")
    print(
        f"  {'':<28} {'fast wall':>9} {'ref wall':>9} {'ratio':>6} {'fast CPU':>9} {'ref CPU':>9} "
        f"{'ratio':>6}"
    )
    for name, ((fw, fc), (rw, rc)) in ratios(paths).items():
        print(f"  {name:<28} {fw:9.4f} {rw:9.4f} {rw / fw:6.2f} {fc:9.4f} {rc:9.4f} {rc / fc:6.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
