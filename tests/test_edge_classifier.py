"""Edge classifiers and the cross-validation folds of thesis 4.2.2."""

import numpy as np
import pytest

from skyline.edges.classifier import (
    LinearEdgeSVM,
    classify_edges,
    cv_folds,
    fn_fp,
    label_edges,
    train_svm,
)


def test_cv_folds_disjoint_and_complete():
    ids = [f"img{i:02d}" for i in range(45)]
    folds = cv_folds(ids, n_folds=5, seed=0)
    assert len(folds) == 5
    trains = [set(tr) for tr, _ in folds]
    for tr, te in folds:
        assert len(tr) == 9 and len(te) == 36
        assert not set(tr) & set(te) and set(tr) | set(te) == set(ids)
    for a in range(5):
        for b in range(a + 1, 5):
            assert not trains[a] & trains[b]  # training sets disjoint
    assert set().union(*trains) == set(ids)  # and cover the data set
    assert cv_folds(ids, 5, seed=0) == folds  # deterministic
    assert cv_folds(ids, 5, seed=1) != folds
    with pytest.raises(ValueError):
        cv_folds(ids[:3], 5)


def test_fn_fp_percentages():
    y = np.array([1, 1, 1, 1, 0, 0, 0, 0, 0, 0], bool)
    p = np.array([1, 1, 1, 0, 1, 1, 0, 0, 0, 0], bool)
    fn, fp = fn_fp(y, p)
    assert fn == pytest.approx(25.0) and fp == pytest.approx(100 * 2 / 6)


def test_label_edges_tolerance_margin_and_subset():
    gt = np.full(10, 5.0)
    gt[9] = np.nan
    edges = np.zeros((20, 10), bool)
    edges[5, :] = True  # horizon
    edges[7, :] = True  # 2 rows off: positive with tolerance 2
    edges[9, :] = True  # 4 rows off: between tolerance and margin -> not scored
    edges[15, :] = True  # negative
    pts, lab = label_edges(gt, edges, tolerance=2, margin=4)
    assert lab.sum() == 18  # rows 5 and 7 of columns 0..8
    assert (~lab).sum() == 9 + 4  # row 15, plus column 9 (no truth)
    np.testing.assert_array_equal(pts[pts[:, 0] == 9, 1], [9])  # row 9 only where no truth
    pts2, lab2 = label_edges(gt, edges, tolerance=2, margin=4, max_neg=4, seed=0)
    assert (~lab2).sum() == 4 and lab2.sum() == 18


def test_linear_export_matches_pipeline_and_classifies():
    rng = np.random.default_rng(0)
    x = np.r_[rng.normal(0, 1, (60, 5)), rng.normal(2, 1, (60, 5))]
    x[:, 4] *= 100.0
    y = np.r_[np.zeros(60, bool), np.ones(60, bool)]
    model = train_svm(x, y, C=1.0)
    lin = LinearEdgeSVM.from_pipeline(model, "hog")
    np.testing.assert_allclose(
        lin.decision_function(x), model.decision_function(x), rtol=1e-9, atol=1e-9
    )
    again = LinearEdgeSVM.from_arrays(lin.to_arrays())
    np.testing.assert_array_equal(again.decision_function(x), lin.decision_function(x))
    assert again.kind == "hog"
    assert (lin.predict(x) == y).mean() > 0.85


def test_classify_edges_maps():
    img = np.zeros((40, 60))
    img[20:, :] = 1.0
    edges = np.zeros((40, 60), bool)
    edges[19, 5:55] = True
    edges[5, 5:55] = True

    class Fake:
        def decision_function(self, f):
            return f[:, -4]  # HOG texture value: high on the step, ~0 in flat sky

    ep, dec = classify_edges(img, edges, Fake(), kind="hog")
    assert np.isnan(dec[~edges]).all() and np.isfinite(dec[edges]).all()
    assert ep[19, 5:55].all() and not ep[5].any()


def test_crossval_descriptors_separates_a_sharp_skyline():
    from skyline.edges.classifier import crossval_descriptors

    rng = np.random.default_rng(0)
    samples = []
    for k in range(5):
        h, w = 60, 80
        gt = np.full(w, 20.0 + k)
        image = np.where(np.arange(h)[:, None] < gt[None, :], 0.9, 0.2) + rng.normal(
            0, 0.01, (h, w)
        )
        edges = np.zeros((h, w), bool)
        edges[int(gt[0]), :] = True  # the skyline
        edges[45, ::2] = True  # texture in the ground
        samples.append((f"im{k}", image, gt, edges))
    folds, results = crossval_descriptors(
        iter(samples),
        ["hog"],
        n_folds=5,
        n_pos=20,
        n_neg=20,
        margin=5,
        tolerance=2,
        max_neg=None,
        seed=1,
    )
    assert len(folds) == 5 and [len(tr) for tr, _ in folds] == [1] * 5
    assert folds == cv_folds([s[0] for s in samples], 5, seed=1)
    assert [r["fold"] for r in results] == list(range(5)) and {r["feature"] for r in results} == {
        "hog"
    }
    assert all(r["n_pos"] == 4 * 80 and r["n_neg"] == 4 * 40 for r in results)
    assert max(r["fn_pct"] for r in results) < 5 and max(r["fp_pct"] for r in results) < 5
