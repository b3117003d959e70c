"""PSO (skyline.geoloc.pso, thesis 7.1.2) and the DCSI fitness (skyline.geoloc.search, eq. 7.1)."""

import numpy as np
import pytest

from skyline.experiments.geoloc import experiment_record, gaussian_band_score
from skyline.geoloc import panorama as render
from skyline.geoloc import projection, pso
from skyline.geoloc import search as geoloc
from skyline.geoloc.camera import ANGLES, angle_errors
from skyline.geoloc.fitness import dcsi_skyline, orientation_fitness, skyline_fitness


def test_pso_finds_optimum_seeded_and_within_window():
    seen = []

    def fitness(x):
        seen.append(x.copy())
        return -np.sum((x - np.array([1.0, -2.0, 0.5])) ** 2, axis=1)

    lo, hi = pso.window_bounds([0.0, 0.0, 0.0], [3.0, 3.0, 3.0])
    a = pso.pso_maximize(fitness, lo, hi, n_particles=20, n_iterations=60, seed=3)
    np.testing.assert_allclose(a.x, [1.0, -2.0, 0.5], atol=1e-3)
    pts = np.concatenate(seen)
    assert np.all(pts >= lo) and np.all(pts <= hi)
    assert a.n_evaluations == 20 * 61 == len(pts)
    assert np.all(np.diff(a.history_fitness) >= 0) and a.history_fitness[-1] == a.fitness
    b = pso.pso_maximize(fitness, lo, hi, n_particles=20, n_iterations=60, seed=3)
    np.testing.assert_array_equal(a.x, b.x)
    c = pso.pso_maximize(fitness, lo, hi, n_particles=20, n_iterations=5, seed=4)
    assert not np.array_equal(a.history_x[5], c.history_x[5])


def test_pso_restarts_keep_best_and_patience_stops():
    # two peaks; the higher one is narrow
    def fitness(x):
        return np.exp(-np.sum((x - 2.0) ** 2, axis=1)) + 2.0 * np.exp(
            -np.sum((x + 2.0) ** 2, axis=1) / 0.05
        )

    lo, hi = [-3.0, -3.0], [3.0, 3.0]
    r = pso.pso_maximize(fitness, lo, hi, n_particles=8, n_iterations=40, restarts=4, seed=0)
    assert len(r.restart_fitness) == 4 and r.fitness == pytest.approx(max(r.restart_fitness))
    assert r.history_fitness.shape == (4 * 41,)
    s = pso.pso_maximize(fitness, lo, hi, n_particles=8, n_iterations=500, patience=5, tol=1e-12)
    assert s.history_fitness.size < 501
    with pytest.raises(ValueError):
        pso.pso_maximize(fitness, [1.0], [0.0])


def test_skyline_fitness_eq_7_1():
    score = np.zeros((10, 4))
    score[3, :] = 1.0
    score[4, :] = 0.5
    assert skyline_fitness(score, np.array([3.0, 3.0, 3.0, 3.0])) == 1.0
    assert skyline_fitness(score, np.array([3.5, 3.5, 3.5, 3.5])) == pytest.approx(0.75)
    # columns outside the image score 0, columns without a skyline are not counted
    assert skyline_fitness(score, np.array([3.0, 3.0, -2.0, 11.0])) == pytest.approx(0.5)
    assert skyline_fitness(score, np.array([3.0, np.nan, np.nan, 4.0])) == pytest.approx(0.75)
    many = skyline_fitness(score, np.array([[3.0] * 4, [np.nan] * 4]))
    np.testing.assert_allclose(many, [1.0, 0.0])


def test_angle_errors_wrap():
    np.testing.assert_allclose(
        angle_errors([359.0, 1.0, -179.0], [1.0, -1.0, 179.0]), [2.0, 2.0, 2.0]
    )


def _panorama(n=7200):
    az = np.arange(n) * (360.0 / n)
    a = np.radians(az)
    elev = (
        3.0
        + 2.0 * np.sin(2 * a)
        + 1.2 * np.sin(7 * a + 0.4)
        + 0.6 * np.sin(17 * a + 2.0)
        + 0.25 * np.cos(41 * a)
    )
    return render.Panorama(az, elev, np.full(n, 8000.0), (0.0, 0.0, 0.0))


@pytest.mark.parametrize(
    "truth,offset", [((37.0, 2.5, 1.5), (2.0, -1.5, 1.5)), ((250.0, 4.0, -3.0), (-3.0, 2.0, -2.0))]
)
def test_localize_recovers_orientation_on_synthetic_score(truth, offset):
    pano = _panorama()
    h, w, fov = 96, 160, 50.0
    gt = projection.skyline_rows(pano, truth, h, w, fov)
    score = gaussian_band_score(gt, h, sigma=1.5)
    prior = np.asarray(truth) + np.asarray(offset)
    res = geoloc.pso_orientation(
        score,
        pano,
        fov,
        prior,
        window_deg=(5.0, 5.0, 5.0),
        n_particles=30,
        n_iterations=100,
        seed=0,
    )
    err = angle_errors(res.orientation, truth)
    assert np.all(err < 0.1), err
    assert res.fitness > 0.95
    assert np.nanmean(np.abs(res.rows - gt)) < 0.5
    # the search never leaves the window
    assert np.all(np.abs(res.pso.history_x - prior) <= 5.0 + 1e-9)


