"""The ``skyline localize`` command (registered by :mod:`skyline.cli`): camera orientation
of photos against a DEM (thesis chapter 7, :func:`skyline.geoloc.localize.localize`).

``skyline localize PHOTO... --dem-dir DIR [--lat LAT --lon LON] [--focal-px F | --fov-deg A]
[--height-m 1.7 | --alt-m Z] [--prior YAW,PITCH,ROLL [--window 15,6,6]]
[--radius-km 80] [--min-distance-m 300] [--missing-tiles error|void]
[--cap-px 25] [--lens-distortion] [--focal-range 0.1] [--method M]
[--out FILE.parquet|.csv|.json] [--overlay DIR]``

The position and the focal length of each photo come from the flags, or else from the photo's
EXIF (:func:`skyline.data.exif.camera_from_exif`: ``GPSLatitude`` / ``GPSLongitude``, and
``FocalLength`` with ``FocalPlaneXResolution`` or ``FocalLengthIn35mmFilm``); a flag wins
over the EXIF for every photo. With neither, one line per photo names what is missing and
the flag that gives it (exit status 2, before any work). The camera stands ``--height-m``
(default 1.7 m) above the DEM's ground, or at ``--alt-m``; with its position from the EXIF
and no height flag, at the EXIF's ``GPSAltitude`` unless that lies below the DEM's ground.
The skyline of each photo is detected with the shipped default model
(``--method`` picks another), the DEM tiles around the position are read from
``--dem-dir`` (``.hgt``, ``.hgt.zip``, GeoTIFF in any CRS or VRT, placed by extent;
:func:`skyline.geoloc.dem.find_tiles`) and stitched; a missing tile
stops with one line naming it (``N45E008.hgt``) unless ``--missing-tiles void``. Without
``--prior`` the yaw search covers the full circle.

Output (one row per photo): ``image_id`` (file stem), ``yaw_deg``, ``pitch_deg``,
``roll_deg`` (:mod:`skyline.geoloc.camera` conventions: yaw clockwise from north, pitch up,
roll clockwise seen from behind), ``rows`` (the detected skyline as the continuous boundary: the
detector's first ground row - 0.5, one float per column,
NaN where none), ``rendered_rows`` (the DEM skyline at the found orientation, NaN where
the DEM shows no terrain), ``distance_px`` (eq. 7.3: mean absolute row distance between
the two over the columns where both exist), ``confidence`` (in [0, 1], see
:mod:`skyline.geoloc.localize`), ``seconds``, then ``trimmed_px`` (the distance the
search minimized), ``coverage`` (share of the detected columns the DEM renders),
``fov_deg``, ``alt_m`` (camera height used), ``k1`` (radial lens distortion found,
division model; 0 without ``--lens-distortion``), ``focal_scale`` (the focal length
found as a multiple of the given one; 1 without ``--focal-range``), ``lat``, ``lon`` (the
position used), where the values came from: ``position_source``, ``focal_source`` (``flag``
or ``exif``), ``alt_source`` (``flag``, ``exif`` or ``default``: the default height above
the ground), then ``path``. Parquet keeps the row
lists as ``list<float32>``; CSV holds them as JSON lists, JSON with ``null`` for NaN. Without
``--out`` one summary line per photo is printed. ``trimmed_px`` is the distance the
search minimized: capped at ``--cap-px`` (default 25 px) per column, or with
``--cap-px 0`` the 20 % trimmed mean. ``--overlay DIR`` writes
``IMAGE_localized.png``: detected skyline in red, rendered DEM skyline in cyan.
Exit status 0 when every photo was localized, 1 when some could not be (each named, the
others still written), 2 on bad arguments.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

# The module top imports the standard library only: the command's parser is built from it
# (skyline.cli.build_parser); numpy, the DEM and the detector are imported by run().

OUT_SUFFIXES = (".parquet", ".csv", ".json")
_STRING_COLUMNS = ("image_id", "position_source", "focal_source", "alt_source", "path")
COLUMNS = [
    "image_id",
    "yaw_deg",
    "pitch_deg",
    "roll_deg",
    "rows",
    "rendered_rows",
    "distance_px",
    "confidence",
    "seconds",
    "trimmed_px",
    "coverage",
    "fov_deg",
    "alt_m",
    "k1",
    "focal_scale",
    "lat",
    "lon",
    "position_source",
    "focal_source",
    "alt_source",
    "path",
]


def _triple(text):
    import argparse

    try:
        vals = [float(v) for v in str(text).split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3 or not all(map(math.isfinite, vals)):
        raise argparse.ArgumentTypeError(f"expected three numbers YAW,PITCH,ROLL, got {text!r}")
    return tuple(vals)


def add_parser(subparsers):
    """Register ``localize`` on the command's sub-parsers.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``skyline`` command's sub-parsers (:func:`skyline.cli.build_parser`).

    Returns
    -------
    argparse.ArgumentParser
        The ``localize`` parser (its ``func`` is :func:`run`).
    """
    from skyline.geoloc.constants import CAP_PX, EYE_HEIGHT_M, MIN_DISTANCE_M, RADIUS_M

    p = subparsers.add_parser(
        "localize",
        help="camera yaw / pitch / roll of photos against a DEM (chapter 7)",
        description="Orientation of each photo (yaw, pitch, roll) at which the DEM's skyline "
        "matches the photo's detected skyline (thesis chapter 7).",
    )
    p.add_argument("images", nargs="+", metavar="PHOTO", help="photos")
    p.add_argument(
        "--lat",
        type=float,
        help="camera latitude (degrees WGS84; default: the photo's EXIF GPSLatitude)",
    )
    p.add_argument(
        "--lon",
        type=float,
        help="camera longitude (degrees WGS84; default: the photo's EXIF GPSLongitude)",
    )
    lens = p.add_mutually_exclusive_group()
    lens.add_argument(
        "--focal-px",
        type=float,
        help="focal length in pixels (default: from the photo's EXIF, FocalLength with "
        "FocalPlaneXResolution or FocalLengthIn35mmFilm)",
    )
    lens.add_argument("--fov-deg", type=float, help="horizontal field of view in degrees")
    p.add_argument(
        "--dem-dir",
        type=Path,
        required=True,
        help="folder of DEM rasters: SRTM .hgt / .hgt.zip, GeoTIFF (any CRS), VRT",
    )
    height = p.add_mutually_exclusive_group()
    height.add_argument(
        "--height-m",
        type=float,
        default=None,
        help=f"camera height above the DEM ground (default {EYE_HEIGHT_M} m, or the photo's "
        "EXIF GPSAltitude with its EXIF position)",
    )
    height.add_argument("--alt-m", type=float, help="absolute camera height (m, the DEM's datum)")
    p.add_argument(
        "--prior",
        type=_triple,
        metavar="YAW,PITCH,ROLL",
        help="rough orientation (degrees); the search stays within --window of it",
    )
    p.add_argument(
        "--window",
        type=_triple,
        default=(15.0, 6.0, 6.0),
        metavar="DYAW,DPITCH,DROLL",
        help="search window half-widths around --prior (default 15,6,6)",
    )
    p.add_argument(
        "--radius-km",
        type=float,
        default=RADIUS_M / 1000.0,
        help=f"DEM reach around the camera (default {RADIUS_M / 1000:g} km)",
    )
    p.add_argument(
        "--min-distance-m",
        type=float,
        default=MIN_DISTANCE_M,
        help=f"ignore terrain nearer than this (default {MIN_DISTANCE_M:g} m)",
    )
    p.add_argument(
        "--missing-tiles",
        choices=("error", "void"),
        default="error",
        help="a needed tile absent from --dem-dir: stop (default) or treat as no terrain",
    )
    p.add_argument(
        "--cap-px",
        type=float,
        default=None,
        metavar="PX",
        help=f"cap of the capped skyline distance the search minimizes (default "
        f"{CAP_PX:g}; 0: the 20 %% trimmed distance instead)",
    )
    p.add_argument(
        "--lens-distortion",
        dest="distortion",
        action="store_true",
        help="also fit a radial lens distortion k1 (ours; default: the thesis's pinhole camera)",
    )
    p.add_argument(
        "--focal-range",
        type=float,
        default=0.0,
        metavar="R",
        help="also fit the focal length within this relative change of the given one "
        "(ours, e.g. 0.1 for an EXIF or default focal length; default 0: as given)",
    )
    p.add_argument(
        "--method", default="default", help="skyline detection method (skyline detect --method)"
    )
    p.add_argument("--out", type=Path, help="write the results to FILE.parquet, .csv or .json")
    p.add_argument(
        "--overlay",
        type=Path,
        metavar="DIR",
        help="write IMAGE_localized.png (detected skyline red, DEM skyline cyan) into DIR",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)
    return p


class _Sourced:
    """A :class:`~skyline.geoloc.orient.PhotoLocalization` whose record also says where the
    photo's position, focal length and height came from."""

    def __init__(self, result, sources):
        self.result, self.sources = result, sources

    def __getattr__(self, name):
        return getattr(self.result, name)

    def as_record(self):
        return {**self.result.as_record(), **self.sources}


