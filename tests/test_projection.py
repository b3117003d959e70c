"""Rendered skyline from the panoramic profile (skyline.geoloc.projection, thesis eq. 7.2)."""

import math

import numpy as np
import pytest

from skyline.geoloc import camera, projection
from skyline.geoloc import panorama as render
from skyline.geoloc.fitness import skyline_fitness


def _synthetic_panorama(n=3600):
    az = np.arange(n) * (360.0 / n)
    a = np.radians(az)
    elev = 2.0 + 1.5 * np.sin(3 * a) + 0.8 * np.sin(11 * a + 1.0) + 0.3 * np.cos(29 * a)
    return render.Panorama(az, elev, np.full(n, 5000.0), (0.0, 0.0, 0.0))


def test_rotation_matrices_match_camera_module(rng):
    ang = np.column_stack(
        [rng.uniform(0, 360, 20), rng.uniform(-30, 30, 20), rng.uniform(-20, 20, 20)]
    )
    rots = projection.rotation_matrices(ang)
    for o, r in zip(ang, rots):
        np.testing.assert_allclose(r, camera.rotation_matrix(*o), atol=1e-12)


@pytest.mark.parametrize(
    "orientation", [(0.0, 0.0, 0.0), (123.4, 3.5, -6.0), (358.0, -4.0, 12.0), (200.0, 40.0, 25.0)]
)
def test_round_trip_through_camera_rays(orientation):
    """Back-projecting every rendered (row, col) gives a ray on the horizon profile."""
    pano = _synthetic_panorama()
    cam = camera.Camera(
        height=120,
        width=200,
        fov_deg=50.0,
        yaw_deg=orientation[0],
        pitch_deg=orientation[1],
        roll_deg=orientation[2],
    )
    rows = projection.camera_skyline_rows(pano, cam)
    assert rows.dtype == np.float32 and rows.shape == (200,)
    assert np.isfinite(rows).all()
    rays = camera.pixel_rays(cam, rows.astype(np.float64), np.arange(200.0))
    az, el = camera.ray_angles(rays)
    expected = render.horizon_elevation(pano, np.degrees(az))
    np.testing.assert_allclose(np.degrees(el), expected, atol=0.01)


def test_matches_projecting_3d_horizon_points():
    pano = _synthetic_panorama()
    cam = camera.Camera(
        height=100,
        width=160,
        fov_deg=40.0,
        yaw_deg=80.0,
        pitch_deg=1.0,
        roll_deg=4.0,
        x=10.0,
        y=-20.0,
        z=500.0,
    )
    d = projection.profile_directions(pano) * pano.distance_m[:, None]
    cols, rows3d, _ = camera.project_points(cam, cam.position + d)
    ok = np.isfinite(cols) & (cols > -5) & (cols < 165)
    order = np.argsort(cols[ok])
    expected = np.interp(np.arange(160), cols[ok][order], rows3d[ok][order])
    rows = projection.camera_skyline_rows(pano, cam)
    np.testing.assert_allclose(rows, expected, atol=0.05)


def test_flat_horizon_analytic_and_roll_sign():
    n = 720
    pano = render.Panorama(np.arange(n) * 0.5, np.full(n, 1.0), np.full(n, 1e4), (0, 0, 0))
    cam = camera.Camera(height=101, width=201, fov_deg=60.0, pitch_deg=4.0)
    rows = projection.camera_skyline_rows(pano, cam)
    f = cam.focal_px
    # a horizontal circle at 1 degree, seen pitched up by 4: below the centre
    assert rows[100] == pytest.approx(50.0 + f * math.tan(math.radians(3.0)), abs=1e-3)
    # positive roll turns the camera's right side down: the horizon rises to the right
    rolled = projection.camera_skyline_rows(pano, cam.with_pose(roll_deg=5.0))
    assert rolled[-1] < rolled[100] < rolled[0]
    slope = (rolled[110] - rolled[90]) / 20.0
    assert slope == pytest.approx(-math.tan(math.radians(5.0)), abs=0.01)


