"""The horizon index (skyline.geoloc.index), ``skyline index``, and ``skyline.locate`` over a
whole indexed region, on a constructed DEM folder."""

import numpy as np
import pandas as pd
import pytest
from constructed import peaks_dem

from skyline.cli import main
from skyline.errors import BadInputError
from skyline.geoloc.dem import latlon_to_local, write_geotiff
from skyline.geoloc.horizon import grid_profiles
from skyline.geoloc.index import (
    NO_TERRAIN,
    build_tile_index,
    index_tiles,
    load_index,
    quantize,
    read_index_manifest,
    tile_bounds,
    tile_points,
    write_index_manifest,
)
from skyline.geoloc.locate import locate
from skyline.geoloc.panorama import camera_height, camera_panorama
from skyline.geoloc.projection import skyline_rows

LAT, LON = 46.5, 8.5
H, W, FOV = 480, 640, 50.0
SMALL = dict(spacing_m=4000.0, reach_m=30_000.0)


@pytest.fixture(scope="module")
def dem():
    return peaks_dem(LAT, LON)


@pytest.fixture(scope="module")
def dem_dir(tmp_path_factory, dem):
    """The peaks DEM as one GeoTIFF: the region is tile N46E008."""
    d = tmp_path_factory.mktemp("dem")
    write_geotiff(dem, d / "peaks.tif")
    return d


@pytest.fixture(scope="module")
def index_dir(tmp_path_factory, dem_dir):
    out = tmp_path_factory.mktemp("index")
    assert (
        main(
            [
                "index",
                "--dem-dir",
                str(dem_dir),
                "--out",
                str(out),
                "--spacing-m",
                "4000",
                "--reach-km",
                "30",
                "--quiet",
            ]
        )
        == 0
    )
    return out


def test_tile_grid():
    assert tile_bounds("N46E008") == (46.0, 8.0, 47.0, 9.0)
    assert tile_bounds("S12W077") == (-12.0, -77.0, -11.0, -76.0)
    with pytest.raises(ValueError):
        tile_bounds("46N8E")
    lat, lon = tile_points("N46E008", 1000.0)
    # 111.2 km of latitude and 76.7 km of longitude at 46.5 N, points at the cell centres
    assert lat.shape == (111, 77)
    assert np.isclose(lat[0, 0], 47.0 - 0.5 / 111) and np.isclose(lon[0, 0], 8.0 + 0.5 / 77)
    assert np.all((lat > 46.0) & (lat < 47.0) & (lon > 8.0) & (lon < 9.0))
    assert np.allclose(np.diff(lat[:, 0]), -1 / 111) and np.allclose(np.diff(lon[0]), 1 / 77)


def test_quantize_round_trip():
    e = np.array([[1.234, -0.005, np.nan, 89.999]])
    q = quantize(e)
    assert q.dtype == np.int16 and q.tolist() == [[123, -0, NO_TERRAIN, 9000]]


def test_index_shard_matches_the_grid_horizons_and_the_panorama(dem, dem_dir, tmp_path):
    assert index_tiles(dem_dir) == ["N46E008"]
    idx = build_tile_index(dem_dir, "N46E008", path=tmp_path / "N46E008.parquet", **SMALL)
    lat, lon = tile_points("N46E008", SMALL["spacing_m"])
    assert len(idx) == lat.size  # the DEM covers the whole tile
    assert idx.horizon_cdeg.shape == (lat.size, 360) and idx.horizon_cdeg.dtype == np.int16
    # the shard holds the grid horizons to 0.005 deg (its quantization)
    ref = grid_profiles(dem, idx.lat, idx.lon, max_distance_m=SMALL["reach_m"])
    got = idx.elevation_deg()
    both = np.isfinite(ref.elevation_deg)
    assert (np.isfinite(got) == both).all()
    assert np.abs(got[both] - ref.elevation_deg[both]).max() <= 0.0051
    # and the panorama engine within 0.1 deg on average at a point near the middle
    i = int(np.argmin(np.hypot(idx.lat - LAT, idx.lon - LON)))
    z = camera_height(dem, idx.lat[i], idx.lon[i])
    pano = camera_panorama(
        dem,
        idx.lat[i],
        idx.lon[i],
        z,
        radius_m=30_000.0,
        n_azimuths=3600,
        min_distance_m=300.0,
        max_distance_m=30_000.0,
    )
    assert np.nanmean(np.abs(got[i] - pano.elevation_deg[::10])) < 0.1
    # the file reads back as the same points and horizons
    back = load_index_shard(tmp_path)
    assert np.array_equal(back.horizon_cdeg, idx.horizon_cdeg)
    assert np.array_equal(back.lat, idx.lat) and back.parameters["spacing_m"] == 4000.0
    # plain pandas reads it too
    df = pd.read_parquet(tmp_path / "N46E008.parquet")
    assert list(df.columns) == ["lat", "lon", "ground_m", "horizon_cdeg"] and len(df) == len(idx)


