"""Panoramic skyline (skyline.geoloc.panorama, thesis 7.1.3): analytic cone, renderer agreement."""

import math

import numpy as np
import pytest

from skyline.geoloc import panorama as render
from skyline.geoloc.camera import curvature_drop
from skyline.geoloc.dem import bilinear
from skyline.geoloc.panorama import camera_panorama, native_patch


def _cone_grid(
    spacing=100.0, half=12_500.0, apex=(0.0, 10_000.0), height=1500.0, base_radius=2000.0
):
    coords = np.arange(-half, half + spacing / 2, spacing)
    gx, gy = np.meshgrid(coords, coords)
    rho = np.hypot(gx - apex[0], gy - apex[1])
    z = np.maximum(0.0, height * (1.0 - rho / base_radius))
    return z, (coords[0], spacing, coords[0], spacing)


@pytest.mark.parametrize("method", ["exact", "sampled"])
@pytest.mark.parametrize("refraction", [None, 0.0, 0.13])
def test_cone_matches_analytic_elevation(refraction, method):
    # a cone of 1500 m, 10 km north of an eye 100 m above a flat plain
    z, tr = _cone_grid()
    eye = (0.0, 0.0, 100.0)
    kw = dict(earth_radius=1e30) if refraction is None else dict(refraction=refraction)
    pano = render.panorama(
        z, tr, eye, n_azimuths=3600, step=10.0, max_distance=12_000.0, method=method, **kw
    )
    drop = 0.0 if refraction is None else float(curvature_drop(10_000.0, refraction))
    apex = math.degrees(math.atan((1500.0 - 100.0 - drop) / 10_000.0))
    assert pano.elevation_deg[0] == pytest.approx(apex, abs=0.02)
    assert pano.distance_m[0] == pytest.approx(10_000.0, abs=20.0)
    # the cone subtends asin(R/D) either side of north; elsewhere the plain's edge
    half_width = math.degrees(math.asin(2000.0 / 10_000.0))
    inside = (pano.azimuth_deg < half_width - 1) | (pano.azimuth_deg > 360 - half_width + 1)
    outside = (pano.azimuth_deg > half_width + 1) & (pano.azimuth_deg < 360 - half_width - 1)
    plain = pano.elevation_deg[outside]
    assert np.all(plain < 0) and np.all(pano.elevation_deg[inside] > 0)
    # along the plain the horizon is its far edge (12 km): atan(-(100 + drop) / d)
    d_edge = pano.distance_m[1800]  # due south
    drop_edge = 0.0 if refraction is None else float(curvature_drop(d_edge, refraction))
    assert pano.elevation_deg[1800] == pytest.approx(
        math.degrees(math.atan((-100.0 - drop_edge) / d_edge)), abs=0.005
    )
    # the profile is symmetric about the apex
    e = pano.elevation_deg
    np.testing.assert_allclose(e[1:200], e[-1:-200:-1], atol=0.02)


