"""Table and figure builders of skyline.experiments.report on constructed inputs with known
answers.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from skyline.data.io import read_table, read_table_meta
from skyline.experiments import thesis
from skyline.experiments.report import Table, accuracy, edges
from skyline.experiments.report import partial as report_partial


def test_table_4_1_reduction_beside_the_thesis():
    stats = {
        "basalt": pd.DataFrame(
            {"n_canny": [100, 200, 0], "n_canny_first": [400, 400, 10], "n_msee": [50, 50, 5]}
        ),
        "alps5": pd.DataFrame({"n_canny": [10], "n_canny_first": [20], "n_msee": [10]}),
    }
    table, speed = edges.table_4_1(stats, {"basalt": [0.1, 0.3, 0.2], "alps5": [1.0]})
    df = table.df.set_index("dataset")
    # (100-50)/100 = 50 %, (200-50)/200 = 75 %; the image without Canny edges is left out
    assert df.loc["basalt", "reduction_pct"] == pytest.approx(62.5)
    assert df.loc["basalt", "reduction_vs_sweep_first_pct"] == pytest.approx(
        (87.5 + 87.5 + 50.0) / 3
    )
    assert df.loc["basalt", "reduction_pct_thesis"] == thesis.TABLE_4_1["basalt"]
    assert (
        np.isnan(df.loc["alps5", "reduction_pct_thesis"])
        and df.loc["alps5", "reduction_pct"] == 0.0
    )
    assert list(speed.df["msee_ms_mean"]) == pytest.approx([200.0, 1000.0])
    assert table.thesis_section == "Table 4.1 (4.2.1)"


def test_table_4_2_fold_statistics():
    res = pd.DataFrame(
        {
            "feature": ["sift", "sift", "new", "new"],
            "fn_pct": [1.0, 3.0, 2.0, 2.0],
            "fp_pct": [10.0, 20.0, 0.0, 4.0],
        }
    )
    t = edges.table_4_2(res, ["sift", "new"], {"sift": 128, "new": 7}, notes="two folds").df
    assert list(t["feature"]) == ["SIFT", "new"] and list(t["dimension"]) == [128, 7]
    assert t.loc[0, "fn_mean"] == 2.0 and t.loc[0, "fn_std"] == pytest.approx(np.sqrt(2.0))
    assert t.loc[1, "fp_std"] == pytest.approx(np.sqrt(8.0))
    assert t.loc[0, "fp_mean_thesis"] == thesis.TABLE_4_2["sift"][2] and np.isnan(
        t.loc[1, "fn_mean_thesis"]
    )
    fig = edges.figure_4_1(t)
    assert len(fig.axes[0].patches) == 4 * len(t)
    plt.close(fig)


def test_table_4_3_columns_and_thesis_values():
    errors = {
        ("basalt", "lie"): [1.0, 3.0, np.nan],
        ("basalt", "gr"): [2.0, 2.0, np.nan],
        ("alps-5", "lie"): [4.0, 6.0],
        ("alps-5", "gr"): [0.0, 1.0],
    }
    table = edges.table_4_3(errors, {"basalt": 1}, ["basalt", "alps-5"], ["lie", "gr"], "sift-hog")
    df = table.df
    assert list(df.columns) == [
        "nodal_cost",
        "basalt_mean",
        "basalt_mean_thesis",
        "basalt_std",
        "basalt_std_thesis",
        "alps_5_mean",
        "alps_5_std",
    ]
    assert list(df["nodal_cost"]) == ["Lie et al. [3]", "G_r"]
    assert df.loc[0, "basalt_mean"] == 2.0 and df.loc[0, "basalt_std"] == pytest.approx(
        np.sqrt(2.0)
    )
    assert df.loc[1, "basalt_mean_thesis"] == thesis.TABLE_4_3["gr"][0]
    assert df.loc[0, "alps_5_mean"] == 5.0
    assert "basalt 3 (1 without overlap)" in table.notes and "basalt 1." in table.notes
    label = edges.table_4_3(
        {("web", "cls_edges"): [1.0]}, {}, ["web"], ["cls_edges"], "sift-hog"
    ).df
    assert label.loc[0, "nodal_cost"] == "SIFT+HOG Edges"
    assert label.loc[0, "web_std_thesis"] == thesis.TABLE_4_3["cls_edges"][3]


def test_error_table_drops_missing_paths_and_reads_the_thesis():
    errors = {
        ("basalt", "svm-mdcsi"): np.array([1.0, 3.0, np.inf, np.nan]),
        ("web", "svm-mdcsi"): np.array([]),
        ("alps5", "svm-mdcsi"): np.array([2.0]),
    }
    t = accuracy.error_table(
        "table_4_4", errors, {"SVM-mDCSI": "svm-mdcsi"}, ["basalt", "web", "alps5"]
    )
    row = t.df.iloc[0]
    assert row["basalt_mu"] == 2.0 and row["basalt_sigma"] == 1.0 and row["basalt_n"] == 2
    assert np.isnan(row["web_mu"]) and row["web_n"] == 0
    assert row["basalt_mu_thesis"] == thesis.TABLES_4_4_TO_4_6["table_4_4"]["SVM-mDCSI"][0]
    assert row["web_sigma_thesis"] == thesis.TABLES_4_4_TO_4_6["table_4_4"]["SVM-mDCSI"][3]
    assert "alps5_mu_thesis" not in t.df.columns and t.thesis_section == "4.3.1"
    ours = accuracy.error_table(
        "table_4_6", {("web", "x"): [1.0]}, {"not in the thesis": "x"}, ["web"]
    ).df
    assert np.isnan(ours.loc[0, "web_mu_thesis"])


def test_figure_4_12_shares():
    err = np.array([0.5, 0.9, 2.0, 7.0, np.nan])  # a NaN (no path) counts as a failure
    fig, table = accuracy.figure_4_12(err, "alps", "svm-dcsi+canny")
    v = dict(zip(table.df["measure"], table.df["value"]))
    assert v == {"share_subpixel_pct": 40.0, "share_below_5px_pct": 60.0, "images": 5.0}
    assert list(table.df["value_thesis"]) == [45.0, 67.0, 203.0]
    heights = [p.get_height() for p in fig.axes[0].patches]
    assert heights[0] == 50.0 and sum(heights) == pytest.approx(
        100.0
    )  # 2 of the 4 finite errors < 1 px
    plt.close(fig)


def _ev(found, error, overlap=1.0):
    return pd.DataFrame(
        {
            "found": found,
            "error": error,
            "overlap": overlap,
            "start_error": [0.0] * len(found),
            "end_error": [2.0] * len(found),
        }
    )


def test_table_5_2_found_share_beside_the_thesis():
    t = report_partial.table_5_2(
        _ev([True, False, True, True], [1.0, 9.0, 1.0, 1.0]),
        _ev([False, False], [20.0, np.nan]),
        0.5,
        5.0,
        4,
        3,
        0.5,
        "peak",
    )
    first, full = t.df.iloc[0], t.df.iloc[1]
    assert first["found"] == 3 and first["found_pct"] == 75.0 and first["error_px_mean"] == 3.0
    assert first["found_thesis"] == 35 and first["found_pct_thesis"] == 87.5
    assert full["found"] == 0 and np.isnan(full["found_thesis"]) and full["error_px_mean"] == 20.0
    assert "IoU >= 0.5" in t.notes and "m = 4" in t.notes


def test_figure_picks_spread_over_the_widths():
    paths = pd.DataFrame(
        {
            "image_id": list("abcde"),
            "gt_start_col": [0, 0, 0, 0, 0],
            "gt_end_col": [50, 10, 40, 20, 30],
        }
    )
    assert report_partial.figure_picks(paths, 3) == ["b", "e", "a"]
    assert report_partial.figure_picks(paths, 0) == []
    assert report_partial.figure_picks(paths, 9) == list("bdeca")


def test_partial_figures_draw_found_and_true_end_points():
    h, w = 40, 60
    score = np.zeros((h, w))
    score[20, 10:50] = 1.0
    path = pd.Series(
        {
            "image_id": "a",
            "gt_start_col": 10,
            "gt_end_col": 49,
            "start_col": 10,
            "end_col": 49,
            "rows": np.where((np.arange(w) >= 10) & (np.arange(w) < 50), 20.0, np.nan),
            "found": True,
            "error": 0.0,
        }
    )
    fig = report_partial.figure_5_3(score, path, "a", 4, 0.0, 3, 0.5, 0.25, "peak")
    assert len(fig.axes) == 6 and len(fig.axes[5].lines) == 4  # two found, two true end points
    plt.close(fig)
    assert len(report_partial.figure_5_3(None, None, None, 4, 0.0, 3, 0.5, 0.25, "peak").axes) == 0
    fig = report_partial.figure_5_4(
        {"a": np.zeros((h, w, 3), np.uint8)},
        {"a": score},
        pd.DataFrame([path]).set_index("image_id"),
        "partial",
        4,
        0.0,
    )
    assert len(fig.axes) == 4 and "found" in fig.axes[3].get_title()
    plt.close("all")


def test_table_writes_its_metadata(tmp_path):
    Table(pd.DataFrame({"a": [1.0]}), "a title", "4.2", "a note").write(tmp_path / "t.parquet")
    assert read_table_meta(tmp_path / "t.parquet") == {
        "title": "a title",
        "thesis_section": "4.2",
        "notes": "a note",
    }
    assert read_table(tmp_path / "t.parquet")["a"].tolist() == [1.0]


def _separable_paths(seed=0):
    rng = np.random.default_rng(seed)
    good = np.r_[np.ones(30, bool), np.zeros(30, bool)]
    paths = pd.DataFrame(
        {
            "image_id": [f"i{k}" for k in range(60)],
            "cost_mean": np.where(good, 0.2, 0.8) + rng.normal(0, 0.03, 60),
            "cost_std": np.where(good, 0.1, 0.4) + rng.normal(0, 0.02, 60),
        }
    )
    return paths, good


def test_verification_rates_count_the_known_misclassified_paths():
    from skyline.confidence import verify
    from skyline.experiments.report import confidence

    paths, good = _separable_paths()
    clfs = verify.fit_verifiers(paths, good)
    # 10 test paths: 4 good ones of which 1 lies among the faulty and 1 has no path (both
    # rejected), 6 faulty ones of which 2 lie among the good (accepted)
    test = pd.DataFrame(
        {
            "cost_mean": [0.2, 0.21, 0.8, np.nan, 0.8, 0.81, 0.79, 0.8, 0.2, 0.19],
            "cost_std": [0.1, 0.1, 0.4, np.nan, 0.4, 0.41, 0.4, 0.39, 0.1, 0.11],
        }
    )
    tgood = np.r_[np.ones(4, bool), np.zeros(6, bool)]
    t = confidence.verification_rates(clfs, test, tgood)
    assert list(t["name"]) == ["1d_mean", "1d_std", "2d_mean_std"]
    np.testing.assert_allclose(t["TP"], 50.0)
    np.testing.assert_allclose(t["FN"], 50.0)
    np.testing.assert_allclose(t["TN"], 400 / 6)
    np.testing.assert_allclose(t["FP"], 200 / 6)
    np.testing.assert_allclose(t["accuracy"], 60.0)
    assert (t["n_good"] == 4).all() and (t["n_faulty"] == 6).all()
    assert t.loc[1, "TP_thesis"] == thesis.TABLE_4_7["1d_std"]["TP"]
    assert t.loc[0, "classifier"] == verify.LABELS["1d_mean"]
    # a verifier that could not be trained: NaN rates, its class counts kept
    u = confidence.verification_rates({k: v for k, v in clfs.items() if k != "1d_std"}, test, tgood)
    assert list(u["name"]) == ["1d_mean", "1d_std", "2d_mean_std"]
    assert u.loc[1, ["TP", "TN", "FP", "FN", "accuracy"]].isna().all() and u.loc[1, "n_good"] == 4
    assert u.loc[2, "TP"] == 50.0


def test_rejection_rates_known_shares():
    from skyline.confidence import verify
    from skyline.experiments.report import confidence

    paths, good = _separable_paths()
    clfs = verify.fit_verifiers(paths, good)
    # 5 paths without a horizon, 4 look faulty (rejected), 1 looks good
    nohorizon = pd.DataFrame(
        {"cost_mean": [0.8, 0.82, 0.79, 0.8, 0.2], "cost_std": [0.4, 0.41, 0.4, 0.39, 0.1]}
    )
    # 4 reference paths: 2 good-looking (one labelled good), 2 faulty-looking (one labelled good)
    reference = pd.DataFrame(
        {"cost_mean": [0.2, 0.21, 0.8, 0.81], "cost_std": [0.1, 0.1, 0.4, 0.4]}
    )
    ref_good = np.array([True, False, True, False])
    r = confidence.rejection_rates(clfs, nohorizon, reference, ref_good)
    np.testing.assert_allclose(r["no_horizon_rejected_pct"], 80.0)
    np.testing.assert_allclose(r["horizon_rejected_pct"], 50.0)
    np.testing.assert_allclose(r["good_horizon_rejected_pct"], 50.0)
    assert (
        (r["n_no_horizon"] == 5).all()
        and (r["n_horizon"] == 4).all()
        and (r["n_horizon_good"] == 2).all()
    )
    assert (r["no_horizon_rejected_pct_thesis"] == thesis.NO_HORIZON_5_1["rejected_pct"]).all()
    u = confidence.rejection_rates({}, nohorizon, reference, np.zeros(4, bool))
    assert (
        u[["no_horizon_rejected_pct", "horizon_rejected_pct", "good_horizon_rejected_pct"]]
        .isna()
        .all()
        .all()
    )


def test_table_4_7_and_verdicts_on_separable_classes():
    from skyline.confidence import verify
    from skyline.experiments.report import confidence

    paths, good = _separable_paths()
    clfs = verify.fit_verifiers(paths, good)
    t = confidence.table_4_7(
        clfs, paths, good, "svm-mdcsi", "web", "alps", 30, 30, 5.0, "equal", "full"
    )
    assert list(t.df.columns[2:5]) == ["method", "train_dataset", "test_dataset"]
    assert (t.df["TP"] == 100).all() and (t.df["TN"] == 100).all()
    assert (
        t.df.loc[t.df["name"] == "1d_std", "TN_thesis"].item() == thesis.TABLE_4_7["1d_std"]["TN"]
    )
    assert "(30 good, 30 faulty)" in t.notes and "NOT TRAINED" not in t.notes
    v = confidence.verdicts(clfs, paths, np.zeros(60), good)
    assert v["accept_2d_mean_std"].tolist() == good.tolist() and "confidence" not in paths.columns
    assert (v.loc[good, "confidence"] > 0.5).all() and (v.loc[~good, "confidence"] < 0.5).all()
    fig = confidence.figure_verification(
        clfs, paths, good, paths, good, "svm-mdcsi", "web", "alps", 5.0
    )
    assert len(fig.axes) == 2
    plt.close(fig)


def test_table_5_1_rejects_the_paths_without_a_horizon():
    from skyline.confidence import verify
    from skyline.experiments.report import confidence

    paths, good = _separable_paths()
    clfs = verify.fit_verifiers(paths, good)
    nohorizon = paths[~good].reset_index(drop=True)  # no-horizon paths look faulty
    reference = paths[good].reset_index(drop=True)
    t = confidence.table_5_1(
        clfs,
        nohorizon,
        reference,
        np.ones(30, bool),
        "svm-mdcsi",
        "nohorizon",
        "alps",
        "web",
        5.0,
        unfit_reason="x",
    )
    assert (t.df["no_horizon_rejected_pct"] == 100).all() and (
        t.df["horizon_rejected_pct"] == 0
    ).all()
    assert (t.df["no_horizon_rejected_pct_thesis"] == thesis.NO_HORIZON_5_1["rejected_pct"]).all()
    assert "all 40" in t.notes and t.notes.endswith("NOT TRAINED: x.")
    assert (
        confidence.evenly(list("abcdefg"), 3) == ["a", "d", "g"] and confidence.evenly([], 3) == []
    )
    img, s = np.zeros((20, 30, 3), np.uint8), np.full((20, 30), 0.5)
    nohorizon["rows"] = [np.full(30, 10.0, np.float32)] * len(nohorizon)
    fig = confidence.figure_5_2(
        clfs, nohorizon, {"i30": (img, s)}, "nohorizon", "svm-mdcsi", 4, 0.0
    )
    assert "rejected (faulty)" in fig.axes[3].get_title()
    plt.close(fig)
    fig = confidence.figure_5_1(
        clfs,
        reference,
        np.ones(30, bool),
        nohorizon,
        {"i0": (img, s)},
        {"i30": (img, s)},
        "nohorizon",
        "alps",
        4,
        0.0,
    )
    assert (
        len(fig.axes) == 7
        and fig.axes[0].get_title() == "alps/i0"
        and fig.axes[3].get_title() == "nohorizon/i30"
    )
    plt.close(fig)


def test_edge_figures_count_what_they_show():
    rgb = np.zeros((20, 30, 3), np.uint8)
    plain = np.zeros((20, 30), bool)
    plain[5, :] = plain[10, :10] = True  # 40 Canny edge pixels
    msee = np.zeros((20, 30), bool)
    msee[5, :] = True  # MSEE keeps the 30 of the skyline row
    fig = edges.figure_3_1(rgb, plain, msee, "a", 3)
    titles = [ax.get_title() for ax in fig.axes]
    assert (
        "40 edge pixels" in titles[1]
        and titles[2].endswith(": 10")
        and "30 (25.0 % fewer)" in titles[3]
    )
    plt.close(fig)
    kp = pd.DataFrame({"row": [5, 15, 16], "col": [1, 2, 3], "label": [True, False, False]})
    fig = edges.figure_3_3(rgb, kp, "a")
    assert "1 positive (red), 2 negative (blue)" in fig.axes[0].get_title()
    plt.close(fig)
    fig = edges.figure_3_6(rgb, msee, plain & msee, "a", "SIFT-HOG")
    assert fig.axes[2].get_title().endswith(": 30")
    plt.close(fig)
    fig = edges.figure_3_7(np.full((20, 30), 0.5), np.full((20, 30), 0.1), msee, 0.5)
    assert len(fig.axes) == 3 and fig.axes[2].images[0].get_array()[5, 0] == pytest.approx(0.3)
    plt.close(fig)


def test_lie_failures_pick_the_worst_finite():
    cands = [
        dict(err=1.0, above=0.0),
        dict(err=np.nan, above=5.0),
        dict(err=9.0, above=1.0),
        dict(err=4.0, above=2.0),
    ]
    assert [c["err"] for c in edges.lie_failures(cands, "err", 2)] == [9.0, 4.0]
    assert [c["above"] for c in edges.lie_failures(cands, "above", 1)] == [5.0]
    gt = np.full(30, 10.0)
    pick = dict(ds="web", image_id="a", gt=gt, lie=gt + 5, dcsi=None, err=5.0)
    fig = edges.figure_lie_failures([pick], [np.zeros((20, 30, 3), np.uint8)], "largest errors")
    assert (
        fig.axes[0].get_title() == "web/a: Lie et al.: 5.0 px" and len(fig.axes[1].lines) == 1
    )  # no DCSI path
    plt.close(fig)


def _solutions():
    rows = []
    for method in ("svm-dcsi", "oracle"):
        for k, err in enumerate([3.0, 1.0, 2.0, 9.0]):
            rows.append(
                dict(
                    method=method,
                    dataset="geoloc",
                    image_id=f"g{k}",
                    pixel_error=err,
                    max_err=err / 2,
                    rows=np.full(30, 10.0),
                    yaw_deg=1.0,
                    pitch_deg=2.0,
                    roll_deg=0.0,
                    yaw_err=0.1,
                    pitch_err=0.2,
                    roll_err=0.3,
                    fitness=0.5,
                    fitness_truth=0.6,
                    history_fitness=np.linspace(0.1, 0.5, 5 + k),
                    history_yaw=np.full(5 + k, 1.0),
                    history_pitch=np.full(5 + k, 2.0),
                    history_roll=np.zeros(5 + k),
                    true_yaw_deg=0.0,
                    true_pitch_deg=2.0,
                    true_roll_deg=0.0,
                )
            )
    return pd.DataFrame(rows)


def test_geoloc_figures():
    from skyline.experiments.report import geoloc as report_geoloc

    sol = _solutions()
    main = report_geoloc.thesis_solutions(sol, "svm")
    assert main["method"].unique().tolist() == ["svm-dcsi"] and main["image_id"].tolist() == [
        "g1",
        "g2",
        "g0",
        "g3",
    ]
    assert (
        report_geoloc.thesis_solutions(sol[sol["method"] == "oracle"], "svm")["method"].iloc[0]
        == "oracle"
    )
    assert report_geoloc.spread(4, 2).tolist() == [1, 2] and report_geoloc.spread(
        2, 5
    ).tolist() == [0, 1]
    truth = pd.Series({"height": 20, "width": 30, "gt_rows": np.full(30, 11.0)})
    picks = [main.iloc[i] for i in report_geoloc.spread(len(main), 2)]
    fig = report_geoloc.figure_7_2(picks, [truth] * 2, [np.zeros((20, 30))] * 2)
    assert fig.axes[1].get_title() == "g2: 2.00 px, max angle error 1.00 deg"
    rendered = fig.axes[0].images[0].get_array()
    assert (
        rendered[9, 0] == 1.0 and rendered[10, 0] == 0.35
    )  # ground from the rendered skyline down
    plt.close(fig)
    fig = report_geoloc.figure_7_5([main.iloc[3]], [truth], [np.zeros((20, 30, 3), np.uint8)])
    assert (
        fig.axes[0].get_title() == "g3 (query)"
        and "fitness 0.500 vs 0.600" in fig.axes[1].get_title()
    )
    plt.close(fig)
    fig = report_geoloc.figure_pso_convergence(sol)
    a1, a2 = fig.axes
    median = [ln for ln in a1.lines if ln.get_label() == "svm-dcsi"][0]
    assert len(median.get_xdata()) == 8  # histories padded to the longest
    # the best particle's largest angle error is the yaw's 1 degree throughout
    assert np.allclose(
        [ln for ln in a2.lines if ln.get_label().startswith("svm-dcsi")][0].get_ydata(), 1.0
    )
    plt.close(fig)


def _experiment_records():
    """Two data sets: eq. 7.1 on the DCSI (the thesis's rows) and the oracle band (ours)."""
    rows = []
    for ds, method, errs in (
        ("a", "svm-dcsi", [1.0, 3.0]),
        ("a", "oracle", [0.2, 0.4]),
        ("b", "svm-dcsi", [2.0, 2.0, 8.0]),
    ):
        for k, e in enumerate(errs):
            rows.append(
                dict(
                    dataset=ds,
                    method=method,
                    image_id=f"{ds}{method}{k}",
                    pixel_error=e,
                    render_floor_px=0.5,
                    yaw_err=e / 4,
                    pitch_err=e / 8,
                    roll_err=0.1,
                    max_err=e / 4,
                    prior_yaw_deg=359.0,
                    true_yaw_deg=1.0,
                    prior_pitch_deg=1.0,
                    true_pitch_deg=0.0,
                    prior_roll_deg=0.0,
                    true_roll_deg=0.0,
                    prior_max_err=2.0,
                    seconds=1.0,
                    seconds_panorama=0.5,
                    n_evaluations=100 * (k + 1),
                    fitness=0.7,
                    fitness_truth=0.6 if k == 0 else 0.8,
                )
            )
    return pd.DataFrame(rows)


def test_geoloc_tables_7_1_7_2_and_summary_beside_the_thesis():
    from skyline.experiments.report import geoloc as report_geoloc

    sol = _experiment_records()
    a = sol[sol["dataset"] == "a"]
    t1 = report_geoloc.table_7_1(a).set_index("method")
    assert t1.loc["svm-dcsi", "mean"] == 2.0 and t1.loc["svm-dcsi", "std"] == 1.0  # population std
    assert t1.loc["svm-dcsi", "mean_thesis"] == thesis.TABLE_7_1["mean"] == 10.27
    assert np.isnan(t1.loc["oracle", "mean_thesis"]) and t1.loc[
        "oracle", "median"
    ] == pytest.approx(0.3)
    assert t1.loc["oracle", "render_floor_px"] == 0.5 and t1.loc["oracle", "n_images"] == 2
    t2 = report_geoloc.table_7_2(a, (0.5, 1.0))
    assert list(t2["angle"]) == ["yaw", "pitch", "roll"] * 2
    yaw = t2.iloc[0]
    assert (yaw["thesis_angle"], yaw["mean_thesis"], yaw["std_thesis"]) == thesis.TABLE_7_2["yaw"]
    assert yaw["mean"] == 0.5 and yaw["within_0_5"] == 0.5 and yaw["within_1"] == 1.0
    assert yaw["prior_mean"] == pytest.approx(2.0)  # 359 vs 1 degree wraps to 2
    assert np.isnan(t2.iloc[3]["mean_thesis"]) and t2.iloc[4]["prior_mean"] == 1.0
    s = report_geoloc.summary_table(a, (0.5, 1.0)).set_index("method")
    assert s.loc["svm-dcsi", "all_within_0_5"] == 0.5 and s.loc["svm-dcsi", "all_within_1"] == 1.0
    assert (
        s.loc["oracle", "all_within_0_5"] == 1.0 and s.loc["svm-dcsi", "prior_all_within_1"] == 0.0
    )
    assert (
        s.loc["svm-dcsi", "seconds_per_image"] == 1.5
        and s.loc["svm-dcsi", "n_evaluations"] == 150.0
    )
    assert (
        s.loc["svm-dcsi", "search_reached_truth"] == 0.5
    )  # the second image's truth scores higher
    assert np.isnan(
        report_geoloc.summary_table(a.drop(columns="seconds_panorama"))["seconds_panorama"]
    ).all()
    assert report_geoloc.method_is_thesis("cnn-dcsi") and not report_geoloc.method_is_thesis(
        "svm-dcsi-contrast"
    )
    # every data set's tables, stacked with the data set first
    t1, t2, ts = report_geoloc.experiment_tables(sol, (0.5, 1.0))
    assert list(t1.columns[:2]) == ["dataset", "method"] and list(t1["dataset"]) == ["a", "a", "b"]
    assert t1.iloc[2]["mean"] == 4.0 and len(t2) == 9 and list(ts["n_images"]) == [2, 2, 3]
    pd.testing.assert_frame_equal(
        t1[t1["dataset"] == "b"].drop(columns="dataset").reset_index(drop=True),
        report_geoloc.table_7_1(sol[sol["dataset"] == "b"]),
    )


def test_ablation_table_per_score_and_variant():
    from skyline.experiments.report import geoloc as report_geoloc

    recs = pd.DataFrame(
        dict(
            method=["svm-dcsi"] * 4 + ["oracle"] * 2,
            variant=["thesis", "thesis", "restarts", "restarts", "thesis", "thesis"],
            max_err=[0.05, 2.0, 0.3, 0.8, 0.01, 0.02],
            reached=[True, False, True, True, True, True],
            n_evaluations=[100, 300, 500, 700, 100, 100],
            seconds=[1.0, 2.0, 3.0, 4.0, 0.5, 0.5],
        )
    )
    t = report_geoloc.ablation_table(recs, thresholds=(0.5, 1.0))
    assert list(zip(t["method"], t["variant"])) == [
        ("svm-dcsi", "thesis"),
        ("svm-dcsi", "restarts"),
        ("oracle", "thesis"),
    ]
    first = t.iloc[0]
    assert (first["all_within_0_5"], first["all_within_1"], first["all_within_0_1"]) == (
        0.5,
        0.5,
        0.5,
    )
    assert (
        first["search_reached_truth"] == 0.5
        and first["n_evaluations"] == 200.0
        and first["seconds_search"] == 1.5
    )
    assert (
        t.iloc[1]["all_within_0_5"] == 0.5
        and t.iloc[1]["all_within_1"] == 1.0
        and t.iloc[1]["all_within_0_1"] == 0.0
    )
    assert t.iloc[2]["n_images"] == 2 and t.iloc[2]["all_within_0_1"] == 1.0


def _real_records():
    """Three real photos of one data set: two with a reference, one rejected."""
    rows = []
    for k, (kept, px, err) in enumerate([(True, 2.0, 0.4), (True, 7.0, 1.5), (False, 3.0, np.nan)]):
        rec = dict(
            dataset="ch1",
            image_id=str(k),
            reference=kept,
            reason="" if kept else "no terrain in view",
            detected=k != 2,
            seconds_panorama=2.0,
        )
        for s in ("full", "window"):
            rec.update(
                {
                    f"{s}_truth_px": px,
                    f"{s}_yaw_err": err,
                    f"{s}_pitch_err": err / 2,
                    f"{s}_roll_err": 0.1 if kept else np.nan,
                    f"{s}_max_err": err,
                    f"{s}_seconds": 1.0,
                }
            )
        rows.append(rec)
    return pd.DataFrame(rows)


def test_real_tables_per_search_and_photo_subset():
    from skyline.experiments.report import geoloc as report_geoloc

    t1, t2, ts = report_geoloc.real_tables(_real_records(), thresholds=(0.5, 1.0, 2.0))
    # the dcsi search is absent from the records: no rows for it
    assert list(ts["search"]) == ["full", "window"] and set(t1["prior"]) == {
        "none (full circle)",
        "thesis window",
    }
    full = t1[t1["search"] == "full"].set_index("photos")
    assert full.loc["all photos", "n_images"] == 3 and full.loc["all photos", "mean"] == 4.0
    assert full.loc["reference photos", "mean"] == 4.5 and full.loc[
        "all photos", "within_6px"
    ] == pytest.approx(2 / 3)
    assert full.loc["all photos", "mean_thesis"] == thesis.TABLE_7_1["mean"]
    yaw = t2[(t2["search"] == "full") & (t2["angle"] == "yaw")].iloc[0]
    assert yaw["n_images"] == 2 and yaw["within_0_5"] == 0.5 and yaw["within_2"] == 1.0
    assert yaw["mean_thesis"] == thesis.TABLE_7_2["yaw"][1] and yaw["thesis_angle"] == "X-angle"
    s = ts.iloc[0]
    assert (s["n_images"], s["n_reference"], s["detected"], s["rejected: no terrain in view"]) == (
        3,
        2,
        2,
        1,
    )
    assert (
        s["median_truth_px"] == 3.0
        and s["all_angles_within_1"] == 0.5
        and s["seconds_per_image"] == 3.0
    )


def test_real_examples_and_their_figure():
    from skyline.experiments.report import geoloc as report_geoloc

    sol = pd.DataFrame(
        dict(
            image_id=list("abcd"),
            full_truth_px=[5.0, np.nan, 1.0, 3.0],
            full_yaw_deg=10.0,
            reference=[True, True, True, False],
            reason=["", "", "", "skyline unlike the DEM"],
            truth_rows=[np.full(30, 10.0)] * 4,
            detected_rows=[np.full(30, 11.0)] * 4,
            full_rows=[np.full(30, 12.0)] * 4,
        )
    )
    picks = report_geoloc.real_examples(sol, 2)
    assert list(picks["image_id"]) == ["c", "a"]  # best and worst, no failed search
    assert list(report_geoloc.real_examples(sol, 9)["image_id"]) == ["c", "d", "a"]
    fig = report_geoloc.figure_real_skylines(
        report_geoloc.real_examples(sol, 3), [np.zeros((20, 30, 3), np.uint8)] * 3
    )
    assert len(fig.axes) == 3 and fig.axes[0].get_title() == "c: 1.0 px to the truth, yaw 10.0 deg"
    assert fig.axes[1].get_title().endswith("(no reference: skyline unlike the DEM)")
    assert [ln.get_ydata()[0] for ln in fig.axes[0].lines] == [10.0, 11.0, 12.0]
    plt.close(fig)
    fig = report_geoloc.figure_real_skylines(report_geoloc.real_examples(sol, 0), [])
    assert len(fig.axes) == 1
    plt.close(fig)


def test_segmentation_tables_pair_our_methods_with_the_thesis_rows():
    from skyline.experiments.report.segment import segmentation_tables

    summary = pd.DataFrame(
        [
            dict(
                dataset="alps",
                method=m,
                postprocessing=pp,
                n_images=4,
                accuracy=0.9 + 0.01 * i,
                pd_mean=10.0,
                pd_std=2.0,
            )
            for i, m in enumerate(["dcsi", "fcn8s"])
            for pp in ("raw", "pp1", "pp2")
        ]
    )
    tables = segmentation_tables(summary, ["dcsi", "fcn8s"], "basalt", ["alps"])
    assert list(tables) == ["pp1", "pp2", "raw"]
    raw = tables["raw"].df
    ours = raw[raw["dataset"] == "alps"].set_index("method")
    assert ours.loc["dcsi", "thesis_approach"] == "Horizon-DCSI-CH1"
    assert ours.loc["fcn8s", "accuracy_thesis"] == thesis.TABLE_6["raw"]["FCN8s-Pascal-CH1"][0]
    assert ours.loc["fcn8s", "accuracy"] == pytest.approx(0.91)
    only = raw[raw["dataset"] == "(thesis only)"]
    assert len(only) == len(thesis.TABLE_6["raw"]) - 2 and only["accuracy"].isna().all()
    assert tables["pp2"].thesis_section == "6.3.6" and "'basalt' set" in tables["raw"].notes


def test_dcsi_figures():
    from skyline.experiments.report import dcsi as report_dcsi

    assert report_dcsi.evenly_spaced(10, 3).tolist() == [0, 4, 9] and report_dcsi.evenly_spaced(
        2, 5
    ).tolist() == [0, 1]
    ex = dict(
        dataset="web",
        image_id="a",
        rgb=np.zeros((20, 30, 3), np.uint8),
        svm=np.full((20, 30), 0.5),
        cnn=np.ones((20, 30)),
        rows=np.full(30, 10.0),
    )
    fig = report_dcsi.figure_3_9([ex, dict(ex, image_id="b")], 4, 0.0)
    assert (
        len(fig.axes) == 8
        and fig.axes[1].get_title() == "web/b"
        and fig.axes[2].get_ylabel() == "SVM-DCSI"
    )
    assert len(fig.axes[6].lines) == 1  # the skyline over the photo
    plt.close(fig)
    fig = report_dcsi.figure_4_2([ex])
    assert [ax.get_title() for ax in fig.axes] == ["test image", "SVM-DCSI", "CNN-DCSI"]
    assert fig.axes[2].images[0].get_array().max() == 1.0
    plt.close(fig)


def test_figure_4_11_panels():
    from skyline.experiments.report import dcsi as report_dcsi

    ex = dict(
        image_id="a",
        rgb=np.zeros((20, 30, 3), np.uint8),
        score=np.full((20, 30), 0.5),
        edges=np.eye(20, 30, dtype=bool),
        fused=np.full((20, 30), 1.5),
        rows=np.full(30, 10.0),
    )
    fig = report_dcsi.figure_4_11([ex], 1.0, "basalt")
    assert [ax.get_title() for ax in fig.axes][:2] == ["(a) query image", "(b) DCSI"]
    assert fig.axes[3].images[0].get_clim() == (0, 2.0) and len(fig.axes[4].lines) == 1
    assert "basalt, b = 1.0" in fig._suptitle.get_text()
    plt.close(fig)
