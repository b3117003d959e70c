"""The ``skyline detect`` command (registered by :mod:`skyline.cli`).

``skyline detect IMG... [--method M] [--out FILE.parquet|.csv|.json] [--overlay DIR]``

For each image: the per-column skyline rows, the method, the DP path cost statistics,
the visible extent, the confidence and the verdict, and the seconds taken
(:func:`skyline.detection.detect`, with the model and the path verifiers shipped in
``skyline/models/``). Without ``--out`` a one-line summary per image is printed. A
progress bar runs over many images.

Bad input gets one line naming the file, never a traceback: the output locations are
checked before any work (``--out`` a file with a known suffix in a writable folder,
``--overlay`` a writable folder); an image that cannot be read, is a folder, is smaller
than 32x32 or has more than 100 megapixels (:func:`skyline.data.image.check_image`) is listed
and skipped; an overlay that cannot be written is listed and the batch goes on. Exit
status 0 when every image was processed; 1 when some image or overlay failed (the other
images are still processed and written); 2 for bad arguments (output location, model
file); 130 on Ctrl-C, after writing the images finished so far to ``X.partial.parquet``
(``.csv`` / ``.json``) beside the requested ``--out X.parquet``, so the requested file
never holds an incomplete batch (the process then ends at once, without waiting for the
image in progress).

Output files (one row per image): ``image_id`` (file stem; a stem that repeats in the
batch gets ``-2``, ``-3``, ... in input order), ``path``, ``method``,
``rows`` (float, NaN outside the visible extent or where no skyline; a JSON list in CSV,
``null`` for NaN in JSON), ``start_col`` / ``end_col`` (inclusive visible extent, thesis
5.2; -1 for ``no_horizon``), ``cost_mean`` / ``cost_std`` (nodal costs along the path,
eqs. 4.4 / 4.5), ``confidence`` (posterior probability in [0, 1] that the path is good,
4.5.7; empty / ``null`` when no shipped verifier fits, e.g. with ``--model``),
``verdict`` (``horizon``, ``no_horizon`` or ``unreliable``), ``seconds``, ``height``,
``width``. The Parquet file follows the detections contract of :mod:`skyline.data.io`.

``--max-work-pixels N``: a photo of more than N pixels (default 4,000,000) is detected at N
pixels and its rows are mapped back to its own columns and rows (``0``: no bound;
:class:`skyline.detection.DetectParams`).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

# The module top imports the standard library only: the command's parser is built from it
# (skyline.cli.build_parser); numpy and the detector are imported by run().

OUT_SUFFIXES = (".parquet", ".csv", ".json")


def add_parser(subparsers):
    """Register ``detect`` on the command's sub-parsers.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``skyline`` command's sub-parsers (:func:`skyline.cli.build_parser`).

    Returns
    -------
    argparse.ArgumentParser
        The ``detect`` parser (its ``func`` is :func:`run`).
    """
    from skyline.detection.methods import METHODS

    p = subparsers.add_parser(
        "detect",
        help="detect the skyline of photos with the shipped model",
        description="Detect the skyline (per-column rows) of each image with the shipped default "
        "model (thesis 3.5 / 4.5.5).",
    )
    p.add_argument(
        "images", nargs="+", metavar="IMG", help="image files (PNG, JPEG, BMP, TIFF; any bit depth)"
    )
    p.add_argument(
        "--method",
        default="default",
        choices=("default",) + METHODS,
        help="detection method (default: the one in the shipped model card)",
    )
    p.add_argument("--out", type=Path, help="write the results to FILE.parquet, .csv or .json")
    p.add_argument(
        "--overlay",
        type=Path,
        metavar="DIR",
        help="write IMAGE_skyline.png overlays (skyline in red) into DIR",
    )
    p.add_argument(
        "--model", type=Path, help="a model file (.npz SVM or .pt CNN) instead of the shipped one"
    )
    p.add_argument(
        "--max-work-pixels",
        type=_work_pixels,
        default=None,
        metavar="N",
        help="detect a photo of more than N pixels at N pixels (aspect kept) and map the rows "
        "back to its size (default: 4000000; 0: always at the photo's own size)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)
    return p


def _work_pixels(text):
    """``--max-work-pixels``: an integer >= 1024, or 0 for no bound."""
    import argparse

    try:
        n = int(text)
    except ValueError:
        n = -1
    if n != 0 and n < 32 * 32:
        raise argparse.ArgumentTypeError(
            f"expected 0 (no bound) or a pixel count >= {32 * 32}, got {text!r}"
        )
    return n


def _writable_folder(folder):
    """None when files can be created in ``folder`` (created if absent), else why not.

    Tried for real (a temporary file is made and removed) rather than with ``os.access``,
    which does not see read-only mounts and says yes to root."""
    import tempfile

    folder = Path(folder)
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        return f"{existing} is a file, not a folder"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".skyline-write-test.", dir=folder)
    except OSError as exc:
        return f"cannot write into {folder} ({exc.strerror or exc})"
    import os

    os.close(fd)
    os.unlink(tmp)
    return None


def check_outputs(out=None, overlay=None):
    """Check the output locations before any work: ``out`` is a file with a known suffix
    whose folder is writable, ``overlay`` a writable folder (created when absent).
    Returns the list of problems, each one line naming the path (empty when all is well).

    Parameters
    ----------
    out : str or Path, optional
        The ``--out`` file.
    overlay : str or Path, optional
        The ``--overlay`` folder.

    Returns
    -------
    list of str
    """
    problems = []
    if out is not None:
        out = Path(out)
        if out.is_dir():
            problems.append(
                f"--out {out}: is a folder; give a file name ending in {', '.join(OUT_SUFFIXES)}"
            )
        elif out.suffix.lower() not in OUT_SUFFIXES:
            problems.append(f"--out must end in {', '.join(OUT_SUFFIXES)}: {out}")
        else:
            why = _writable_folder(out.parent if str(out.parent) else Path("."))
            if why:
                problems.append(f"--out {out}: {why}")
    if overlay is not None:
        overlay = Path(overlay)
        if overlay.exists() and not overlay.is_dir():
            problems.append(f"--overlay {overlay}: is a file, not a folder")
        else:
            why = _writable_folder(overlay)
            if why:
                problems.append(f"--overlay {overlay}: {why}")
    return problems


def image_ids(paths):
    """One ``image_id`` per input path: the file stem, and for a stem seen before in the
    batch (the same name in another folder, ``a.png`` beside ``a.jpg``) the stem with the
    smallest suffix ``-2``, ``-3``, ... that no other input uses, so that ids and overlay
    files stay distinct.

    Parameters
    ----------
    paths : sequence of str or Path

    Returns
    -------
    list of str
        In the order of ``paths``.
    """
    stems = [Path(p).stem for p in paths]
    all_stems, taken, ids = set(stems), set(), []
    for stem in stems:
        cand = stem
        if cand in taken:
            k = 2
            while f"{stem}-{k}" in taken or f"{stem}-{k}" in all_stems:
                k += 1
            cand = f"{stem}-{k}"
        taken.add(cand)
        ids.append(cand)
    return ids


def partial_path(out):
    """Where the finished results of an interrupted run go: ``X.partial.parquet`` beside
    ``X.parquet``, so that the requested file never holds an incomplete batch.

    Parameters
    ----------
    out : str or Path
        The requested ``--out`` file.

    Returns
    -------
    Path
    """
    out = Path(out)
    return out.with_name(f"{out.stem}.partial{out.suffix}")


def _overlay(image, rows, path):
    import cv2
    import numpy as np

    from skyline.data.files import atomic_path
    from skyline.data.image import to_rgb8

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
    import numpy as np
    import pandas as pd

    from skyline.data.io import DETECT_COLUMNS, atomic_path, write_detections

    suffix = out.suffix.lower()
    df = pd.DataFrame(records, columns=list(DETECT_COLUMNS))
    if suffix == ".parquet":
        write_detections(df, out)
        return

    def finite(v):
        return float(v) if np.isfinite(v) else None

    plain = [
        {
            **r,
            "rows": [finite(v) for v in r["rows"]],
            "cost_mean": finite(r["cost_mean"]),
            "cost_std": finite(r["cost_std"]),
            "confidence": finite(r["confidence"]),
        }
        for r in records
    ]
    with atomic_path(out) as tmp:
        if suffix == ".json":
            tmp.write_text(json.dumps(plain, indent=1, allow_nan=False))
        else:
            df = pd.DataFrame(plain, columns=df.columns)
            df["rows"] = [json.dumps(r) for r in df["rows"]]
            df.to_csv(tmp, index=False)


def run(args):
    """Run ``skyline detect``; returns the exit status (0 all processed, 1 some image
    failed or the results could not be written, 2 bad arguments, 130 interrupted).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``detect`` arguments.

    Returns
    -------
    int
    """
    import signal
    import threading

    import numpy as np

    from skyline.cli.startup import imports_done, progress
    from skyline.data.image import MAX_PIXELS, check_image, load_image
    from skyline.detection import DEFAULT_MAX_WORK_PIXELS, DetectParams, detect, model_problem
    from skyline.edgeless.dcsi import load_model
    from skyline.errors import SkylineError

    problems = check_outputs(args.out, args.overlay)
    if problems:
        for msg in problems:
            print(f"skyline detect: {msg}", file=sys.stderr)
        return 2
    model = None
    if args.model is not None:
        try:
            model, _ = load_model(args.model)
        except SkylineError as exc:
            print(f"skyline detect: {exc}", file=sys.stderr)
            return 2
        problem = model_problem(model, args.method)
        if problem:  # once, naming the file, rather than once per photo
            print(f"skyline detect: --model {args.model}: {problem}", file=sys.stderr)
            return 2
    work = getattr(args, "max_work_pixels", None)
    params = DetectParams(
        max_work_pixels=DEFAULT_MAX_WORK_PIXELS if work is None else (work or None)
    )
    ids = image_ids(args.images)
    dup = sorted({Path(n).stem for i, n in zip(ids, args.images) if i != Path(n).stem})
    if dup:
        print(
            f"skyline detect: file name(s) {', '.join(dup)} repeat in this batch; the repeats get "
            "image_id NAME-2, NAME-3, ... (see the path column)",
            file=sys.stderr,
        )
    records, failed, interrupted, crashed = [], [], False, []
    bar = progress(
        list(zip(args.images, ids)),
        desc="skyline detect",
        unit="img",
        disable=args.quiet or len(args.images) < 2,
    )
    stop, done = threading.Event(), threading.Event()

    def work():
        # Ctrl-C is the main thread's: delivered to this thread (or to the native threads it
        # starts, which inherit the mask) it would interrupt their system calls mid-work.
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            for name, image_id in bar:
                if stop.is_set():
                    return
                _one(Path(name), image_id)
        except BaseException as exc:  # noqa: BLE001 - re-raised by the main thread
            crashed.append(exc)
        finally:
            done.set()

    def _one(path, image_id):
        try:
            image = check_image(load_image(path, max_pixels=MAX_PIXELS), str(path))
            det = detect(image, args.method, params, model=model)
        except (SkylineError, OSError, ValueError) as exc:
            msg = str(exc) if str(path) in str(exc) else f"{path}: {exc}"
            failed.append(msg)
            bar.write(f"skyline detect: cannot process {msg}", file=sys.stderr)
            return
        finally:
            imports_done()
        if stop.is_set():  # interrupted during this image: it is not reported
            return
        rec = det.as_record(image_id)
        rec.update(path=str(path), height=int(image.shape[0]), width=int(image.shape[1]))
        records.append(rec)
        if args.overlay is not None:
            target = args.overlay / f"{image_id}_skyline.png"
            try:
                _overlay(image, det.rows, target)
            except OSError as exc:  # the batch goes on; the image is listed as failed
                msg = f"{target}: cannot write the overlay ({exc.strerror or exc})"
                failed.append(msg)
                bar.write(f"skyline detect: {msg}", file=sys.stderr)
        if args.out is None:
            r = det.rows[np.isfinite(det.rows)]
            bar.write(
                f"{path}: {det.verdict} (confidence {det.confidence:.2f}), {det.method}, "
                f"columns {det.start_col}-{det.end_col}, mean row "
                f"{r.mean() if r.size else float('nan'):.1f}, cost mean {det.cost_mean:.4f} "
                f"sd {det.cost_std:.4f}, {det.seconds:.3f} s"
            )

    # The images are processed in a worker thread so that Ctrl-C is handled at once: the
    # main thread waits in short, interruptible joins, while a long numpy / torch call of
    # the worker could otherwise hold the KeyboardInterrupt back for seconds. The worker is
    # a daemon: an interrupted run does not wait for the image in progress.
    worker = threading.Thread(target=work, name="skyline-detect", daemon=True)
    worker.start()
    try:
        # (not Thread.join: interrupted by Ctrl-C it can report a running thread as ended)
        while not done.wait(0.05):
            pass
    except KeyboardInterrupt:
        interrupted = True
        stop.set()
    if not interrupted:
        bar.close()
        if crashed:
            raise crashed[0]
    records = list(records)  # what is finished now; the worker appends no more after stop
    # a second Ctrl-C must not cut the writing of what is finished (it takes milliseconds)
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if interrupted else None
    try:
        target = args.out if args.out is None or not interrupted else partial_path(args.out)
        written = None
        if target is not None and records:
            try:
                _write(records, target)
                written = target
            except OSError as exc:
                print(
                    f"skyline detect: cannot write {target} ({exc.strerror or exc}); "
                    f"the results of {len(records)} image(s) are lost",
                    file=sys.stderr,
                )
                if not interrupted:
                    return 1
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    if interrupted:
        where = f"; the finished results are in {written}" if written else ""
        print(
            f"skyline detect: interrupted after {len(records)} of {len(args.images)} "
            f"image(s){where}",
            file=sys.stderr,
        )
        # End the process now, everything finished being written and flushed: the image in
        # progress may be deep in a native call (torch, numba), and a normal interpreter
        # shutdown takes seconds and can make C++ runtimes abort under a running thread.
        import os

        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    if failed:
        if len(args.images) > 1:
            print(
                f"skyline detect: {len(failed)} problem(s) in {len(args.images)} image(s), listed "
                "above",
                file=sys.stderr,
            )
        return 1
    return 0
