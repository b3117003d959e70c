"""Digital elevation models: SRTM ``.hgt`` and GeoTIFF reading, voids, stitching, and a
local metric frame around a camera (thesis 7.1.3 and 7.2.1: the DEM patch ``P`` around
the known GPS position, stitched from several slices where one does not cover the view).

Grids
-----
:class:`DEM` is a raster in its own coordinate reference system: ``elevation[i, j]``
(float32 metres, NaN = void) is the value at the pixel *centre*
``x = x0 + j * dx``, ``y = y0 + i * dy``. For SRTM tiles ``x`` is longitude and ``y``
latitude in degrees (``crs = "EPSG:4326"``, ``dy < 0``: row 0 is the northern edge); for
a GeoTIFF with a world file the coordinates are whatever the ``.tfw`` uses (e.g. UTM
metres; ``crs`` is then ``"projected"``).

:class:`LocalDEM` is a regular east/north metre grid around an origin, the frame of
:mod:`skyline.camera`: ``elevation[i, j]`` is at ``east = x[j]``, ``north = y[i]``, with
``x`` and ``y`` ascending (row 0 is the *southern* edge). For geographic DEMs the frame
is the **tangent plane of the WGS84 ellipsoid at the origin** ``(lat0, lon0)``: a point
of the ellipsoid surface has the east/north coordinates of its ECEF position in the
origin's local east-north-up (ENU) frame (:func:`latlon_to_local`; the inverse,
:func:`local_to_latlon`, puts the point back on the ellipsoid below the tangent plane in
closed form). So the bearing ``atan2(east, north)`` of a grid point *is* the azimuth a
camera at the origin sees it under, and the horizontal distance ``hypot(east, north)`` is
the one whose curvature drop :func:`skyline.camera.curvature_drop` models: straight lines
of the grid are the camera's vertical planes at every distance (an equirectangular map
bends them by 0.10 degree at 20 km and 0.42 degree at 80 km at 46.9 N). Terrain at
height ``h`` stands on the ellipsoid normal of its own position, which leans away from
the camera's vertical by ``d / R``: the point moves ``h d / R`` outward (4 m at 80 km for
``h = 3000`` m) along its own bearing, so its azimuth is unchanged; we neglect the move.

Tiles: :func:`tiles_for` names the 1x1 degree SRTM tiles a camera needs up to a
distance, :func:`load_tiles` reads them from a folder of ``.hgt`` files or GeoTIFFs and
stitches them (void-filling each tile on its own), and a missing tile is an error naming
it (e.g. ``N46E008.hgt``), never flat ground.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
from scipy import ndimage

from .errors import BadInputError

__all__ = [
    "DEM",
    "LocalDEM",
    "read_hgt",
    "read_geotiff",
    "read_dem",
    "fill_voids",
    "stitch",
    "local_dem",
    "latlon_to_local",
    "local_to_latlon",
    "bilinear",
    "tile_name",
    "tiles_for",
    "find_tiles",
    "load_tiles",
    "ground_height",
    "WGS84_A",
    "WGS84_F",
]

HGT_VOID = -32768
#: WGS84 semi-major axis (m) and flattening.
WGS84_A = 6_378_137.0
WGS84_F = 1.0 / 298.257223563
_E2 = WGS84_F * (2.0 - WGS84_F)


@dataclass(frozen=True)
class DEM:
    """A georeferenced elevation raster (see module docstring for the grid convention)."""

    elevation: np.ndarray  # (H, W) float32, NaN = void
    x0: float
    y0: float
    dx: float
    dy: float
    crs: str = "EPSG:4326"
    source: str = ""

    @property
    def shape(self):
        return self.elevation.shape

    @property
    def has_voids(self) -> bool:
        return bool(np.isnan(self.elevation).any())

    def xy_to_index(self, x, y):
        """Fractional ``(row, col)`` of coordinates ``(x, y)``."""
        return ((np.asarray(y, np.float64) - self.y0) / self.dy,
                (np.asarray(x, np.float64) - self.x0) / self.dx)

    def elevation_at(self, x, y):
        """Bilinear elevation at coordinates ``(x, y)`` (NaN outside or next to voids)."""
        r, c = self.xy_to_index(x, y)
        return bilinear(self.elevation, r, c)


@dataclass(frozen=True)
class LocalDEM:
    """Elevation on a regular east/north metre grid (module docstring)."""

    elevation: np.ndarray  # (H, W) float32, row i at north y[i], column j at east x[j]
    x: np.ndarray  # (W,) ascending east coordinates (m)
    y: np.ndarray  # (H,) ascending north coordinates (m)
    lat0: float = float("nan")
    lon0: float = float("nan")
    source: str = ""

    @property
    def spacing(self) -> float:
        return float(self.x[1] - self.x[0]) if len(self.x) > 1 else 1.0

    @property
    def shape(self):
        return self.elevation.shape

    def elevation_at(self, x, y):
        """Bilinear elevation (m) at east/north coordinates ``(x, y)``; NaN outside."""
        c = (np.asarray(x, np.float64) - self.x[0]) / (self.x[1] - self.x[0])
        r = (np.asarray(y, np.float64) - self.y[0]) / (self.y[1] - self.y[0])
        return bilinear(self.elevation, r, c)


def bilinear(grid, rows, cols):
    """Bilinear interpolation of ``grid`` at fractional ``(rows, cols)``; NaN outside
    (and wherever a corner used is NaN). Compiled; float64 result."""
    grid = np.asarray(grid)
    rows, cols = np.broadcast_arrays(np.asarray(rows, np.float64), np.asarray(cols, np.float64))
    shape = rows.shape
    g = np.ascontiguousarray(grid, dtype=np.float64 if grid.dtype == np.float64 else np.float32)
    out = _bilinear_kernel(g, np.ascontiguousarray(rows).ravel(), np.ascontiguousarray(cols).ravel())
    return out.reshape(shape)


@numba.njit(cache=True)
def _bilinear_kernel(g, rows, cols):
    h, w = g.shape
    n = rows.shape[0]
    out = np.empty(n, np.float64)
    for i in range(n):
        r = rows[i]
        c = cols[i]
        if not (r >= 0.0 and c >= 0.0 and r <= h - 1 and c <= w - 1):
            out[i] = np.nan
            continue
        r0 = min(int(r), max(h - 2, 0))
        c0 = min(int(c), max(w - 2, 0))
        r1 = min(r0 + 1, h - 1)
        c1 = min(c0 + 1, w - 1)
        fr = r - r0
        fc = c - c0
        out[i] = ((1.0 - fr) * ((1.0 - fc) * g[r0, c0] + fc * g[r0, c1])
                  + fr * ((1.0 - fc) * g[r1, c0] + fc * g[r1, c1]))
    return out


# --------------------------------------------------------------------------- readers
_HGT_NAME = re.compile(r"^([NS])(\d{1,2})([EW])(\d{1,3})$", re.IGNORECASE)


def read_hgt(path) -> DEM:
    """Read an SRTM ``.hgt`` tile (SRTM1 3601x3601 or SRTM3 1201x1201, big-endian int16,
    -32768 = void -> NaN). The file name gives the south-west corner (``N36E137``).
    """
    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "file does not exist")
    m = _HGT_NAME.match(path.stem.split(".")[0])
    if not m:
        raise BadInputError(path, "an SRTM tile name must look like N36E137.hgt")
    size = path.stat().st_size
    n = int(round(np.sqrt(size / 2)))
    if n * n * 2 != size or n < 2:
        raise BadInputError(path, f"{size} bytes is not a square int16 SRTM tile")
    data = np.fromfile(path, dtype=">i2").reshape(n, n)
    elev = data.astype(np.float32)
    elev[data == HGT_VOID] = np.nan
    lat = int(m.group(2)) * (1 if m.group(1).upper() == "N" else -1)
    lon = int(m.group(4)) * (1 if m.group(3).upper() == "E" else -1)
    step = 1.0 / (n - 1)
    return DEM(elev, x0=float(lon), y0=float(lat + 1), dx=step, dy=-step,
               crs="EPSG:4326", source=str(path))


def _read_world_file(path):
    vals = []
    for line in Path(path).read_text().split():
        vals.append(float(line))
    if len(vals) != 6:
        raise BadInputError(path, f"a world file has 6 numbers, found {len(vals)}")
    a, d, b, e, c, f = vals
    if abs(d) > 1e-12 or abs(b) > 1e-12:
        raise BadInputError(path, "rotated world files are not supported")
    return a, e, c, f


def read_geotiff(path, nodata=None) -> DEM:
    """Read a single-band GeoTIFF DEM, georeferenced by its world file (``.tfw``, same
    stem) or, failing that, by its ModelPixelScale / ModelTiepoint tags.

    Void values (``nodata``, the GDAL_NODATA tag, SRTM's -32768, or 32767 as used by
    several SRTM GeoTIFFs) become NaN.
    """
    import logging

    import tifffile

    logging.getLogger("tifffile").setLevel(logging.ERROR)  # it warns on int16 GDAL_NODATA 32767
    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "file does not exist")
    try:
        with tifffile.TiffFile(path) as tif:
            page = tif.pages[0]
            data = page.asarray()
            tags = {t.name: t.value for t in page.tags.values()}
    except Exception as exc:  # noqa: BLE001 - any decoding failure is a bad input
        raise BadInputError(path, f"not a readable GeoTIFF ({exc})") from exc
    if data.ndim != 2:
        data = np.asarray(data).squeeze()
        if data.ndim != 2:
            raise BadInputError(path, f"expected a single-band raster, got shape {data.shape}")
    elev = data.astype(np.float32)
    void_values = [HGT_VOID]
    if np.issubdtype(data.dtype, np.integer) and data.dtype.itemsize == 2:
        void_values.append(32767)
    gdal_nodata = tags.get("GDAL_NODATA")
    if gdal_nodata not in (None, ""):
        try:
            void_values.append(float(str(gdal_nodata).strip("\x00 ")))
        except ValueError:
            pass
    if nodata is not None:
        void_values.append(float(nodata))
    for v in void_values:
        elev[data == v] = np.nan
    elev[~np.isfinite(elev)] = np.nan
    tfw = None
    for suffix in (".tfw", ".TFW", ".tifw", ".wld"):
        cand = path.with_suffix(suffix)
        if cand.is_file():
            tfw = cand
            break
    if tfw is not None:
        a, e, c, f = _read_world_file(tfw)
        x0, y0, dx, dy = c, f, a, e  # the world file gives the centre of the upper-left pixel
    elif "ModelPixelScaleTag" in tags and "ModelTiepointTag" in tags:
        sx, sy = tags["ModelPixelScaleTag"][:2]
        i, j, _, x, y, _ = tags["ModelTiepointTag"][:6]
        dx, dy = float(sx), -float(sy)
        # tie point refers to the pixel corner (PixelIsArea); shift to the centre
        x0 = float(x) - i * dx + 0.5 * dx
        y0 = float(y) - j * dy + 0.5 * dy
    else:
        raise BadInputError(path, "no world file (.tfw) and no GeoTIFF georeferencing tags")
    geographic = abs(dx) < 0.1 and abs(x0) <= 360 and abs(y0) <= 90
    return DEM(elev, x0=float(x0), y0=float(y0), dx=float(dx), dy=float(dy),
               crs="EPSG:4326" if geographic else "projected", source=str(path))


def read_dem(path) -> DEM:
    """Read ``.hgt`` or GeoTIFF by suffix."""
    suffix = Path(path).suffix.lower()
    if suffix == ".hgt":
        return read_hgt(path)
    if suffix in (".tif", ".tiff"):
        return read_geotiff(path)
    raise BadInputError(path, "unsupported DEM format (expected .hgt, .tif or .tiff)")


# --------------------------------------------------------------------------- voids
def fill_voids(elevation, iterations=None):
    """Fill NaN voids smoothly: start from the nearest valid value, then relax the void
    pixels towards the harmonic (Laplace) interpolation of their rim by Jacobi
    iterations. Valid pixels are unchanged; the input is not modified.
    Returns float32; an all-void input raises ``ValueError``.
    """
    elev = np.array(elevation, dtype=np.float32, copy=True)
    void = ~np.isfinite(elev)
    if not void.any():
        return elev
    if void.all():
        raise ValueError("cannot fill an elevation grid that is entirely void")
    _, (ri, ci) = ndimage.distance_transform_edt(void, return_indices=True)
    elev = elev[ri, ci].astype(np.float64)
    # relax only within the bounding box of the voids (plus a margin)
    rr, cc = np.nonzero(void)
    r0, r1 = max(rr.min() - 1, 0), min(rr.max() + 2, elev.shape[0])
    c0, c1 = max(cc.min() - 1, 0), min(cc.max() + 2, elev.shape[1])
    sub = elev[r0:r1, c0:c1]
    vsub = void[r0:r1, c0:c1]
    if iterations is None:
        dist = ndimage.distance_transform_edt(vsub)
        iterations = int(min(400, 4 * dist.max() ** 2 + 10))
    kernel = np.array([[0, 0.25, 0], [0.25, 0, 0.25], [0, 0.25, 0]])
    for _ in range(iterations):
        avg = ndimage.convolve(sub, kernel, mode="nearest")
        sub[vsub] = avg[vsub]
    elev[r0:r1, c0:c1] = sub
    return elev.astype(np.float32)


# --------------------------------------------------------------------------- stitching
def stitch(dems) -> DEM:
    """Mosaic DEMs on the same grid spacing (e.g. neighbouring SRTM tiles, whose edge
    rows/columns are shared) into one DEM covering all of them. Where tiles overlap the
    first valid value wins; uncovered cells are NaN.
    """
    dems = list(dems)
    if not dems:
        raise ValueError("stitch needs at least one DEM")
    ref = dems[0]
    for d in dems[1:]:
        if not (np.isclose(d.dx, ref.dx, rtol=1e-6) and np.isclose(d.dy, ref.dy, rtol=1e-6)):
            raise ValueError(f"cannot stitch DEMs with different spacing: {d.source} vs {ref.source}")
        if d.crs != ref.crs:
            raise ValueError(f"cannot stitch DEMs in different CRS: {d.source} vs {ref.source}")
    offs = []
    for d in dems:
        oi = int(round((d.y0 - ref.y0) / ref.dy))
        oj = int(round((d.x0 - ref.x0) / ref.dx))
        offs.append((oi, oj))
    i_min = min(o[0] for o in offs)
    j_min = min(o[1] for o in offs)
    i_max = max(o[0] + d.shape[0] for o, d in zip(offs, dems))
    j_max = max(o[1] + d.shape[1] for o, d in zip(offs, dems))
    out = np.full((i_max - i_min, j_max - j_min), np.nan, dtype=np.float32)
    for (oi, oj), d in zip(offs, dems):
        win = out[oi - i_min: oi - i_min + d.shape[0], oj - j_min: oj - j_min + d.shape[1]]
        take = np.isnan(win) & np.isfinite(d.elevation)
        win[take] = d.elevation[take]
    return DEM(out, x0=ref.x0 + j_min * ref.dx, y0=ref.y0 + i_min * ref.dy, dx=ref.dx,
               dy=ref.dy, crs=ref.crs, source=";".join(d.source for d in dems))


# --------------------------------------------------------------------------- local frame
def _degree_lengths(lat):
    """Metres per degree of latitude and of longitude at ``lat`` on WGS84."""
    la = np.radians(lat)
    w = np.sqrt(1.0 - _E2 * np.sin(la) ** 2)
    return (np.pi / 180.0 * WGS84_A * (1.0 - _E2) / w ** 3,
            np.pi / 180.0 * WGS84_A * np.cos(la) / w)


def _ecef(lat, lon):
    """ECEF coordinates (m) of points on the WGS84 ellipsoid surface (height 0)."""
    la, lo = np.radians(lat), np.radians(lon)
    n = WGS84_A / np.sqrt(1.0 - _E2 * np.sin(la) ** 2)
    return (n * np.cos(la) * np.cos(lo), n * np.cos(la) * np.sin(lo),
            n * (1.0 - _E2) * np.sin(la))


def _enu_axes(lat0, lon0):
    """Unit east, north, up vectors (ECEF) at ``(lat0, lon0)``."""
    la, lo = np.radians(lat0), np.radians(lon0)
    e = np.array([-np.sin(lo), np.cos(lo), 0.0])
    n = np.array([-np.sin(la) * np.cos(lo), -np.sin(la) * np.sin(lo), np.cos(la)])
    u = np.array([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)])
    return e, n, u


def latlon_to_local(lat, lon, lat0, lon0):
    """East/north metres of ``(lat, lon)`` in the tangent-plane frame at ``(lat0, lon0)``
    (module docstring): the ENU east / north of the ellipsoid point, exact on WGS84."""
    x, y, z = _ecef(np.asarray(lat, np.float64), np.asarray(lon, np.float64))
    x0, y0, z0 = _ecef(float(lat0), float(lon0))
    e, n, _ = _enu_axes(lat0, lon0)
    dx, dy, dz = x - x0, y - y0, z - z0
    return e[0] * dx + e[1] * dy + e[2] * dz, n[0] * dx + n[1] * dy + n[2] * dz


def local_to_latlon(east, north, lat0, lon0):
    """Inverse of :func:`latlon_to_local`: the ellipsoid point straight below (along the
    origin's up axis) the tangent-plane point ``(east, north)``, in closed form (the
    root of a quadratic), then its geodetic latitude / longitude."""
    east = np.asarray(east, np.float64)
    north = np.asarray(north, np.float64)
    c = _ecef(float(lat0), float(lon0))
    e, n, u = _enu_axes(lat0, lon0)
    ax = c[0] + e[0] * east + n[0] * north
    ay = c[1] + e[1] * east + n[1] * north
    az = c[2] + e[2] * east + n[2] * north
    b2 = (WGS84_A * (1.0 - WGS84_F)) ** 2
    a2 = WGS84_A ** 2
    # |A + t u| on the ellipsoid: alpha t^2 + beta t + gamma = 0, the root near 0
    alpha = (u[0] ** 2 + u[1] ** 2) / a2 + u[2] ** 2 / b2
    beta = 2.0 * ((ax * u[0] + ay * u[1]) / a2 + az * u[2] / b2)
    gamma = (ax * ax + ay * ay) / a2 + az * az / b2 - 1.0
    t = -2.0 * gamma / (beta + np.sqrt(beta * beta - 4.0 * alpha * gamma))
    px, py, pz = ax + t * u[0], ay + t * u[1], az + t * u[2]
    lat = np.degrees(np.arctan2(pz, (1.0 - _E2) * np.hypot(px, py)))
    lon = np.degrees(np.arctan2(py, px))
    return lat, lon


def _grid_indices(dem, coords, lat0, lon0, every=8):
    """Fractional DEM ``(row, col)`` of the square tangent-plane grid ``coords x coords``.

    :func:`local_to_latlon` runs on every ``every``-th node only and is interpolated
    bilinearly in between: the map's curvature is ~1/R, so over 8 cells of 90 m the
    interpolation is off by ~(720 m)^2 / (8 R) = 1 cm, for an eighth of the cost."""
    n = coords.size
    idx = np.unique(np.r_[np.arange(0, n, every), n - 1])
    ce, cn = np.meshgrid(coords[idx], coords[idx])
    lat, lon = local_to_latlon(ce, cn, lat0, lon0)
    r_c = (lat - dem.y0) / dem.dy
    c_c = (lon - dem.x0) / dem.dx
    # fractional position of every fine node among the coarse ones
    f = np.interp(np.arange(n), idx, np.arange(idx.size, dtype=np.float64))
    fr, fc = np.meshgrid(f, f, indexing="ij")
    return bilinear(r_c, fr, fc), bilinear(c_c, fr, fc)


def local_dem(dem: DEM, lat0, lon0, radius_m=30_000.0, spacing_m=None, fill=True) -> LocalDEM:
    """Resample ``dem`` onto a square east/north grid of half-width ``radius_m`` around
    ``(lat0, lon0)``, in the WGS84 tangent-plane frame at that origin (module docstring:
    grid lines through the origin are true bearings). For a projected DEM (``crs == "projected"``, e.g. UTM) pass the
    projected centre as ``lat0 = northing``, ``lon0 = easting``.

    ``spacing_m`` defaults to the DEM's own spacing. Voids are filled first
    (:func:`fill_voids`) when ``fill``; cells outside the DEM are NaN.
    """
    elev = fill_voids(dem.elevation) if (fill and dem.has_voids) else dem.elevation
    geographic = dem.crs == "EPSG:4326"
    if spacing_m is None:
        if geographic:
            m_lat, n_lon = _degree_lengths(lat0)
            spacing_m = float(min(abs(dem.dy) * m_lat, abs(dem.dx) * n_lon))
        else:
            spacing_m = float(min(abs(dem.dx), abs(dem.dy)))
    n = int(np.floor(radius_m / spacing_m))
    coords = np.arange(-n, n + 1, dtype=np.float64) * spacing_m
    if geographic:
        r, c = _grid_indices(dem, coords, lat0, lon0)
    else:
        east, north = np.meshgrid(coords, coords)
        r, c = (north + lat0 - dem.y0) / dem.dy, (east + lon0 - dem.x0) / dem.dx
    grid = bilinear(elev, r, c).astype(np.float32)
    return LocalDEM(grid, coords.copy(), coords.copy(), lat0=float(lat0), lon0=float(lon0),
                    source=dem.source)


def ground_height(dem: DEM, lat, lon):
    """DEM height (m) at ``(lat, lon)`` (bilinear); a position outside the DEM or on a void
    raises :class:`~skyline.errors.BadInputError` naming the DEM."""
    h = float(dem.elevation_at(lon, lat))
    if not np.isfinite(h):
        raise BadInputError(dem.source.split(";")[0] or "DEM",
                            f"no elevation at lat {lat:.5f}, lon {lon:.5f} (outside the tiles or a void)")
    return h


# --------------------------------------------------------------------------- tiles
def tile_name(lat, lon):
    """SRTM name of the 1x1 degree tile holding ``(lat, lon)``: its south-west corner,
    e.g. ``tile_name(46.5, 8.2) == "N46E008"``."""
    la, lo = int(np.floor(lat)), int(np.floor(lon))
    return f"{'N' if la >= 0 else 'S'}{abs(la):02d}{'E' if lo >= 0 else 'W'}{abs(lo):03d}"


def _reach_box(lat, lon, radius_m):
    """``(south, north, west, east)`` degrees of the square of half-width ``radius_m``
    around ``(lat, lon)``: WGS84 lengths of a degree (longitude at the poleward edge),
    plus one 3 arc-second cell."""
    m_lat, _ = _degree_lengths(lat)
    dlat = radius_m / m_lat + 1.0 / 1200
    _, n_lon = _degree_lengths(min(abs(lat) + dlat, 89.9))
    dlon = radius_m / n_lon + 1.0 / 1200
    return lat - dlat, lat + dlat, lon - dlon, lon + dlon


def tiles_for(lat, lon, radius_m):
    """Names of the 1x1 degree tiles (:func:`tile_name`) touching the square of half-width
    ``radius_m`` (m) around ``(lat, lon)`` -- the DEM's reach from a camera --, sorted
    north to south, west to east."""
    s, n, w, e = _reach_box(lat, lon, radius_m)
    lats = range(int(np.floor(n)), int(np.floor(s)) - 1, -1)
    lons = range(int(np.floor(w)), int(np.floor(e)) + 1)
    return [tile_name(a + 0.5, ((b + 180) % 360) - 180 + 0.5) for a in lats for b in lons]


def _geotiff_index(folder):
    """``[(path, (west, south, east, north))]`` of the geographic GeoTIFFs in ``folder``."""
    out = []
    for path in sorted(Path(folder).iterdir()):
        if path.suffix.lower() not in (".tif", ".tiff"):
            continue
        d = read_geotiff(path)
        if d.crs != "EPSG:4326":
            continue
        h, w = d.shape
        xs = (d.x0 - 0.5 * d.dx, d.x0 + (w - 0.5) * d.dx)
        ys = (d.y0 - 0.5 * d.dy, d.y0 + (h - 0.5) * d.dy)
        out.append((path, (min(xs), min(ys), max(xs), max(ys))))
    return out


def find_tiles(folder, lat, lon, radius_m):
    """The DEM files of ``folder`` a camera at ``(lat, lon)`` needs up to ``radius_m``.

    ``.hgt`` tiles are found by name (``N46E008.hgt``, any case, also with a suffix
    after the name such as ``N46E008.SRTMGL3.hgt``); failing those, the geographic
    GeoTIFFs whose extent overlaps a needed tile. Returns ``(paths, missing)``:
    the files to read and the names (``N45E008.hgt``) of needed tiles no file covers.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise BadInputError(folder, "DEM folder does not exist")
    hgt = {}
    for path in sorted(folder.iterdir()):
        if path.suffix.lower() == ".hgt":
            m = _HGT_NAME.match(path.name.split(".")[0])
            if m:
                hgt.setdefault(path.name.split(".")[0].upper(), path)
    tifs = None
    bs, bn, bw, be = _reach_box(lat, lon, radius_m)
    paths, missing = [], []
    for name in tiles_for(lat, lon, radius_m):
        if name in hgt:
            paths.append(hgt[name])
            continue
        if tifs is None:
            tifs = _geotiff_index(folder)
        m = _HGT_NAME.match(name)
        s = int(m.group(2)) * (1 if m.group(1) == "N" else -1)
        w = int(m.group(4)) * (1 if m.group(3) == "E" else -1)
        # covered when GeoTIFFs span the tile's part of the reach (their union, sampled
        # on a 5x5 grid)
        xs = np.linspace(max(w, bw), min(w + 1, be), 5)
        ys = np.linspace(max(s, bs), min(s + 1, bn), 5)
        pts = [(x, y) for x in xs for y in ys]
        hit = [p for p, (x0, y0, x1, y1) in tifs
               if x0 <= xs[-1] and x1 >= xs[0] and y0 <= ys[-1] and y1 >= ys[0]]
        covered = all(any(x0 <= x <= x1 and y0 <= y <= y1 for p, (x0, y0, x1, y1) in tifs)
                      for x, y in pts)
        if hit and covered:
            paths.extend(p for p in hit if p not in paths)
        else:
            missing.append(f"{name}.hgt")
    return paths, missing


