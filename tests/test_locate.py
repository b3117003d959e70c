"""``skyline.locate`` (skyline.geoloc.locate) and the grid horizons it retrieves from
(skyline.geoloc.horizon), on a constructed DEM."""

import math

import numpy as np
import pytest
from constructed import peaks_dem

from skyline.errors import BadInputError
from skyline.geoloc.dem import geod, latlon_to_local, local_to_latlon
from skyline.geoloc.horizon import grid_positions, grid_profiles, march_distances
from skyline.geoloc.locate import locate, photo_profile, profile_scores
from skyline.geoloc.panorama import camera_height, camera_panorama
from skyline.geoloc.projection import skyline_rows

LAT, LON = 46.5, 8.5
H, W, FOV = 480, 640, 50.0


@pytest.fixture(scope="module")
def dem():
    """The peaks DEM around (46.5 N, 8.5 E) of tests/constructed.py."""
    return peaks_dem(LAT, LON)


def test_grid_positions_and_distances():
    lat, lon = grid_positions(LAT, LON, 1000.0, 500.0)
    assert len(lat) == 13 and np.isclose(lat, LAT).sum() == 5 and np.isclose(lon, LON).sum() == 5
    e, n = latlon_to_local(lat, lon, LAT, LON)
    assert np.all(np.hypot(e, n) <= 1000.0 + 1.0)
    d = march_distances(90.0, 40_000.0, 300.0, 0.01)
    assert d[0] == 300.0 and d[-1] == 40_000.0 and np.all(np.diff(d) > 0)
    assert np.isclose(d[1] - d[0], 90.0) and np.isclose(d[-2] - d[-3], 0.01 * d[-3])


def test_grid_horizons_agree_with_the_panorama_engine(dem):
    lat, lon = grid_positions(LAT, LON, 2000.0, 1000.0)
    grid = grid_profiles(dem, lat, lon, max_distance_m=30_000.0)
    assert grid.elevation_deg.shape == (13, 360) and grid.n_azimuths == 360
    diffs = []
    for i in range(0, 13, 4):
        z = camera_height(dem, lat[i], lon[i])
        pano = camera_panorama(
            dem,
            lat[i],
            lon[i],
            z,
            radius_m=30_000.0,
            n_azimuths=3600,
            min_distance_m=300.0,
            max_distance_m=30_000.0,
        )
        diffs.append(grid.elevation_deg[i] - pano.elevation_deg[::10])
    d = np.abs(np.concatenate(diffs))
    assert np.isfinite(d).all()
    assert d.mean() < 0.05 and np.percentile(d, 99) < 0.12 and d.max() < 0.15
    # a point off the DEM has no profile
    off = grid_profiles(dem, [48.0], [8.5], max_distance_m=5000.0)
    assert np.isnan(off.elevation_deg).all() and np.isnan(off.ground_m).all()


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_profile_scores_equal_the_direct_least_squares(dtype):
    rng = np.random.default_rng(0)
    q = rng.normal(size=(4, 36)).cumsum(axis=1)
    offsets = np.arange(-4, 5)
    e = rng.normal(size=offsets.size)
    e[2] = np.nan
    got = profile_scores(q, offsets, e, dtype)
    assert got.dtype == dtype
    ok = np.isfinite(e)
    for n in range(4):
        for s in (0, 7, 33):
            qs = q[n, (s + offsets[ok]) % 36]
            a = np.stack([np.ones(ok.sum()), offsets[ok]], axis=1)
            r = e[ok] - qs
            res = r - a @ np.linalg.lstsq(a, r, rcond=None)[0]
            tol = 1e-9 if dtype == np.float64 else 2e-3
            assert np.isclose(got[n, s], math.sqrt((res**2).mean()), atol=tol)
    # the photo's own profile, shifted: zero residual at the true shift, whatever offset and slope
    target = q[2, (11 + offsets) % 36] + 3.0 + 0.1 * offsets
    assert got.shape == (4, 36) and profile_scores(q, offsets, target)[2].argmin() == 11
    with pytest.raises(ValueError, match="fewer than 3"):
        profile_scores(q, offsets, np.full(offsets.size, np.nan))


