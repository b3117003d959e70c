"""Tests of DEM reading, void filling, stitching and the local metric frame (skyline.geoloc.dem)."""

import numpy as np
import pytest

from skyline.errors import BadInputError
from skyline.geoloc.dem import (
    DEM,
    fill_voids,
    geod,
    latlon_to_local,
    local_dem,
    local_to_latlon,
    read_dem,
    read_hgt,
    stitch,
    write_geotiff,
)

rasterio = pytest.importorskip("rasterio")


def _write_hgt(path, data):
    np.asarray(data, dtype=">i2").tofile(path)


def _write_tile(path, data, south, west):
    """A 1x1 degree geographic GeoTIFF tile laid out like SRTM (pixel centres on the
    whole degrees, edge rows / columns shared with the neighbours): GDAL reads ``.hgt``
    only in the real SRTM sizes, GeoTIFFs in any."""
    n = data.shape[0]
    step = 1.0 / (n - 1)
    write_geotiff(
        DEM(np.asarray(data, np.float32), x0=float(west), y0=float(south + 1), dx=step, dy=-step),
        path,
    )


def test_read_hgt_with_voids(tmp_path):
    n = 1201  # SRTM3, a size GDAL's SRTM driver knows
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
    assert np.isclose(dem.x0, 137.0) and np.isclose(dem.y0, 37.0) and np.isclose(dem.dy, -1 / 1200)
    assert np.isclose(dem.elevation_at(137.0 + 5 / 1200, 37.0 - 3 / 1200), data[3, 5])
    filled = fill_voids(dem.elevation)
    assert np.isfinite(filled).all()
    valid = np.isfinite(dem.elevation)
    np.testing.assert_array_equal(filled[valid], dem.elevation[valid])
    assert np.isnan(dem.elevation[10, 20])  # input not modified
    south = tmp_path / "S05W071.hgt"
    _write_hgt(south, data)
    d2 = read_hgt(south)
    assert np.isclose(d2.x0, -71.0) and np.isclose(d2.y0, -4.0)


def test_srtm_tiles_read_without_gdal_as_gdal_reads_them(tmp_path):
    from skyline.geoloc import dem as dem_mod

    rng = np.random.default_rng(3)
    for name, n in (("N46E008.hgt", 1201), ("s05w071.hgt", 1201), ("N36E137.hgt", 3601)):
        data = rng.integers(-500, 4800, (n, n)).astype(np.int16)
        data[rng.random((n, n)) < 1e-3] = -32768
        path = tmp_path / name
        _write_hgt(path, data)
        native, gdal = dem_mod._read_srtm(path), dem_mod._read_gdal(path)
        assert native is not None
        np.testing.assert_array_equal(native.elevation, gdal.elevation)  # voids NaN in both
        assert native.elevation.dtype == gdal.elevation.dtype == np.float32
        assert (native.x0, native.y0, native.dx, native.dy) == (gdal.x0, gdal.y0, gdal.dx, gdal.dy)
        assert (native.crs, native.source) == (gdal.crs, gdal.source)
    # not a plain SRTM tile: left to GDAL
    odd = tmp_path / "N10E010.hgt"
    _write_hgt(odd, np.zeros((100, 100)))
    assert dem_mod._read_srtm(odd) is None and dem_mod._read_srtm(tmp_path / "N11E010.hgt") is None


