"""What ``skyline localize`` and ``skyline locate`` share: the lens arguments' check and the
loop over the photos (a progress bar, one line per photo that fails, the others kept,
the overlays and the records)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

__all__ = ["lens_problem", "run_photos", "write_overlay"]


def lens_problem(command, focal_px, fov_deg):
    """The message for a focal length or field of view that cannot be, or None.

    Parameters
    ----------
    command : str
        The sub-command (named in the message).
    focal_px, fov_deg : float or None
        ``--focal-px`` / ``--fov-deg`` (one of them is None).

    Returns
    -------
    str or None
    """
    for name, v in (("--focal-px", focal_px), ("--fov-deg", fov_deg)):
        if v is not None and not (v > 0 and (name == "--focal-px" or v < 180)):
            return (
                f"skyline {command}: {name} must be positive (and a field of view below 180): {v}"
            )
    return None


def run_photos(command, images, process, *, describe, quiet=False, overlay=None, overlay_suffix=""):
    """Run ``process`` on each photo of ``images``, in turn, with a progress bar; a photo that
    cannot be read or processed is one line naming it, and the others go on.

    Parameters
    ----------
    command : str
        The sub-command (``localize``, ``locate``), named in the messages.
    images : sequence of str
        The photos.
    process : callable
        ``process(image, path)`` -> a result with ``as_record()``, ``rows`` and
        ``rendered_rows``.
    describe : callable
        ``describe(path, result)`` -> the line printed per photo, or None to print nothing.
    quiet : bool
        No progress bar.
    overlay : Path, optional
        The folder of ``IMAGE<overlay_suffix>.png`` overlays
        (:func:`write_overlay`).
    overlay_suffix : str

    Returns
    -------
    records : list of dict
        The results' records, each with ``path``.
    failed : list of str
        One message per photo that failed.
    """
    from skyline.cli.startup import imports_done, progress
    from skyline.data.image import load_image
    from skyline.errors import SkylineError

    records, failed = [], []
    bar = progress(images, desc=f"skyline {command}", unit="img", disable=quiet or len(images) < 2)
    for name in bar:
        path = Path(name)
        try:
            image = load_image(path)
            res = process(image, path)
        except (SkylineError, OSError, ValueError) as exc:
            msg = str(exc) if str(path) in str(exc) or path.stem in str(exc) else f"{path}: {exc}"
            failed.append(msg)
            bar.write(f"skyline {command}: cannot process {msg}", file=sys.stderr)
            continue
        finally:
            imports_done()
        rec = res.as_record()
        rec["path"] = str(path)
        records.append(rec)
        if overlay is not None:
            write_overlay(
                image,
                res.rows,
                res.rendered_rows,
                Path(overlay) / f"{path.stem}{overlay_suffix}.png",
            )
        line = describe(path, res)
        if line is not None:
            bar.write(line)
    if failed:
        print(
            f"skyline {command}: {len(failed)} of {len(images)} photo(s) could not be {command}d:",
            file=sys.stderr,
        )
        for msg in failed:
            print(f"  {msg}", file=sys.stderr)
    return records, failed


def write_overlay(image, rows, rendered, path):
    """The photo with its detected skyline (red) and the DEM's (cyan), as a PNG written
    atomically.

    Parameters
    ----------
    image : ndarray
    rows, rendered : (W,) array_like
        The detected and the rendered skyline (rows per column, NaN where none).
    path : str or Path
    """
    import cv2

    from skyline.data.files import atomic_path
    from skyline.data.image import to_rgb8

    rgb = to_rgb8(image).copy()
    thick = max(1, int(round(rgb.shape[0] / 400)))
    for r, colour in ((rendered, (0, 255, 255)), (rows, (255, 0, 0))):
        r = np.asarray(r, np.float64)
        ok = np.isfinite(r) & (r > -1e4) & (r < 1e4)
        # one polyline per run of finite columns
        edges = np.flatnonzero(np.diff(np.r_[0, ok.astype(np.int8), 0]))
        for a, b in zip(edges[::2], edges[1::2]):
            cols = np.arange(a, b)
            pts = np.stack([cols, np.round(r[cols])], axis=1).astype(np.int32)
            cv2.polylines(rgb, [pts.reshape(-1, 1, 2)], False, colour, thick)
    ok, buf = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    with atomic_path(path) as tmp:
        tmp.write_bytes(buf.tobytes())
