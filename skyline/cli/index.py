"""``skyline index``: the horizon index of a DEM folder, for ``skyline locate`` without
``--near`` (:mod:`skyline.geoloc.index`).

``skyline index --dem-dir DIR --out INDEX [--spacing-m 250] [--reach-km 40] [--n-azimuths
360] [--tiles N46E007,...] [--force] [--quiet]``

Writes ``INDEX/{tile}.parquet`` for every 1x1 degree tile of the folder (or of
``--tiles``), then ``INDEX/manifest.parquet``. A shard already there with the same
parameters is kept (an interrupted build resumes), unless ``--force``. Exit status: 0
built, 1 a tile or shard failed, 2 bad arguments.
"""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers):
    """Register ``index`` on the command's sub-parsers.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``skyline`` command's sub-parsers (:func:`skyline.cli.build_parser`).

    Returns
    -------
    argparse.ArgumentParser
        The ``index`` parser (its ``func`` is :func:`run`).
    """
    p = subparsers.add_parser(
        "index",
        help="build the horizon index of a DEM folder (for skyline locate without --near)",
        description="The 360-degree horizon of every point of a regular grid over the DEM "
        "folder, one Parquet shard per 1x1 degree tile and a manifest.",
    )
    p.add_argument(
        "--dem-dir",
        type=Path,
        required=True,
        help="folder of DEM rasters: SRTM .hgt / .hgt.zip, GeoTIFF (any CRS), VRT",
    )
    p.add_argument("--out", type=Path, required=True, help="the index folder to write")
    p.add_argument(
        "--spacing-m", type=float, default=250.0, help="grid spacing in metres (default 250)"
    )
    p.add_argument(
        "--reach-km", type=float, default=40.0, help="how far each horizon reaches (default 40)"
    )
    p.add_argument(
        "--n-azimuths", type=int, default=360, help="azimuths over the circle (default 360)"
    )
    p.add_argument(
        "--tiles", help="comma-separated tiles to build (default: every tile of the folder)"
    )
    p.add_argument("--force", action="store_true", help="rebuild shards that already exist")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)
    return p


def run(args):
    """Run ``skyline index``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``index`` arguments.

    Returns
    -------
    int
        The exit status.
    """
    from tqdm import tqdm

    from skyline.errors import SkylineError
    from skyline.geoloc.index import (
        PARAMETERS,
        build_tile_index,
        index_tiles,
        read_shard_parameters,
        write_index_manifest,
    )

    if not 10.0 <= args.spacing_m <= 10_000.0:
        print(
            f"skyline index: --spacing-m must be in [10, 10000]: {args.spacing_m}", file=sys.stderr
        )
        return 2
    if not 1.0 <= args.reach_km <= 200.0:
        print(f"skyline index: --reach-km must be in [1, 200]: {args.reach_km}", file=sys.stderr)
        return 2
    if not 8 <= args.n_azimuths <= 3600:
        print(
            f"skyline index: --n-azimuths must be in [8, 3600]: {args.n_azimuths}", file=sys.stderr
        )
        return 2
    params = dict(
        PARAMETERS,
        spacing_m=float(args.spacing_m),
        reach_m=float(args.reach_km) * 1000.0,
        n_azimuths=int(args.n_azimuths),
    )
    try:
        tiles = index_tiles(args.dem_dir)
    except SkylineError as exc:
        print(f"skyline index: {exc}", file=sys.stderr)
        return 1
    if args.tiles:
        wanted = [t.strip() for t in args.tiles.split(",") if t.strip()]
        absent = [t for t in wanted if t not in tiles]
        if absent:
            print(
                f"skyline index: {args.dem_dir}: no DEM covers tile {absent[0]} "
                f"(the folder covers {', '.join(tiles)})",
                file=sys.stderr,
            )
            return 2
        tiles = wanted
    shards = []
    bar = tqdm(tiles, unit="tile", disable=args.quiet, file=sys.stderr, desc="skyline index")
    for tile in bar:
        path = args.out / f"{tile}.parquet"
        bar.set_postfix_str(tile)
        try:
            if args.force or read_shard_parameters(path) != params:
                build_tile_index(args.dem_dir, tile, path=path, **params)
        except SkylineError as exc:
            tqdm.write(f"skyline index: {exc}", file=sys.stderr)
            return 1
        shards.append(path)
    try:
        man = write_index_manifest(args.out, shards)
    except SkylineError as exc:
        print(f"skyline index: {exc}", file=sys.stderr)
        return 1
    size = sum((args.out / f).stat().st_size for f in man.file)
    print(
        f"{args.out}: {len(man)} tiles, {int(man.n_points.sum()):,} positions every "
        f"{params['spacing_m']:g} m, {size / 1e6:.0f} MB"
    )
    return 0
