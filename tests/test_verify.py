"""Gaussian verification classifiers (thesis 4.5.7, Table 4.7)."""

import numpy as np
import pandas as pd
import pytest
from scipy.stats import multivariate_normal, norm

from skyline.confidence import verify
from skyline.errors import BadInputError

GOOD_X = np.array([0.1, 0.2, 0.3])
BAD_X = np.array([0.5, 0.7, 0.9, 1.1])


def _clf_1d(priors="empirical"):
    X = np.concatenate([GOOD_X, BAD_X])[:, None]
    y = np.array([True] * 3 + [False] * 4)
    return verify.fit_gaussian(X, y, features=("cost_mean",), priors=priors)


def test_1d_fit_matches_hand_estimates():
    clf = _clf_1d()
    g, f = clf.classes.index("good"), clf.classes.index("faulty")
    assert clf.means[g, 0] == pytest.approx(0.2)
    assert clf.means[f, 0] == pytest.approx(0.8)
    assert clf.covariances[g, 0, 0] == pytest.approx(0.02 / 3)  # ML variance (1/n)
    assert clf.covariances[f, 0, 0] == pytest.approx(0.05)
    assert clf.priors[g] == pytest.approx(3 / 7)


def test_1d_decisions_match_hand_computation():
    clf = _clf_1d()
    xs = np.array([-0.3, 0.0, 0.25, 0.37, 0.40, 0.45, 0.8, 1.5])
    pg = 3 / 7 * norm.pdf(xs, 0.2, np.sqrt(0.02 / 3))
    pf = 4 / 7 * norm.pdf(xs, 0.8, np.sqrt(0.05))
    expected = np.where(pg > pf, "good", "faulty")
    assert list(verify.predict(clf, xs[:, None])) == list(expected)
    np.testing.assert_allclose(verify.probability_of(clf, xs[:, None]), pg / (pg + pf), rtol=1e-9)
    # hand result: good between the two crossings (-0.166, 0.382), faulty outside; the
    # broad faulty class wins the far cheap tail too (unequal variances)
    assert list(expected) == [
        "faulty",
        "good",
        "good",
        "good",
        "faulty",
        "faulty",
        "faulty",
        "faulty",
    ]


def test_equal_priors_and_pooled_covariance_by_hand():
    X = np.concatenate([GOOD_X, BAD_X])[:, None]
    y = np.array([True] * 3 + [False] * 4)
    clf = verify.fit_gaussian(X, y, features=("cost_mean",))  # defaults: equal, full
    np.testing.assert_allclose(clf.priors, [0.5, 0.5])
    xs = np.array([0.3, 0.38, 0.4, 0.6])
    pg = norm.pdf(xs, 0.2, np.sqrt(0.02 / 3))
    pf = norm.pdf(xs, 0.8, np.sqrt(0.05))
    np.testing.assert_allclose(verify.probability_of(clf, xs[:, None]), pg / (pg + pf), rtol=1e-9)
    pooled = verify.fit_gaussian(X, y, features=("cost_mean",), covariance="pooled")
    v = (3 * 0.02 / 3 + 4 * 0.05) / 7
    np.testing.assert_allclose(pooled.covariances[:, 0, 0], [v, v])
    # equal variances and priors: one threshold, half-way between the means
    np.testing.assert_allclose(verify.thresholds_1d(pooled), [0.5])
    with pytest.raises(ValueError, match="covariance"):
        verify.fit_gaussian(X, y, features=("cost_mean",), covariance="diag")


def test_1d_thresholds_are_where_the_posteriors_cross():
    clf = _clf_1d()
    t = verify.thresholds_1d(clf)
    assert len(t) == 2
    lo = verify.log_odds(clf, t[:, None])
    np.testing.assert_allclose(lo, 0.0, atol=1e-9)
    mid = np.array([[0.5 * (t[0] + t[1])]])
    assert verify.predict(clf, mid)[0] == "good"
    assert verify.predict(clf, np.array([[t[1] + 0.01]]))[0] == "faulty"


def test_equal_priors_move_the_boundary_towards_the_faulty_class():
    t_emp = verify.thresholds_1d(_clf_1d("empirical"))
    t_eq = verify.thresholds_1d(_clf_1d("equal"))
    assert t_eq[1] > t_emp[1]