def test_coarse_sweep_seeds_the_swarm():
    pano = _panorama()
    truth = (100.0, 3.0, 0.0)
    gt = projection.skyline_rows(pano, truth, 80, 120, 40.0)
    score = gaussian_band_score(gt, 80, sigma=1.0)
    fit = orientation_fitness(score, pano, 40.0)
    lo, hi = pso.window_bounds([103.0, 1.0, 0.0], [5.0, 5.0, 5.0])
    best, n = geoloc.coarse_sweep(fit, lo, hi, 0.5, keep=4)
    assert best.shape == (4, 3) and n == 21 * 21
    assert abs(best[0, 0] - 100.0) <= 0.5 and abs(best[0, 1] - 3.0) <= 0.5
    res = geoloc.pso_orientation(
        score,
        pano,
        40.0,
        (103.0, 1.0, 0.0),
        sweep_step_deg=0.5,
        n_particles=20,
        n_iterations=60,
        seed=1,
    )
    assert res.n_evaluations == n + 20 * 61
    assert np.all(angle_errors(res.orientation, truth) < 0.1)


def test_experiment_record_finds_the_truth_of_a_band_score():
    pano = _panorama()
    h, w, fov = 64, 100, 45.0
    for k, (truth, offset) in enumerate(
        [((20.0, 3.0, 0.5), (1.0, -1.0, 1.0)), ((140.0, 2.0, -1.0), (-2.0, 1.0, 0.5))]
    ):
        line = projection.skyline_rows(pano, truth, h, w, fov)
        gt = projection.pixel_rows(line, h)  # the truth as first terrain rows
        score = gaussian_band_score(line, h, sigma=1.5)
        rec = experiment_record(
            score,
            pano,
            fov,
            np.add(truth, offset),
            truth,
            gt,
            seed=k,
            window_deg=(4, 4, 4),
            n_particles=20,
            n_iterations=50,
        )
        assert rec["render_floor_px"] == 0.0
        assert rec["prior_max_err"] == pytest.approx(np.abs(offset).max())
        assert [rec[f"prior_{a}_deg"] - rec[f"true_{a}_deg"] for a in ANGLES] == pytest.approx(
            offset
        )
        assert rec["pixel_error"] < 0.5 and rec["max_err"] < 0.2
        assert rec["fitness"] >= rec["fitness_truth"] - 1e-3
        assert len(rec["history_yaw"]) == len(rec["history_fitness"]) == 51
    # the tables of such records: skyline.experiments.report.geoloc (tests/test_report_tables.py)


def test_contrast_fitness_ignores_a_saturated_sky():
    pano = _panorama()
    h, w, fov = 80, 120, 45.0
    truth = (60.0, 3.0, 0.0)
    gt = projection.skyline_rows(pano, truth, h, w, fov)
    rows_i = np.arange(h)[:, None]
    score = (rows_i <= gt[None, :]).astype(float)  # a classifier that calls all sky horizon
    thesis = orientation_fitness(score, pano, fov)
    contrast = orientation_fitness(score, pano, fov, "contrast", contrast_px=6.0)
    up = np.array([[60.0, 0.0, 0.0]])  # pitched down: the skyline rises into the sky
    assert thesis(up)[0] >= thesis(np.array([truth]))[0]  # eq. 7.1 cannot tell them apart
    assert contrast(np.array([truth]))[0] > 0.4 > 0.1 > contrast(up)[0]
    res = geoloc.pso_orientation(
        score,
        pano,
        fov,
        (62.0, 4.5, 1.0),
        window_deg=(4, 4, 4),
        seed=0,
        n_particles=20,
        n_iterations=60,
        fitness="contrast",
        contrast_px=6.0,
    )
    # on a step-shaped map the contrast is maximal on a plateau up to contrast_px above
    # the sky's lower edge: the solution lies there, not anywhere in the sky
    above = gt - res.rows
    assert (
        res.fitness > 0.9 and -1.0 <= np.nanmedian(above) <= 7.0 and np.nanmax(np.abs(above)) < 12
    )
    with pytest.raises(ValueError):
        orientation_fitness(score, pano, fov, "other")


def _wrong_segment_dcsi(pano, truth, wrong, h, w, fov, cols):
    """A DCSI with a weak band on the true skyline and, over ``cols``, a confident band on
    the skyline of the ``wrong`` orientation (thesis 7.2.3: a cloud edge scored high)."""
    true_line = projection.skyline_rows(pano, truth, h, w, fov)
    wrong_line = projection.skyline_rows(pano, wrong, h, w, fov)
    score = 0.3 * gaussian_band_score(true_line, h, sigma=1.5)
    bright = gaussian_band_score(wrong_line, h, sigma=1.5)
    score[:, cols] = np.maximum(score[:, cols], bright[:, cols])
    return score


