"""Grouped cross-validation records, their summary, the default choice and the crops."""

import numpy as np
import pandas as pd
import pytest

from skyline.experiments import crossval
from skyline.experiments.crossval import (
    HARM_TOLERANCE_PX,
    choose_default,
    crop_sky_ground,
    summary_table,
)


def _records():
    rows = []
    for method, errs, full, verdicts in (
        (
            "ctx",
            [0.5, 1.0, 3.0, np.nan],
            [0.5, 1.0, 2.0, 1.0],
            ["horizon", "horizon", "unreliable", "no_horizon"],
        ),
        ("base", [0.4, 8.0, 30.0, 2.0], [0.4, 8.0, 30.0, 2.0], ["horizon"] * 4),
    ):
        for i, (e, f, v) in enumerate(zip(errs, full, verdicts)):
            rows.append(
                dict(
                    dataset="d",
                    method=method,
                    image_id=f"i{i}",
                    height=100,
                    rows=np.zeros(5),
                    error=e,
                    error_full=f,
                    verdict=v,
                    crop_sky="no_horizon" if i < 2 else "",
                    crop_ground="horizon" if i == 0 else "",
                )
            )
    return pd.DataFrame(rows)


def test_summary_table_counts_harm_and_rejections():
    t = summary_table(_records()).set_index("method")
    ctx = t.loc["ctx"]
    # the rejected horizon counts as half the height (50 px)
    assert ctx.mean_px == np.mean([0.5, 1.0, 3.0, 50.0]) and ctx.share_5px == 0.75
    assert ctx.mean_px_full == np.mean([0.5, 1.0, 2.0, 1.0])
    # harm: 3.0 > 2.0 + tolerance, and the rejection
    assert HARM_TOLERANCE_PX < 1.0 and ctx.harmed == 2
    assert ctx.horizon_share == 0.5
    assert ctx.nohorizon_crops == 2 / 3 and ctx.n_crops == 3
    assert t.loc["base", "harmed"] == 0


def test_choose_default():
    t = summary_table(_records())
    won, why = choose_default(t, "ctx")
    assert not won and "base" in why  # mean 13.6 px against 10.1 px: the baseline keeps it
    t2 = t.copy()
    t2.loc[t2.method == "ctx", "mean_px"] = 1.0
    assert choose_default(t2, "ctx")[0]
    # pooled over the photos: a small set lost does not outvote a large set won
    two = pd.concat([t2, t2.assign(dataset="e", n_images=1)])
    two.loc[(two.dataset == "e") & (two.method == "ctx"), "mean_px"] = 20.0
    assert choose_default(two, "ctx")[0]
    t3 = t2.copy()
    t3.loc[t3.method == "ctx", "share_5px"] = 0.25  # fewer photos within 5 px: no
    assert not choose_default(t3, "ctx")[0]
    assert not choose_default(t[t.method == "ctx"], "ctx")[0]


def test_crop_sky_ground():
    img = np.zeros((100, 40, 3), np.uint8)
    gt = np.full(40, 50.0)
    gt[5] = 45.0
    sky, ground = crop_sky_ground(img, gt, margin=3, min_rows=32)
    assert sky.shape[0] == 42 and ground.shape[0] == 100 - 54
    sky, ground = crop_sky_ground(img, np.full(40, 20.0), min_rows=32)
    assert sky is None and ground is not None
    assert crop_sky_ground(img, np.full(40, np.nan)) == (None, None)


def test_fit_real_verifier_separates_its_classes():
    from skyline.confidence import verify

    rng = np.random.default_rng(0)
    n = 40
    stats = pd.DataFrame(
        {
            "cost_mean": np.r_[
                rng.normal(0.3, 0.02, n), rng.normal(0.6, 0.03, n), rng.normal(0.9, 0.02, n)
            ],
            "cost_std": np.r_[
                rng.normal(0.1, 0.01, n), rng.normal(0.25, 0.02, n), rng.normal(0.05, 0.01, n)
            ],
            "label": ["good"] * n + ["faulty"] * n + ["no_horizon"] * n,
        }
    )
    clf = crossval.fit_real_verifier(stats)
    assert set(clf.classes) == {"good", "faulty", "no_horizon"}
    pred = verify.predict(clf, stats[["cost_mean", "cost_std"]].to_numpy())
    assert (pred == stats["label"].to_numpy()).mean() > 0.95
    # a class with fewer than 3 paths is left out; without good paths there is no verifier
    few = stats[(stats["label"] != "no_horizon") | (np.arange(len(stats)) < 2 * n + 2)]
    assert set(crossval.fit_real_verifier(few).classes) == {"good", "faulty"}
    with pytest.raises(ValueError, match="too few good"):
        crossval.fit_real_verifier(stats[stats["label"] != "good"])