def test_2d_decisions_match_scipy_multivariate_normal(rng):
    good = rng.normal([0.1, 0.05], [0.03, 0.02], size=(20, 2))
    bad = rng.multivariate_normal([0.4, 0.3], [[0.02, 0.01], [0.01, 0.02]], size=(15,))
    X = np.vstack([good, bad])
    y = np.array([True] * 20 + [False] * 15)
    clf = verify.fit_gaussian(X, y, priors="empirical")
    pts = np.array([[0.1, 0.05], [0.2, 0.1], [0.25, 0.2], [0.4, 0.3], [0.15, 0.3], [0.3, 0.05]])
    scores = {}
    for name, Xc, n in (("good", good, 20), ("faulty", bad, 15)):
        cov = np.cov(Xc.T, bias=True)
        scores[name] = n / 35 * multivariate_normal(Xc.mean(axis=0), cov).pdf(pts)
    expected = np.where(scores["good"] > scores["faulty"], "good", "faulty")
    assert list(verify.predict(clf, pts)) == list(expected)
    assert "good" in expected and "faulty" in expected
    np.testing.assert_allclose(
        verify.probability_of(clf, pts),
        scores["good"] / (scores["good"] + scores["faulty"]),
        rtol=1e-8,
    )


def test_predict_from_a_table_and_nan_rows():
    clf = _clf_1d()
    df = pd.DataFrame({"cost_mean": [0.2, np.nan, 1.0], "cost_std": [0.0, 0.0, 0.0]})
    out = verify.predict(clf, df)
    assert out[0] == "good" and out[1] is None and out[2] == "faulty"


def test_fit_verifiers_gives_the_three_classifiers_of_table_4_7(rng):
    n = 30
    df = pd.DataFrame(
        {
            "cost_mean": np.r_[rng.normal(0.1, 0.02, n), rng.normal(0.3, 0.05, n), np.nan],
            "cost_std": np.r_[rng.normal(0.05, 0.01, n), rng.normal(0.2, 0.04, n), np.nan],
        }
    )
    good = np.r_[np.ones(n, bool), np.zeros(n, bool), False]
    clfs = verify.fit_verifiers(df, good)
    assert set(clfs) == {"1d_mean", "1d_std", "2d_mean_std"}
    assert clfs["1d_std"].features == ("cost_std",)
    assert clfs["2d_mean_std"].counts.sum() == 2 * n  # the NaN row is left out
    rates = verify.confusion_rates(
        verify.predict(clfs["2d_mean_std"], df.iloc[:-1]) == "good", good[:-1]
    )
    assert rates["TP"] > 90 and rates["TN"] > 90


def test_confusion_rates_hand_counts():
    true = np.array([1, 1, 1, 1, 0, 0, 0], bool)
    pred = np.array([1, 1, 1, 0, 1, 0, 0], bool)
    r = verify.confusion_rates(pred, true)
    assert r["TP"] == pytest.approx(75.0) and r["FN"] == pytest.approx(25.0)
    assert r["TN"] == pytest.approx(200 / 3) and r["FP"] == pytest.approx(100 / 3)
    assert r["n_good"] == 4 and r["n_faulty"] == 3
    assert np.isnan(verify.confusion_rates(pred[:4], true[:4])["TN"])


def test_label_good_threshold_is_inclusive():
    np.testing.assert_array_equal(
        verify.label_good([0.0, 5.0, 5.01, np.nan]), [True, True, False, False]
    )


def test_fit_rejects_nan_and_missing_class():
    with pytest.raises(ValueError, match="NaN"):
        verify.fit_gaussian([[np.nan], [1.0]], [True, False], features=("cost_mean",))
    with pytest.raises(ValueError, match="no training samples"):
        verify.fit_gaussian(
            [[0.0], [1.0]], [True, True], features=("cost_mean",), classes=("faulty", "good")
        )