def test_photo_profile_of_a_level_horizon():
    # a horizon at the image centre row is elevation 0 at every azimuth, across the field of view
    rows = np.full(W, (H - 1) / 2.0)
    offsets, el = photo_profile(rows, H, W, FOV)
    assert offsets[0] == -24 and offsets[-1] == 24
    assert np.allclose(el, 0.0, atol=1e-9)
    rows[: W // 2] = np.nan
    _, el = photo_profile(rows, H, W, FOV)
    assert np.isnan(el[:20]).all() and np.isfinite(el[-20:]).all()


def test_a_rendered_skyline_is_located_within_a_grid_cell(dem):
    east, north, truth = 1234.0, -2210.0, (60.0, 2.0, 1.0)
    lat, lon = (float(v) for v in local_to_latlon(east, north, LAT, LON))
    pano = camera_panorama(
        dem,
        lat,
        lon,
        camera_height(dem, lat, lon),
        radius_m=30_000.0,
        n_azimuths=7200,
        min_distance_m=300.0,
    )
    rows = np.ceil(skyline_rows(pano, truth, H, W, FOV))  # first ground rows, as detected
    res = locate(
        np.zeros((H, W), np.uint8),
        fov_deg=FOV,
        dem=dem,
        near=(LAT, LON),
        radius_km=3.0,
        rows=rows,
        reach_m=30_000.0,
        spacing_m=250.0,
        image_id="probe",
    )
    _, _, err = geod().inv(res.lon, res.lat, lon, lat)
    assert err <= 250.0
    d = (
        np.array([res.yaw_deg, res.pitch_deg, res.roll_deg]) - np.array(truth) + 180.0
    ) % 360.0 - 180.0
    assert np.abs(d).max() < 0.5
    assert res.verdict == "located" and 0.0 < res.confidence <= 1.0 and res.distance_px < 1.0
    assert res.candidates.shape[1] == 3 and res.candidates[0, 2] == res.distance_px
    rec = res.as_record()
    assert rec["image_id"] == "probe" and len(rec["candidates"]) <= 10


def test_bad_input_names_the_problem(dem):
    rows = np.full(W, 200.0)
    with pytest.raises(BadInputError, match="no elevation at lat 49"):
        locate(np.zeros((H, W)), fov_deg=FOV, dem=dem, near=(49.0, 8.5), rows=rows)
    with pytest.raises(BadInputError, match="too short"):
        locate(np.zeros((H, W)), fov_deg=FOV, dem=dem, near=(LAT, LON), rows=np.full(W, np.nan))
    with pytest.raises(ValueError, match="exactly one"):
        locate(np.zeros((H, W)), dem=dem, near=(LAT, LON), rows=rows)


def test_cli_locate_writes_one_row_per_photo(dem, tmp_path):
    import cv2
    import pandas as pd

    from skyline.cli import main
    from skyline.geoloc.dem import write_geotiff

    folder = tmp_path / "dem"
    folder.mkdir()
    write_geotiff(dem, folder / "N46E008.tif")
    lat, lon = (float(v) for v in local_to_latlon(-900.0, 1400.0, LAT, LON))
    pano = camera_panorama(
        dem,
        lat,
        lon,
        camera_height(dem, lat, lon),
        radius_m=30_000.0,
        n_azimuths=7200,
        min_distance_m=300.0,
    )
    rows = skyline_rows(pano, (135.0, 3.0, 0.0), H, W, FOV)
    sky = np.arange(H)[:, None] < rows[None, :]
    photo = np.where(sky[..., None], np.uint8([235, 215, 200]), np.uint8([50, 75, 60])).astype(
        np.uint8
    )
    cv2.imwrite(str(tmp_path / "p1.png"), photo)
    (tmp_path / "broken.jpg").write_bytes(b"\xff\xd8 not a JPEG")
    out = tmp_path / "where.parquet"
    args = [
        "locate",
        str(tmp_path / "p1.png"),
        "--dem-dir",
        str(folder),
        "--fov-deg",
        str(FOV),
        "--near",
        f"{LAT},{LON}",
        "--radius-km",
        "3",
        "--missing-tiles",
        "void",
        "--out",
        str(out),
        "--quiet",
    ]
    assert main(args) == 0
    df = pd.read_parquet(out)
    assert list(df["image_id"]) == ["p1"] and df.loc[0, "verdict"] in ("located", "unsure")
    _, _, err = geod().inv(df.loc[0, "lon"], df.loc[0, "lat"], lon, lat)
    assert err <= 500.0
    # a corrupt photo is one line naming it, the others still written; a bad --near is refused
    assert main(args[:1] + [str(tmp_path / "broken.jpg")] + args[2:]) == 1
    with pytest.raises(SystemExit):
        main(["locate", "x.png", "--dem-dir", str(folder), "--fov-deg", "50", "--near", "95,8"])
