"""The horizon index of a DEM folder: the 360-degree horizon of every point of a regular grid,
one Parquet file per 1x1 degree tile and a manifest (ours, for ``skyline locate``).

A search of a camera's *position* over a whole region scores millions of candidate
positions; their horizons do not depend on the photo, so they are computed once
(:func:`skyline.geoloc.horizon.grid_profiles`) and stored:

- **the grid** of a tile (:func:`tile_points`): ``round(1 deg / spacing)`` rows and columns
  at the tile's middle latitude, points at the cell centres, so neighbouring tiles never
  share a point; a point off the DEM (a void the filling could not reach, a coast) is
  left out;
- **a shard** ``{tile}.parquet`` (:func:`build_tile_index`): one row per point, ``lat``,
  ``lon`` float64, ``ground_m`` float32, ``horizon_cdeg`` fixed-size list<int16> (the
  elevation angle per azimuth ``k * 360 / n_azimuths`` clockwise from north, in
  hundredths of a degree, :data:`NO_TERRAIN` where a bearing meets no terrain); the build
  parameters (:data:`PARAMETERS`) and the DEM files read are in the Parquet metadata under
  ``skyline_index``;
- **the manifest** ``manifest.parquet`` (:func:`write_index_manifest`): one row per shard,
  ``tile``, ``file``, ``n_points``, ``south``, ``west``, ``north``, ``east``, the
  parameters and the shard's ``sha256``.

The horizons are marched over the folder's tiles and those of the reach the folder lacks
are no terrain: the folder is the region, and a point near its edge sees less of the
horizon. A shard is the same bytes whoever builds it (one machine or a cluster job): the
compiled march has no reduction across threads and nothing in a shard records a time or
a path.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skyline.errors import BadInputError

__all__ = [
    "HorizonIndex",
    "NO_TERRAIN",
    "PARAMETERS",
    "INDEX_VERSION",
    "build_tile_index",
    "folder_index",
    "index_tiles",
    "load_index",
    "quantize",
    "read_index_manifest",
    "read_shard_parameters",
    "tile_bounds",
    "tile_points",
    "write_index_manifest",
]

#: Format version of the shards (metadata ``skyline_index.version``).
INDEX_VERSION = 1
#: ``horizon_cdeg`` of a bearing that meets no terrain.
NO_TERRAIN = -32768
#: The build parameters recorded in every shard and the manifest, with their defaults:
#: 250 m spacing (a 500 m grid steps over the narrow minima of near ridges,
#: docs/geolocalization.md), 40 km reach (ranks candidates as 80 km does at half the
#: cost), one azimuth per degree.
PARAMETERS = dict(
    spacing_m=250.0, reach_m=40_000.0, n_azimuths=360, eye_height_m=1.7, refraction=0.13
)
_META_KEY = b"skyline_index"
_ROWS_PER_CHUNK = 40  # grid rows marched at once: bounds the offsets' memory (~60 MB)


def tile_bounds(tile):
    """``(south, west, north, east)`` degrees of an SRTM-named 1x1 degree tile.

    Parameters
    ----------
    tile : str
        E.g. ``"N46E007"``.

    Returns
    -------
    tuple of 4 float

    Examples
    --------
    >>> tile_bounds("N46E007")
    (46.0, 7.0, 47.0, 8.0)
    >>> tile_bounds("S01W002")
    (-1.0, -2.0, 0.0, -1.0)
    """
    import re

    m = re.fullmatch(r"([NS])(\d{2})([EW])(\d{3})", str(tile))
    if not m:
        raise ValueError(f"not a tile name like N46E007: {tile!r}")
    s = int(m.group(2)) * (1 if m.group(1) == "N" else -1)
    w = int(m.group(4)) * (1 if m.group(3) == "E" else -1)
    return float(s), float(w), float(s + 1), float(w + 1)


def tile_points(tile, spacing_m=PARAMETERS["spacing_m"]):
    """The grid points of a tile (module docstring).

    Parameters
    ----------
    tile : str
        SRTM name of the tile.
    spacing_m : float
        The grid spacing (m), north-south and east-west at the tile's middle latitude.

    Returns
    -------
    lat, lon : (R, C) ndarray of float64
        Row by row from the north, west to east.

    Examples
    --------
    >>> lat, lon = tile_points("N46E007", 25_000.0)
    >>> lat.shape, round(float(lat[0, 0]), 4), round(float(lon[0, 0]), 4)
    ((4, 3), 46.875, 7.1667)
    """
    from skyline.geoloc.dem import degree_lengths

    s, w, n, e = tile_bounds(tile)
    m_lat, m_lon = degree_lengths(0.5 * (s + n))
    rows = max(1, round(m_lat / float(spacing_m)))
    cols = max(1, round(m_lon / float(spacing_m)))
    la = n - (np.arange(rows) + 0.5) / rows
    lo = w + (np.arange(cols) + 0.5) / cols
    return np.meshgrid(la, lo, indexing="ij")


def index_tiles(dem_dir):
    """The 1x1 degree tiles a DEM folder covers: those whose middle lies within a file's
    extent (:func:`skyline.geoloc.dem.dem_extent`), as the index is built over.

    Parameters
    ----------
    dem_dir : str or Path

    Returns
    -------
    list of str
        SRTM names, sorted.

    Raises
    ------
    BadInputError
        When the folder does not exist or holds no DEM raster.
    """
    from skyline.geoloc.dem import dem_extent, is_dem_file, tile_name

    folder = Path(dem_dir)
    if not folder.is_dir():
        raise BadInputError(folder, "DEM folder does not exist")
    tiles = set()
    files = [p for p in sorted(folder.iterdir()) if is_dem_file(p)]
    if not files:
        raise BadInputError(folder, "no DEM raster (.hgt, .hgt.zip, GeoTIFF, VRT) in the folder")
    for p in files:
        x0, y0, x1, y1 = dem_extent(p)
        for la in range(math.floor(y0), math.ceil(y1)):
            for lo in range(math.floor(x0), math.ceil(x1)):
                if y0 <= la + 0.5 <= y1 and x0 <= lo + 0.5 <= x1:
                    tiles.add(tile_name(la + 0.5, lo + 0.5))
    return sorted(tiles)


def _parameters(**kw):
    p = dict(PARAMETERS)
    for k, v in kw.items():
        if k not in p:
            raise TypeError(f"unknown index parameter {k!r}")
        if v is not None:
            p[k] = type(PARAMETERS[k])(v)
    return p


def build_tile_index(dem_dir, tile, path=None, **parameters):
    """The horizon index shard of one tile (module docstring).

    Parameters
    ----------
    dem_dir : str or Path
        The DEM folder: the tile and whatever the reach needs around it (absent
        neighbours are no terrain).
    tile : str
        SRTM name of the tile (:func:`index_tiles`).
    path : str or Path, optional
        Write the shard there (atomically); otherwise only return it.
    **parameters
        ``spacing_m``, ``reach_m``, ``n_azimuths``, ``eye_height_m``, ``refraction``
        (:data:`PARAMETERS`).

    Returns
    -------
    HorizonIndex
        The tile's points and horizons.

    Raises
    ------
    BadInputError
        When the folder lacks the tile itself.
    """
    from skyline.geoloc.dem import degree_lengths, load_tiles
    from skyline.geoloc.horizon import grid_profiles

    p = _parameters(**parameters)
    s, w, n, e = tile_bounds(tile)
    lat0, lon0 = 0.5 * (s + n), 0.5 * (w + e)
    if tile not in index_tiles(dem_dir):
        raise BadInputError(Path(dem_dir) / f"{tile}.hgt", "DEM tile missing from the folder")
    m_lat, m_lon = degree_lengths(s if s >= 0 else n)  # the wider edge
    half = 0.5 * math.hypot(m_lat, m_lon)
    dem = load_tiles(dem_dir, lat0, lon0, half + p["reach_m"], missing="void")
    la, lo = tile_points(tile, p["spacing_m"])
    lat_parts, lon_parts, ground, horizon = [], [], [], []
    for r0 in range(0, la.shape[0], _ROWS_PER_CHUNK):
        g = grid_profiles(
            dem,
            la[r0 : r0 + _ROWS_PER_CHUNK].ravel(),
            lo[r0 : r0 + _ROWS_PER_CHUNK].ravel(),
            n_azimuths=p["n_azimuths"],
            max_distance_m=p["reach_m"],
            eye_height_m=p["eye_height_m"],
            refraction=p["refraction"],
            spacing_m=p["spacing_m"],
        )
        keep = np.isfinite(g.ground_m)
        lat_parts.append(g.lat[keep])
        lon_parts.append(g.lon[keep])
        ground.append(g.ground_m[keep])
        horizon.append(quantize(g.elevation_deg[keep]))
    files = sorted(Path(f).name for f in dem.source.split(";") if f)
    idx = HorizonIndex(
        np.concatenate(lat_parts),
        np.concatenate(lon_parts),
        np.concatenate(ground).astype(np.float32),
        np.concatenate(horizon),
        dict(p, version=INDEX_VERSION, tile=tile, dem_files=files),
    )
    if path is not None:
        _write_shard(idx, path)
    return idx


def folder_index(dem_dir, progress=None, **parameters):
    """The index of every tile of a DEM folder (:func:`index_tiles`), in memory.

    Parameters
    ----------
    dem_dir : str or Path
    progress : callable, optional
        Called with each tile's name before it is computed.
    **parameters
        :data:`PARAMETERS`.

    Returns
    -------
    HorizonIndex
    """
    parts = []
    for tile in index_tiles(dem_dir):
        if progress is not None:
            progress(tile)
        parts.append(build_tile_index(dem_dir, tile, **parameters))
    meta = {k: v for k, v in parts[0].parameters.items() if k not in ("tile", "dem_files")}
    return HorizonIndex(
        np.concatenate([p.lat for p in parts]),
        np.concatenate([p.lon for p in parts]),
        np.concatenate([p.ground_m for p in parts]),
        np.concatenate([p.horizon_cdeg for p in parts]),
        meta,
    )


def quantize(elevation_deg):
    """Elevation angles (degrees, NaN: no terrain) as the shards' int16 hundredths.

    Parameters
    ----------
    elevation_deg : array_like

    Returns
    -------
    ndarray of int16
    """
    e = np.asarray(elevation_deg, np.float64)
    q = np.round(np.clip(e, -90.0, 90.0) * 100.0)
    return np.where(np.isfinite(e), q, NO_TERRAIN).astype(np.int16)


@dataclass(frozen=True)
class HorizonIndex:
    """Points and horizons of an index (a shard, or the shards :func:`load_index` read).

    ``lat`` / ``lon`` (N,) float64, ``ground_m`` (N,) float32, ``horizon_cdeg`` (N, A)
    int16 (:func:`quantize`), ``parameters`` the build parameters (:data:`PARAMETERS`,
    ``version``; a shard's also ``tile`` and ``dem_files``).
    """

    lat: np.ndarray
    lon: np.ndarray
    ground_m: np.ndarray
    horizon_cdeg: np.ndarray
    parameters: dict

    def __len__(self):
        return int(self.lat.size)

    def elevation_deg(self, rows=slice(None)):
        """The horizons of ``rows`` as float32 degrees, NaN where no terrain.

        Parameters
        ----------
        rows : slice or index array

        Returns
        -------
        ndarray of float32
        """
        q = self.horizon_cdeg[rows]
        return np.where(q == NO_TERRAIN, np.float32(np.nan), q.astype(np.float32) / 100.0)


def _write_shard(idx: HorizonIndex, path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from skyline.data.io import atomic_path

    n_az = idx.horizon_cdeg.shape[1]
    flat = pa.array(np.ascontiguousarray(idx.horizon_cdeg).ravel(), pa.int16())
    table = pa.table(
        {
            "lat": pa.array(idx.lat, pa.float64()),
            "lon": pa.array(idx.lon, pa.float64()),
            "ground_m": pa.array(idx.ground_m, pa.float32()),
            "horizon_cdeg": pa.FixedSizeListArray.from_arrays(flat, n_az),
        }
    )
    meta = json.dumps(idx.parameters, sort_keys=True).encode()
    table = table.replace_schema_metadata({_META_KEY: meta})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd", row_group_size=1 << 16)


def _read_shard(path, expect=None):
    """A shard as a :class:`HorizonIndex`; ``expect`` the parameters it must have been built
    with (the manifest's)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
        meta = json.loads((table.schema.metadata or {})[_META_KEY])
        n_az = int(meta["n_azimuths"])
        col = table.column("horizon_cdeg").combine_chunks()
        if not pa.types.is_fixed_size_list(col.type) or col.type.list_size != n_az:
            raise ValueError(f"horizon_cdeg is not a list of {n_az} values")
        horizon = col.values.to_numpy(zero_copy_only=False).reshape(-1, n_az)
        lat = table.column("lat").to_numpy()
        lon = table.column("lon").to_numpy()
        ground = table.column("ground_m").to_numpy().astype(np.float32)
    except FileNotFoundError as exc:
        raise BadInputError(path, "index shard missing (rebuild with skyline index)") from exc
    except (OSError, KeyError, ValueError, TypeError, pa.ArrowException) as exc:
        raise BadInputError(
            path, f"not a skyline horizon index shard ({type(exc).__name__}: {exc})"
        ) from exc
    if expect is not None:
        bad = [k for k in (*PARAMETERS, "version") if meta.get(k) != expect.get(k)]
        if bad:
            k = bad[0]
            raise BadInputError(
                path,
                f"index shard built with {k}={meta.get(k)!r}, the manifest says "
                f"{expect.get(k)!r}: rebuild it with skyline index",
            )
    return HorizonIndex(lat, lon, ground, horizon, meta)


def read_shard_parameters(path):
    """The build parameters (:data:`PARAMETERS`) a shard records, or None when the file is
    absent or not a readable shard (it is then built again).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    dict or None
    """
    import pyarrow.parquet as pq

    try:
        meta = json.loads((pq.read_schema(path).metadata or {})[_META_KEY])
        if meta.get("version") != INDEX_VERSION:
            return None
        return {k: meta[k] for k in PARAMETERS}
    except Exception:  # noqa: BLE001 -- anything unreadable is rebuilt
        return None


def write_index_manifest(index_dir, shards=None):
    """Write ``manifest.parquet`` of an index folder from its shards (module docstring).

    Parameters
    ----------
    index_dir : str or Path
    shards : list of str or Path, optional
        The shard files (default: every ``*.parquet`` of the folder but the manifest).

    Returns
    -------
    DataFrame
        The manifest.

    Raises
    ------
    BadInputError
        A shard that cannot be read, or shards built with different parameters.
    """
    import pandas as pd

    from skyline.data.io import atomic_path

    index_dir = Path(index_dir)
    if shards is None:
        shards = sorted(p for p in index_dir.glob("*.parquet") if p.name != "manifest.parquet")
    rows, first = [], None
    for path in sorted(Path(p) for p in shards):
        idx = _read_shard(path, expect=first)
        first = first or idx.parameters
        s, w, n, e = tile_bounds(idx.parameters["tile"])
        rows.append(
            dict(
                tile=idx.parameters["tile"],
                file=path.name,
                n_points=len(idx),
                south=s,
                west=w,
                north=n,
                east=e,
                **{k: idx.parameters[k] for k in PARAMETERS},
                version=int(idx.parameters["version"]),
                sha256=hashlib.sha256(path.read_bytes()).hexdigest(),
            )
        )
    if not rows:
        raise BadInputError(index_dir, "no index shard (*.parquet) in the folder")
    df = pd.DataFrame(rows)
    with atomic_path(index_dir / "manifest.parquet") as tmp:
        df.to_parquet(tmp, index=False)
    return df


def read_index_manifest(index_dir):
    """The manifest of an index folder.

    Parameters
    ----------
    index_dir : str or Path

    Returns
    -------
    DataFrame

    Raises
    ------
    BadInputError
        When the folder or its manifest is missing or unreadable.
    """
    import pandas as pd

    path = Path(index_dir) / "manifest.parquet"
    if not path.is_file():
        raise BadInputError(
            path, "horizon index manifest missing (build the index with skyline index)"
        )
    try:
        df = pd.read_parquet(path)
    except Exception as exc:  # noqa: BLE001 -- any reader failure is a corrupt manifest
        raise BadInputError(path, f"not a readable Parquet manifest ({exc})") from exc
    need = {"tile", "file", "n_points", "south", "west", "north", "east", *PARAMETERS}
    if not need <= set(df.columns):
        raise BadInputError(
            path, f"not a horizon index manifest (lacks {sorted(need - set(df.columns))})"
        )
    return df


def load_index(index_dir, near=None, radius_m=None):
    """The points and horizons of an index, all of them or those within ``radius_m`` of
    ``near``.

    Parameters
    ----------
    index_dir : str or Path
        A folder :func:`write_index_manifest` wrote.
    near : (lat, lon), optional
        The centre of the search area (degrees).
    radius_m : float, optional
        Its radius (m).

    Returns
    -------
    HorizonIndex
        Its ``parameters`` are the manifest's.

    Raises
    ------
    BadInputError
        A missing, corrupt or mismatched shard (named), or no indexed point in the area.
    """
    from skyline.geoloc.dem import degree_lengths

    man = read_index_manifest(index_dir)
    expect = {k: man[k].iloc[0] for k in PARAMETERS}
    expect = {k: type(PARAMETERS[k])(v) for k, v in expect.items()}
    expect["version"] = int(man["version"].iloc[0]) if "version" in man else INDEX_VERSION
    sel = man
    if near is not None:
        lat0, lon0 = float(near[0]), float(near[1])
        m_lat, m_lon = degree_lengths(lat0)
        dla, dlo = radius_m / m_lat, radius_m / m_lon
        sel = man[
            (man.south <= lat0 + dla)
            & (man.north >= lat0 - dla)
            & (man.west <= lon0 + dlo)
            & (man.east >= lon0 - dlo)
        ]
    parts = []
    for f in sel.file:
        idx = _read_shard(Path(index_dir) / f, expect=expect)
        if near is not None:
            d = np.hypot((idx.lat - lat0) * m_lat, (idx.lon - lon0) * m_lon)
            keep = d <= radius_m
            idx = HorizonIndex(
                idx.lat[keep],
                idx.lon[keep],
                idx.ground_m[keep],
                idx.horizon_cdeg[keep],
                idx.parameters,
            )
        parts.append(idx)
    if not parts or sum(len(p) for p in parts) == 0:
        where = (
            f"within {radius_m / 1000:g} km of lat {near[0]:.4f}, lon {near[1]:.4f}"
            if near is not None
            else "at all"
        )
        raise BadInputError(index_dir, f"the horizon index has no point {where}")
    return HorizonIndex(
        np.concatenate([p.lat for p in parts]),
        np.concatenate([p.lon for p in parts]),
        np.concatenate([p.ground_m for p in parts]),
        np.concatenate([p.horizon_cdeg for p in parts]),
        expect,
    )