def test_single_sample_class_stays_usable():
    clf = verify.fit_gaussian([[0.1], [0.5], [0.6]], [True, False, False], features=("cost_mean",))
    assert np.all(np.isfinite(verify.predict_proba(clf, [[0.1], [0.55]])))
    assert verify.predict(clf, [[0.1]])[0] == "good"
    # the lone good sample takes the variance of all the samples
    assert clf.covariances[clf.classes.index("good"), 0, 0] == pytest.approx(
        np.var([0.1, 0.5, 0.6])
    )


def test_clip_below_good_mean_fixes_the_cheap_tail():
    clf = _clf_1d()
    x = np.array([[-0.3]])
    assert verify.predict(clf, x)[0] == "faulty"
    assert verify.predict(clf, verify.clip_below_class_mean(clf, x))[0] == "good"


def test_decision_grid_zero_contour_of_1d_is_a_vertical_line():
    clf = _clf_1d()
    means = np.linspace(0, 1.2, 61)
    grid = verify.decision_grid(clf, means, np.linspace(0, 1, 5))
    assert grid.shape == (5, 61)
    np.testing.assert_allclose(grid, np.broadcast_to(grid[0], grid.shape))
    t = verify.thresholds_1d(clf)
    assert np.all(grid[0][(means > t[0]) & (means < t[1])] > 0)


def test_save_load_roundtrip_without_pickle(tmp_path, rng):
    clf1 = _clf_1d()
    clf2 = verify.fit_gaussian(rng.random((10, 2)), np.arange(10) % 3 == 0)
    path = tmp_path / "verifier.npz"
    verify.save_classifiers(
        {"1d_mean": clf1, "2d_mean_std": clf2}, path, meta={"method": "svm-mdcsi"}
    )
    loaded, meta = verify.load_classifiers(path)
    assert meta == {"method": "svm-mdcsi"}
    assert loaded["1d_mean"].classes == clf1.classes and loaded["1d_mean"].features == (
        "cost_mean",
    )
    pts = rng.random((7, 2))
    np.testing.assert_array_equal(
        verify.predict_proba(loaded["2d_mean_std"], pts), verify.predict_proba(clf2, pts)
    )
    with np.load(path, allow_pickle=False) as z:  # plain arrays only
        assert all(z[k].dtype != object for k in z.files)