def test_read_zipped_hgt(tmp_path):
    import zipfile

    n = 1201
    data = (np.arange(n * n).reshape(n, n) % 2500).astype(np.int16)
    data[7, 9] = -32768
    _write_hgt(tmp_path / "N46E008.hgt", data)
    with zipfile.ZipFile(tmp_path / "N46E008.hgt.zip", "w", zipfile.ZIP_DEFLATED) as z:
        z.write(tmp_path / "N46E008.hgt", "N46E008.hgt")
    (tmp_path / "N46E008.hgt").unlink()
    for name in (
        tmp_path / "N46E008.hgt.zip",
        f"/vsizip/{tmp_path}/N46E008.hgt.zip/N46E008.hgt",
        f"zip://{tmp_path}/N46E008.hgt.zip!N46E008.hgt",
    ):
        dem = read_dem(name)
        assert dem.shape == (n, n) and np.isclose(dem.x0, 8.0) and np.isclose(dem.y0, 47.0)
        assert np.isnan(dem.elevation[7, 9]) and dem.elevation[1200, 3] == data[1200, 3]
    assert read_hgt(tmp_path / "N46E008.hgt.zip").shape == (n, n)
    # a folder of zipped tiles: found and read like .hgt
    from skyline.geoloc.dem import dem_extent, load_tiles

    assert dem_extent(tmp_path / "N46E008.hgt.zip") == (8.0, 46.0, 9.0, 47.0)
    d = load_tiles(tmp_path, 46.5, 8.5, 20_000)
    assert d.shape == (n, n) and np.isfinite(d.elevation).all()  # the void filled
    # a Cloud-Optimized GeoTIFF of it (tiled, with overviews) reads the same
    import rasterio.shutil

    rasterio.shutil.copy(tmp_path / "N46E008.hgt.zip", tmp_path / "cog.tif", driver="COG")
    np.testing.assert_array_equal(read_dem(tmp_path / "cog.tif").elevation, dem.elevation)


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


def _utm32_plane(e, n):
    """The constructed terrain: a plane in UTM 32N metres."""
    return 500.0 + 0.02 * (e - 430_000.0) + 0.03 * (n - 5_190_000.0)


def test_projected_geotiff_is_warped_to_geographic(tmp_path):
    from pyproj import Transformer

    # 30 m cells of UTM 32N (EPSG:32632) around 46.85 N, 8.1 E, one void block
    e0, n0, cell, size = 430_000.0, 5_200_000.0, 30.0, 400
    e = e0 + cell * (np.arange(size) + 0.5)
    n = n0 - cell * (np.arange(size) + 0.5)
    z = _utm32_plane(e[None, :], n[:, None]).astype(np.float32)
    z[100:120, 200:230] = -9999.0
    path = tmp_path / "utm.tif"
    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        height=size,
        width=size,
        count=1,
        dtype="float32",
        crs="EPSG:32632",
        nodata=-9999.0,
        transform=rasterio.Affine(cell, 0, e0, 0, -cell, n0),
    ) as dst:
        dst.write(z, 1)
    dem = read_dem(path)
    assert dem.crs == "EPSG:4326" and dem.dy < 0 < dem.dx
    # geographic truth: the plane at the UTM position of each (lat, lon) probed
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    to_geo = Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)
    rng = np.random.default_rng(1)
    pe, pn = (
        rng.uniform(e0 + 300, e0 + size * cell - 300, 200),
        rng.uniform(n0 - size * cell + 300, n0 - 300, 200),
    )
    keep = ~(
        (pn < n0 - 90 * cell)
        & (pn > n0 - 130 * cell)
        & (pe > e0 + 190 * cell)
        & (pe < e0 + 240 * cell)
    )
    lon, lat = to_geo.transform(pe[keep], pn[keep])
    got = dem.elevation_at(lon, lat)
    ue, un = to_utm.transform(lon, lat)
    np.testing.assert_allclose(got, _utm32_plane(ue, un), atol=0.1)
    # the nodata block stays a void after warping; the area around it is terrain
    vlon, vlat = to_geo.transform(e0 + 215 * cell, n0 - 110 * cell)
    assert np.isnan(dem.elevation_at(vlon, vlat))
    assert np.isfinite(dem.elevation_at(*to_geo.transform(e0 + 215 * cell, n0 - 150 * cell)))