def _arrow_table(records):
    """The records as an Arrow table (strings ``large_string``, ``rows`` / ``rendered_rows``
    ``list<float>``, the rest ``double``; the schema pandas gave them), built from buffers:
    ``pyarrow.array`` imports pandas, a third of a second of a one-photo command."""
    import numpy as np
    import pyarrow as pa

    def buffer(a):
        return pa.py_buffer(np.ascontiguousarray(a).tobytes())

    def strings(values):
        valid = np.array([v is not None for v in values], bool)
        data = [str(v).encode() if v is not None else b"" for v in values]
        offsets = np.concatenate([[0], np.cumsum([len(d) for d in data])]).astype(np.int64)
        bitmap = None if valid.all() else buffer(np.packbits(valid, bitorder="little"))
        return pa.Array.from_buffers(
            pa.large_string(), len(values), [bitmap, buffer(offsets), buffer(b"".join(data))]
        )

    def lists(values):
        parts = [np.asarray(v, np.float32).reshape(-1) for v in values]
        flat = np.concatenate(parts) if parts else np.zeros(0, np.float32)
        offsets = np.concatenate([[0], np.cumsum([len(p) for p in parts])]).astype(np.int32)
        child = pa.Array.from_buffers(pa.float32(), len(flat), [None, buffer(flat)])
        return pa.Array.from_buffers(
            pa.list_(pa.field("element", pa.float32())),
            len(parts),
            [None, buffer(offsets)],
            children=[child],
        )

    def floats(values):
        a = np.array([np.nan if v is None else float(v) for v in values], np.float64)
        return pa.Array.from_buffers(pa.float64(), len(a), [None, buffer(a)])

    columns = []
    for name in COLUMNS:
        values = [r[name] for r in records]
        if name in _STRING_COLUMNS:
            columns.append(strings(values))
        elif name in ("rows", "rendered_rows"):
            columns.append(lists(values))
        else:
            columns.append(floats(values))
    return pa.Table.from_arrays(columns, names=list(COLUMNS))


