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
    # WGS84: meridian radius M and prime-vertical radius N at 36.5 N (+0.19 m: the
    # parallel of the target bends south of the camera's east axis)
    e2 = 1 / 298.257223563 * (2 - 1 / 298.257223563)
    w = np.sqrt(1 - e2 * np.sin(np.radians(36.505)) ** 2)
    m = 6378137.0 * (1 - e2) / w ** 3 * np.radians(0.01)
    n_par = 6378137.0 / w * np.cos(np.radians(36.51)) * np.radians(0.02)
    assert abs(nn - (m + 0.19)) < 0.3 and abs(e - n_par) < 0.5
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


def _vincenty_azimuth(lat1, lon1, lat2, lon2):
    """Initial geodesic azimuth (degrees) on WGS84 by Vincenty's inverse formula: an
    independent reference for the bearings of the tangent-plane frame."""
    a, f = 6378137.0, 1 / 298.257223563
    b = a * (1 - f)
    u1, u2 = np.arctan((1 - f) * np.tan(np.radians(lat1))), np.arctan((1 - f) * np.tan(np.radians(lat2)))
    lam0 = np.radians(lon2 - lon1)
    lam = lam0
    for _ in range(200):
        sl, cl = np.sin(lam), np.cos(lam)
        ss = np.hypot(np.cos(u2) * sl, np.cos(u1) * np.sin(u2) - np.sin(u1) * np.cos(u2) * cl)
        cs = np.sin(u1) * np.sin(u2) + np.cos(u1) * np.cos(u2) * cl
        sig = np.arctan2(ss, cs)
        sa = np.cos(u1) * np.cos(u2) * sl / ss
        c2a = 1 - sa ** 2
        c2sm = cs - 2 * np.sin(u1) * np.sin(u2) / c2a
        c = f / 16 * c2a * (4 + f * (4 - 3 * c2a))
        new = lam0 + (1 - c) * f * sa * (sig + c * ss * (c2sm + c * cs * (-1 + 2 * c2sm ** 2)))
        if abs(new - lam) < 1e-13:
            lam = new
            break
        lam = new
    del b
    return np.degrees(np.arctan2(np.cos(u2) * np.sin(lam),
                                 np.cos(u1) * np.sin(u2) - np.sin(u1) * np.cos(u2) * np.cos(lam)))


def test_tangent_plane_frame_has_true_bearings():
    # the case: 80 km diagonals at 46.9 N, where an equirectangular map bends
    # bearings by ~0.4 degree
    lat0, lon0 = 46.9, 8.0
    for az in (45.0, 135.0, 225.0, 315.0, 10.0):
        e, n = 80_000 * np.sin(np.radians(az)), 80_000 * np.cos(np.radians(az))
        lat, lon = local_to_latlon(e, n, lat0, lon0)
        geodesic = _vincenty_azimuth(lat0, lon0, float(lat), float(lon))
        assert abs((geodesic - az + 180) % 360 - 180) < 0.002
        ee, nn = latlon_to_local(lat, lon, lat0, lon0)
        assert abs(ee - e) < 1e-4 and abs(nn - n) < 1e-4
    # the old equirectangular frame would have been off by far more
    k = np.pi / 180 * 6371000.0
    lat, lon = local_to_latlon(56_569.0, 56_569.0, lat0, lon0)
    flat = np.degrees(np.arctan2((lon - lon0) * k * np.cos(np.radians(lat0)), (lat - lat0) * k))
    assert abs(flat - 45.0) > 0.2


def _corner_tiles(folder, n=241, skip=()):
    """Four tiles meeting at (46 N, 8 E): flat sea level with a ring of 2000 m between 30
    and 32 km from the corner, 15 arc-second cells; tiles named in ``skip`` not written."""
    from skyline.dem import latlon_to_local

    for la in (45, 46):
        for lo in (7, 8):
            name = f"N{la}E{lo:03d}"
            if name in skip:
                continue
            lat = la + 1 - np.arange(n)[:, None] / (n - 1)
            lon = lo + np.arange(n)[None, :] / (n - 1)
            e, nn = latlon_to_local(lat, lon, 46.0, 8.0)
            d = np.hypot(e, nn)
            z = np.where((d >= 30_000) & (d <= 32_000), 2000, 0).astype(np.int16)
            _write_hgt(folder / f"{name}.hgt", z)


def test_tiles_across_a_corner_give_the_known_horizon(tmp_path):
    from skyline import geoloc
    from skyline.dem import load_tiles, tile_name, tiles_for

    assert tile_name(46.5, 8.2) == "N46E008" and tile_name(-0.5, -70.1) == "S01W071"
    assert tiles_for(46.0, 8.0, 35_000) == ["N46E007", "N46E008", "N45E007", "N45E008"]
    assert tiles_for(46.5, 8.5, 20_000) == ["N46E008"]
    _corner_tiles(tmp_path)
    dem = load_tiles(tmp_path, 46.0, 8.0, 35_000)
    assert dem.shape == (481, 481) and dem.x0 == 7.0 and dem.y0 == 47.0
    pano = geoloc.camera_panorama(dem, 46.0, 8.0, 1.7, radius_m=35_000, n_azimuths=720)
    # the ring's near top edge at 30 km (up to one 463 m tile cell plus one 322 m cell of
    # the resampled grid farther): curvature and refraction drop (1 - 0.13) d^2 / (2 R)
    def angle(d):
        return np.degrees(np.arctan((2000 - 1.7 - 0.87 * d ** 2 / (2 * 6371000.0)) / d))
    assert np.all(pano.elevation_deg <= angle(30_000) + 0.005)
    assert np.all(pano.elevation_deg >= angle(30_850) - 0.005)
    assert 30_000 - 1 <= np.nanmin(pano.distance_m) and np.nanmax(pano.distance_m) < 30_850
    assert np.isfinite(pano.elevation_deg).all()  # every quadrant, each from its own tile


def test_a_missing_tile_is_named(tmp_path):
    from skyline.dem import find_tiles, load_tiles

    _corner_tiles(tmp_path, n=61, skip=("N45E007",))
    with pytest.raises(BadInputError, match="N45E007.hgt"):
        load_tiles(tmp_path, 46.0, 8.0, 35_000)
    paths, missing = find_tiles(tmp_path, 46.0, 8.0, 35_000)
    assert missing == ["N45E007.hgt"] and len(paths) == 3
    # as voids: no terrain there, never flat ground
    dem = load_tiles(tmp_path, 46.0, 8.0, 35_000, missing="void")
    assert np.isnan(dem.elevation_at(7.5, 45.5)) and dem.elevation_at(8.5, 45.5) == 0
    with pytest.raises(BadInputError, match="does not exist"):
        load_tiles(tmp_path / "nowhere", 46.0, 8.0, 1000)


def test_geotiff_folder_covers_tiles(tmp_path):
    tifffile = pytest.importorskip("tifffile")
    from skyline.dem import load_tiles

    # one geographic GeoTIFF spanning 45.5-46.5 N, 7.5-8.5 E (pixel centres)
    n = 121
    data = np.full((n, n), 700, np.int16)
    tifffile.imwrite(tmp_path / "patch.tif", data)
    step = 1 / (n - 1)
    (tmp_path / "patch.tfw").write_text(f"{step}\n0\n0\n{-step}\n7.5\n46.5\n")
    dem = load_tiles(tmp_path, 46.0, 8.0, 10_000)
    assert dem.elevation_at(8.0, 46.0) == 700
    with pytest.raises(BadInputError, match="N46E008.hgt"):
        load_tiles(tmp_path, 46.4, 8.4, 30_000)