def test_batch_equals_single_and_profile_reach():
    pano = _synthetic_panorama()
    many = np.array([[10.0, 1.0, 0.0], [200.0, -2.0, 3.0], [359.5, 0.0, -8.0]])
    batch = projection.skyline_rows(pano, many, 80, 120, 45.0)
    for o, r in zip(many, batch):
        np.testing.assert_array_equal(projection.skyline_rows(pano, o, 80, 120, 45.0), r)
    # a profile that exists only on bearings 0..90 leaves the other columns empty
    e = pano.elevation_deg.copy()
    e[pano.azimuth_deg > 90] = np.nan
    part = render.Panorama(pano.azimuth_deg, e, pano.distance_m, (0, 0, 0))
    rows = projection.skyline_rows(part, (90.0, 0.0, 0.0), 80, 120, 45.0)
    assert np.isfinite(rows[:55]).all() and np.isnan(rows[65:]).all()


def _spans_reference(rots, n, height, width, f, cx, cy, margin_deg=1.0):
    """The azimuth spans in NumPy, step by step: every border direction's azimuth
    relative to the yaw, the extremes widened by the margin and one sample."""
    d = np.einsum("pij,kj->pki", rots, projection._border_directions(height, width, f, cx, cy))
    az = np.degrees(np.arctan2(d[..., 0], d[..., 1]))
    yaw = np.degrees(np.arctan2(rots[:, 0, 2], rots[:, 1, 2]))
    rel = (az - yaw[:, None] + 180.0) % 360.0 - 180.0
    lo, hi = rel.min(axis=1) - margin_deg, rel.max(axis=1) + margin_deg
    full = (hi - lo >= 300.0) | (np.hypot(d[..., 0], d[..., 1]).min(axis=1) < 1e-3)
    full |= np.abs(rots[:, 2, 2]) > 0.999
    step = 360.0 / n
    first = np.floor((yaw + lo) / step).astype(np.int64) - 1
    count = np.ceil((hi - lo) / step).astype(np.int64) + 3
    return np.where(full, 0, first % n), np.where(full, n + 1, np.minimum(count, n + 1))


def test_azimuth_spans_compiled_match_numpy(rng):
    # every yaw (the wrap at north), steep pitches, rolls, narrow and wide lenses
    for fov in (20.0, 60.0, 120.0):
        many = np.column_stack(
            [rng.uniform(0, 360, 60), rng.uniform(-80, 80, 60), rng.uniform(-30, 30, 60)]
        )
        many[:3] = [[0.0, 0.0, 0.0], [359.99, 89.5, 0.0], [180.0, -89.9, 10.0]]
        rots = np.ascontiguousarray(projection.rotation_matrices(many))
        cam = camera.Camera(height=90, width=160, fov_deg=fov)
        f, (cx, cy) = cam.focal_px, cam.principal_point
        first, count = projection._azimuth_spans(rots, 7200, 90, 160, f, cx, cy)
        ref_first, ref_count = _spans_reference(rots, 7200, 90, 160, f, cx, cy)
        np.testing.assert_array_equal(first, ref_first)
        np.testing.assert_array_equal(count, ref_count)
        assert (count[1:3] == 7201).all()  # a view holding a pole: the whole profile
        assert (count[3:] < 7201).any()


def test_pixel_rows_follow_the_sky_mask_convention():
    rows = np.array([-0.5, 0.0, 0.2, 3.0, 3.01, 8.9, 9.0, 9.5, np.nan])
    np.testing.assert_array_equal(
        projection.pixel_rows(rows, 10), [np.nan, np.nan, 1, 3, 4, 9, 9, np.nan, np.nan]
    )


def test_projector_fitness_equals_reference(rng):

    pano = _synthetic_panorama()
    score = rng.random((70, 110))
    many = np.column_stack(
        [rng.uniform(0, 360, 12), rng.uniform(-3, 8, 12), rng.uniform(-5, 5, 12)]
    )
    proj = projection.ProfileProjector(pano, 70, 110, 50.0)
    np.testing.assert_allclose(
        proj.rows(many), projection.skyline_rows(pano, many, 70, 110, 50.0), atol=1e-4
    )
    ref = skyline_fitness(score, proj.rows(many))
    np.testing.assert_allclose(proj.fitness(many, score), ref, rtol=1e-12)