def write_localizations(records, out):
    """Write ``skyline localize`` records (module docstring) to ``.parquet`` / ``.csv`` /
    ``.json``, atomically.

    Parameters
    ----------
    records : sequence of dict
        :meth:`skyline.geoloc.orient.PhotoLocalization.as_record` rows.
    out : str or Path
        The file; its suffix chooses the format.
    """
    import numpy as np

    from skyline.data.files import atomic_path

    out = Path(out)
    suffix = out.suffix.lower()
    if suffix == ".parquet":
        import pyarrow.parquet as pq

        table = _arrow_table(records)
        with atomic_path(out) as tmp:
            pq.write_table(table, tmp)
        return

    import pandas as pd

    def finite(v):
        return float(v) if np.isfinite(v) else None

    plain = [
        {
            k: (
                [finite(v) for v in r[k]]
                if k in ("rows", "rendered_rows")
                else finite(r[k])
                if isinstance(r[k], float)
                else r[k]
            )
            for k in COLUMNS
        }
        for r in records
    ]
    with atomic_path(out) as tmp:
        if suffix == ".json":
            tmp.write_text(json.dumps(plain, indent=1, allow_nan=False))
        else:
            flat = pd.DataFrame(plain, columns=COLUMNS)
            for c in ("rows", "rendered_rows"):
                flat[c] = [json.dumps(v) for v in flat[c]]
            flat.to_csv(tmp, index=False)


