"""Digital elevation models: reading through rasterio / GDAL, voids, stitching, and a
local metric frame around a camera through pyproj (thesis 7.1.3 and 7.2.1: the DEM patch
``P`` around the known GPS position, stitched from several slices where one does not
cover the view).

Grids
-----
:class:`DEM` is a raster on a regular WGS84 longitude / latitude grid
(``crs = "EPSG:4326"``): ``elevation[i, j]`` (float32 metres, NaN = void) is the value at
the pixel *centre* ``lon = x0 + j * dx``, ``lat = y0 + i * dy`` (``dy < 0``: row 0 is the
northern edge). :func:`read_dem` reads any single-band raster GDAL reads (SRTM ``.hgt``
and ``.hgt.zip``, GeoTIFF / COG in any CRS, VRT) and warps projected ones (e.g. UTM) onto
such a grid. (A DEM built in memory may carry ``crs = "projected"`` with easting /
northing metres; :func:`local_dem` then shifts it without reprojection.)

:class:`LocalDEM` is a regular east/north metre grid around an origin, the frame of
:mod:`skyline.geoloc.camera`: ``elevation[i, j]`` is at ``east = x[j]``, ``north = y[i]``, with
``x`` and ``y`` ascending (row 0 is the *southern* edge). For geographic DEMs the frame
is the **tangent plane of the WGS84 ellipsoid at the origin** ``(lat0, lon0)``: a point
of the ellipsoid surface has the east/north coordinates of its ECEF position in the
origin's local east-north-up (ENU) frame (:func:`latlon_to_local`, a pyproj pipeline
``cart`` + ``topocentric``; the inverse, :func:`local_to_latlon`, puts the point back on
the ellipsoid below the tangent plane). So the bearing ``atan2(east, north)`` of a grid
point *is* the geodesic azimuth a camera at the origin sees it under (to 1e-6 degree at
80 km against :meth:`pyproj.Geod.inv`), and the horizontal distance
``hypot(east, north)`` is the one whose curvature drop
:func:`skyline.geoloc.camera.curvature_drop` models: straight lines of the grid are the
camera's vertical planes at every distance (an equirectangular map bends them by 0.10
degree at 20 km and 0.42 degree at 80 km at 46.9 N). Terrain at height ``h`` stands on
the ellipsoid normal of its own position, which leans away from the camera's vertical by
``d / R``: the point moves ``h d / R`` outward (4 m at 80 km for ``h = 3000`` m) along
its own bearing, so its azimuth is unchanged; we neglect the move.

Tiles: :func:`tiles_for` names the 1x1 degree SRTM tiles a camera needs up to a
distance, :func:`find_tiles` picks the files of a folder (``.hgt``, ``.hgt.zip``,
GeoTIFF, VRT) that cover them by their extent, :func:`load_tiles` reads and stitches
them (void-filling each file on its own), and a missing tile is an error naming it
(e.g. ``N46E008.hgt``), never flat ground.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from skyline.errors import BadInputError

__all__ = [
    "DEM",
    "LocalDEM",
    "read_dem",
    "read_hgt",
    "write_geotiff",
    "dem_extent",
    "geod",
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
    "degree_lengths",
    "DEM_SUFFIXES",
    "is_dem_file",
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
        """Fractional grid position of coordinates.

        Parameters
        ----------
        x, y : array_like
            Longitude / latitude (degrees) of a geographic DEM, easting / northing (m) of a
            projected one.

        Returns
        -------
        row, col : ndarray of float64
            Fractional row and column (pixel centres at integers).
        """
        return (
            (np.asarray(y, np.float64) - self.y0) / self.dy,
            (np.asarray(x, np.float64) - self.x0) / self.dx,
        )

    def elevation_at(self, x, y):
        """Bilinear elevation at coordinates (:func:`bilinear`).

        Parameters
        ----------
        x, y : array_like
            Longitude / latitude (degrees), or easting / northing (m) of a projected DEM.

        Returns
        -------
        ndarray of float64
            Heights (m); NaN outside the grid or next to voids.
        """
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
        """Bilinear elevation at east / north coordinates of the local frame.

        Parameters
        ----------
        x, y : array_like
            East and north (m) from the frame's origin.

        Returns
        -------
        ndarray of float64
            Heights (m); NaN outside the grid.
        """
        c = (np.asarray(x, np.float64) - self.x[0]) / (self.x[1] - self.x[0])
        r = (np.asarray(y, np.float64) - self.y[0]) / (self.y[1] - self.y[0])
        return bilinear(self.elevation, r, c)


def bilinear(grid, rows, cols):
    """Bilinear interpolation of a grid at fractional positions (compiled).

    Parameters
    ----------
    grid : array_like (H, W)
        float32 or float64 values, NaN = void.
    rows, cols : array_like
        Broadcastable fractional rows and columns (cell centres at integers).

    Returns
    -------
    ndarray of float64
        Of the broadcast shape; NaN outside the grid and wherever a corner used is NaN.
    """
    grid = np.asarray(grid)
    rows, cols = np.broadcast_arrays(np.asarray(rows, np.float64), np.asarray(cols, np.float64))
    shape = rows.shape
    g = np.ascontiguousarray(grid, dtype=np.float64 if grid.dtype == np.float64 else np.float32)
    out = _bilinear_kernel(
        g, np.ascontiguousarray(rows).ravel(), np.ascontiguousarray(cols).ravel()
    )
    return out.reshape(shape)


@numba.njit(cache=True, nogil=True, inline="always")
def _bilinear_at(g, r, c):
    """The bilinear value of grid ``g`` at fractional ``(r, c)``; NaN outside it."""
    h, w = g.shape
    if not (r >= 0.0 and c >= 0.0 and r <= h - 1 and c <= w - 1):
        return np.nan
    r0 = min(int(r), max(h - 2, 0))
    c0 = min(int(c), max(w - 2, 0))
    r1 = min(r0 + 1, h - 1)
    c1 = min(c0 + 1, w - 1)
    fr = r - r0
    fc = c - c0
    return (1.0 - fr) * ((1.0 - fc) * g[r0, c0] + fc * g[r0, c1]) + fr * (
        (1.0 - fc) * g[r1, c0] + fc * g[r1, c1]
    )


# nogil: it runs beside the photo's detection; parallel: a camera's local grid is millions
@numba.njit(cache=True, nogil=True, parallel=True)
def _bilinear_kernel(g, rows, cols):
    n = rows.shape[0]
    out = np.empty(n, np.float64)
    for i in numba.prange(n):
        out[i] = _bilinear_at(g, rows[i], cols[i])
    return out


@numba.njit(cache=True, nogil=True, parallel=True)
def _resample_kernel(elev, r_coarse, c_coarse, f):
    """The DEM at every node of the square grid ``f x f``: each node's DEM position
    interpolated among the coarse nodes' (``r_coarse``, ``c_coarse`` at the fractional
    coarse indices ``f``), then the DEM there, in one pass (no grid-sized temporaries; the
    arithmetic of :func:`bilinear` three times)."""
    n = f.size
    out = np.empty((n, n), np.float32)
    for i in numba.prange(n):
        for j in range(n):
            r = _bilinear_at(r_coarse, f[i], f[j])
            c = _bilinear_at(c_coarse, f[i], f[j])
            out[i, j] = _bilinear_at(elev, r, c)
    return out


# --------------------------------------------------------------------------- readers
_HGT_NAME = re.compile(r"^([NS])(\d{1,2})([EW])(\d{1,3})$", re.IGNORECASE)


def _tile_corner(match):
    """The south-west corner ``(south, west)`` (whole degrees) of an :data:`_HGT_NAME` match."""
    s = int(match.group(2)) * (1 if match.group(1).upper() == "N" else -1)
    w = int(match.group(4)) * (1 if match.group(3).upper() == "E" else -1)
    return s, w


#: suffixes of the files :func:`find_tiles` looks at in a DEM folder
DEM_SUFFIXES = (".hgt", ".hgt.zip", ".tif", ".tiff", ".vrt")
GEOGRAPHIC = "EPSG:4326"


def _dataset_name(path):
    """The GDAL name of ``path``: GDAL's own virtual paths (``/vsizip/...``) and URLs
    (``zip://``, ``https://``) pass unchanged; a local file must exist."""
    s = str(path)
    if s.startswith("/vsi") or "://" in s:
        return s
    if not Path(s).is_file():
        raise BadInputError(path, "file does not exist")
    return s


def _is_wgs84_geographic(crs):
    return crs is not None and crs.is_geographic and crs.to_epsg() == 4326


def read_dem(path) -> DEM:
    """Read a single-band elevation raster in any format GDAL reads, through rasterio.

    SRTM ``.hgt`` (SRTM1 / SRTM3; the name gives the tile) and ``.hgt.zip``, GeoTIFF and
    Cloud-Optimized GeoTIFF in any coordinate reference system, VRT mosaics, and GDAL
    virtual paths (``/vsizip/tiles.zip/N46E008.hgt``, ``zip://``). The raster's nodata
    value (SRTM's -32768) and non-finite values become NaN voids (fill them with
    :func:`fill_voids`). A raster in another CRS (e.g. UTM, EPSG:32632) is warped
    bilinearly onto a regular WGS84 latitude / longitude grid
    (:func:`rasterio.warp.calculate_default_transform` picks its spacing; cells outside
    the source are voids), so every DEM is geographic (``crs == "EPSG:4326"``, the frame
    of thesis 7.1.3's GPS positions). A raster without any CRS (a bare world file) is
    taken as WGS84 when its extent is a longitude / latitude one, else refused. A plain
    SRTM ``.hgt`` tile is read without GDAL (:func:`_read_srtm`), into the same array and
    grid.

    Parameters
    ----------
    path : str or Path
        The raster file or GDAL path.

    Returns
    -------
    DEM
        ``elevation`` float32 (NaN voids), ``(x0, y0)`` the centre of the north-west pixel.

    Raises
    ------
    BadInputError
        Naming the file: missing, unreadable, several bands, rotated without a CRS, or
        projected without a CRS.

    Examples
    --------
    A GeoTIFF written by :func:`write_geotiff` reads back with its grid and voids:

    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> heights = np.arange(12, dtype=np.float32).reshape(3, 4)
    >>> heights[0, 0] = np.nan
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = Path(folder.name) / "N46E008.tif"
    >>> write_geotiff(DEM(heights, 8.0, 47.0, 0.25, -0.25), path)
    >>> dem = read_dem(path)
    >>> dem.shape, dem.crs, (dem.x0, dem.y0, dem.dx, dem.dy), dem.has_voids
    ((3, 4), 'EPSG:4326', (8.0, 47.0, 0.25, -0.25), True)
    >>> float(dem.elevation_at(8.75, 46.5))
    11.0
    >>> folder.cleanup()
    """
    srtm = _read_srtm(path)
    return srtm if srtm is not None else _read_gdal(path)


#: the sizes of the SRTM1 and SRTM3 tiles (samples along a side)
_SRTM_SIDES = (3601, 1201)


def _read_srtm(path):
    """A plain SRTM ``.hgt`` tile read as GDAL's SRTM driver reads it, without GDAL:
    big-endian int16 heights on a square of 3601 or 1201 samples, the south-west
    corner from the name, -32768 a void. None for anything else (``.hgt.zip``, another
    size, another name), which :func:`_read_gdal` reads. The same array and grid as
    GDAL's, bit for bit (tested), without importing rasterio (0.1-0.2 s of a one-photo
    ``skyline localize``)."""
    p = Path(path)
    m = _HGT_NAME.match(p.name[:-4]) if p.name.lower().endswith(".hgt") else None
    if m is None or not p.is_file():
        return None
    size = p.stat().st_size
    n = next((k for k in _SRTM_SIDES if size == 2 * k * k), None)
    if n is None:
        return None
    raw = np.fromfile(p, dtype=">i2").reshape(n, n)
    elev = raw.astype(np.float32)
    elev[raw == -32768] = np.nan
    s, w = _tile_corner(m)
    step = 1.0 / (n - 1)
    # GDAL's geotransform (pixel corners) and read_dem's centres from it, the same
    # floating-point operations
    c, f = w - 0.5 * step, (s + 1) + 0.5 * step
    return DEM(
        elev,
        x0=float(c + 0.5 * step),
        y0=float(f + 0.5 * -step),
        dx=float(step),
        dy=float(-step),
        crs=GEOGRAPHIC,
        source=str(path),
    )


def _read_gdal(path) -> DEM:
    """:func:`read_dem` through rasterio (every format GDAL reads)."""
    import rasterio
    from rasterio.vrt import WarpedVRT
    from rasterio.warp import Resampling

    name = _dataset_name(path)
    try:
        with rasterio.open(name) as src:
            if src.count != 1:
                raise BadInputError(
                    path, f"expected a single-band elevation raster, got {src.count} bands"
                )
            crs, transform, bounds = src.crs, src.transform, src.bounds
            if crs is None:
                # GDAL reads a .tfw but no CRS: accept it only where it can only be lon/lat
                if not (
                    abs(transform.a) < 0.1
                    and -180.5 <= bounds.left
                    and bounds.right <= 360.5
                    and -90.5 <= bounds.bottom
                    and bounds.top <= 90.5
                ):
                    raise BadInputError(
                        path,
                        "the raster has no coordinate reference system "
                        "(add a .prj or set one with gdal_edit.py -a_srs)",
                    )
            elif not _is_wgs84_geographic(crs) or not transform.is_rectilinear:
                # tolerance 0: GDAL's default approximate transformer (0.125 px) shifts
                # the warped grid by up to 4 m on 30 m cells, a 0.17 m height error on
                # a 4 % slope
                with WarpedVRT(
                    src,
                    crs="EPSG:4326",
                    resampling=Resampling.bilinear,
                    tolerance=0.0,
                    nodata=np.nan,
                    dtype="float32",
                ) as vrt:
                    data, transform = vrt.read(1, masked=True), vrt.transform
            if crs is None or (_is_wgs84_geographic(crs) and transform.is_rectilinear):
                data = src.read(1, masked=True)
    except rasterio.errors.RasterioIOError as exc:
        raise BadInputError(path, f"not a raster GDAL can read ({exc})") from exc
    elev = np.ma.filled(data.astype(np.float32), np.nan)
    elev[~np.isfinite(elev)] = np.nan
    if transform.e > 0:  # south-up rasters: flip to the north-up convention
        elev = elev[::-1].copy()
        transform = (
            transform @ rasterio.Affine.translation(0, elev.shape[0]) @ rasterio.Affine.scale(1, -1)
        )
    return DEM(
        elev,
        x0=float(transform.c + 0.5 * transform.a),
        y0=float(transform.f + 0.5 * transform.e),
        dx=float(transform.a),
        dy=float(transform.e),
        crs=GEOGRAPHIC,
        source=str(path),
    )


def read_hgt(path) -> DEM:
    """Read an SRTM tile with :func:`read_dem`, after checking the file is named as one.

    GDAL's SRTM driver takes the south-west corner from the name (``N36E137.hgt``).

    Parameters
    ----------
    path : str or Path
        A ``.hgt`` or ``.hgt.zip`` file (SRTM1 3601x3601 or SRTM3 1201x1201).

    Returns
    -------
    DEM

    Raises
    ------
    BadInputError
        Naming the file when its name is not an SRTM tile's (or :func:`read_dem`'s).
    """
    p = Path(path)
    if not _HGT_NAME.match(p.name.split(".")[0]):
        raise BadInputError(path, "an SRTM tile name must look like N36E137.hgt")
    return read_dem(path)


def _affine(x0, y0, dx, dy):
    """GDAL's geotransform (pixel *corner* origin) of a grid whose first pixel centre is
    ``(x0, y0)``."""
    from affine import Affine

    return Affine(dx, 0.0, x0 - 0.5 * dx, 0.0, dy, y0 - 0.5 * dy)


def write_geotiff(dem: DEM, path, nodata=-32768.0):
    """Write a DEM as a single-band float32 GeoTIFF, atomically: :func:`read_dem` reads it
    back unchanged.

    Parameters
    ----------
    dem : DEM
        Written in its CRS, deflate-compressed.
    path : str or Path
        The ``.tif`` file.
    nodata : float
        The value NaN voids are stored as.
    """
    import rasterio

    from skyline.data.files import atomic_path

    elev = np.where(np.isnan(dem.elevation), np.float32(nodata), dem.elevation).astype(np.float32)
    transform = _affine(dem.x0, dem.y0, dem.dx, dem.dy)
    with atomic_path(path) as tmp:
        with rasterio.open(
            tmp,
            "w",
            driver="GTiff",
            height=elev.shape[0],
            width=elev.shape[1],
            count=1,
            dtype="float32",
            crs=dem.crs,
            transform=transform,
            nodata=nodata,
            compress="deflate",
        ) as dst:
            dst.write(elev, 1)


# --------------------------------------------------------------------------- voids
def fill_voids(elevation, iterations=None):
    """Fill NaN voids smoothly (thesis 7.2.1: SRTM tiles have voids on steep terrain).

    Start from the nearest valid value, then relax the void pixels towards the harmonic
    (Laplace) interpolation of their rim by Jacobi iterations. Valid pixels are unchanged;
    the input is not modified.

    Parameters
    ----------
    elevation : array_like (H, W)
        Heights (m), NaN = void.
    iterations : int, optional
        Jacobi iterations; default enough for the voids' size.

    Returns
    -------
    ndarray of float32 (H, W)
        Without NaN.

    Raises
    ------
    ValueError
        When the grid is entirely void.
    """
    elev = np.array(elevation, dtype=np.float32, copy=True)
    void = ~np.isfinite(elev)
    if not void.any():
        return elev
    if void.all():
        raise ValueError("cannot fill an elevation grid that is entirely void")
    from scipy import ndimage  # only for a DEM with voids: 0.2 s of every command's start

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
    """Mosaic DEMs on the same grid spacing into one DEM covering all of them.

    Neighbouring SRTM tiles share their edge rows / columns; where tiles overlap the first
    valid value wins; uncovered cells are NaN.

    Parameters
    ----------
    dems : iterable of DEM
        At least one, all of one spacing and one CRS.

    Returns
    -------
    DEM
        Its ``source`` joins the tiles' sources.

    Raises
    ------
    ValueError
        When no DEM is given or their spacings or CRS differ.
    """
    dems = list(dems)
    if not dems:
        raise ValueError("stitch needs at least one DEM")
    ref = dems[0]
    for d in dems[1:]:
        if not (np.isclose(d.dx, ref.dx, rtol=1e-6) and np.isclose(d.dy, ref.dy, rtol=1e-6)):
            raise ValueError(
                f"cannot stitch DEMs with different spacing: {d.source} vs {ref.source}"
            )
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
        win = out[oi - i_min : oi - i_min + d.shape[0], oj - j_min : oj - j_min + d.shape[1]]
        take = np.isnan(win) & np.isfinite(d.elevation)
        win[take] = d.elevation[take]
    return DEM(
        out,
        x0=ref.x0 + j_min * ref.dx,
        y0=ref.y0 + i_min * ref.dy,
        dx=ref.dx,
        dy=ref.dy,
        crs=ref.crs,
        source=";".join(d.source for d in dems),
    )


# --------------------------------------------------------------------------- local frame
_GEOD = None


def geod():
    """The WGS84 ellipsoid of :class:`pyproj.Geod` (geodesic azimuths and distances, Karney's
    algorithm), built once.

    Returns
    -------
    pyproj.Geod
    """
    global _GEOD
    if _GEOD is None:
        from pyproj import Geod

        _GEOD = Geod(ellps="WGS84")
    return _GEOD


@functools.lru_cache(maxsize=64)
def _enu_transformer(lat0, lon0):
    """pyproj pipeline geodetic (lon, lat degrees, h m) -> WGS84 ECEF (``proj=cart``) ->
    east / north / up of the topocentric frame at ``(lat0, lon0, 0)``."""
    from pyproj import Transformer

    return Transformer.from_pipeline(
        "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad "
        "+step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat0!r} +lon_0={lon0!r} +h_0=0"
    )


def degree_lengths(lat):
    """Metres per degree of latitude and of longitude on WGS84: the cell size of a geographic
    grid (the meridian and prime-vertical radii of curvature).

    Parameters
    ----------
    lat : float or array_like
        Latitude (degrees).

    Returns
    -------
    m_per_deg_lat, m_per_deg_lon : float or ndarray of float64
    """
    la = np.radians(lat)
    w = np.sqrt(1.0 - _E2 * np.sin(la) ** 2)
    return (np.pi / 180.0 * WGS84_A * (1.0 - _E2) / w**3, np.pi / 180.0 * WGS84_A * np.cos(la) / w)


def latlon_to_local(lat, lon, lat0, lon0):
    """East / north metres of geodetic points in the tangent-plane frame at an origin.

    The ENU east / north of the ellipsoid point (pyproj ``cart`` + ``topocentric``),
    exact on WGS84 (module docstring).

    Parameters
    ----------
    lat, lon : array_like
        Broadcastable latitudes / longitudes (degrees).
    lat0, lon0 : float
        The frame's origin (degrees), the camera.

    Returns
    -------
    east, north : ndarray of float64
        Metres, of the broadcast shape.
    """
    lat, lon = np.broadcast_arrays(np.asarray(lat, np.float64), np.asarray(lon, np.float64))
    e, n, _ = _enu_transformer(float(lat0), float(lon0)).transform(lon, lat, np.zeros(lat.shape))
    return np.asarray(e, np.float64), np.asarray(n, np.float64)


def local_to_latlon(east, north, lat0, lon0):
    """Inverse of :func:`latlon_to_local`: the ellipsoid point straight below (along the
    origin's up axis) a tangent-plane point, as geodetic latitude / longitude.

    The up coordinate of that point is found by Newton steps on its ellipsoidal height
    (inverse pyproj pipeline), starting from the sphere's ``-(e^2 + n^2) / 2R``: the
    height changes by ``cos(d / R)`` per metre of up, so two steps leave less than a
    micrometre at 100 km.

    Parameters
    ----------
    east, north : array_like
        Broadcastable tangent-plane coordinates (m).
    lat0, lon0 : float
        The frame's origin (degrees).

    Returns
    -------
    lat, lon : ndarray of float64
        Degrees, of the broadcast shape.
    """
    east, north = np.broadcast_arrays(np.asarray(east, np.float64), np.asarray(north, np.float64))
    tr = _enu_transformer(float(lat0), float(lon0))
    d2 = east * east + north * north
    up = -d2 / (2.0 * WGS84_A)
    cos_t = 1.0 - d2 / (2.0 * WGS84_A**2)
    for _ in range(2):
        lon, lat, h = tr.transform(east, north, up, direction="INVERSE")
        up = up - np.asarray(h) / cos_t
    lon, lat, _ = tr.transform(east, north, up, direction="INVERSE")
    return np.asarray(lat, np.float64), np.asarray(lon, np.float64)


def _coarse_indices(dem, coords, lat0, lon0, every=8):
    """Fractional DEM ``(row, col)`` of every ``every``-th node of the square tangent-plane
    grid ``coords x coords``, and each node's fractional index among them.

    :func:`local_to_latlon` runs on every ``every``-th node only and is interpolated
    bilinearly in between: the map's curvature is ~1/R, so over 8 cells of 90 m the
    interpolation is off by ~(720 m)^2 / (8 R) = 1 cm, for an eighth of the cost.

    Returns
    -------
    r_c, c_c : ndarray of float64 (m, m)
        The coarse nodes' DEM row and column.
    f : ndarray of float64 (n,)
        Fractional position of every node of ``coords`` among the coarse ones.
    """
    n = coords.size
    idx = np.unique(np.r_[np.arange(0, n, every), n - 1])
    ce, cn = np.meshgrid(coords[idx], coords[idx])
    lat, lon = local_to_latlon(ce, cn, lat0, lon0)
    r_c = (lat - dem.y0) / dem.dy
    c_c = (lon - dem.x0) / dem.dx
    f = np.interp(np.arange(n), idx, np.arange(idx.size, dtype=np.float64))
    return np.ascontiguousarray(r_c), np.ascontiguousarray(c_c), f


def local_dem(dem: DEM, lat0, lon0, radius_m=30_000.0, spacing_m=None, fill=True) -> LocalDEM:
    """Resample a DEM onto a square east / north grid around a camera (thesis 7.1.3's patch).

    The grid is the WGS84 tangent-plane frame at the origin (module docstring: grid lines
    through the origin are true bearings). For a projected DEM (``crs == "projected"``,
    e.g. UTM) pass the projected centre as ``lat0 = northing``, ``lon0 = easting``.

    Parameters
    ----------
    dem : DEM
    lat0, lon0 : float
        The origin (degrees; northing / easting of a projected DEM).
    radius_m : float
        Half-width of the grid (m).
    spacing_m : float, optional
        Cell size (m); default the DEM's own spacing at the origin.
    fill : bool
        Fill the DEM's voids first (:func:`fill_voids`).

    Returns
    -------
    LocalDEM
        Cells outside the DEM are NaN.
    """
    elev = fill_voids(dem.elevation) if (fill and dem.has_voids) else dem.elevation
    geographic = dem.crs == "EPSG:4326"
    if spacing_m is None:
        if geographic:
            m_lat, n_lon = degree_lengths(lat0)
            spacing_m = float(min(abs(dem.dy) * m_lat, abs(dem.dx) * n_lon))
        else:
            spacing_m = float(min(abs(dem.dx), abs(dem.dy)))
    n = int(np.floor(radius_m / spacing_m))
    coords = np.arange(-n, n + 1, dtype=np.float64) * spacing_m
    if geographic:
        # the positions and the DEM at them in one compiled pass: the values of
        # bilinear(elev, bilinear(r_c, fr, fc), bilinear(c_c, fr, fc)) on the meshgrid of f
        # bit for bit, without its four grid-sized temporaries (0.3 s of a one-photo
        # localization at 80 km)
        r_c, c_c, f = _coarse_indices(dem, coords, lat0, lon0)
        g = np.ascontiguousarray(elev, dtype=np.float64 if elev.dtype == np.float64 else np.float32)
        grid = _resample_kernel(g, r_c, c_c, f)
    else:
        east, north = np.meshgrid(coords, coords)
        r, c = (north + lat0 - dem.y0) / dem.dy, (east + lon0 - dem.x0) / dem.dx
        grid = bilinear(elev, r, c).astype(np.float32)
    return LocalDEM(
        grid, coords.copy(), coords.copy(), lat0=float(lat0), lon0=float(lon0), source=dem.source
    )


def ground_height(dem: DEM, lat, lon):
    """DEM height at a GPS position (bilinear), the base of the camera height.

    Parameters
    ----------
    dem : DEM
    lat, lon : float
        Degrees.

    Returns
    -------
    float
        Metres.

    Raises
    ------
    BadInputError
        Naming the DEM when the position is outside it or on a void.
    """
    h = float(dem.elevation_at(lon, lat))
    if not np.isfinite(h):
        raise BadInputError(
            dem.source.split(";")[0] or "DEM",
            f"no elevation at lat {lat:.5f}, lon {lon:.5f} (outside the tiles or a void)",
        )
    return h


# --------------------------------------------------------------------------- tiles
def tile_name(lat, lon):
    """SRTM name of the 1x1 degree tile holding a position: its south-west corner.

    Parameters
    ----------
    lat, lon : float
        Degrees.

    Returns
    -------
    str
        E.g. ``tile_name(46.5, 8.2) == "N46E008"``.
    """
    la, lo = int(np.floor(lat)), int(np.floor(lon))
    return f"{'N' if la >= 0 else 'S'}{abs(la):02d}{'E' if lo >= 0 else 'W'}{abs(lo):03d}"


def _reach_box(lat, lon, radius_m):
    """``(south, north, west, east)`` degrees of the square of half-width ``radius_m``
    around ``(lat, lon)``: the geodesics of ``radius_m`` due north / south
    (:func:`geod`) and of ``radius_m`` east / west along the poleward edge's parallel,
    plus one 3 arc-second cell."""
    g = geod()
    _, north, _ = g.fwd(lon, lat, 0.0, radius_m)
    _, south, _ = g.fwd(lon, lat, 180.0, radius_m)
    _, n_lon = degree_lengths(min(max(abs(north), abs(south)), 89.9))
    dlon = radius_m / n_lon + 1.0 / 1200
    return south - 1.0 / 1200, north + 1.0 / 1200, lon - dlon, lon + dlon


def tiles_for(lat, lon, radius_m):
    """Names of the 1x1 degree tiles (:func:`tile_name`) a camera's DEM reach touches.

    Parameters
    ----------
    lat, lon : float
        The camera (degrees).
    radius_m : float
        Half-width (m) of the square around it.

    Returns
    -------
    list of str
        Sorted north to south, west to east.
    """
    s, n, w, e = _reach_box(lat, lon, radius_m)
    lats = range(int(np.floor(n)), int(np.floor(s)) - 1, -1)
    lons = range(int(np.floor(w)), int(np.floor(e)) + 1)
    return [tile_name(a + 0.5, ((b + 180) % 360) - 180 + 0.5) for a in lats for b in lons]


def is_dem_file(path):
    """Whether ``path`` is a DEM raster the tile readers consider (:data:`DEM_SUFFIXES`).

    Parameters
    ----------
    path : Path

    Returns
    -------
    bool
    """
    name = path.name.lower()
    return path.is_file() and any(name.endswith(s) for s in DEM_SUFFIXES)


def dem_extent(path):
    """The area a DEM file has values for, from its header alone.

    A projected raster's bounds are transformed with
    :func:`rasterio.warp.transform_bounds`. An SRTM tile (``N46E008.hgt``, ``.hgt.zip``)
    is placed by its name without opening it, as GDAL's SRTM driver does, so a folder of
    the world's 14,000 tiles is indexed at once.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    tuple of 4 float
        ``(west, south, east, north)``, degrees WGS84, of the pixel *centres*.

    Raises
    ------
    BadInputError
        Naming the file when it cannot be read.
    """
    name = Path(path).name.lower()
    m = _HGT_NAME.match(Path(path).name.split(".")[0])
    if m and (name.endswith(".hgt") or name.endswith(".hgt.zip")):
        s, w = _tile_corner(m)
        return (float(w), float(s), float(w + 1), float(s + 1))
    import rasterio
    from rasterio.warp import transform_bounds

    try:
        with rasterio.open(_dataset_name(path)) as src:
            crs, t, (h, w) = src.crs, src.transform, src.shape
    except rasterio.errors.RasterioIOError as exc:
        raise BadInputError(path, f"not a raster GDAL can read ({exc})") from exc
    xs = (t.c + 0.5 * t.a, t.c + (w - 0.5) * t.a)
    ys = (t.f + 0.5 * t.e, t.f + (h - 0.5) * t.e)
    box = (min(xs), min(ys), max(xs), max(ys))
    if crs is not None and not _is_wgs84_geographic(crs):
        box = transform_bounds(crs, "EPSG:4326", *box, densify_pts=21)
    return tuple(float(v) for v in box)


def find_tiles(folder, lat, lon, radius_m):
    """The DEM files of a folder a camera needs up to its reach.

    Every raster of the folder (``.hgt``, ``.hgt.zip``, ``.tif`` / ``.tiff`` in any CRS,
    ``.vrt``; :data:`DEM_SUFFIXES`) is placed by its extent (:func:`dem_extent`, read
    from the header), not its name. The reach (:func:`tiles_for`) is cut into its 1x1
    degree tiles; a tile is covered when the files' union holds a 5x5 grid of points over
    its part of the reach.

    Parameters
    ----------
    folder : str or Path
    lat, lon : float
        The camera (degrees).
    radius_m : float
        The reach (m).

    Returns
    -------
    paths : list of Path
        The files overlapping the reach.
    missing : list of str
        The SRTM names (``N45E008.hgt``) of the tiles no file covers.

    Raises
    ------
    BadInputError
        When the folder does not exist.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise BadInputError(folder, "DEM folder does not exist")
    index = [(p, dem_extent(p)) for p in sorted(folder.iterdir()) if is_dem_file(p)]
    bs, bn, bw, be = _reach_box(lat, lon, radius_m)
    paths, missing = [], []
    for name in tiles_for(lat, lon, radius_m):
        m = _HGT_NAME.match(name)
        s, w = _tile_corner(m)
        xs = np.linspace(max(w, bw), min(w + 1, be), 5)
        ys = np.linspace(max(s, bs), min(s + 1, bn), 5)
        # files sharing more than an edge with the tile's part of the reach (an SRTM
        # tile's last row and column repeat its neighbours' first ones)
        hit = [
            p
            for p, (x0, y0, x1, y1) in index
            if x0 < xs[-1] and x1 > xs[0] and y0 < ys[-1] and y1 > ys[0]
        ]
        covered = all(
            any(x0 <= x <= x1 and y0 <= y <= y1 for _, (x0, y0, x1, y1) in index)
            for x in xs
            for y in ys
        )
        if hit and covered:
            paths.extend(p for p in hit if p not in paths)
        else:
            missing.append(f"{name}.hgt")
    return paths, missing


def _on_grid(dem: DEM, ref: DEM) -> DEM:
    """``dem`` resampled (bilinear, :func:`rasterio.warp.reproject`) onto the lattice of
    ``ref`` (same spacing, pixel centres offset by whole cells), over ``dem``'s own
    extent, so that :func:`stitch` can mosaic it with ``ref``."""
    from rasterio.warp import Resampling, reproject

    h, w = dem.shape
    xe, ye = dem.x0 + (w - 1) * dem.dx, dem.y0 + (h - 1) * dem.dy
    j0 = int(np.ceil((min(dem.x0, xe) - ref.x0) / ref.dx - 1e-9))
    j1 = int(np.floor((max(dem.x0, xe) - ref.x0) / ref.dx + 1e-9))
    i0 = int(np.ceil((max(dem.y0, ye) - ref.y0) / ref.dy - 1e-9))
    i1 = int(np.floor((min(dem.y0, ye) - ref.y0) / ref.dy + 1e-9))
    x0, y0 = ref.x0 + j0 * ref.dx, ref.y0 + i0 * ref.dy
    out = np.full((i1 - i0 + 1, j1 - j0 + 1), np.nan, np.float32)
    reproject(
        dem.elevation,
        out,
        src_transform=_affine(dem.x0, dem.y0, dem.dx, dem.dy),
        src_crs=dem.crs,
        src_nodata=np.nan,
        dst_transform=_affine(x0, y0, ref.dx, ref.dy),
        dst_crs=ref.crs,
        dst_nodata=np.nan,
        resampling=Resampling.bilinear,
    )
    return DEM(out, x0, y0, ref.dx, ref.dy, ref.crs, dem.source)


def load_tiles(folder, lat, lon, radius_m, missing="error"):
    """One DEM holding every file a camera needs up to its reach (:func:`find_tiles`).

    Each file is read (:func:`read_dem`) and void-filled (:func:`fill_voids`) on its own,
    then :func:`stitch`-ed; files on another grid (another spacing, or a warped projected
    GeoTIFF) are first resampled onto the finest one's lattice.

    Parameters
    ----------
    folder : str or Path
    lat, lon : float
        The camera (degrees).
    radius_m : float
        The reach (m).
    missing : {"error", "void"}
        ``"error"`` raises naming the missing tile(s) (``N45E008.hgt``); ``"void"``
        leaves them NaN -- no terrain there, never flat ground -- and reads what exists.

    Returns
    -------
    DEM
        Its ``source`` lists the files read.

    Raises
    ------
    BadInputError
        A missing tile (``missing="error"``), or no file covering the camera.
    """
    if missing not in ("error", "void"):
        raise ValueError(f"missing must be 'error' or 'void', got {missing!r}")
    paths, absent = find_tiles(folder, lat, lon, radius_m)
    if absent and missing == "error":
        raise BadInputError(
            Path(folder) / absent[0],
            f"DEM tile missing (no .hgt / .hgt.zip / GeoTIFF / VRT in the "
            f"folder covers it; needed within {radius_m / 1000:g} km of "
            f"lat {lat:.4f}, lon {lon:.4f}; also missing: "
            f"{', '.join(absent[1:]) or 'none'})",
        )
    if not paths:
        raise BadInputError(folder, f"no DEM tile covers lat {lat:.4f}, lon {lon:.4f}")
    dems = []
    for path in paths:
        d = read_dem(path)
        if d.has_voids:
            d = DEM(fill_voids(d.elevation), d.x0, d.y0, d.dx, d.dy, d.crs, d.source)
        dems.append(d)
    if len(dems) == 1:
        return dems[0]
    ref = min(dems, key=lambda d: abs(d.dx) * abs(d.dy))
    dems = [d if _same_lattice(d, ref) else _on_grid(d, ref) for d in dems]
    return stitch(dems)


def _same_lattice(d: DEM, ref: DEM) -> bool:
    if not (np.isclose(d.dx, ref.dx, rtol=1e-6) and np.isclose(d.dy, ref.dy, rtol=1e-6)):
        return False
    fj, fi = (d.x0 - ref.x0) / ref.dx, (d.y0 - ref.y0) / ref.dy
    return abs(fj - round(fj)) < 1e-3 and abs(fi - round(fi)) < 1e-3
