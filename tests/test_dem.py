"""Tests of DEM reading, void filling, stitching and the local metric frame (skyline.dem)."""

import numpy as np
import pytest

from skyline.dem import (fill_voids, latlon_to_local, local_dem, local_to_latlon, read_dem,
                         read_geotiff, read_hgt, stitch)
from skyline.errors import BadInputError


def _write_hgt(path, data):
    np.asarray(data, dtype=">i2").tofile(path)


def test_read_hgt_with_voids(tmp_path):
    n = 121
    data = (np.arange(n * n).reshape(n, n) % 3000).astype(np.int16)
    data[10, 20] = -32768
    data[50:53, 60:64] = -32768
    path = tmp_path / "N36E137.hgt"
    _write_hgt(path, data)
    dem = read_hgt(path)
    assert dem.shape == (n, n) and dem.elevation.dtype == np.float32
    assert np.isnan(dem.elevation[10, 20]) and np.isnan(dem.elevation[51, 62])
    assert dem.elevation[0, 1] == data[0, 1]
    # north-west corner at (lat 37, lon 137); spacing 1/(n-1) degree
    assert dem.x0 == 137.0 and dem.y0 == 37.0 and np.isclose(dem.dy, -1 / 120)
    assert np.isclose(dem.elevation_at(137.0 + 5 / 120, 37.0 - 3 / 120), data[3, 5])
    filled = fill_voids(dem.elevation)
    assert np.isfinite(filled).all()
    valid = np.isfinite(dem.elevation)
    np.testing.assert_array_equal(filled[valid], dem.elevation[valid])
    assert np.isnan(dem.elevation[10, 20])  # input not modified
    south = tmp_path / "S05W071.hgt"
    _write_hgt(south, data)
    d2 = read_hgt(south)
    assert d2.x0 == -71.0 and d2.y0 == -4.0


def test_fill_voids_is_smooth_on_a_plane():
    yy, xx = np.mgrid[0:40, 0:50]
    plane = (3.0 * xx + 2.0 * yy + 100).astype(np.float32)
    holed = plane.copy()
    holed[15:25, 20:32] = np.nan
    filled = fill_voids(holed)
    # harmonic interpolation reproduces a linear surface
    np.testing.assert_allclose(filled, plane, atol=0.5)
    with pytest.raises(ValueError):
        fill_voids(np.full((3, 3), np.nan))


def test_bad_hgt_names_the_file(tmp_path):
    bad = tmp_path / "N10E010.hgt"
    bad.write_bytes(b"\x00" * 7)
    with pytest.raises(BadInputError, match="N10E010.hgt"):
        read_hgt(bad)
    with pytest.raises(BadInputError, match="tile name"):
        p = tmp_path / "tile.hgt"
        p.write_bytes(b"\x00" * 8)
        read_hgt(p)


def test_geotiff_with_world_file(tmp_path):
    tifffile = pytest.importorskip("tifffile")
    data = np.arange(12 * 15, dtype=np.int16).reshape(12, 15)
    data[4, 7] = 32767  # nodata of SRTM GeoTIFFs
    path = tmp_path / "dem.tif"
    tifffile.imwrite(path, data)
    (tmp_path / "dem.tfw").write_text("30.0\n0.0\n0.0\n-30.0\n376000.0\n3807000.0\n")
    dem = read_geotiff(path)
    assert dem.crs == "projected"
    assert (dem.x0, dem.y0, dem.dx, dem.dy) == (376000.0, 3807000.0, 30.0, -30.0)
    assert np.isnan(dem.elevation[4, 7]) and dem.elevation[2, 3] == data[2, 3]
    # coordinate of pixel (row 2, col 3) centre
    assert np.isclose(dem.elevation_at(376000.0 + 90.0, 3807000.0 - 60.0), data[2, 3])
    assert read_dem(path).shape == (12, 15)
    # local frame of a projected DEM: origin at easting/northing (lon0/lat0)
    loc = local_dem(dem, lat0=3807000.0 - 150.0, lon0=376000.0 + 150.0, radius_m=120.0)
    assert np.isclose(loc.elevation_at(0.0, 0.0), data[5, 5])


def test_stitch_neighbouring_tiles(tmp_path):
    n = 11
    a = np.full((n, n), 100, np.int16)
    b = np.full((n, n), 200, np.int16)
    _write_hgt(tmp_path / "N36E137.hgt", a)
    _write_hgt(tmp_path / "N36E138.hgt", b)
    m = stitch([read_hgt(tmp_path / "N36E137.hgt"), read_hgt(tmp_path / "N36E138.hgt")])
    assert m.shape == (n, 2 * n - 1)  # the shared edge column appears once
    assert m.x0 == 137.0 and m.elevation[0, 0] == 100 and m.elevation[0, -1] == 200


def test_local_frame_round_trip_and_resampling(tmp_path):
    n = 121
    lat = 37.0 - np.arange(n)[:, None] / (n - 1)
    lon = 137.0 + np.arange(n)[None, :] / (n - 1)
    data = (1000 + 2000 * (lat - 36) + 500 * (lon - 137)).astype(np.int16)
    _write_hgt(tmp_path / "N36E137.hgt", data)
    dem = read_hgt(tmp_path / "N36E137.hgt")
    e, nn = latlon_to_local(36.51, 137.52, 36.5, 137.5)
    assert np.isclose(nn, 1111.95, atol=0.1) and 1780 < e < 1800
    la, lo = local_to_latlon(e, nn, 36.5, 137.5)
    assert np.isclose(la, 36.51) and np.isclose(lo, 137.52)
    loc = local_dem(dem, 36.5, 137.5, radius_m=3000.0, spacing_m=100.0)
    assert loc.shape == (61, 61) and np.isclose(loc.spacing, 100.0)
    # row index grows northwards: elevation rises with latitude
    assert loc.elevation[-1, 30] > loc.elevation[0, 30]
    expected = 1000 + 2000 * (36.51 - 36) + 500 * (137.52 - 137)
    assert abs(loc.elevation_at(e, nn) - expected) < 2.0
    assert np.isnan(loc.elevation_at(1e6, 0.0))


def test_real_srtm_tile_in_repo():
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "data" / "dem" / "N36E137.hgt"
    dem = read_hgt(path)
    assert dem.shape == (1201, 1201)
    assert 3000 < np.nanmax(dem.elevation) < 3200  # Northern Japanese Alps
