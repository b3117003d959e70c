"""The ``skyline detect`` command (registered by :mod:`skyline.cli`).

``skyline detect IMG... [--method M] [--out FILE.parquet|.csv|.json] [--overlay DIR]``

For each image: the per-column skyline rows, the method, the DP path cost statistics,
the visible extent, the confidence and the verdict, and the seconds taken
(:func:`skyline.detect.detect`, with the model and the path verifiers shipped in
``skyline/models/``). Without ``--out`` a one-line summary per image is printed. A
progress bar runs over many images. Exit status 0 when every image was processed; 1,
with a message naming each file that could not be read, otherwise (the other images are
still processed and written).

Output files (one row per image): ``image_id`` (file stem), ``path``, ``method``,
``rows`` (float, NaN outside the visible extent or where no skyline; a JSON list in CSV,
``null`` for NaN in JSON), ``start_col`` / ``end_col`` (inclusive visible extent, thesis
5.2; -1 for ``no_horizon``), ``cost_mean`` / ``cost_std`` (nodal costs along the path,
eqs. 4.4 / 4.5), ``confidence`` (posterior probability in [0, 1] that the path is good,
4.5.7; empty / ``null`` when no shipped verifier fits, e.g. with ``--model``),
``verdict`` (``horizon``, ``no_horizon`` or ``unreliable``), ``seconds``, ``height``,
``width``. The Parquet file follows the detections contract of :mod:`skyline.io`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

OUT_SUFFIXES = (".parquet", ".csv", ".json")


def add_parser(subparsers):
    """Register ``detect`` on an ``argparse`` sub-parser collection."""
    from .detect import METHODS

    p = subparsers.add_parser(
        "detect", help="detect the skyline of photos with the shipped model",
        description="Detect the skyline (per-column rows) of each image with the shipped default "
                    "model (thesis 3.5 / 4.5.5).")
    p.add_argument("images", nargs="+", metavar="IMG", help="image files (PNG, JPEG, BMP, TIFF; any bit depth)")
    p.add_argument("--method", default="default", choices=("default",) + METHODS,
                   help="detection method (default: the one in the shipped model card)")
    p.add_argument("--out", type=Path, help="write the results to FILE.parquet, .csv or .json")
    p.add_argument("--overlay", type=Path, metavar="DIR",
                   help="write IMAGE_skyline.png overlays (skyline in red) into DIR")
    p.add_argument("--model", type=Path, help="a model file (.npz SVM or .pt CNN) instead of the shipped one")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)
    return p


def _overlay(image, rows, path):
    import cv2

    from .image import to_rgb8
    from .io import atomic_path

    rgb = to_rgb8(image).copy()
    cols = np.flatnonzero(np.isfinite(rows))
    if cols.size:
        pts = np.stack([cols, np.round(rows[cols]).astype(np.int64)], axis=1).astype(np.int32)
        thick = max(1, int(round(rgb.shape[0] / 400)))
        cv2.polylines(rgb, [pts.reshape(-1, 1, 2)], False, (255, 0, 0), thick)
    ok, buf = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    with atomic_path(path) as tmp:
        tmp.write_bytes(buf.tobytes())


def _write(records, out):
    import pandas as pd

    from .io import DETECT_COLUMNS, atomic_path, write_detections

    suffix = out.suffix.lower()
    df = pd.DataFrame(records, columns=list(DETECT_COLUMNS))
    if suffix == ".parquet":
        write_detections(df, out)
        return
    def finite(v):
        return float(v) if np.isfinite(v) else None

    plain = [{**r, "rows": [finite(v) for v in r["rows"]], "cost_mean": finite(r["cost_mean"]),
              "cost_std": finite(r["cost_std"]), "confidence": finite(r["confidence"])}
             for r in records]
    with atomic_path(out) as tmp:
        if suffix == ".json":
            tmp.write_text(json.dumps(plain, indent=1, allow_nan=False))
        else:
            df = pd.DataFrame(plain, columns=df.columns)
            df["rows"] = [json.dumps(r) for r in df["rows"]]
            df.to_csv(tmp, index=False)


def run(args):
    """Run ``skyline detect``; returns the exit status."""
    from tqdm import tqdm

    from .dcsi import load_model
    from .detect import detect
    from .errors import SkylineError
    from .image import load_image

    if args.out is not None and args.out.suffix.lower() not in OUT_SUFFIXES:
        print(f"skyline detect: --out must end in {', '.join(OUT_SUFFIXES)}: {args.out}", file=sys.stderr)
        return 2
    model = None
    if args.model is not None:
        try:
            model, _ = load_model(args.model)
        except SkylineError as exc:
            print(f"skyline detect: {exc}", file=sys.stderr)
            return 2
    records, failed = [], []
    bar = tqdm(args.images, desc="skyline detect", unit="img", file=sys.stderr,
               disable=args.quiet or len(args.images) < 2)
    for name in bar:
        path = Path(name)
        try:
            image = load_image(path)
            det = detect(image, method=args.method, model=model)
        except (SkylineError, OSError, ValueError) as exc:
            msg = str(exc) if str(path) in str(exc) else f"{path}: {exc}"
            failed.append(msg)
            tqdm.write(f"skyline detect: cannot process {msg}", file=sys.stderr)
            continue
        rec = det.as_record(path.stem)
        rec.update(path=str(path), height=int(image.shape[0]), width=int(image.shape[1]))
        records.append(rec)
        if args.overlay is not None:
            _overlay(image, det.rows, args.overlay / f"{path.stem}_skyline.png")
        if args.out is None:
            r = det.rows[np.isfinite(det.rows)]
            tqdm.write(f"{path}: {det.verdict} (confidence {det.confidence:.2f}), {det.method}, "
                       f"columns {det.start_col}-{det.end_col}, mean row "
                       f"{r.mean() if r.size else float('nan'):.1f}, cost mean {det.cost_mean:.4f} "
                       f"sd {det.cost_std:.4f}, {det.seconds:.3f} s")
    if args.out is not None and records:
        _write(records, args.out)
    if failed:
        print(f"skyline detect: {len(failed)} of {len(args.images)} image(s) could not be processed:",
              file=sys.stderr)
        for msg in failed:
            print(f"  {msg}", file=sys.stderr)
        return 1
    return 0
