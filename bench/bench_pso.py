"""Speed of the geo-localization search (CONTRIBUTING.md, "Library conventions").

Prints, measured in the same run on real SRTM terrain (data/dem/N36E137.hgt, or the
``dem/`` folder of the real-data folder ``SKYLINE_SHARED_DATA`` when the committed tile
is absent):

1. one fitness evaluation (eq. 7.1) from the panoramic profile against one with the
   skyline re-rendered per particle by open3d ray casting (each image column bisected
   against the terrain mesh, the mesh built once), and their ratio;
2. the panoramic profile by the height-field march against the open3d reference;
3. whole PSO runs (config defaults: 3 swarms of 30 particles, up to 100 iterations)
   per image, which must stay within 1 s.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/bench_pso.py``.
"""

import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from skyline.geoloc import search as geoloc, projection, panorama as render  # noqa: E402
from skyline.experiments.geoloc import gaussian_band_score
from skyline.geoloc.camera import angle_errors
from skyline.geoloc.fitness import orientation_fitness, skyline_fitness
from skyline.geoloc.camera import Camera, pixel_rays  # noqa: E402
from skyline.geoloc.dem import local_dem, read_hgt  # noqa: E402

H, W, FOV = 519, 1388, 55.0  # the geoloc photos (thesis image size)
RADIUS = 40_000.0
SEARCH = dict(
    window_deg=(15.0, 6.0, 6.0), n_particles=30, n_iterations=100, restarts=3, patience=10, tol=1e-6
)  # config.yaml geoloc defaults


def tile():
    data = Path(os.environ.get("SKYLINE_SHARED_DATA", REPO.parent / "shared" / "data"))
    for p in (REPO / "data" / "dem" / "N36E137.hgt", data / "dem" / "N36E137.hgt"):
        if p.is_file():
            return p
    sys.exit(f"no N36E137.hgt found (data/dem/ or {data / 'dem'})")


def best_of(fn, repeat=5, number=1):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def open3d_skyline_rows(scene, camera, max_range, iterations=14):
    """Reference renderer: per column, bisect the row of the topmost terrain pixel ray."""
    import open3d as o3d

    lo = np.full(camera.width, -0.5 * camera.height)  # sky side
    hi = np.full(camera.width, 1.5 * camera.height)  # terrain side
    cols = np.arange(camera.width, dtype=np.float64)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        d = pixel_rays(camera, mid, cols)
        rays = np.zeros((camera.width, 6), np.float32)
        rays[:, 3:] = d
        t = scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
        hit = np.isfinite(t) & (t <= max_range)
        hi = np.where(hit, mid, hi)
        lo = np.where(hit, lo, mid)
    return 0.5 * (lo + hi)


