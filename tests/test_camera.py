"""Known-answer tests of the pinhole camera (skyline.geoloc.camera)."""

import numpy as np
import pytest

from skyline.geoloc.camera import (
    Camera,
    curvature_drop,
    pixel_rays,
    project_points,
    ray_angles,
    rotation_matrix,
)


def test_rotation_is_orthonormal_and_axes_follow_conventions():
    R = rotation_matrix(30.0, 10.0, -5.0)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(R), 1.0)
    R0 = rotation_matrix(90.0, 0.0, 0.0)  # looking east
    np.testing.assert_allclose(R0[:, 2], [1, 0, 0], atol=1e-12)  # forward = east
    np.testing.assert_allclose(R0[:, 0], [0, -1, 0], atol=1e-12)  # right = south
    np.testing.assert_allclose(R0[:, 1], [0, 0, -1], atol=1e-12)  # down = down
    # positive roll: the right axis goes down
    assert rotation_matrix(0.0, 0.0, 10.0)[2, 0] < 0


def test_flat_plane_horizon_row_from_pitch_and_focal_length():
    cam = Camera(height=480, width=640, fov_deg=60.0, pitch_deg=5.0, z=10.0)
    f = cam.focal_px
    assert np.isclose(f, 320.0 / np.tan(np.radians(30.0)))
    cx, cy = cam.principal_point
    # a ground point straight ahead at distance D is seen at angle atan(z/D) below level
    for dist in (50.0, 500.0, 1e7):
        cols, rows, depth = project_points(cam, [[0.0, dist, 0.0]])
        expected = cy + f * np.tan(np.radians(5.0) + np.arctan(10.0 / dist))
        assert np.isclose(rows[0], expected)
        assert np.isclose(cols[0], cx)
    # the limit (the horizon of an infinite plane) is cy + f tan(pitch), below the centre
    _, rows, _ = project_points(cam, [[0.0, 1e9, 0.0]])
    assert np.isclose(rows[0], cy + f * np.tan(np.radians(5.0)), atol=1e-4)
    # the ray through the pixel row just above the horizon points up, just below points down
    row_h = cy + f * np.tan(np.radians(5.0))
    rays = pixel_rays(cam, rows=np.array([np.floor(row_h), np.ceil(row_h)]), cols=cx)
    assert rays[0, 2] > 0 > rays[1, 2]


def test_projection_round_trip_with_roll():
    cam = Camera(
        height=90,
        width=160,
        fov_deg=70.0,
        yaw_deg=123.0,
        pitch_deg=-7.0,
        roll_deg=4.0,
        x=10.0,
        y=-20.0,
        z=300.0,
    )
    rng = np.random.default_rng(0)
    rows = rng.uniform(0, 89, 50)
    cols = rng.uniform(0, 159, 50)
    rays = pixel_rays(cam, rows=rows, cols=cols)
    np.testing.assert_allclose(np.linalg.norm(rays, axis=-1), 1.0)
    dist = rng.uniform(1, 5000, 50)[:, None]
    pts = cam.position + rays * dist
    c2, r2, depth = project_points(cam, pts)
    np.testing.assert_allclose(c2, cols, atol=1e-7)
    np.testing.assert_allclose(r2, rows, atol=1e-7)
    assert (depth > 0).all()
    # a point behind the camera has NaN image coordinates
    c3, r3, d3 = project_points(cam, cam.position - 100 * rays[:1])
    assert d3[0] < 0 and np.isnan(c3[0]) and np.isnan(r3[0])


def test_single_ridge_elevation_angle():
    # a ridge 1000 m high (above the camera) at 5 km due north subtends atan(1000/5000)
    cam = Camera(height=200, width=300, fov_deg=50.0, yaw_deg=0.0, pitch_deg=0.0, z=500.0)
    _, rows, _ = project_points(cam, [[0.0, 5000.0, 1500.0]])
    cy = cam.principal_point[1]
    angle = np.arctan((cy - rows[0]) / cam.focal_px)
    assert np.isclose(angle, np.arctan(1000.0 / 5000.0))
    az, el = ray_angles(pixel_rays(cam, rows=rows, cols=cam.principal_point[0]))
    assert np.isclose(el, np.arctan(0.2)) and np.isclose(az, 0.0)


def test_curvature_drop():
    # 10 km -> 7.85 m geometric; refraction 0.13 reduces it by 13 %
    geometric = curvature_drop(10_000.0, refraction=0.0)
    assert np.isclose(geometric, 1e8 / (2 * 6_371_000.0))
    assert np.isclose(curvature_drop(10_000.0, 0.13), 0.87 * geometric)
    assert np.isclose(curvature_drop(10_000.0), 0.87 * geometric)  # the default k = 0.13
    assert curvature_drop(0.0) == 0.0


def test_camera_validates():
    with pytest.raises(ValueError):
        Camera(height=0, width=10, fov_deg=40)
    with pytest.raises(ValueError):
        Camera(height=10, width=10, fov_deg=180)
