"""Tests of the synthetic scene renderer and data sets (skyline.synth)."""

import numpy as np
import pytest

from skyline.geoloc.camera import Camera, curvature_drop
from skyline.synth import generate_dataset, merge_preset
from skyline.synth.raycast import (
    HeightField,
    cast,
    horizon_tangents,
    raycast_open3d,
    skyline_rows,
    subpixel_skyline,
)
from skyline.synth.terrain import make_terrain


def test_flat_plane_horizon_row_from_pitch_and_focal_length():
    field = HeightField(np.zeros((32, 32), np.float32), 100.0, -1600, -1600, periodic=True)
    cam = Camera(48, 128, 60.0, yaw_deg=17.0, pitch_deg=0.0, z=10.0)
    f = cam.focal_px
    cy = cam.principal_point[1]
    # choose the pitch so that the horizon lies half-way between two pixel rows
    pitch = np.degrees(np.arctan((30.5 - cy) / f))
    cam = cam.with_pose(pitch_deg=pitch)
    hits = cast(field, cam, max_distance=200_000.0, curvature=False)
    rows = skyline_rows(hits.terrain)
    np.testing.assert_array_equal(rows, np.full(128, 31.0))
    np.testing.assert_allclose(subpixel_skyline(hits.margin), 30.5, atol=0.05)


def test_curvature_lowers_the_horizon_of_a_plane():
    # from 1000 m above a sphere the horizon dips by acos(R/(R+h)) ~ sqrt(2h/R)
    field = HeightField(np.zeros((32, 32), np.float32), 100.0, -1600, -1600, periodic=True)
    cam = Camera(64, 128, 40.0, pitch_deg=0.0, z=1000.0)
    hits = cast(field, cam, max_distance=300_000.0, curvature=True, refraction=0.0)
    dip = np.sqrt(2 * 1000.0 / 6_371_000.0)
    expected = cam.principal_point[1] + cam.focal_px * np.tan(dip)
    row = subpixel_skyline(hits.margin)[64]
    assert abs(row - expected) < 0.15
    assert row - cam.principal_point[1] > 2.0  # clearly below the level row


@pytest.mark.parametrize("curvature", [False, True])
def test_single_ridge_elevation_angle(curvature):
    # an east-west ridge 800 m high at 3 km north; camera at 200 m looks north
    spacing = 50.0
    ys = np.arange(-40, 121) * spacing
    prof = np.clip(1.0 - np.abs(ys - 3000.0) / 500.0, 0, None) * 800.0
    elev = np.repeat(prof[:, None], 401, axis=1).astype(np.float32)
    field = HeightField(elev, spacing, x0=-200 * spacing, y0=ys[0], periodic=False, outside=0.0)
    cam = Camera(96, 160, 50.0, yaw_deg=0.0, pitch_deg=0.0, z=200.0)
    hits = cast(field, cam, max_distance=8000.0, curvature=curvature, refraction=0.0)
    drop = curvature_drop(3000.0, refraction=0.0) if curvature else 0.0
    el = np.arctan((800.0 - 200.0 - drop) / 3000.0)
    expected_centre = cam.principal_point[1] - cam.focal_px * np.tan(el)
    rows = subpixel_skyline(hits.margin)
    assert abs(rows[80] - expected_centre) < 0.1
    # a straight ridge parallel to the image plane is a straight line in the image
    if not curvature:
        np.testing.assert_allclose(rows, expected_centre, atol=0.15)
    M, _ = horizon_tangents(
        field, cam.position, np.array([0.0]), 8000.0, curvature=curvature, refraction=0.0
    )
    assert np.isclose(np.arctan(M[0, -1]), el, atol=1e-5)


def test_marcher_agrees_with_open3d_on_random_terrain():
    pytest.importorskip("open3d")
    rng = np.random.default_rng(3)
    elev = make_terrain(64, 60.0, rng, relief_m=600.0, base_m=0.0, ridged=0.5)
    field = HeightField(elev, 60.0, x0=-32 * 60.0, y0=-32 * 60.0, periodic=False, outside=-1e4)
    z = 0.7 * float(elev.max())
    errs = []
    for yaw, pitch, roll in [(140.0, -2.0, 0.0), (200.0, -3.0, 4.0), (260.0, -2.0, -3.0)]:
        cam = Camera(48, 128, 60.0, yaw, pitch, roll, 0.0, 0.0, z)
        hits = cast(field, cam, max_distance=4000.0, curvature=False)
        ours = subpixel_skyline(hits.margin)
        # reference: open3d rays at 1/16-pixel steps down every column
        sub = np.arange(0, 48, 1 / 16)
        rr, cc = np.meshgrid(sub, np.arange(128), indexing="ij")
        t = raycast_open3d(field, cam, rr, cc)
        hit = np.isfinite(t)
        any_hit = hit.any(axis=0)
        first = sub[np.argmax(hit, axis=0)]
        ref = np.where(any_hit & (first > 0), first, np.nan)
        both = np.isfinite(ours) & np.isfinite(ref)
        assert both.mean() > 0.9
        errs.append(np.abs(ours[both] - ref[both]))
        # pixel-centre masks agree except where the boundary passes within 0.5 px
        t_px = raycast_open3d(field, cam)
        assert (np.isfinite(t_px) == hits.terrain).mean() > 0.995
    errs = np.concatenate(errs)
    assert errs.max() < 0.5, errs.max()