def main():
    import open3d as o3d

    dem = read_hgt(tile())
    lat, lon = 36.30, 137.62
    ldem = local_dem(dem, lat, lon, radius_m=RADIUS)
    elevation, tr = render.grid_of(ldem)
    z = float(ldem.elevation_at(0.0, 0.0)) + 2.0
    eye = (0.0, 0.0, z)

    render.panorama(elevation, tr, eye, n_azimuths=360, max_distance=RADIUS)  # compile
    t_march = best_of(
        lambda: render.panorama(
            elevation, tr, eye, n_azimuths=7200, max_distance=RADIUS, refraction=0.13
        ),
        repeat=3,
    )
    t0 = time.perf_counter()
    verts, tris = render.terrain_mesh(elevation, tr, eye, RADIUS, refraction=0.13)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(verts), o3d.core.Tensor(tris.astype(np.uint32)))
    t_mesh = time.perf_counter() - t0
    t_ray = best_of(
        lambda: render.panorama_raycast(
            elevation, tr, eye, n_azimuths=7200, max_distance=RADIUS, refraction=0.13, scene=scene
        ),
        repeat=1,
    )
    print(
        f"panorama (7200 azimuths, {RADIUS / 1000:.0f} km): march {t_march * 1e3:.1f} ms, "
        f"open3d {t_ray * 1e3:.1f} ms (+{t_mesh * 1e3:.0f} ms mesh): ratio {t_ray / t_march:.1f}x"
    )

    pano = render.panorama(
        elevation, tr, eye, n_azimuths=7200, max_distance=RADIUS, refraction=0.13
    )
    truth = np.array([135.0, 0.0, 1.0])  # pitched to put the skyline mid-image
    truth[1] = float(np.nanmedian(render.horizon_elevation(pano, 135.0 + np.linspace(-25, 25, 51))))
    gt = projection.skyline_rows(pano, truth, H, W, FOV)
    score = gaussian_band_score(gt, H, 2.0)
    fit = orientation_fitness(score, pano, FOV)
    one = truth[None, :] + 0.3
    fit(one)  # compile
    t_profile = best_of(lambda: fit(one), repeat=5, number=200)

    # the open3d renderer works in the mesh's frame (eye at the origin)
    cam = Camera(H, W, FOV, *one[0])

    def o3d_eval():
        rows = open3d_skyline_rows(scene, cam, max_range=2 * RADIUS)
        return skyline_fitness(score, rows)

    rows_ref = open3d_skyline_rows(scene, cam, max_range=2 * RADIUS)
    pano_tri = render.panorama(
        elevation,
        tr,
        eye,
        n_azimuths=7200,
        max_distance=RADIUS,
        refraction=0.13,
        interpolation="triangle",
    )  # the mesh's surface
    rows_fast = projection.skyline_rows(pano_tri, one[0], H, W, FOV)
    t_o3d = best_of(o3d_eval, repeat=3)
    print(
        f"one fitness evaluation ({H}x{W}): profile {t_profile * 1e6:.0f} us, open3d re-render "
        f"{t_o3d * 1e3:.1f} ms: ratio {t_o3d / t_profile:.0f}x "
        f"(skylines differ by {np.nanmean(np.abs(rows_ref - rows_fast)):.2f} px on average)"
    )
    swarm = truth[None, :] + np.random.default_rng(0).normal(0, 1, (30, 3))
    t_swarm = best_of(lambda: fit(swarm), repeat=5, number=20)
    print(
        f"one swarm of 30 from the profile: {t_swarm * 1e3:.2f} ms "
        f"({t_swarm / 30 * 1e6:.0f} us per particle; open3d: {30 * t_o3d * 1e3:.0f} ms)"
    )

    rng = np.random.default_rng(1)
    secs, secs1, errs = [], [], []
    for k in range(5):
        t = np.array([rng.uniform(0, 360), 0.0, rng.uniform(-3, 3)])
        t[1] = float(np.nanmedian(render.horizon_elevation(pano, t[0] + np.linspace(-25, 25, 51))))
        g = projection.skyline_rows(pano, t, H, W, FOV)
        s = gaussian_band_score(g, H, 2.0)
        prior = t + rng.normal(0, 1.0, 3) * np.array([5.0, 2.0, 2.0])
        t0 = time.perf_counter()
        res = geoloc.pso_orientation(s, pano, FOV, prior, seed=k, **SEARCH)
        secs.append(time.perf_counter() - t0)
        errs.append(angle_errors(res.orientation, t).max())
        t0 = time.perf_counter()
        geoloc.pso_orientation(
            s, pano, FOV, prior, seed=k, **{**SEARCH, "restarts": 1, "patience": 0}
        )
        secs1.append(time.perf_counter() - t0)
    print(
        f"whole PSO run ({H}x{W}, 3 swarms): {np.mean(secs):.3f} s per image (max "
        f"{np.max(secs):.3f} s; within 1 s: {np.max(secs) < 1.0}); largest angle error "
        f"{np.max(errs):.3f} deg; one thesis swarm (30 x 100): {np.mean(secs1):.3f} s; "
        f"+ {t_march:.2f} s panorama once per position"
    )


if __name__ == "__main__":
    main()