def test_geotiff_nodata_is_void_and_round_trips(tmp_path):
    data = np.arange(12 * 15, dtype=np.float32).reshape(12, 15)
    data[4, 7] = np.nan
    dem = DEM(data, x0=7.5, y0=46.5, dx=0.01, dy=-0.01)
    write_geotiff(dem, tmp_path / "dem.tif")
    with rasterio.open(tmp_path / "dem.tif") as src:
        assert src.nodata == -32768 and src.read(1)[4, 7] == -32768
    back = read_dem(tmp_path / "dem.tif")
    assert (back.x0, back.y0, back.dx, back.dy) == pytest.approx((7.5, 46.5, 0.01, -0.01))
    assert np.isnan(back.elevation[4, 7]) and back.elevation[2, 3] == data[2, 3]
    assert np.isclose(back.elevation_at(7.53, 46.48), data[2, 3])
    # a VRT over it reads the same
    vrt = tmp_path / "dem.vrt"
    vrt.write_text("""<VRTDataset rasterXSize="15" rasterYSize="12">
  <SRS>EPSG:4326</SRS><GeoTransform>7.495, 0.01, 0, 46.505, 0, -0.01</GeoTransform>
  <VRTRasterBand dataType="Float32" band="1"><NoDataValue>-32768</NoDataValue>
    <SimpleSource><SourceFilename relativeToVRT="1">dem.tif</SourceFilename>
      <SourceBand>1</SourceBand></SimpleSource></VRTRasterBand></VRTDataset>""")
    v = read_dem(vrt)
    np.testing.assert_array_equal(v.elevation, back.elevation)
    # a south-up raster (positive y step) of the same grid is flipped to north-up
    with rasterio.open(
        tmp_path / "south_up.tif",
        "w",
        driver="GTiff",
        height=12,
        width=15,
        count=1,
        dtype="float32",
        crs="EPSG:4326",
        nodata=-32768,
        transform=rasterio.Affine(0.01, 0, 7.495, 0, 0.01, 46.385),
    ) as dst:
        dst.write(np.nan_to_num(data[::-1], nan=-32768), 1)
    up = read_dem(tmp_path / "south_up.tif")
    assert (up.x0, up.y0, up.dy) == pytest.approx((7.5, 46.5, -0.01))
    np.testing.assert_array_equal(up.elevation, back.elevation)
    # no CRS but a longitude / latitude extent (a bare world file): taken as WGS84
    with rasterio.open(
        tmp_path / "bare_geo.tif",
        "w",
        driver="GTiff",
        height=12,
        width=15,
        count=1,
        dtype="float32",
        transform=rasterio.Affine(0.01, 0, 7.495, 0, -0.01, 46.505),
    ) as dst:
        dst.write(np.nan_to_num(data, nan=0.0), 1)
    bare = read_dem(tmp_path / "bare_geo.tif")
    assert bare.crs == "EPSG:4326" and bare.elevation[2, 3] == data[2, 3]
    # no CRS and metre coordinates: refused with the file named, nothing guessed
    with rasterio.open(
        tmp_path / "bare.tif",
        "w",
        driver="GTiff",
        height=4,
        width=4,
        count=1,
        dtype="float32",
        transform=rasterio.Affine(30, 0, 376000, 0, -30, 3807000),
    ) as dst:
        dst.write(np.zeros((4, 4), np.float32), 1)
    with pytest.raises(BadInputError, match="bare.tif: .*coordinate reference system"):
        read_dem(tmp_path / "bare.tif")
    with pytest.raises(BadInputError, match="two.tif: .*2 bands"):
        with rasterio.open(
            tmp_path / "two.tif",
            "w",
            driver="GTiff",
            height=4,
            width=4,
            count=2,
            dtype="float32",
            crs="EPSG:4326",
            transform=rasterio.Affine(0.1, 0, 8, 0, -0.1, 46),
        ) as dst:
            dst.write(np.zeros((2, 4, 4), np.float32))
        read_dem(tmp_path / "two.tif")


def test_local_frame_of_a_projected_dem():
    # an in-memory DEM in easting / northing metres: local_dem shifts it, no reprojection
    data = np.arange(12 * 15, dtype=np.float32).reshape(12, 15)
    dem = DEM(data, x0=376000.0, y0=3807000.0, dx=30.0, dy=-30.0, crs="projected")
    loc = local_dem(dem, lat0=3807000.0 - 150.0, lon0=376000.0 + 150.0, radius_m=120.0)
    assert np.isclose(loc.elevation_at(0.0, 0.0), data[5, 5])


def test_stitch_neighbouring_tiles(tmp_path):
    n = 11
    _write_tile(tmp_path / "a.tif", np.full((n, n), 100, np.int16), 36, 137)
    _write_tile(tmp_path / "b.tif", np.full((n, n), 200, np.int16), 36, 138)
    m = stitch([read_dem(tmp_path / "a.tif"), read_dem(tmp_path / "b.tif")])
    assert m.shape == (n, 2 * n - 1)  # the shared edge column appears once
    assert np.isclose(m.x0, 137.0) and m.elevation[0, 0] == 100 and m.elevation[0, -1] == 200


