"""``skyline locate``: where was this photo taken? The camera position and orientation from
the photo's skyline and a DEM (:func:`skyline.geoloc.locate.locate`).

``skyline locate PHOTO... --dem-dir DIR (--focal-px F | --fov-deg D) [--near LAT,LON
[--radius-km R]] [--index INDEX] [--focal-range R] [--missing-tiles {error,void}] [--out FILE]
[--overlay DIR] [--quiet]``

One record per photo: ``image_id``, ``lat``, ``lon``, ``alt_m``, ``yaw_deg``, ``pitch_deg``,
``roll_deg``, ``distance_px`` (eq. 7.3 between the photo's and the DEM's skyline at the
answer), ``verdict`` (``located`` / ``unsure``), ``confidence``, ``candidates`` (the best
verified positions: lat, lon, distance_px), ``n_retrieved`` (positions scored), ``seconds``,
``path``. ``--out`` writes them as ``.parquet``, ``.csv`` (``candidates`` as JSON) or
``.json``; without it a line per photo is printed. ``--overlay DIR`` writes
``IMAGE_located.png``: the detected skyline in red, the DEM's at the answer in cyan.

The search covers the disc of ``--radius-km`` around ``--near``, or without ``--near`` the
whole region of the horizon index (``--index``, built once by ``skyline index``) or, with no
index, of the DEM folder (its horizons are then computed first, about two minutes a 1x1
degree tile).
Exit status: 0 all located (``unsure`` included), 1 a photo failed, 2 bad arguments.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

__all__ = ["add_parser", "run", "write_locations", "COLUMNS", "OUT_SUFFIXES"]

#: Columns of ``skyline locate --out``.
COLUMNS = [
    "image_id",
    "lat",
    "lon",
    "alt_m",
    "yaw_deg",
    "pitch_deg",
    "roll_deg",
    "distance_px",
    "verdict",
    "confidence",
    "candidates",
    "n_retrieved",
    "seconds",
    "focal_source",
    "path",
]
OUT_SUFFIXES = (".parquet", ".csv", ".json")


def _pair(text):
    import argparse

    try:
        vals = [float(v) for v in str(text).split(",")]
    except ValueError:
        vals = []
    if len(vals) != 2 or not all(math.isfinite(v) for v in vals) or not -90 <= vals[0] <= 90:
        raise argparse.ArgumentTypeError(f"expected LAT,LON in degrees, got {text!r}")
    return tuple(vals)


def add_parser(subparsers):
    """Register ``locate`` on the command's sub-parsers.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``skyline`` command's sub-parsers (:func:`skyline.cli.build_parser`).

    Returns
    -------
    argparse.ArgumentParser
        The ``locate`` parser (its ``func`` is :func:`run`).
    """
    p = subparsers.add_parser(
        "locate",
        help="camera position and orientation of photos from their skyline and a DEM",
        description="Where each photo was taken: the position (and yaw / pitch / roll) whose "
        "DEM skyline matches the photo's detected skyline, searched around --near.",
    )
    p.add_argument("images", nargs="+", metavar="PHOTO")
    lens = p.add_mutually_exclusive_group()
    lens.add_argument(
        "--focal-px", type=float, help="focal length in pixels (default: the photo's EXIF)"
    )
    lens.add_argument("--fov-deg", type=float, help="horizontal field of view in degrees")
    p.add_argument(
        "--dem-dir",
        type=Path,
        required=True,
        help="folder of DEM rasters: SRTM .hgt / .hgt.zip, GeoTIFF (any CRS), VRT",
    )
    p.add_argument(
        "--near",
        type=_pair,
        metavar="LAT,LON",
        help="centre of the search area (degrees WGS84; default: the whole region)",
    )
    p.add_argument(
        "--index",
        type=Path,
        metavar="INDEX",
        help="the horizon index of --dem-dir (skyline index): its positions are searched",
    )
    p.add_argument(
        "--radius-km", type=float, default=10.0, help="radius of the search area (default 10 km)"
    )
    p.add_argument(
        "--missing-tiles",
        choices=("error", "void"),
        default="error",
        help="a needed tile absent from --dem-dir: stop (default) or treat as no terrain",
    )
    p.add_argument(
        "--method", default="default", help="skyline detection method (skyline detect --method)"
    )
    p.add_argument(
        "--focal-range",
        type=float,
        default=0.1,
        metavar="R",
        help="fit the focal length within this relative change of the given one (default 0.1; "
        "0: as given)",
    )
    p.add_argument("--out", type=Path, help="write the results to FILE.parquet, .csv or .json")
    p.add_argument(
        "--overlay",
        type=Path,
        metavar="DIR",
        help="write IMAGE_located.png (detected skyline red, DEM skyline cyan) into DIR",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)
    return p


def _lenses(args):
    """Each photo's focal length: the flag's, else its EXIF's
    (:func:`skyline.data.exif.camera_from_exif`); the lines for photos that have neither."""
    if args.focal_px is not None or args.fov_deg is not None:
        return {}, []
    from skyline.data.exif import camera_from_exif
    from skyline.errors import SkylineError

    lenses, problems = {}, []
    for name in args.images:
        try:
            focal = camera_from_exif(name)["focal_px"]
        except SkylineError:
            continue  # unreadable: the photo loop names it
        if focal is None:
            problems.append(
                f"{name}: no focal length (FocalLength with FocalPlaneXResolution, or "
                "FocalLengthIn35mmFilm) in its EXIF; give --focal-px or --fov-deg"
            )
        else:
            lenses[str(Path(name))] = dict(focal_px=focal, fov_deg=None, focal_source="exif")
    return lenses, problems


def write_locations(records, out):
    """Write ``skyline locate`` records to ``.parquet`` / ``.csv`` / ``.json``, atomically.

    Parameters
    ----------
    records : sequence of dict
        :meth:`skyline.geoloc.locate.PhotoLocation.as_record` rows with ``path``.
    out : str or Path
        The file; its suffix chooses the format.
    """
    import pandas as pd

    from skyline.data.io import atomic_path

    out = Path(out)
    df = pd.DataFrame(records, columns=COLUMNS)
    with atomic_path(out) as tmp:
        if out.suffix.lower() == ".parquet":
            df.to_parquet(tmp, index=False)
        elif out.suffix.lower() == ".json":
            tmp.write_text(json.dumps(df.to_dict("records"), indent=1))
        else:
            flat = df.copy()
            flat["candidates"] = [json.dumps(c) for c in flat["candidates"]]
            flat.to_csv(tmp, index=False)


def run(args):
    """Run ``skyline locate`` on every photo of the arguments.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``locate`` arguments.

    Returns
    -------
    int
        The exit status: 0 every photo answered, 1 a photo failed or the DEM is unusable,
        2 bad arguments.
    """
    from skyline.cli.photos import lens_problem, run_photos
    from skyline.errors import SkylineError
    from skyline.geoloc.index import folder_index, load_index
    from skyline.geoloc.locate import locate, search_dem

    if args.out is not None and args.out.suffix.lower() not in OUT_SUFFIXES:
        print(
            f"skyline locate: --out must end in {', '.join(OUT_SUFFIXES)}: {args.out}",
            file=sys.stderr,
        )
        return 2
    if not 0.0 <= args.focal_range < 0.5:
        print(
            f"skyline locate: --focal-range must be in [0, 0.5): {args.focal_range}",
            file=sys.stderr,
        )
        return 2
    if not 0 < args.radius_km <= 100:
        print(f"skyline locate: --radius-km must be in (0, 100]: {args.radius_km}", file=sys.stderr)
        return 2
    problem = lens_problem("locate", args.focal_px, args.fov_deg)
    if problem:
        print(problem, file=sys.stderr)
        return 2
    lenses, problems = _lenses(args)
    if problems:
        print("\n".join(f"skyline locate: {m}" for m in problems), file=sys.stderr)
        return 2
    reach_m = 40_000.0
    radius_m = args.radius_km * 1000.0 if args.near is not None else None
    index = None
    try:  # the index and the tiles once for every photo of the area
        if args.index is not None:
            index = load_index(args.index, args.near, radius_m)
        elif args.near is None:
            if not args.quiet:
                print(
                    f"skyline locate: no --index: computing the horizons of every tile of "
                    f"{args.dem_dir} first (build them once with skyline index)",
                    file=sys.stderr,
                )
            index = folder_index(args.dem_dir)
        if index is not None:
            reach_m = float(index.parameters["reach_m"])
        dem = search_dem(
            args.dem_dir, args.near, radius_m, reach_m, index=index, missing=args.missing_tiles
        )
    except SkylineError as exc:
        print(f"skyline locate: {exc}", file=sys.stderr)
        return 1

    def process(image, path):
        lens = lenses.get(str(path), dict(focal_px=args.focal_px, fov_deg=args.fov_deg))
        return locate(
            image,
            focal_px=lens["focal_px"],
            fov_deg=lens["fov_deg"],
            dem=dem,
            near=args.near,
            radius_km=args.radius_km,
            index=index,
            focal_range=args.focal_range or None,
            method=args.method,
            reach_m=reach_m,
            image_id=path.stem,
        )

    def describe(path, res):
        if args.out is not None:
            return None
        return (
            f"{path}: {res.verdict} at {res.lat:.5f}, {res.lon:.5f} (alt {res.alt_m:.0f} m), "
            f"yaw {res.yaw_deg:.2f} pitch {res.pitch_deg:.2f} roll {res.roll_deg:.2f} deg, "
            f"distance {res.distance_px:.2f} px, confidence {res.confidence:.2f}, "
            f"{res.seconds:.1f} s"
        )

    records, failed = run_photos(
        "locate",
        args.images,
        process,
        describe=describe,
        quiet=args.quiet,
        overlay=args.overlay,
        overlay_suffix="_located",
    )
    for r in records:
        r["focal_source"] = lenses.get(str(r.get("path")), {}).get("focal_source", "flag")
    if args.out is not None and records:
        write_locations(records, args.out)
    if failed:
        return 1
    return 0
