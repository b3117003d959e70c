"""Tests of ``skyline.localize`` (skyline.geoloc.localize) and the ``skyline localize`` command on
a constructed DEM whose skyline is rendered at a known orientation."""

import json

import numpy as np
import pytest
from constructed import peaks_dem

from skyline.errors import BadInputError
from skyline.experiments.geoloc import (
    experiment_record,
    experiment_setup,
    gaussian_band_score,
    localize_photo,
    localize_real_photos,
    oracle_score,
    real_photo_record,
    real_timings,
)
from skyline.geoloc import localize as geolocate
from skyline.geoloc.camera import fov_from_focal
from skyline.geoloc.dem import load_tiles, write_geotiff
from skyline.geoloc.fitness import trimmed_distance
from skyline.geoloc.orient import distort_rows, orient_to_skyline, undistort_rows
from skyline.geoloc.panorama import camera_height, camera_panorama
from skyline.geoloc.projection import skyline_rows

LAT, LON = 46.5, 8.5
H, W, FOCAL = 480, 640, 700.0


def _write_tile(folder):
    """N46E008, the peaks DEM of tests/constructed.py, as a GeoTIFF laid out like the SRTM
    tile (GDAL reads .hgt only in SRTM's own sizes)."""
    write_geotiff(peaks_dem(LAT, LON), folder / "N46E008.tif")