def photo_cameras(args):
    """Where each photo's position, focal length and height come from: the flags, else the
    photo's EXIF (:func:`skyline.data.exif.camera_from_exif`, read only for what the flags
    leave open).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``localize`` arguments.

    Returns
    -------
    cameras : dict
        Per photo path (str): ``lat``, ``lon``, ``focal_px``, ``fov_deg``, ``alt_m`` (None:
        ``height_m`` above the ground), ``height_m``, and ``position_source``,
        ``focal_source`` (``flag`` / ``exif``), ``alt_source`` (``flag`` / ``exif`` /
        ``default``). A photo whose EXIF cannot be read is left out (the photo loop
        reports it).
    problems : list of str
        One line per photo missing a value, naming it and the flag that gives it.
    """
    from skyline.data.exif import camera_from_exif
    from skyline.errors import SkylineError
    from skyline.geoloc.constants import EYE_HEIGHT_M

    flag_position = args.lat is not None
    flag_lens = args.focal_px is not None or args.fov_deg is not None
    flag_height = args.alt_m is not None or args.height_m is not None
    cameras, problems = {}, []
    for name in args.images:
        cam = dict(
            lat=args.lat,
            lon=args.lon,
            focal_px=args.focal_px,
            fov_deg=args.fov_deg,
            alt_m=args.alt_m,
            height_m=EYE_HEIGHT_M if args.height_m is None else args.height_m,
            position_source="flag",
            focal_source="flag",
            alt_source="flag" if flag_height else "default",
        )
        if not (flag_position and flag_lens):
            try:
                exif = camera_from_exif(name)
            except SkylineError:
                continue  # unreadable: the photo loop names it
            missing = []
            if not flag_position:
                if exif["lat"] is None:
                    missing.append(
                        ("no GPS position (GPSLatitude, GPSLongitude)", "--lat and --lon")
                    )
                else:
                    cam.update(lat=exif["lat"], lon=exif["lon"], position_source="exif")
                    # an altitude belongs to the EXIF's own position, not to one typed in
                    if not flag_height and exif["alt_m"] is not None:
                        cam.update(alt_m=exif["alt_m"], alt_source="exif")
            if not flag_lens:
                if exif["focal_px"] is None:
                    missing.append(
                        (
                            "no focal length (FocalLength with FocalPlaneXResolution, or "
                            "FocalLengthIn35mmFilm)",
                            "--focal-px or --fov-deg",
                        )
                    )
                else:
                    cam.update(focal_px=exif["focal_px"], focal_source="exif")
            if missing:
                what = " and ".join(m for m, _ in missing)
                flags = ", and ".join(f for _, f in missing)
                problems.append(f"{name}: {what} in its EXIF; give {flags}")
                continue
        cameras[str(name)] = cam
    return cameras, problems