def load_tiles(folder, lat, lon, radius_m, missing="error"):
    """One DEM holding every tile a camera at ``(lat, lon)`` needs up to ``radius_m``
    (:func:`find_tiles`), each void-filled (:func:`fill_voids`) on its own, then
    :func:`stitch`-ed.

    ``missing="error"`` (default) raises :class:`~skyline.errors.BadInputError` naming
    the missing tile(s) (``N45E008.hgt``); ``missing="void"`` leaves them NaN -- no
    terrain there, never flat ground -- and reads what exists. Returns the
    :class:`DEM`; its ``source`` lists the files read.
    """
    if missing not in ("error", "void"):
        raise ValueError(f"missing must be 'error' or 'void', got {missing!r}")
    paths, absent = find_tiles(folder, lat, lon, radius_m)
    if absent and missing == "error":
        raise BadInputError(Path(folder) / absent[0],
                            f"DEM tile missing (needed within {radius_m / 1000:g} km of "
                            f"lat {lat:.4f}, lon {lon:.4f}; also missing: "
                            f"{', '.join(absent[1:]) or 'none'})")
    if not paths:
        raise BadInputError(folder, f"no DEM tile covers lat {lat:.4f}, lon {lon:.4f}")
    dems = []
    for path in paths:
        d = read_dem(path)
        if d.has_voids:
            d = DEM(fill_voids(d.elevation), d.x0, d.y0, d.dx, d.dy, d.crs, d.source)
        dems.append(d)
    return stitch(dems) if len(dems) > 1 else dems[0]