def test_local_frame_round_trip_and_resampling(tmp_path):
    n = 121
    lat = 37.0 - np.arange(n)[:, None] / (n - 1)
    lon = 137.0 + np.arange(n)[None, :] / (n - 1)
    data = (1000 + 2000 * (lat - 36) + 500 * (lon - 137)).astype(np.int16)
    _write_tile(tmp_path / "N36E137.tif", data, 36, 137)
    dem = read_dem(tmp_path / "N36E137.tif")
    e, nn = latlon_to_local(36.51, 137.52, 36.5, 137.5)
    # WGS84: meridian radius M and prime-vertical radius N at 36.5 N (+0.19 m: the
    # parallel of the target bends south of the camera's east axis)
    e2 = 1 / 298.257223563 * (2 - 1 / 298.257223563)
    w = np.sqrt(1 - e2 * np.sin(np.radians(36.505)) ** 2)
    m = 6378137.0 * (1 - e2) / w**3 * np.radians(0.01)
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
    # the one-pass resampling equals the positions and the bilinear DEM step by step, bit
    # for bit (a void corner, a grid reaching off the DEM)
    from skyline.geoloc.dem import _coarse_indices, bilinear

    holed = DEM(dem.elevation.copy(), dem.x0, dem.y0, dem.dx, dem.dy)
    holed.elevation[40:43, 50:52] = np.nan
    for radius, spacing in ((3000.0, 100.0), (40_000.0, 700.0)):
        loc = local_dem(holed, 36.5, 137.5, radius_m=radius, spacing_m=spacing, fill=False)
        r_c, c_c, f = _coarse_indices(holed, loc.x, 36.5, 137.5)
        fr, fc = np.meshgrid(f, f, indexing="ij")
        ref = bilinear(holed.elevation, bilinear(r_c, fr, fc), bilinear(c_c, fr, fc))
        np.testing.assert_array_equal(loc.elevation, ref.astype(np.float32))
    assert np.isnan(loc.elevation).any() and np.isfinite(loc.elevation).any()


def test_real_srtm_tile_in_repo():
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "data" / "dem" / "N36E137.hgt"
    dem = read_hgt(path)
    assert dem.shape == (1201, 1201)
    assert 3000 < np.nanmax(dem.elevation) < 3200  # Northern Japanese Alps


def test_tangent_plane_frame_has_true_bearings():
    # the case that matters: 80 km diagonals at 46.9 N, where an equirectangular map bends
    # bearings by ~0.4 degree
    lat0, lon0 = 46.9, 8.0
    for az in (45.0, 135.0, 225.0, 315.0, 10.0):
        e, n = 80_000 * np.sin(np.radians(az)), 80_000 * np.cos(np.radians(az))
        lat, lon = local_to_latlon(e, n, lat0, lon0)
        # the geodesic azimuth on WGS84 (Karney's algorithm, independent of the frame's
        # ECEF / topocentric pipeline)
        geodesic, _, dist = geod().inv(lon0, lat0, float(lon), float(lat))
        assert abs((geodesic - az + 180) % 360 - 180) < 1e-5
        # the tangent-plane distance is the chord's projection: 2.1 m short at 80 km
        assert 2.0 < dist - 80_000 < 2.2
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
    from skyline.geoloc.dem import latlon_to_local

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
            _write_tile(folder / f"{name}.tif", z, la, lo)