def load_index_shard(folder):
    write_index_manifest(folder)
    return load_index(folder)


def test_shards_are_byte_identical_and_the_manifest_records_them(dem_dir, index_dir, tmp_path):
    again = tmp_path / "again"
    build_tile_index(dem_dir, "N46E008", path=again / "N46E008.parquet", **SMALL)
    a = (index_dir / "N46E008.parquet").read_bytes()
    assert a == (again / "N46E008.parquet").read_bytes()
    man = read_index_manifest(index_dir)
    assert man.tile.tolist() == ["N46E008"] and man.spacing_m.iloc[0] == 4000.0
    assert man.reach_m.iloc[0] == 30_000.0 and man.n_points.iloc[0] > 100
    import hashlib

    assert man.sha256.iloc[0] == hashlib.sha256(a).hexdigest()
    # a search area selects its points
    near = load_index(index_dir, (LAT, LON), 10_000.0)
    e, n = latlon_to_local(near.lat, near.lon, LAT, LON)
    assert 0 < len(near) < man.n_points.iloc[0] and np.all(np.hypot(e, n) <= 10_000.0 + 1)


def test_locate_over_the_whole_index(dem, dem_dir, index_dir):
    """A skyline rendered at a known position and orientation is found without a prior
    within one grid cell and 0.5 degree."""
    index = load_index(index_dir)
    i = int(np.argmin(np.hypot(index.lat - 46.52, index.lon - 8.46)))  # a grid point
    lat, lon = float(index.lat[i]), float(index.lon[i])
    z = camera_height(dem, lat, lon)
    pano = camera_panorama(
        dem,
        lat,
        lon,
        z,
        radius_m=30_000.0,
        n_azimuths=3600,
        min_distance_m=300.0,
        max_distance_m=30_000.0,
    )
    rows = skyline_rows(pano, (123.0, 1.0, -0.5), H, W, FOV)
    res = locate(
        np.zeros((H, W), np.uint8), fov_deg=FOV, dem=dem, index=index, rows=rows, focal_range=None
    )
    e, n = latlon_to_local(res.lat, res.lon, lat, lon)
    assert np.hypot(e, n) <= SMALL["spacing_m"]
    assert abs(res.yaw_deg - 123.0) < 0.5 and abs(res.pitch_deg - 1.0) < 0.5
    assert res.n_retrieved == len(index)


def rendered_view(dem, index, near, yaw_deg):
    """The indexed position nearest ``near`` and a photo of the DEM's skyline from it at
    ``yaw_deg`` (sky light, ground dark)."""
    i = int(np.argmin(np.hypot(index.lat - near[0], index.lon - near[1])))
    lat, lon = float(index.lat[i]), float(index.lon[i])
    pano = camera_panorama(
        dem,
        lat,
        lon,
        camera_height(dem, lat, lon),
        radius_m=30_000.0,
        n_azimuths=3600,
        min_distance_m=300.0,
        max_distance_m=30_000.0,
    )
    rows = skyline_rows(pano, (yaw_deg, 0.0, 0.0), H, W, FOV)
    img = np.full((H, W, 3), 200, np.uint8)
    for c in range(W):
        if np.isfinite(rows[c]):
            img[int(np.ceil(rows[c])) :, c] = 40
    return lat, lon, img