@pytest.fixture(scope="module")
def tiles(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dem")
    _write_tile(folder)
    return folder


@pytest.fixture(scope="module")
def pano(tiles):
    dem = load_tiles(tiles, LAT, LON, 30_000)
    z = camera_height(dem, LAT, LON)
    return dem, camera_panorama(
        dem, LAT, LON, z, radius_m=30_000, n_azimuths=7200, min_distance_m=geolocate.MIN_DISTANCE_M
    )


def test_trimmed_distance_known_values():
    obs = np.array([10.0, 10.0, 10.0, 10.0, 10.0, np.nan])
    rend = np.array(
        [
            [11.0, 9.0, 10.0, 10.0, 60.0, 10.0],  # one outlier, trimmed
            [np.nan, np.nan, np.nan, np.nan, 12.0, 1.0],
        ]
    )  # covers 1 of 5 columns
    d, cov = trimmed_distance(rend, obs, trim=0.2)
    assert np.isclose(d[0], 0.5) and np.isclose(cov[0], 1.0)  # (1 + 1 + 0 + 0) / 4
    assert np.isinf(d[1]) and np.isclose(cov[1], 0.2)
    d, _ = trimmed_distance(rend[0], obs, trim=0.0)
    assert np.isclose(d[0], 10.4)


@pytest.mark.parametrize("truth", [(37.0, 2.0, 0.0), (212.5, -6.0, 3.0), (301.3, 14.0, -2.0)])
def test_full_circle_recovers_a_rendered_orientation(pano, truth):
    dem, pan = pano
    fov = fov_from_focal(FOCAL, W)
    rows = skyline_rows(pan, truth, H, W, fov).astype(np.float64)
    rows[(rows < 0) | (rows > H - 1)] = np.nan
    assert np.isfinite(rows).mean() > 0.9
    # as a detector would see it: whole pixels (the first terrain row), half a row up
    obs = np.ceil(rows) - 0.5
    res = orient_to_skyline(pan, obs, H, W, fov)
    err = np.abs((res.orientation - np.array(truth) + 180) % 360 - 180)
    assert err.max() < 0.1, (res.orientation, truth)
    assert res.distance_px < 1.0 and res.coverage > 0.99 and res.confidence > 0.3


def test_window_search_and_localize_from_tiles(tiles, pano):
    truth = (120.0, 4.0, 1.0)
    _, pan = pano
    fov = fov_from_focal(FOCAL, W)
    rows = skyline_rows(pan, truth, H, W, fov).astype(np.float64)
    rows[(rows < 0) | (rows > H - 1)] = np.nan
    # a wrong-but-confident segment (a foreground object) on 10 % of the columns
    rows[100:164] = 40.0
    res = geolocate.localize(
        np.zeros((H, W), np.uint8),
        LAT,
        LON,
        focal_px=FOCAL,
        dem_dir=tiles,
        radius_m=30_000,
        rows=rows,
        prior=(125.0, 2.0, 0.0),
        window_deg=(15.0, 6.0, 6.0),
    )
    err = np.abs((res.orientation - np.array(truth) + 180) % 360 - 180)
    assert err.max() < 0.1
    assert 115.0 - 1e-9 <= res.yaw_deg <= 140.0 + 1e-9
    assert np.isnan(res.rendered_rows).sum() == 0 and res.rendered_rows.shape == (W,)
    assert res.seconds >= res.seconds_search > 0 and res.seconds_panorama > 0
    # the camera stands 1.7 m above the DEM
    assert abs(res.alt_m - 1.7 - load_tiles(tiles, LAT, LON, 1000).elevation_at(LON, LAT)) < 1e-6
    with pytest.raises(ValueError, match="exactly one"):
        geolocate.localize(np.zeros((H, W)), LAT, LON, dem_dir=tiles, rows=rows)


def test_localize_names_a_missing_tile(tiles):
    with pytest.raises(BadInputError, match="N46E007.hgt"):
        geolocate.localize(
            np.zeros((H, W)),
            LAT,
            8.05,
            fov_deg=50.0,
            dem_dir=tiles,
            radius_m=30_000,
            rows=np.full(W, 100.0),
        )


def _scene_image(rows):
    """A two-tone photo: bright sky above the skyline ``rows``, dark ground below."""
    i = np.arange(H)[:, None]
    sky = i < rows[None, :]
    img = np.zeros((H, W, 3), np.uint8)
    img[sky] = (200, 215, 235)
    img[~sky] = (60, 75, 50)
    return img


def test_cli_localize_writes_one_row_per_photo(tiles, pano, tmp_path):
    cv2 = pytest.importorskip("cv2")
    from skyline.cli import main

    truth = (120.0, 8.0, 0.0)  # the skyline inside the photo, 90 rows of relief
    _, pan = pano
    fov = fov_from_focal(FOCAL, W)
    rows = skyline_rows(pan, truth, H, W, fov).astype(np.float64)
    path = tmp_path / "photo.png"
    cv2.imwrite(str(path), _scene_image(rows)[..., ::-1])
    out = tmp_path / "pose.json"
    code = main(
        [
            "localize",
            str(path),
            "--lat",
            str(LAT),
            "--lon",
            str(LON),
            "--focal-px",
            str(FOCAL),
            "--dem-dir",
            str(tiles),
            "--radius-km",
            "30",
            "--out",
            str(out),
            "--overlay",
            str(tmp_path / "ov"),
            "--quiet",
        ]
    )
    assert code == 0
    rec = json.loads(out.read_text())
    assert len(rec) == 1 and rec[0]["image_id"] == "photo"
    got = np.array([rec[0]["yaw_deg"], rec[0]["pitch_deg"], rec[0]["roll_deg"]])
    assert np.abs((got - np.array(truth) + 180) % 360 - 180).max() < 0.1
    assert len(rec[0]["rows"]) == W and len(rec[0]["rendered_rows"]) == W
    assert rec[0]["distance_px"] < 2.0 and 0 <= rec[0]["confidence"] <= 1
    assert (tmp_path / "ov" / "photo_localized.png").is_file()
    # parquet too; a missing tile is one line naming it, exit status 1
    pq = tmp_path / "pose.parquet"
    assert (
        main(
            [
                "localize",
                str(path),
                "--lat",
                str(LAT),
                "--lon",
                str(LON),
                "--fov-deg",
                str(fov),
                "--dem-dir",
                str(tiles),
                "--radius-km",
                "30",
                "--out",
                str(pq),
                "--quiet",
            ]
        )
        == 0
    )
    import pandas as pd

    df = pd.read_parquet(pq)
    assert list(df.columns[:9]) == [
        "image_id",
        "yaw_deg",
        "pitch_deg",
        "roll_deg",
        "rows",
        "rendered_rows",
        "distance_px",
        "confidence",
        "seconds",
    ]
    # the Parquet table (built from Arrow buffers, no pandas) holds the JSON run's values
    row = df.iloc[0]
    assert row["rows"].dtype == np.float32 and len(row["rows"]) == W
    np.testing.assert_array_equal(row["rendered_rows"], np.float32(rec[0]["rendered_rows"]))
    for k, v in rec[0].items():
        if k not in ("rows", "rendered_rows", "seconds"):
            assert row[k] == v or (v is None and pd.isna(row[k])), k
    assert (
        main(
            [
                "localize",
                str(path),
                "--lat",
                str(LAT),
                "--lon",
                "8.05",
                "--fov-deg",
                "50",
                "--dem-dir",
                str(tiles),
                "--radius-km",
                "30",
                "--quiet",
            ]
        )
        == 1
    )
    # the trimmed distance instead of the capped one finds the same pose; a negative cap
    # is a bad argument
    pq0 = tmp_path / "pose0.parquet"
    assert (
        main(
            [
                "localize",
                str(path),
                "--lat",
                str(LAT),
                "--lon",
                str(LON),
                "--fov-deg",
                str(fov),
                "--dem-dir",
                str(tiles),
                "--radius-km",
                "30",
                "--out",
                str(pq0),
                "--cap-px",
                "0",
                "--quiet",
            ]
        )
        == 0
    )
    r0 = pd.read_parquet(pq0).iloc[0]
    assert abs((r0["yaw_deg"] - df.loc[0, "yaw_deg"] + 180) % 360 - 180) < 0.1
    assert r0["trimmed_px"] != df.loc[0, "trimmed_px"]  # another distance was minimized
    assert (
        main(
            [
                "localize",
                str(path),
                "--lat",
                str(LAT),
                "--lon",
                str(LON),
                "--fov-deg",
                str(fov),
                "--dem-dir",
                str(tiles),
                "--cap-px",
                "-3",
                "--quiet",
            ]
        )
        == 2
    )
    # a photo taken at 1.05x the focal length given: --focal-range finds it; a range of
    # 0.5 or more is a bad argument
    long = tmp_path / "long.png"
    cv2.imwrite(
        str(long),
        _scene_image(
            skyline_rows(pan, truth, H, W, fov_from_focal(1.05 * FOCAL, W)).astype(np.float64)
        )[..., ::-1],
    )
    pqf = tmp_path / "posef.parquet"
    assert (
        main(
            [
                "localize",
                str(long),
                "--lat",
                str(LAT),
                "--lon",
                str(LON),
                "--focal-px",
                str(FOCAL),
                "--dem-dir",
                str(tiles),
                "--radius-km",
                "30",
                "--out",
                str(pqf),
                "--focal-range",
                "0.1",
                "--quiet",
            ]
        )
        == 0
    )
    rf = pd.read_parquet(pqf).iloc[0]
    assert abs(rf["focal_scale"] - 1.05) < 0.005 and df.loc[0, "focal_scale"] == 1.0
    assert (
        np.abs(
            (np.array([rf["yaw_deg"], rf["pitch_deg"], rf["roll_deg"]]) - np.array(truth) + 180)
            % 360
            - 180
        ).max()
        < 0.1
    )
    assert (
        main(
            [
                "localize",
                str(path),
                "--lat",
                str(LAT),
                "--lon",
                str(LON),
                "--fov-deg",
                str(fov),
                "--dem-dir",
                str(tiles),
                "--focal-range",
                "0.7",
                "--quiet",
            ]
        )
        == 2
    )


def test_lens_distortion_round_trip_and_recovery(pano):
    rows = 200.0 + 30.0 * np.sin(np.arange(W) / 50.0)
    u = undistort_rows(rows, H, W, 50.0, 0.1)
    # division model: points move towards the centre for k1 > 0 (the first column leaves)
    assert np.isnan(u[0]) and abs(u[20] - rows[20]) > 1.0 and abs(u[W // 2] - rows[W // 2]) < 0.2
    back = distort_rows(u, H, W, 50.0, 0.1)
    ok = np.isfinite(back)
    assert ok.sum() >= W - 4 and np.abs(back[ok] - rows[ok]).max() < 0.01
    # a photo through a lens with k1 = 0.1: the search finds the lens and the orientation
    _, pan = pano
    fov = fov_from_focal(FOCAL, W)
    truth = (120.0, 4.0, 1.0)
    pin = skyline_rows(pan, truth, H, W, fov).astype(np.float64)
    photo = distort_rows(pin, H, W, fov, 0.1)
    plain = orient_to_skyline(pan, photo, H, W, fov)
    res = orient_to_skyline(pan, photo, H, W, fov, distortion=True)
    assert res.k1 == 0.1 and plain.k1 == 0.0
    err = np.abs((res.orientation - np.array(truth) + 180) % 360 - 180)
    assert err.max() < 0.1 and res.distance_px < 0.5 * plain.distance_px
    # on a distortion-free skyline the lens stays 0
    assert orient_to_skyline(pan, pin, H, W, fov, distortion=True).k1 == 0.0


def test_focal_length_fit_recovers_a_wrong_focal_length(pano):
    """A photo taken at a focal length 5 % longer than the stated one (as the 943 px of 53
    ch1-dev photos): with the stated focal length the best orientation leaves a residual
    growing towards the image sides; fitting the focal length (ours) recovers it, the
    orientation and a sub-pixel residual."""
    from skyline.geoloc.projection import ProfileProjector

    _, pan = pano
    fov = fov_from_focal(FOCAL, W)
    truth = (120.0, 4.0, 1.0)
    photo = skyline_rows(pan, truth, H, W, fov_from_focal(1.05 * FOCAL, W)).astype(np.float64)
    photo[(photo < 0) | (photo > H - 1)] = np.nan
    # the projector's own focal multiple is the scaled camera
    proj = ProfileProjector(pan, H, W, fov)
    np.testing.assert_allclose(proj.rows(np.array([truth]), 1.05)[0], photo, atol=1e-3)
    plain = orient_to_skyline(pan, photo, H, W, fov)
    res = orient_to_skyline(pan, photo, H, W, fov, focal_range=0.1)
    assert plain.focal_scale == 1.0 and abs(res.focal_scale - 1.05) < 0.002
    assert np.isclose(res.fov_deg, fov_from_focal(res.focal_scale * FOCAL, W))
    err = np.abs((res.orientation - np.array(truth) + 180) % 360 - 180)
    assert err.max() < 0.05, res.orientation
    assert plain.distance_px > 1.0 and res.distance_px < 0.1 * plain.distance_px, (
        plain.distance_px,
        res.distance_px,
    )
    # the bound holds, and a photo at the stated focal length keeps it
    tight = orient_to_skyline(pan, photo, H, W, fov, focal_range=0.02)
    assert 1.0 < tight.focal_scale <= 1.02 + 1e-12
    pin = skyline_rows(pan, truth, H, W, fov).astype(np.float64)
    assert abs(orient_to_skyline(pan, pin, H, W, fov, focal_range=0.1).focal_scale - 1.0) < 0.002


def test_capped_distance_known_values():
    obs = np.array([10.0, 10.0, 10.0, 10.0, 10.0, np.nan])
    rend = np.array(
        [
            [11.0, 9.0, 10.0, 10.0, 60.0, 10.0],  # one outlier: counts the cap
            [np.nan, 10.0, 10.0, 10.0, 13.0, np.nan],  # one column unreached: the cap
            [np.nan, np.nan, np.nan, np.nan, 12.0, 1.0],
        ]
    )  # 1 of 5: too little
    d, cov = trimmed_distance(rend, obs, cap_px=8.0)
    assert np.isclose(d[0], (1 + 1 + 0 + 0 + 8) / 5) and np.isclose(cov[0], 1.0)
    assert np.isclose(d[1], (8 + 0 + 0 + 0 + 3) / 5) and np.isclose(cov[1], 0.8)
    assert np.isinf(d[2])
    # a cap above every distance: the plain mean (eq. 7.3)
    assert np.isclose(trimmed_distance(rend[0], obs, cap_px=100.0)[0][0], 10.4)


def test_capped_search_recovers_a_skyline_wrong_on_a_third(pano):
    """A detection that followed a cloud edge on a third of the photo (40 px above the
    terrain): more than the trimmed share, so only a loss that caps each column
    is safe from it; the capped search finds the rendered orientation."""
    _, pan = pano
    fov = fov_from_focal(FOCAL, W)
    truth = np.array([212.5, -6.0, 3.0])
    rows = skyline_rows(pan, truth, H, W, fov).astype(np.float64)
    rows[(rows < 0) | (rows > H - 1)] = np.nan
    obs = np.ceil(rows) - 0.5
    obs[400:613] = np.clip(obs[400:613] - 40.0 - 0.2 * np.arange(213), 0, None)
    for window in ({}, dict(prior=truth + (5.0, 2.0, 1.0), window_deg=(15.0, 6.0, 6.0))):
        res = orient_to_skyline(pan, obs, H, W, fov, cap_px=10.0, **window)
        err = np.abs((res.orientation - truth + 180) % 360 - 180)
        assert err.max() < 0.1, (res.orientation, window)
        # the rendered skyline follows the terrain, not the cloud
        assert np.nanmedian(np.abs(res.rendered_rows[:400] - rows[:400])) < 1.0


def test_real_photo_record_dcsi_fitness_and_timings(pano):
    """Chapter 7 on one photo whose truth orientation is known: the reference
    alignment, the two searches from the detected skyline and the thesis's PSO on a
    score map (a band around the truth skyline as the DCSI) all recover it; the
    timing columns split off, and the tables have one row per search (fitness)."""
    import pandas as pd

    _, pan = pano
    fov = fov_from_focal(FOCAL, W)
    truth = np.array([37.0, 2.0, 0.0])
    rows = skyline_rows(pan, truth, H, W, fov).astype(np.float64)
    rows[(rows < 0) | (rows > H - 1)] = np.nan
    obs = np.ceil(rows) - 0.5
    score = gaussian_band_score(obs, H, sigma=2.0)
    rec = real_photo_record(
        pan,
        obs,
        obs,
        H,
        W,
        fov,
        (3.0, -1.0, 1.0),
        score=score,
        pso=dict(n_particles=30, n_iterations=100, restarts=2, patience=10, tol=1e-6),
        seed=5,
    )
    assert rec["reference"] and abs(rec["ref_yaw_deg"] - 37.0) < 0.1
    for s in ("full", "window", "dcsi"):
        assert rec[f"{s}_max_err"] < 0.15, (s, rec[f"{s}_max_err"])
        assert rec[f"{s}_truth_px"] < 1.0 and rec[f"{s}_rows"].shape == (W,)
        assert rec[f"{s}_seconds"] > 0
    assert rec["dcsi_confidence"] > 0.8  # eq. 7.1: the band's score along the skyline
    sol = pd.DataFrame([dict(rec, image_id="a", dataset="d", seconds_panorama=1.0)])
    res, timings = real_timings(sol)
    assert not [c for c in res.columns if "seconds" in c]
    assert set(timings.columns) == {
        "image_id",
        "dataset",
        "seconds_panorama",
        "ref_seconds",
        "full_seconds",
        "window_seconds",
        "dcsi_seconds",
    }
    assert "full_seconds" in sol.columns  # the input is not modified
    from skyline.experiments.report.geoloc import real_tables

    t1, t2, ts = real_tables(res.merge(timings, on=["image_id", "dataset"]))
    assert list(ts["search"]) == ["full", "window", "dcsi"]
    assert set(t1["fitness"]) == {"detected skyline (eq. 7.3)", "DCSI (eq. 7.1, PSO)"}
    assert len(t2) == 9 and (t2["within_1"] == 1.0).all()
    assert np.isclose(ts.loc[2, "seconds_per_image"], 1.0 + rec["dcsi_seconds"])


def test_the_package_exports_localize_and_detect():
    import skyline
    from skyline.detection import detect
    from skyline.geoloc.localize import localize

    assert skyline.localize is localize and skyline.detect is detect


def test_experiment_setup_of_each_score():
    reaches = {
        "max_distance_m": [20_000, 5_000, 90_000],
        "cap_px": 12,
        "polish_deg": [1.0, 0.5, 0.5],
    }
    pso = {"n_particles": 10, "n_iterations": 5}
    method, search, reach = experiment_setup("dcsi", "svm", [5, 3, 2], pso, 8, 40_000, reaches)
    assert method == "svm-dcsi" and reach == [40_000.0]
    assert search == {"window_deg": (5, 3, 2), "n_particles": 10, "n_iterations": 5}
    method, search, reach = experiment_setup(
        "dcsi_contrast", "cnn", [5, 3, 2], pso, 6, 40_000, reaches
    )
    assert (
        method == "cnn-dcsi-contrast"
        and search["fitness"] == "contrast"
        and search["contrast_px"] == 6.0
    )
    method, search, reach = experiment_setup(
        "dcsi_reaches", "svm", [5, 3, 2], pso, 8, 40_000, reaches
    )
    # the full reach first, then the shorter ones only
    assert method == "svm-dcsi-reaches" and reach == [40_000.0, 20_000.0, 5_000.0]
    assert (search["fitness"], search["cap_px"], search["polish_deg"]) == (
        "capped",
        12.0,
        (1.0, 0.5, 0.5),
    )
    _, search, _ = experiment_setup(
        "dcsi_reaches", "svm", [5, 3, 2], pso, 8, 40_000, {**reaches, "polish_deg": None}
    )
    assert search["polish_deg"] is None
    method, search, reach = experiment_setup("oracle", "svm", [5, 3, 2], pso, 8, 40_000, reaches)
    assert method == "oracle" and "fitness" not in search and reach == [40_000.0]
    assert pso == {"n_particles": 10, "n_iterations": 5}  # not modified
    with pytest.raises(ValueError, match="unknown geo-localization score"):
        experiment_setup("edges", "svm", [5, 3, 2], pso, 8, 40_000, reaches)


def test_oracle_score_peaks_half_a_row_above_the_first_terrain_row():
    gt = np.array([10.0, np.nan, 3.0])
    s = oracle_score(gt, 20, 1.5)
    assert s.shape == (20, 3) and (s[:, 1] == 0).all()
    # rows 9 and 10 are equally far from 9.5: the two maxima of the first column
    assert s[9, 0] == pytest.approx(s[10, 0]) and s[9, 0] == s[:, 0].max()
    assert s[2, 2] == pytest.approx(s[3, 2]) and s[2, 2] == pytest.approx(
        np.exp(-0.5 * (0.5 / 1.5) ** 2)
    )


def test_localize_photo_renders_and_finds_the_oracle_pose(pano):
    from collections import namedtuple

    dem, _ = pano
    truth, prior = (120.0, 4.0, 1.0), (121.0, 3.0, 0.5)
    fov = fov_from_focal(FOCAL, W)
    z = camera_height(dem, LAT, LON)
    kw = dict(radius_m=30_000, n_azimuths=3600, min_distance_m=geolocate.MIN_DISTANCE_M)
    pan = camera_panorama(dem, LAT, LON, z, **kw)
    from skyline.geoloc.projection import pixel_rows

    gt = pixel_rows(skyline_rows(pan, truth, H, W, fov), H)
    Row = namedtuple(
        "Row",
        "lat lon alt_m fov_deg yaw_deg pitch_deg roll_deg prior_yaw_deg prior_pitch_deg "
        "prior_roll_deg gt_rows",
    )
    row = Row(LAT, LON, z, fov, *truth, *prior, gt)
    score = oracle_score(gt, H, 1.5)
    search = dict(window_deg=(3.0, 3.0, 3.0), n_particles=20, n_iterations=40)
    rec = localize_photo(row, score, dem, [30_000.0], search, seed=3, **kw)
    assert rec["seconds_panorama"] > 0 and rec["reach_index"] == 0
    assert (
        rec["max_err"] < 0.3
        and rec["pixel_error"] < 1.0
        and rec["prior_max_err"] == pytest.approx(1.0)
    )
    # the same as rendering the panorama oneself and calling experiment_record
    ref = experiment_record(score, pan, fov, prior, truth, gt, seed=3, **search)
    assert rec["yaw_deg"] == ref["yaw_deg"] and rec["fitness"] == ref["fitness"]


def test_localize_real_photos_of_a_manifest(tiles, pano):
    """Chapter 7 on a constructed data set: two photos of the constructed DEM at known
    orientations (one with its detection in the cross-validation records, one
    without), one without GPS; the reference of each is the truth, the detected photo
    is found from its skyline, the prior noise is the seeded one of its manifest
    position, and the rows come out in manifest order with their timings apart."""
    import pandas as pd

    _, pan = pano
    fov = fov_from_focal(FOCAL, W)
    truths = [(37.0, 2.0, 0.0), (0.0, 0.0, 0.0), (212.5, -6.0, 3.0)]
    gts = []
    for t in truths:
        rows = skyline_rows(pan, t, H, W, fov).astype(np.float64)
        rows[(rows < 0) | (rows > H - 1)] = np.nan
        gts.append(np.ceil(rows).astype(np.float32))  # first ground row
    man = pd.DataFrame(
        dict(
            image_id=["a", "nogps", "c"],
            path=["a.png", "b.png", "c.png"],
            height=H,
            width=W,
            gt_rows=gts,
            lat=[LAT, np.nan, LAT],
            lon=[LON, np.nan, LON],
            focal_px=FOCAL,
        )
    )
    cv = pd.DataFrame(
        dict(
            dataset=["d", "d", "other"],
            method=["m", "x", "m"],
            image_id=["a", "c", "c"],
            group=["g1", "g2", "g3"],
            rows=[gts[0], gts[2], gts[2]],
        )
    )  # as detected
    kw = dict(dataset="d", radius_m=30_000, prior_sigma_deg=(1.0, 0.5, 0.5), seed=4)
    shapes = []

    def score_of(row):
        shapes.append(row.image_id)
        return gaussian_band_score(np.asarray(row.gt_rows, np.float64) - 0.5, H, sigma=2.0)

    df = localize_real_photos(
        man, cv, "m", tiles, score_of=score_of, pso=dict(n_particles=20, n_iterations=40), **kw
    )
    assert list(df["image_id"]) == ["a", "c"] and list(df.columns[:3]) == [
        "image_id",
        "dataset",
        "group",
    ]
    assert list(df["group"]) == ["g1", ""] and shapes == [
        "a",
        "c",
    ]  # "c" has no record of method "m" in "d"
    assert list(df["detected"]) == [True, False] and np.isnan(df.loc[1, "detected_rows"]).all()
    for i, k in ((0, 0), (1, 2)):
        ref = np.array([df.loc[i, f"ref_{a}_deg"] for a in ("yaw", "pitch", "roll")])
        err = np.abs((ref - np.array(truths[k]) + 180) % 360 - 180)
        assert df.loc[i, "reference"] and err.max() < 0.1
        # the prior: the reference plus the seeded noise of the photo's manifest position
        noise = np.random.default_rng([4, k]).normal(0.0, (1.0, 0.5, 0.5))
        prior = [df.loc[i, f"prior_{a}_deg"] for a in ("yaw", "pitch", "roll")]
        assert np.allclose(prior, ref + noise)
    # the detected rows (first ground rows) are moved to the boundary, like the truth: no
    # half-row offset left between the rendered skyline and the truth (0.5 px without)
    assert df.loc[0, "full_max_err"] < 0.1 and df.loc[0, "full_truth_px"] < 0.35
    assert np.allclose(df.loc[0, "detected_rows"], gts[0] - 0.5, equal_nan=True)
    assert np.isnan(df.loc[1, "full_max_err"]) and df.loc[0, "dcsi_max_err"] < 0.5
    assert df.loc[0, "fov_deg"] == pytest.approx(fov) and df.loc[0, "alt_m"] == df.loc[1, "alt_m"]
    assert df.loc[0, "truth_rows"].dtype == np.float32 and np.allclose(
        df.loc[0, "truth_rows"], gts[0] - 0.5, equal_nan=True
    )
    res, timings = real_timings(df)
    assert list(timings["image_id"]) == ["a", "c"] and "seconds_panorama" in timings
    # same inputs, same rows (timings aside)
    again, _ = real_timings(localize_real_photos(man, cv, "m", tiles, **kw))
    pd.testing.assert_frame_equal(
        res.drop(columns=[c for c in res if c.startswith("dcsi_")]), again
    )
    with pytest.raises(BadInputError, match="man.parquet.*GPS column 'lat'"):
        localize_real_photos(man.drop(columns="lat"), cv, "m", tiles, source="man.parquet", **kw)
    with pytest.raises(BadInputError, match="a.png.*image is \\(4, 4\\)"):
        localize_real_photos(man, cv, "m", tiles, score_of=lambda row: np.zeros((4, 4)), **kw)
    half = man.iloc[[0, 2]].assign(lat=[LAT, np.nan], lon=[np.nan, LON])  # no photo has both
    with pytest.raises(BadInputError, match="no photo with a GPS position"):
        localize_real_photos(half, cv, "m", tiles, **kw)


def test_coarse_sweep_selection_is_the_sorted_order_statistic():
    # the coarse sweep's trimming threshold: the k-th smallest by quickselect, in place,
    # equals the sorted array's k-th entry, with ties, repeats and a single element
    from skyline.geoloc.orient import _select

    rng = np.random.default_rng(5)
    for m in (1, 2, 3, 7, 96, 97):
        for a in (rng.random(m + 5), rng.integers(0, 4, m + 5).astype(float)):
            for k in {0, m // 2, m - 1, max(m - 3, 0)}:
                scratch = a.copy()
                assert _select(scratch, m, k) == np.sort(a[:m])[k]
                assert sorted(scratch[:m]) == sorted(a[:m])  # only reordered
                np.testing.assert_array_equal(scratch[m:], a[m:])