def test_exact_walk_stops_only_where_no_terrain_could_rise_higher():
    # the march stops a bearing once the highest terrain ahead of it (per sector and ring,
    # _polar_bound) cannot rise above its current maximum: the answers are those of the
    # walk that never stops, bit for bit, for an eye in a valley, on a peak, beside voids
    # and off the grid's centre, bilinear and triangles
    rng = np.random.default_rng(7)
    n, spacing = 401, 90.0
    coords = (np.arange(n) - n // 2) * spacing
    gx, gy = np.meshgrid(coords, coords)
    z = np.zeros((n, n))
    for _ in range(30):
        cx, cy = rng.uniform(-18e3, 18e3, 2)
        z += rng.uniform(200, 2500) * np.exp(
            -((gx - cx) ** 2 + (gy - cy) ** 2) / rng.uniform(1e6, 2e7)
        )
    z += rng.normal(0, 5, z.shape)
    z[150:170, 250:300] = np.nan  # a void
    tr = (coords[0], spacing, coords[-1], -spacing)
    elev = np.ascontiguousarray(z[::-1])
    az = np.radians(np.arange(3000) * 360.0 / 3000)
    kappa = (1.0 - 0.13) / (2.0 * 6371e3)
    for x, y, above in [(0.0, 0.0, 2.0), (6000.0, -8000.0, 30.0), (-17000.0, 9000.0, 2.0)]:
        ground = bilinear(elev, (y - tr[2]) / tr[3], (x - tr[0]) / tr[1])
        eye = (x, y, float(ground) + above)
        for tri in (False, True):
            bound = render._polar_bound(elev, *tr, eye[0], eye[1], 8, 1440, 1000.0, 60)
            sector = np.floor(az / (2 * math.pi / 1440)).astype(np.int64) % 1440
            args = (elev, *tr, *eye, np.sin(az), np.cos(az), 1.0, 60_000.0, kappa)
            fast = render._traverse(*args, bound, sector, 1000.0, tri)
            never = render._traverse(*args, np.full_like(bound, np.inf), sector, 1000.0, tri)
            np.testing.assert_array_equal(fast[0], never[0])
            np.testing.assert_array_equal(fast[1], never[1])
            assert np.isfinite(fast[0]).all()
            # and the bound does stop bearings: a bound 50 m too low changes answers
            low = render._traverse(*args, bound - 50.0, sector, 1000.0, tri)
            assert np.any(low[0] != never[0])


def test_cone_reference_raycast_matches_analytic():
    pytest.importorskip("open3d")
    z, tr = _cone_grid()
    pano = render.panorama_raycast(
        z, tr, (0.0, 0.0, 100.0), n_azimuths=360, max_distance=12_000.0, refraction=0.13
    )
    drop = float(curvature_drop(10_000.0, 0.13))
    apex = math.degrees(math.atan((1500.0 - 100.0 - drop) / 10_000.0))
    assert pano.elevation_deg[0] == pytest.approx(apex, abs=0.005)


def _compare(elevation, transform, eye, max_distance):
    ref = render.panorama_raycast(
        elevation, transform, eye, n_azimuths=720, max_distance=max_distance, refraction=0.13
    )
    kw = dict(n_azimuths=720, max_distance=max_distance, refraction=0.13)
    tri = render.panorama(elevation, transform, eye, interpolation="triangle", **kw)
    tri_sampled = render.panorama(
        elevation, transform, eye, interpolation="triangle", method="sampled", **kw
    )
    bil = render.panorama(elevation, transform, eye, **kw)
    bil_sampled = render.panorama(elevation, transform, eye, method="sampled", **kw)
    assert np.isfinite(ref.elevation_deg).all() and np.isfinite(tri.elevation_deg).all()
    # the height-field march on the mesh's own surface: within 0.1 degree everywhere
    # (the exact cell walk agrees to the bisection's tolerance)
    assert np.max(np.abs(tri_sampled.elevation_deg - ref.elevation_deg)) < 0.1
    assert np.max(np.abs(tri.elevation_deg - ref.elevation_deg)) < 0.01
    # sampling can only miss maxima: the sampled march is never above the exact walk
    assert np.all(bil_sampled.elevation_deg <= bil.elevation_deg + 1e-9)
    assert np.max(np.abs(bil_sampled.elevation_deg - bil.elevation_deg)) < 0.1
    # bilinear cells differ from the mesh's two triangles by up to a quarter of the
    # cell's twist (tens of metres on steep SRTM cells): that matters only near the eye
    far = ref.distance_m > 3000.0
    assert far.sum() >= 20
    assert np.max(np.abs(bil.elevation_deg - ref.elevation_deg)[far]) < 0.1
    return ref


def test_renderers_agree_on_jacksboro_dem():
    pytest.importorskip("open3d")
    cbook = pytest.importorskip("matplotlib.cbook")
    d = cbook.get_sample_data("jacksboro_fault_dem.npz")
    z = d["elevation"].astype(np.float64)[100:300, 100:300]
    dx = float(d["dx"]) * math.pi / 180 * 6371e3 * math.cos(math.radians(36.6))
    dy = float(d["dy"]) * math.pi / 180 * 6371e3
    tr = (0.0, dx, 0.0, dy)
    i, j = 100, 100
    eye = (j * dx + 0.3 * dx, i * dy + 0.6 * dy, z[i, j] + 20.0)
    ref = _compare(z, tr, eye, max_distance=7000.0)
    assert np.ptp(ref.elevation_deg) > 1.0  # real relief, not a flat test


def _srtm_tile(repo_root):
    tile = repo_root / "data" / "dem" / "N36E137.hgt"  # committed, public domain
    if not tile.is_file():
        pytest.skip(f"{tile} is absent")
    return tile


def test_renderers_agree_on_srtm(repo_root):
    pytest.importorskip("open3d")
    from skyline.geoloc.dem import local_dem, read_hgt

    dem = read_hgt(_srtm_tile(repo_root))
    ldem = local_dem(dem, 36.28, 137.65, radius_m=8000.0)  # Northern Japanese Alps
    elevation, tr = render.grid_of(ldem)
    eye = (0.0, 0.0, float(ldem.elevation_at(0.0, 0.0)) + 30.0)
    ref = _compare(elevation, tr, eye, max_distance=7900.0)
    assert np.ptp(ref.elevation_deg) > 5.0


def test_voids_and_inputs_unchanged():
    z, tr = _cone_grid(spacing=200.0)
    z[30:40, 30:40] = np.nan
    before = z.copy()
    pano = render.panorama(z, tr, (0.0, 0.0, 100.0), n_azimuths=90)
    np.testing.assert_array_equal(np.isnan(before), np.isnan(z))
    np.testing.assert_array_equal(before[np.isfinite(before)], z[np.isfinite(z)])
    assert np.isfinite(pano.elevation_deg).all()
    with pytest.raises(ValueError):
        render.panorama(np.zeros(5), tr, (0, 0, 0))
    with pytest.raises(ValueError):
        render.panorama(z, tr, (0, 0, 0), interpolation="cubic")


@pytest.mark.parametrize("method", ["exact", "sampled"])
def test_a_window_of_a_larger_grid_gives_the_panorama_of_its_copy(method):
    # a strided view (a DEM window, every other row) must give the same bytes as the same
    # values in a fresh C-ordered grid, and the view's parent stays unchanged
    z, tr = _cone_grid(spacing=100.0)
    z[40:50, 60:70] = np.nan
    parent = np.vstack([z, z[:1]]).repeat(2, axis=0)
    window = parent[0:-2:2]
    assert not window.flags.c_contiguous and np.array_equal(window, z, equal_nan=True)
    before = parent.copy()
    eye = (300.0, -700.0, 250.0)
    a = render.panorama(window, tr, eye, n_azimuths=360, method=method)
    b = render.panorama(np.array(z), tr, eye, n_azimuths=360, method=method)
    assert a.elevation_deg.tobytes() == b.elevation_deg.tobytes()
    assert a.distance_m.tobytes() == b.distance_m.tobytes()
    assert np.array_equal(parent, before, equal_nan=True)
    assert np.isfinite(a.elevation_deg).all()


def test_horizon_elevation_interpolates_and_wraps():
    az = np.arange(4) * 90.0
    pano = render.Panorama(az, np.array([0.0, 1.0, 2.0, 3.0]), np.ones(4), (0, 0, 0))
    np.testing.assert_allclose(
        render.horizon_elevation(pano, [45.0, 315.0, 360.0, -45.0]), [0.5, 1.5, 0.0, 1.5]
    )


def test_native_patch_approximates_the_tangent_frame(repo_root):
    from skyline.geoloc.dem import bilinear, local_dem, read_hgt

    dem = read_hgt(_srtm_tile(repo_root))
    lat, lon = 36.41, 137.58
    ldem = local_dem(dem, lat, lon, radius_m=3000.0)
    elevation, (x0, dx, y0, dy) = native_patch(dem, lat, lon, 3000.0)
    gx, gy = np.meshgrid(ldem.x, ldem.y)
    native = bilinear(elevation, (gy - y0) / dy, (gx - x0) / dx)
    # the equirectangular cut agrees with the tangent-plane frame near the camera (within
    # 3 km its grid points move < 1 m, here < 1 m of height on steep slopes)
    np.testing.assert_allclose(native, ldem.elevation, atol=1.0)
    # both surfaces give the same far horizon
    kw = dict(n_azimuths=360, radius_m=3000.0, refraction=0.13)
    z = float(ldem.elevation_at(0.0, 0.0)) + 50.0
    a = camera_panorama(dem, lat, lon, z, resample=True, **kw)
    b = camera_panorama(dem, lat, lon, z, resample=False, **kw)
    far = (a.distance_m > 1500.0) & (b.distance_m > 1500.0)
    assert far.sum() > 30
    assert np.median(np.abs(a.elevation_deg - b.elevation_deg)[far]) < 0.05


def test_curvature_and_refraction_by_hand():
    # flat sea-level ground, a 500 m wall from 50.0 to 50.5 km north of the eye (1.7 m):
    # its near top edge at exactly 50 km is the horizon. Drop (1 - k) d^2 / (2 R):
    # k = 0.13: 0.87 * 5e4^2 / 12742000 = 170.695 m; k = 0: 196.202 m.
    y = np.arange(0, 52_001, 100.0)
    x = np.arange(-2_000, 2_001, 100.0)
    z = np.where((y >= 50_000) & (y <= 50_500), 500.0, 0.0)[:, None] * np.ones(x.size)
    tr = (x[0], 100.0, y[0], 100.0)
    for k, drop in ((0.13, 170.695), (0.0, 196.202)):
        kw = {} if k == 0.13 else {"refraction": 0.0}  # 0.13 is the default
        pano = render.panorama(z, tr, (0.0, 0.0, 1.7), n_azimuths=360, **kw)
        expected = np.degrees(np.arctan((500.0 - drop - 1.7) / 50_000.0))
        assert abs(pano.elevation_deg[0] - expected) < 2e-4
        assert abs(pano.distance_m[0] - 50_000.0) < 1.0
    from skyline.geoloc.camera import curvature_drop, fov_from_focal

    assert abs(curvature_drop(50_000.0) - 170.695) < 1e-3
    assert abs(fov_from_focal(1000.0, 1024) - 54.2249) < 1e-3  # 2 atan(0.512)