def test_tiles_across_a_corner_give_the_known_horizon(tmp_path):
    from skyline.geoloc.dem import load_tiles, tile_name, tiles_for
    from skyline.geoloc.panorama import camera_panorama

    assert tile_name(46.5, 8.2) == "N46E008" and tile_name(-0.5, -70.1) == "S01W071"
    assert tiles_for(46.0, 8.0, 35_000) == ["N46E007", "N46E008", "N45E007", "N45E008"]
    assert tiles_for(46.5, 8.5, 20_000) == ["N46E008"]
    _corner_tiles(tmp_path)
    dem = load_tiles(tmp_path, 46.0, 8.0, 35_000)
    assert dem.shape == (481, 481) and np.isclose(dem.x0, 7.0) and np.isclose(dem.y0, 47.0)
    pano = camera_panorama(dem, 46.0, 8.0, 1.7, radius_m=35_000, n_azimuths=720)

    # the ring's near top edge at 30 km (up to one 463 m tile cell plus one 322 m cell of
    # the resampled grid farther): curvature and refraction drop (1 - 0.13) d^2 / (2 R)
    def angle(d):
        return np.degrees(np.arctan((2000 - 1.7 - 0.87 * d**2 / (2 * 6371000.0)) / d))

    assert np.all(pano.elevation_deg <= angle(30_000) + 0.005)
    assert np.all(pano.elevation_deg >= angle(30_850) - 0.005)
    assert 30_000 - 1 <= np.nanmin(pano.distance_m) and np.nanmax(pano.distance_m) < 30_850
    assert np.isfinite(pano.elevation_deg).all()  # every quadrant, each from its own tile


def test_a_missing_tile_is_named(tmp_path):
    from skyline.geoloc.dem import find_tiles, load_tiles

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


def test_folder_of_mixed_rasters_is_placed_by_extent(tmp_path):
    from pyproj import Transformer

    from skyline.geoloc.dem import find_tiles, load_tiles

    # one geographic GeoTIFF, named like nothing, spanning 45.5-46.5 N, 7.5-8.5 E
    n = 121
    step = 1 / (n - 1)
    write_geotiff(
        DEM(np.full((n, n), 700, np.float32), 7.5, 46.5, step, -step), tmp_path / "patch.tif"
    )
    dem = load_tiles(tmp_path, 46.0, 8.0, 10_000)
    assert dem.elevation_at(8.0, 46.0) == 700
    with pytest.raises(BadInputError, match="N46E008.hgt"):
        load_tiles(tmp_path, 46.4, 8.4, 30_000)
    # add a UTM 32N GeoTIFF (200 m cells) east of it, 46.2-46.8 N, 8.4-9.1 E: the reach
    # from (46.5 N, 8.6 E) is covered by the two together, the UTM one warped onto the
    # geographic grid of the finer one (the UTM one: 0.0022 degree)
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    e0, n1 = to_utm.transform(8.4, 46.8)
    e1, n0 = to_utm.transform(9.1, 46.2)
    cols, rows = int((e1 - e0) / 200), int((n1 - n0) / 200)
    with rasterio.open(
        tmp_path / "utm.tif",
        "w",
        driver="GTiff",
        height=rows,
        width=cols,
        count=1,
        dtype="float32",
        crs="EPSG:32632",
        nodata=-9999.0,
        transform=rasterio.Affine(200.0, 0, e0, 0, -200.0, n1),
    ) as dst:
        dst.write(np.full((rows, cols), 1500, np.float32), 1)
    paths, missing = find_tiles(tmp_path, 46.45, 8.45, 5_000)
    assert missing == [] and sorted(p.name for p in paths) == ["patch.tif", "utm.tif"]
    dem = load_tiles(tmp_path, 46.45, 8.45, 5_000)
    assert 0.002 < dem.dx < 0.0023 and abs(dem.elevation_at(8.0, 46.0) - 700) < 1e-3
    assert abs(dem.elevation_at(8.8, 46.5) - 1500) < 1e-3


def test_degree_lengths_known_values():
    from skyline.geoloc.dem import degree_lengths

    # WGS84 at 45 degrees: 78,846.84 m per degree of longitude; both lengths against
    # short geodesics (Karney's algorithm) at 45 and 47 degrees
    m_lat, n_lon = degree_lengths(45.0)
    assert abs(n_lon - 78_846.84) < 0.01
    for lat in (45.0, 47.0):
        m_lat, n_lon = degree_lengths(lat)
        _, _, d_lat = geod().inv(8.0, lat - 0.0005, 8.0, lat + 0.0005)
        _, _, d_lon = geod().inv(7.9995, lat, 8.0005, lat)
        assert abs(d_lat / 0.001 - m_lat) < 0.01 and abs(d_lon / 0.001 - n_lon) < 0.01