def _photos():
    from skyline.data.real import RealPhoto

    out = []
    for i in range(4):
        rng = np.random.default_rng(i)
        h, w = 48, 64
        rows = (20 + 4 * np.sin(np.arange(w) / 7 + i)).round()
        sky = np.arange(h)[:, None] < rows[None, :]
        img = np.where(sky[..., None], [140, 180, 240], [80, 70, 50]) + rng.normal(0, 4, (h, w, 3))
        out.append(
            RealPhoto(
                "d",
                f"p{i}",
                np.clip(img, 0, 255).astype(np.uint8),
                rows.astype(np.float32),
                sky,
                np.ones_like(sky),
                np.nan,
                np.nan,
                group=i // 2,
            )
        )
    return out


def test_fold_network_trains_on_the_other_folds_and_crossval_reuses_given_nets(monkeypatch):
    from skyline import context

    photos, folds = _photos(), np.array([0, 0, 1, 1])
    params = context.ContextTrainParams(
        work_width=64, crop=(32, 48), batch_size=2, steps=2, widths=(4, 4, 4, 4, 4), threads=1
    )
    seen = []
    real_train = context.train_context_net

    def spy(images, skies, valid=None, params=params, log=None):
        seen.append([int(im[0, 0, 0]) for im in images])
        return real_train(images, skies, valid, params, log)

    monkeypatch.setattr(context, "train_context_net", spy)
    net = crossval.fold_network(photos, folds, 1, params)
    assert seen == [[int(p.image[0, 0, 0]) for p in photos[:2]]]  # the photos of fold 0 only
    with pytest.raises(ValueError, match="fold 2 holds no photo"):
        crossval.fold_network(photos, folds, 2, params)

    def no_training(*a, **k):
        raise AssertionError("a given fold network was trained again")

    monkeypatch.setattr(context, "train_context_net", no_training)
    recs, nets = crossval.context_crossval(
        photos, folds, params, method="ctx+bnd+canny", nets={0: net, 1: net}
    )
    assert nets[0] is net and nets[1] is net
    assert sorted(recs["image_id"]) == ["p0", "p1", "p2", "p3"]
    assert recs.set_index("image_id")["fold"].to_dict() == {"p0": 0, "p1": 0, "p2": 1, "p3": 1}


def _weight_records():
    # fold 0 photos favour weight 0.5, fold 1 and fold 2 photos weight 0.25
    err = {
        (0, 0.25): [9.0, 1.0],
        (0, 0.5): [1.0, 1.0],
        (1, 0.25): [1.0, 2.0],
        (1, 0.5): [30.0, 2.0],
        (2, 0.25): [0.5, 6.0],
        (2, 0.5): [0.5, 7.0],
    }
    rows = []
    for (k, w), es in err.items():
        for i, e in enumerate(es):
            rows.append(
                dict(
                    dataset="a" if i == 0 else "b",
                    image_id=f"f{k}i{i}",
                    group=k,
                    fold=k,
                    weight=w,
                    error_full=e,
                )
            )
    return pd.DataFrame(rows)


def test_weight_table_chooses_each_folds_weight_on_the_other_folds():
    t = crossval.weight_table(_weight_records())
    nested = t[t["selection"] == "nested"].set_index("dataset")
    # fold 0 is judged on folds 1, 2 (0.25: mean 2.375, 0.5: 9.875) -> 0.25: errors 9, 1;
    # fold 1 on folds 0, 2 (0.25: 4.125, 0.5: 2.375) -> 0.5: errors 30, 2;
    # fold 2 on folds 0, 1 (0.25: 3.25, 0.5: 8.5) -> 0.25: errors 0.5, 6
    assert nested.loc["all", "mean_px"] == pytest.approx(np.mean([9, 1, 30, 2, 0.5, 6]))
    assert nested.loc["a", "n_images"] == 3 and nested.loc["a", "share_5px"] == pytest.approx(1 / 3)
    grid = t[(t["selection"] == "grid") & (t["dataset"] == "all")].set_index("weight")
    assert grid.loc[0.25, "folds_choosing"] == 2 and grid.loc[0.5, "folds_choosing"] == 1
    assert grid.loc[0.5, "mean_px"] == pytest.approx(np.mean([1, 1, 30, 2, 0.5, 7]))
    with pytest.raises(ValueError, match="only fold"):
        crossval.weight_table(_weight_records().query("fold == 0"))
    fig = crossval.weight_figure(t)
    ax = fig.axes[0]
    assert len(ax.lines) == 3 + 3  # data sets all / a / b, each with its nested level
    (all_line,) = [ln for ln in ax.lines if ln.get_label().startswith("all")]
    np.testing.assert_allclose(all_line.get_ydata(), grid["mean_px"].to_numpy())


