"""PSO (skyline.pso, thesis 7.1.2) and the DCSI fitness (skyline.geoloc, eq. 7.1)."""

import numpy as np
import pytest

from skyline import geoloc, projection, pso, render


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
        return (np.exp(-np.sum((x - 2.0) ** 2, axis=1)) +
                2.0 * np.exp(-np.sum((x + 2.0) ** 2, axis=1) / 0.05))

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
    assert geoloc.skyline_fitness(score, np.array([3.0, 3.0, 3.0, 3.0])) == 1.0
    assert geoloc.skyline_fitness(score, np.array([3.5, 3.5, 3.5, 3.5])) == pytest.approx(0.75)
    # columns outside the image score 0, columns without a skyline are not counted
    assert geoloc.skyline_fitness(score, np.array([3.0, 3.0, -2.0, 11.0])) == pytest.approx(0.5)
    assert geoloc.skyline_fitness(score, np.array([3.0, np.nan, np.nan, 4.0])) == pytest.approx(0.75)
    many = geoloc.skyline_fitness(score, np.array([[3.0] * 4, [np.nan] * 4]))
    np.testing.assert_allclose(many, [1.0, 0.0])


def test_angle_errors_wrap():
    np.testing.assert_allclose(geoloc.angle_errors([359.0, 1.0, -179.0], [1.0, -1.0, 179.0]),
                               [2.0, 2.0, 2.0])


def _panorama(n=7200):
    az = np.arange(n) * (360.0 / n)
    a = np.radians(az)
    elev = (3.0 + 2.0 * np.sin(2 * a) + 1.2 * np.sin(7 * a + 0.4) + 0.6 * np.sin(17 * a + 2.0)
            + 0.25 * np.cos(41 * a))
    return render.Panorama(az, elev, np.full(n, 8000.0), (0.0, 0.0, 0.0))


@pytest.mark.parametrize("truth,offset", [((37.0, 2.5, 1.5), (2.0, -1.5, 1.5)),
                                          ((250.0, 4.0, -3.0), (-3.0, 2.0, -2.0))])
def test_localize_recovers_orientation_on_synthetic_score(truth, offset):
    pano = _panorama()
    h, w, fov = 96, 160, 50.0
    gt = projection.skyline_rows(pano, truth, h, w, fov)
    score = geoloc.gaussian_band_score(gt, h, sigma=1.5)
    prior = np.asarray(truth) + np.asarray(offset)
    res = geoloc.localize(score, pano, fov, prior, window_deg=(5.0, 5.0, 5.0), n_particles=30,
                          n_iterations=100, seed=0)
    err = geoloc.angle_errors(res.orientation, truth)
    assert np.all(err < 0.1), err
    assert res.fitness > 0.95
    assert np.nanmean(np.abs(res.rows - gt)) < 0.5
    # the search never leaves the window
    assert np.all(np.abs(res.pso.history_x - prior) <= 5.0 + 1e-9)


def test_coarse_sweep_seeds_the_swarm():
    pano = _panorama()
    truth = (100.0, 3.0, 0.0)
    gt = projection.skyline_rows(pano, truth, 80, 120, 40.0)
    score = geoloc.gaussian_band_score(gt, 80, sigma=1.0)
    fit = geoloc.orientation_fitness(score, pano, 40.0)
    lo, hi = pso.window_bounds([103.0, 1.0, 0.0], [5.0, 5.0, 5.0])
    best, n = geoloc.coarse_sweep(fit, lo, hi, 0.5, keep=4)
    assert best.shape == (4, 3) and n == 21 * 21
    assert abs(best[0, 0] - 100.0) <= 0.5 and abs(best[0, 1] - 3.0) <= 0.5
    res = geoloc.localize(score, pano, 40.0, (103.0, 1.0, 0.0), sweep_step_deg=0.5,
                          n_particles=20, n_iterations=60, seed=1)
    assert res.n_evaluations == n + 20 * 61
    assert np.all(geoloc.angle_errors(res.orientation, truth) < 0.1)


def test_experiment_record_and_tables():
    pano = _panorama()
    h, w, fov = 64, 100, 45.0
    recs = []
    for k, (truth, offset) in enumerate([((20.0, 3.0, 0.5), (1.0, -1.0, 1.0)),
                                         ((140.0, 2.0, -1.0), (-2.0, 1.0, 0.5))]):
        line = projection.skyline_rows(pano, truth, h, w, fov)
        gt = projection.pixel_rows(line, h)  # the truth as first terrain rows
        score = geoloc.gaussian_band_score(line, h, sigma=1.5)
        rec = geoloc.experiment_record(score, pano, fov, np.add(truth, offset), truth, gt,
                                       seed=k, window_deg=(4, 4, 4), n_particles=20,
                                       n_iterations=50)
        rec.update(method="svm-dcsi", dataset="t", image_id=str(k), seconds_panorama=0.1)
        recs.append(rec)
        assert rec["render_floor_px"] == 0.0
        assert rec["pixel_error"] < 0.5 and rec["max_err"] < 0.2
        assert rec["fitness"] >= rec["fitness_truth"] - 1e-3
        assert len(rec["history_yaw"]) == len(rec["history_fitness"]) == 51
    import pandas as pd

    sol = pd.DataFrame(recs)
    t1 = geoloc.table_7_1(sol)
    assert t1.loc[0, "mean_thesis"] == 10.27 and t1.loc[0, "mean"] == pytest.approx(sol["pixel_error"].mean())
    t2 = geoloc.table_7_2(sol)
    assert list(t2["angle"]) == ["yaw", "pitch", "roll"] and (t2["within_1"] == 1.0).all()
    assert t2.loc[0, "prior_mean"] == pytest.approx(1.5)
    s = geoloc.summary_table(sol)
    assert s.loc[0, "all_within_1"] == 1.0 and s.loc[0, "seconds_per_image"] > 0.1


def test_contrast_fitness_ignores_a_saturated_sky():
    pano = _panorama()
    h, w, fov = 80, 120, 45.0
    truth = (60.0, 3.0, 0.0)
    gt = projection.skyline_rows(pano, truth, h, w, fov)
    rows_i = np.arange(h)[:, None]
    score = (rows_i <= gt[None, :]).astype(float)  # a classifier that calls all sky horizon
    thesis = geoloc.orientation_fitness(score, pano, fov)
    contrast = geoloc.orientation_fitness(score, pano, fov, "contrast", contrast_px=6.0)
    up = np.array([[60.0, 0.0, 0.0]])  # pitched down: the skyline rises into the sky
    assert thesis(up)[0] >= thesis(np.array([truth]))[0]  # eq. 7.1 cannot tell them apart
    assert contrast(np.array([truth]))[0] > 0.4 > 0.1 > contrast(up)[0]
    res = geoloc.localize(score, pano, fov, (62.0, 4.5, 1.0), window_deg=(4, 4, 4), seed=0,
                          n_particles=20, n_iterations=60, fitness="contrast", contrast_px=6.0)
    # on a step-shaped map the contrast is maximal on a plateau up to contrast_px above
    # the sky's lower edge: the solution lies there, not anywhere in the sky
    above = gt - res.rows
    assert res.fitness > 0.9 and -1.0 <= np.nanmedian(above) <= 7.0 and np.nanmax(np.abs(above)) < 12
    with pytest.raises(ValueError):
        geoloc.orientation_fitness(score, pano, fov, "other")