def test_locate_cli_with_an_index(dem, dem_dir, index_dir, tmp_path):
    lat, lon, img = rendered_view(dem, load_index(index_dir), (46.45, 8.55), 250.0)
    import cv2

    cv2.imwrite(str(tmp_path / "view.png"), img)
    out = tmp_path / "where.parquet"
    code = main(
        [
            "locate",
            str(tmp_path / "view.png"),
            "--dem-dir",
            str(dem_dir),
            "--index",
            str(index_dir),
            "--fov-deg",
            str(FOV),
            "--out",
            str(out),
            "--quiet",
            "--focal-range",
            "0",
        ]
    )
    assert code == 0
    df = pd.read_parquet(out)
    e, n = latlon_to_local(df.lat.iloc[0], df.lon.iloc[0], lat, lon)
    assert np.hypot(e, n) <= SMALL["spacing_m"]


def test_bad_index_files(dem_dir, index_dir, tmp_path, capsys):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(index_dir, bad)
    # a corrupt shard is named
    (bad / "N46E008.parquet").write_bytes(b"not parquet")
    with pytest.raises(BadInputError, match="N46E008.parquet"):
        load_index(bad)
    # a shard of other parameters than the manifest's
    build_tile_index(
        dem_dir, "N46E008", path=bad / "N46E008.parquet", spacing_m=8000.0, reach_m=30_000.0
    )
    with pytest.raises(BadInputError, match="spacing_m"):
        load_index(bad)
    # no manifest
    (bad / "manifest.parquet").unlink()
    with pytest.raises(BadInputError, match="manifest"):
        load_index(bad)
    # a search area off the index
    with pytest.raises(BadInputError, match="no point"):
        load_index(index_dir, (40.0, 2.0), 5000.0)
    # the command: one line naming the file, nothing written
    out = tmp_path / "res.parquet"
    code = main(
        [
            "locate",
            str(tmp_path / "nothing.png"),
            "--dem-dir",
            str(dem_dir),
            "--index",
            str(bad),
            "--fov-deg",
            "50",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "manifest.parquet" in err[0] and not out.exists()
    # skyline index on a folder without tiles
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["index", "--dem-dir", str(empty), "--out", str(tmp_path / "x"), "--quiet"]) == 1
    assert "no DEM raster" in capsys.readouterr().err
    with pytest.raises(BadInputError, match="missing"):
        build_tile_index(dem_dir, "N40E002", **SMALL)


def test_locate_reads_the_focal_length_from_exif(dem, dem_dir, index_dir, tmp_path, capsys):
    """Without --focal-px / --fov-deg the EXIF's focal length is used (focal_source exif); a
    photo without one is one line naming the flags, before any work."""
    from PIL import Image

    lat, lon, img = rendered_view(dem, load_index(index_dir), (46.45, 8.55), 250.0)
    focal_35 = 0.5 * 36.0 / np.tan(np.radians(FOV / 2))  # 35 mm equivalent of 50 deg
    exif = Image.Exif()
    exif.get_ifd(0x8769)[0xA405] = int(round(focal_35))  # FocalLengthIn35mmFilm
    Image.fromarray(img).save(tmp_path / "tagged.jpg", exif=exif, quality=95)
    Image.fromarray(img).save(tmp_path / "plain.jpg", quality=95)
    out = tmp_path / "where.parquet"
    args = ["--dem-dir", str(dem_dir), "--index", str(index_dir), "--out", str(out), "--quiet"]
    assert main(["locate", str(tmp_path / "plain.jpg"), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "plain.jpg" in err[0] and "--focal-px or --fov-deg" in err[0]
    assert not out.exists()
    assert main(["locate", str(tmp_path / "tagged.jpg"), *args, "--focal-range", "0"]) == 0
    df = pd.read_parquet(out)
    assert df.focal_source.tolist() == ["exif"]
    e, n = latlon_to_local(df.lat.iloc[0], df.lon.iloc[0], lat, lon)
    assert np.hypot(e, n) <= SMALL["spacing_m"]