def test_weight_crossval_equals_the_crossval_full_width_path(monkeypatch):
    from skyline import context
    from skyline.detection import DetectParams

    photos, folds = _photos(), np.array([0, 0, 1, 1])
    truth = {p.image.tobytes(): p.gt_rows for p in photos}

    def wrong_by_12_rows(image, model, work_width=320, full_size=True, flip=False):
        # a network sure that the skyline lies 12 rows below the true one (the edges' ridge)
        rows = truth[np.ascontiguousarray(image).tobytes()]
        return (np.arange(image.shape[0])[:, None] < rows[None, :] + 12).astype(np.float32)

    monkeypatch.setattr(context, "sky_probability", wrong_by_12_rows)
    params = context.ContextTrainParams(
        work_width=64, crop=(32, 48), batch_size=2, steps=2, widths=(4, 4, 4, 4, 4), threads=1
    )
    nets = {k: crossval.fold_network(photos, folds, k, params) for k in (0, 1)}
    w = crossval.weight_crossval(
        photos,
        folds,
        nets,
        [0.0, 0.5, 4.0],
        method="ctx+cnn-dcsi+msee",
        params=DetectParams(ctx_work_width=64, ctx_weight=1.0),
    )
    assert len(w) == 12 and sorted(w["weight"].unique()) == [0.0, 0.5, 4.0]
    assert w.set_index("image_id")["fold"].to_dict() == {"p0": 0, "p1": 0, "p2": 1, "p3": 1}
    by = w.groupby("weight")["error_full"].mean()
    assert by[0.0] < 1.5 and by[4.0] > 10  # the edges alone, the network's split alone
    for wt in (0.0, 4.0):  # each weight's path is the crossval's full-width path at that weight
        recs, _ = crossval.context_crossval(
            photos,
            folds,
            params,
            method="ctx+cnn-dcsi+msee",
            params=DetectParams(ctx_work_width=64, ctx_weight=wt),
            nets=nets,
        )
        assert np.allclose(
            recs.sort_values("image_id")["error_full"],
            w[w["weight"] == wt].sort_values("image_id")["error_full"],
        )
    with pytest.raises(ValueError, match="no network for fold"):
        crossval.weight_crossval(photos, folds, {0: nets[0]}, [0.5], method="ctx+cnn-dcsi+msee")
    with pytest.raises(ValueError, match="weights"):
        crossval.weight_crossval(photos, folds, nets, [], method="ctx+cnn-dcsi+msee")


def test_fold_patch_cnn_trains_on_the_other_folds_and_crossval_never_uses_the_real_shipped_cnn(
    monkeypatch,
):
    from skyline.detection import default_model
    from skyline.edgeless import cnn

    photos, folds = _photos(), np.array([0, 0, 1, 1])
    seen = []

    def spy(images, gt_rows, **kw):
        seen.append(([int(im[0, 0, 0]) for im in images], kw))
        return "trained"

    monkeypatch.setattr(cnn, "train_on_photos", spy)
    assert (
        crossval.fold_patch_cnn(
            photos,
            folds,
            0,
            sampling={"n_pos": 7, "n_neg": 5, "margin": 3},
            cnn_params={"epochs": 2},
            seed=4,
        )
        == "trained"
    )
    images, kw = seen[-1]
    assert images == [int(p.image[0, 0, 0]) for p in photos[2:]]  # fold 1's photos only
    assert (kw["n_pos"], kw["n_neg"], kw["margin"], kw["epochs"], kw["seed"]) == (7, 5, 3, 2, 4)
    crossval.fold_patch_cnn(photos, folds, None)  # the shipped one: every photo
    assert len(seen[-1][0]) == 4
    with pytest.raises(ValueError, match="fold 3 holds no photo"):
        crossval.fold_patch_cnn(photos, folds, 3)
    # a fold without its own patch CNN is detected with the thesis's (trained on rendered
    # scenes), never with the shipped real-photo CNN, which saw every fold's photos
    mine = object()
    assert crossval._fold_patches({0: mine}, 0, "ctx+cnn-dcsi+msee") is mine
    assert crossval._fold_patches({0: mine}, 1, "ctx+cnn-dcsi+msee") is default_model("cnn")
    assert crossval._fold_patches(None, 1, "ctx+svm-dcsi+canny") is default_model("svm")
    assert crossval._fold_patches(None, 1, "ctx+bnd+canny") is None