def run(args):
    """Run ``skyline localize`` on every photo of the arguments.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``localize`` arguments.

    Returns
    -------
    int
        The exit status: 0 all localized, 1 a photo failed or the results could not be
        written, 2 bad arguments.
    """
    from skyline.cli.photos import lens_problem, run_photos
    from skyline.errors import BadInputError, SkylineError
    from skyline.geoloc.dem import load_tiles
    from skyline.geoloc.localize import CAP_PX, localize
    from skyline.geoloc.panorama import ground_height

    if args.out is not None and args.out.suffix.lower() not in OUT_SUFFIXES:
        print(
            f"skyline localize: --out must end in {', '.join(OUT_SUFFIXES)}: {args.out}",
            file=sys.stderr,
        )
        return 2
    if not 0.0 <= args.focal_range < 0.5:
        print(
            f"skyline localize: --focal-range must be in [0, 0.5): {args.focal_range}",
            file=sys.stderr,
        )
        return 2
    if args.cap_px is not None and not args.cap_px >= 0:
        print(
            f"skyline localize: --cap-px must be 0 (trimmed) or positive: {args.cap_px}",
            file=sys.stderr,
        )
        return 2
    if (args.lat is None) != (args.lon is None):
        print(
            "skyline localize: give both --lat and --lon, or neither (the EXIF's)", file=sys.stderr
        )
        return 2
    cameras, problems = photo_cameras(args)
    if problems:
        for msg in problems:
            print(f"skyline localize: {msg}", file=sys.stderr)
        return 2
    for cam in cameras.values():
        problem = lens_problem("localize", cam["focal_px"], cam["fov_deg"])
        if problem:  # a flag's value (an EXIF focal length is positive by construction)
            print(problem, file=sys.stderr)
            return 2
    radius_m = float(args.radius_km) * 1000.0
    tiles = {}  # the DEM around the last position, read once for the photos taken there

    def dem_at(lat, lon):
        if (lat, lon) not in tiles:
            tiles.clear()
            tiles[lat, lon] = load_tiles(
                args.dem_dir, lat, lon, radius_m, missing=args.missing_tiles
            )
        return tiles[lat, lon]

    positions = {(c["lat"], c["lon"]) for c in cameras.values()}
    if len(positions) == 1:
        try:  # the tiles once for every photo of the place, before any work
            dem_at(*positions.pop())
        except SkylineError as exc:
            print(f"skyline localize: {exc}", file=sys.stderr)
            return 1

    def process(image, path):
        cam = cameras.get(str(path))
        if cam is None:  # Pillow cannot read it (OpenCV could): no EXIF to take values from
            raise BadInputError(path, "its EXIF cannot be read; give --lat, --lon and --focal-px")
        dem = dem_at(cam["lat"], cam["lon"])
        alt_m, alt_source = cam["alt_m"], cam["alt_source"]
        if alt_source == "exif" and alt_m < ground_height(dem, cam["lat"], cam["lon"]):
            # a GPS altitude below the DEM's ground (its error, or another datum) would put
            # the camera inside the terrain: the default height above the ground instead
            alt_m, alt_source = None, "default"
        res = localize(
            image,
            cam["lat"],
            cam["lon"],
            focal_px=cam["focal_px"],
            fov_deg=cam["fov_deg"],
            dem=dem,
            height_m=cam["height_m"],
            alt_m=alt_m,
            prior=args.prior,
            window_deg=args.window,
            method=args.method,
            radius_m=radius_m,
            min_distance_m=args.min_distance_m,
            distortion=args.distortion,
            cap_px=(CAP_PX if args.cap_px is None else (args.cap_px or None)),
            focal_range=args.focal_range or None,
            image_id=path.stem,
        )
        return _Sourced(
            res,
            dict(
                lat=cam["lat"],
                lon=cam["lon"],
                position_source=cam["position_source"],
                focal_source=cam["focal_source"],
                alt_source=alt_source,
            ),
        )

    def describe(path, res):
        if args.out is not None:
            return None
        return (
            f"{path}: yaw {res.yaw_deg:.2f} pitch {res.pitch_deg:.2f} roll "
            f"{res.roll_deg:.2f} deg, distance {res.distance_px:.2f} px (trimmed "
            f"{res.trimmed_px:.2f}), confidence {res.confidence:.2f}, {res.seconds:.2f} s"
        )

    records, failed = run_photos(
        "localize",
        args.images,
        process,
        describe=describe,
        quiet=args.quiet,
        overlay=args.overlay,
        overlay_suffix="_localized",
    )
    if args.out is not None and records:
        write_localizations(records, args.out)
    if failed:
        return 1
    return 0