def test_load_bad_files_name_the_file(tmp_path):
    with pytest.raises(BadInputError, match="does not exist"):
        verify.load_classifiers(tmp_path / "missing.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(BadInputError, match="bad.npz"):
        verify.load_classifiers(bad)


def _stats_table(rng, n_good=30, n_bad=20):
    return pd.DataFrame(
        {
            "image_id": [f"i{k}" for k in range(n_good + n_bad)],
            "cost_mean": np.r_[rng.normal(0.1, 0.02, n_good), rng.normal(0.3, 0.05, n_bad)],
            "cost_std": np.r_[rng.normal(0.05, 0.01, n_good), rng.normal(0.2, 0.04, n_bad)],
        }
    ), np.r_[np.ones(n_good, bool), np.zeros(n_bad, bool)]


def test_cross_val_rates(rng):
    train, good = _stats_table(rng)
    cv = verify.cross_val_rates(train, good, n_folds=5)
    assert cv["2d_mean_std"]["accuracy"] > 90


def test_path_errors_from_rows_or_column():
    man = pd.DataFrame(
        {"image_id": ["a", "b"], "gt_rows": [np.array([1.0, 2.0]), np.array([np.nan, np.nan])]}
    )
    paths = pd.DataFrame(
        {"image_id": ["b", "a"], "rows": [np.array([0.0, 0.0]), np.array([2.0, 4.0])]}
    )
    e = verify.path_errors(paths, man)
    assert np.isnan(e[0]) and e[1] == pytest.approx(1.5)
    np.testing.assert_array_equal(
        verify.path_errors(paths.assign(error=[3.0, 4.0]), man), [3.0, 4.0]
    )
    with pytest.raises(ValueError, match="not in the manifest"):
        verify.path_errors(paths.assign(image_id=["x", "a"]), man)


def test_fit_rejects_labels_outside_the_classes():
    with pytest.raises(ValueError, match="not among the classes"):
        verify.fit_gaussian(
            [[0.0], [1.0], [2.0]],
            ["good", "faulty", "no_horizon"],
            features=("cost_mean",),
            classes=("faulty", "good"),
        )


def _three_class_paths(rng, n=20):
    paths = pd.DataFrame(
        {
            "method": ["svm-dcsi"] * (2 * n) + ["cnn-dcsi"] * 3,
            "error": np.r_[np.full(n, 1.0), np.full(n, 20.0), np.full(3, 1.0)],
            "cost_mean": np.r_[rng.normal(0.1, 0.01, n), rng.normal(0.5, 0.01, n), np.zeros(3)],
            "cost_std": np.r_[rng.normal(0.05, 0.005, n), rng.normal(0.1, 0.005, n), np.zeros(3)],
        }
    )
    nohorizon = pd.DataFrame(
        {
            "method": ["svm-dcsi"] * (n + 1),
            "cost_mean": np.r_[rng.normal(0.9, 0.01, n), np.nan],
            "cost_std": np.r_[rng.normal(0.4, 0.01, n), np.nan],
        }
    )
    return paths, nohorizon


def test_three_class_samples_labels_and_drops_missing_paths(rng):
    paths, nohorizon = _three_class_paths(rng)
    X, y = verify.three_class_samples([(paths, None)], nohorizon, "svm-dcsi", good_error_px=5.0)
    assert X.shape == (60, 2) and np.isfinite(X).all()  # the NaN no-horizon path is left out
    assert list(y) == [verify.GOOD] * 20 + [verify.FAULTY] * 20 + [verify.NO_HORIZON] * 20
    np.testing.assert_array_equal(X[:20, 0], paths["cost_mean"][:20])
    # the label follows the eq. 4.1 threshold
    _, y = verify.three_class_samples([(paths, None)], nohorizon, "svm-dcsi", good_error_px=25.0)
    assert (y[:40] == verify.GOOD).all()
    X, y = verify.three_class_samples([(paths, None)], nohorizon, "cnn-dcsi")
    assert len(X) == 3 and (y == verify.GOOD).all()


def test_fit_three_class_on_separated_classes(rng):
    paths, nohorizon = _three_class_paths(rng)
    X, y = verify.three_class_samples([(paths, None)], nohorizon, "svm-dcsi")
    clf, summary = verify.fit_three_class(X, y, seed=0)
    assert clf.classes == (verify.FAULTY, verify.GOOD, verify.NO_HORIZON)
    assert summary["classes"] == "faulty,good,no_horizon" and summary["cv5_accuracy"] == 100.0
    assert summary["n_good"] == summary["n_faulty"] == summary["n_no_horizon"] == 20
    assert summary["good_cost_mean"] == pytest.approx(X[:20, 0].mean())
    assert summary["no_horizon_cost_std"] == pytest.approx(X[40:, 1].mean())
    assert summary["cv5_recall_faulty"] == 100.0
    assert list(summary)[:2] == ["classes", "cv5_accuracy"]
    # without the no-horizon paths: two classes
    clf, summary = verify.fit_three_class(X[:40], y[:40])
    assert clf.classes == (verify.FAULTY, verify.GOOD) and "n_no_horizon" not in summary
    with pytest.raises(ValueError, match="need good paths"):
        verify.fit_three_class(X[20:], y[20:])
    with pytest.raises(ValueError, match="need good paths"):
        verify.fit_three_class(X[:20], y[:20])


def test_cross_val_predict_leaves_folds_without_a_class_unpredicted():
    jitter = np.r_[np.linspace(0, 0.1, 10), np.linspace(0, 0.1, 10), 0.0]
    X = np.c_[
        np.r_[np.zeros(10), np.ones(10), 5.0] + jitter,
        np.r_[np.zeros(10), np.ones(10), 5.0] - jitter**2,
    ]
    y = np.array(["a"] * 10 + ["b"] * 10 + ["c"], dtype=object)
    pred = verify.cross_val_predict(X[:20], y[:20], ("a", "b"), n_folds=5, seed=1)
    assert list(pred) == list(y[:20])
    # "c" has one sample: its own fold's training part lacks it, so that fold has no prediction
    pred = verify.cross_val_predict(X, y, ("a", "b", "c"), n_folds=5, seed=1, covariance="pooled")
    assert pred[20] == "" and (pred == "").sum() == 5
    assert all(p in ("", t) for p, t in zip(pred, y))