@pytest.fixture(scope="module")
def tiny_sets(tmp_path_factory):
    out = {}
    for name in ("web", "nohorizon", "partial"):
        preset = merge_preset({"name": name, "kind": "normal" if name == "web" else name})
        preset["terrain"].update(size=128, spacing_m=120.0, images_per_terrain=2)
        d = tmp_path_factory.mktemp(name)
        out[name] = (generate_dataset(preset, 2, 48, 128, seed=5, out_dir=d, progress=False), d)
    return out


def test_mask_and_skyline_agree_everywhere(tiny_sets):
    import cv2

    for df, _ in tiny_sets.values():
        for rec in df.itertuples():
            mask = cv2.imread(rec.sky_mask_path, cv2.IMREAD_UNCHANGED)
            img = cv2.imread(rec.path, cv2.IMREAD_UNCHANGED)
            assert mask.shape == (48, 128) and img.shape == (48, 128, 3)
            assert set(np.unique(mask)) <= {0, 255}
            ground = mask == 255
            rows = np.asarray(rec.gt_rows)
            assert rows.shape == (128,)
            for c in range(128):
                col = ground[:, c]
                if np.isfinite(rows[c]):
                    r = int(rows[c])
                    assert r > 0 and not col[:r].any() and col[r:].all()
                else:  # no boundary: all sky or all ground
                    assert col.all() or not col.any()
            assert rec.has_horizon == bool(np.isfinite(rows).any())


def test_presets_play_their_roles(tiny_sets):
    web, _ = tiny_sets["web"]
    assert all(np.isfinite(np.asarray(r)).mean() >= 0.99 for r in web["gt_rows"])
    noh, _ = tiny_sets["nohorizon"]
    assert not noh["has_horizon"].any()
    part, _ = tiny_sets["partial"]
    for r in part["gt_rows"]:
        missing = 1 - np.isfinite(np.asarray(r)).mean()
        assert 0.15 <= missing <= 0.7
    cols = {
        "image_id",
        "path",
        "height",
        "width",
        "has_horizon",
        "gt_rows",
        "sky_mask_path",
        "yaw_deg",
        "pitch_deg",
        "roll_deg",
        "fov_deg",
        "alt_m",
        "source",
        "license",
    }
    assert cols <= set(web.columns) and "split" not in web.columns


def test_same_seed_gives_identical_images(tiny_sets, tmp_path):
    df, _ = tiny_sets["web"]
    preset = merge_preset({"name": "web"})
    preset["terrain"].update(size=128, spacing_m=120.0, images_per_terrain=2)
    again = generate_dataset(preset, 2, 48, 128, seed=5, out_dir=tmp_path, progress=False)
    for a, b in zip(df["path"], again["path"]):
        assert open(a, "rb").read() == open(b, "rb").read()
    other = generate_dataset(preset, 1, 48, 128, seed=6, out_dir=tmp_path / "o", progress=False)
    assert open(other["path"][0], "rb").read() != open(df["path"][0], "rb").read()


def test_geoloc_scenes_from_the_srtm_tile(tmp_path):
    from pathlib import Path

    from skyline.geoloc.dem import read_hgt

    dem_path = Path(__file__).resolve().parents[1] / "data" / "dem" / "N36E137.hgt"
    preset = merge_preset(
        {
            "name": "geoloc",
            "kind": "geoloc",
            "terrain": {
                "source": "dem",
                "path": str(dem_path),
                "radius_m": 8000.0,
                "spacing_m": 180.0,
            },
            "camera": {"height_m": 1.7},
            "render": {"max_distance_m": 8000.0},
        }
    )
    df = generate_dataset(preset, 1, 48, 128, seed=1, out_dir=tmp_path, progress=False)
    rec = df.iloc[0]
    assert 36.0 < rec.lat < 37.0 and 137.0 < rec.lon < 138.0
    assert rec.dem_path == str(dem_path)
    for k in ("yaw", "pitch", "roll"):
        assert np.isfinite(rec[f"prior_{k}_deg"]) and rec[f"prior_{k}_deg"] != rec[f"{k}_deg"]
    # the camera stands 1.7 m above the DEM at its lat/lon
    dem = read_hgt(dem_path)
    assert abs(rec.alt_m - 1.7 - dem.elevation_at(rec.lon, rec.lat)) < 30.0
    assert np.isfinite(np.asarray(rec.gt_rows)).mean() >= 0.99


def test_realism_statistics_on_a_known_image():
    import pandas as pd

    from skyline.experiments.realism import compare, image_statistics

    h, w = 64, 160
    img = np.zeros((h, w, 3), np.uint8)
    gt = (24 + 6 * np.sin(np.arange(w) / 15.0)).astype(np.float32)
    rows = np.arange(h)[:, None]
    sky = rows < gt[None, :]
    img[sky] = (90, 150, 235)
    rng = np.random.default_rng(0)
    img[~sky] = (100, 80, 50) + rng.integers(-10, 10, ((~sky).sum(), 3))
    st = image_statistics(img, np.ceil(gt))
    assert st["sky_b"] > 0.9 and st["sky_b"] > st["sky_r"]
    assert st["ground_r"] > st["ground_b"]
    assert st["contrast"] > 0.2  # sky brighter than ground
    assert st["grad_ratio"] > 3  # the boundary stands out
    assert st["msee_on_skyline"] > 0.9  # MSEE finds the skyline
    assert st["edges_sky"] == 0.0  # a clear sky has no edges
    per = pd.DataFrame(
        [
            dict(dataset="a", kind="synthetic", **st),
            dict(dataset="r", kind="real", **st),
            dict(dataset="r", kind="real", **st),
        ]
    )
    t = compare(per)
    assert list(t["dataset"]) == ["a", "r"] and t["n_images"].tolist() == [1, 2]