def test_capped_fitness_ranks_the_truth_above_a_wrong_confident_segment():
    pano = _panorama()
    h, w, fov = 96, 160, 50.0
    truth = np.array([37.0, 2.5, 1.5])
    wrong = truth + np.array([-3.0, 4.0, 0.0])
    score = _wrong_segment_dcsi(pano, truth, wrong, h, w, fov, np.arange(100, 160))
    both = np.stack([truth, wrong])
    # eq. 7.1 prefers the bright segment (37 % of the columns at score 1) ...
    thesis = orientation_fitness(score, pano, fov)(both)
    assert thesis[1] > thesis[0]
    # ... the capped distance to the DCSI's skyline the 63 % of columns that agree
    capped = orientation_fitness(score, pano, fov, "capped", cap_px=5.0)(both)
    assert capped[0] > capped[1]
    det = dcsi_skyline(score)
    assert det.shape == (w,) and np.all(np.isfinite(det))


def _hazy_panoramas(pano, truth, h, w, fov):
    """A near horizon (what the photo shows) and the full reach, where a far ridge rises
    above it over part of the view (what haze hides)."""
    a = np.radians(pano.azimuth_deg)
    far_ridge = 8.0 + 1.5 * np.sin(3 * a + 1.0)
    far = np.where(
        (pano.azimuth_deg > 22.0) & (pano.azimuth_deg < 56.0),
        np.maximum(pano.elevation_deg, far_ridge),
        pano.elevation_deg,
    )
    full = render.Panorama(pano.azimuth_deg, far, pano.distance_m * 3, pano.viewpoint)
    return [full, pano]


def test_localize_reaches_finds_the_hazy_horizon():
    near = _panorama()
    h, w, fov = 96, 160, 50.0
    truth = np.array([37.0, 2.5, 1.5])
    panos = _hazy_panoramas(near, truth, h, w, fov)
    seen = projection.skyline_rows(near, truth, h, w, fov)
    hidden = projection.skyline_rows(panos[0], truth, h, w, fov)
    assert np.nanmean(np.abs(seen - hidden) > 3) > 0.4  # the far ridge rules half the view
    score = gaussian_band_score(seen, h, sigma=1.5)
    prior = truth + np.array([2.0, -1.5, 1.0])
    kw = dict(window_deg=(5.0, 5.0, 5.0), n_particles=30, n_iterations=100, restarts=2, seed=0)
    # the full reach alone: the thesis's fitness fits the far ridge somewhere wrong
    alone = geoloc.pso_orientation(score, panos[0], fov, prior, **kw)
    assert angle_errors(alone.orientation, truth).max() > 0.5
    res, k = geoloc.pso_orientation_reaches(score, panos, fov, prior, cap_px=10.0, **kw)
    assert k == 1
    err = angle_errors(res.orientation, truth)
    assert np.all(err < 0.1), err
    assert res.n_evaluations > alone.n_evaluations
    rec = experiment_record(
        score, panos, fov, prior, truth, projection.pixel_rows(seen, h), cap_px=10.0, **kw
    )
    assert rec["reach_index"] == 1 and rec["max_err"] < 0.1
    # the truth's own render floor comes from the full reach, which the photo does not show
    assert rec["render_floor_px"] > 3.0
    assert rec["pixel_error"] == pytest.approx(rec["render_floor_px"], abs=1.0)
    with pytest.raises(ValueError, match="at least one"):
        geoloc.pso_orientation_reaches(score, [], fov, prior)


def test_capped_fitness_counts_columns_without_terrain():
    pano = _panorama()
    h, w, fov = 96, 160, 50.0
    truth = np.array([37.0, 2.5, 0.0])
    det = projection.skyline_rows(pano, truth, h, w, fov)
    score = gaussian_band_score(det, h, sigma=1.5)
    # a DEM hole: no terrain over 10 degrees of azimuth inside the view
    elev = pano.elevation_deg.copy()
    elev[(pano.azimuth_deg > 30.0) & (pano.azimuth_deg < 40.0)] = np.nan
    holed = render.Panorama(pano.azimuth_deg, elev, pano.distance_m, pano.viewpoint)
    rows = projection.skyline_rows(holed, truth, h, w, fov)
    n_hole = int(np.sum(np.isfinite(det) & ~np.isfinite(rows)))
    assert 0 < n_hole < w
    cap = 12.0
    got = orientation_fitness(score, holed, fov, "capped", cap_px=cap, detected=det)(truth[None])[0]
    # every column of the hole counts the cap, the others match exactly
    assert got == pytest.approx(-cap * n_hole / np.isfinite(det).sum(), abs=1e-6)
    # eq. 7.1 leaves those columns out, so the hole barely costs it (near-perfect score)
    assert orientation_fitness(score, holed, fov)(truth[None])[0] > 0.9
    assert n_hole / np.isfinite(det).sum() > 0.15
    with pytest.raises(ValueError, match="cap_px"):
        orientation_fitness(score, pano, fov, "capped", cap_px=0)
