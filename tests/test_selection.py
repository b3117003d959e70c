"""skyline.experiments.selection: the choice of the shipped `skyline detect` model."""

import numpy as np
import pandas as pd
import pytest
import torch
from test_dcsi import scene

from skyline.data.image import to_gray
from skyline.data.metrics import mean_abs_error
from skyline.detection import (
    PROBE_POINTS,
    default_model,
    probe_image,
    shipped_parameters,
    thesis_cost,
)
from skyline.dp import shortest_path
from skyline.edgeless import dcsi
from skyline.experiments import selection

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def shipped():
    p = shipped_parameters()
    # the context card's method may stand in for the thesis one: the candidates are thesis methods
    p["method"] = p.get("thesis_method", p["method"])
    return p, {("ship", "svm"): default_model("svm"), ("ship", "cnn"): default_model("cnn")}


def test_candidate_errors_are_the_errors_of_the_thesis_cost_paths(shipped):
    p, models = shipped
    img, gt = scene(11)
    gray = to_gray(img)
    methods = ["svm-dcsi", "svm-mdcsi+msee", "cnn-dcsi+canny", "cnn-mdcsi+gr"]
    got = selection.candidate_errors(gray, gt, models, methods, p, p)
    # every model with the methods of its classifier only, in the order of the models
    assert [(r["train_set"], r["method"]) for r in got] == [("ship", m) for m in methods]
    for r in got:
        kind = r["method"].split("-")[0]
        _, cost = thesis_cost(gray, r["method"], models["ship", kind], p)
        res = shortest_path(cost, delta=p["delta"], link_weight=p["link_weight"])
        assert r["error"] == pytest.approx(mean_abs_error(res.rows, gt), abs=1e-9)
        assert r["seconds"] > 0
    # a clean constructed skyline: every candidate finds it (the fused ones within a pixel)
    errors = {r["method"]: r["error"] for r in got}
    assert errors["svm-dcsi"] <= 5.0
    assert max(errors[m] for m in methods[1:]) <= 1.0


def test_selection_table_ranks_by_the_unweighted_mean_over_data_sets():
    rows = []
    # ds1 has 3 images, ds2 one: each data set counts once in the score
    for ts, method, e1, e2 in (
        ("a", "svm-dcsi", [1.0, 2.0, 3.0], 10.0),
        ("a", "cnn-dcsi", [4.0, 4.0, 4.0], 2.0),
        ("b", "svm-dcsi", [5.0, 5.0, 5.0], 1.0),
    ):
        for k, e in enumerate(e1):
            rows.append(
                dict(
                    train_set=ts,
                    method=method,
                    dataset="ds1",
                    image_id=f"x{k}",
                    error=e,
                    seconds=1.0,
                )
            )
        rows.append(
            dict(train_set=ts, method=method, dataset="ds2", image_id="y", error=e2, seconds=5.0)
        )
    t = selection.selection_table(pd.DataFrame(rows))
    # scores: a/svm (2 + 10) / 2 = 6, a/cnn (4 + 2) / 2 = 3, b/svm (5 + 1) / 2 = 3: tie broken by
    # train set
    assert list(zip(t["train_set"], t["method"])) == [
        ("a", "cnn-dcsi"),
        ("b", "svm-dcsi"),
        ("a", "svm-dcsi"),
    ]
    np.testing.assert_allclose(t["score"], [3.0, 3.0, 6.0])
    np.testing.assert_allclose(t["ds1_mean_error"], [4.0, 5.0, 2.0])
    np.testing.assert_allclose(t["ds2_mean_error"], [2.0, 1.0, 10.0])
    np.testing.assert_allclose(t["seconds"], 2.0)  # (3 x 1 + 5) / 4 per image
    with pytest.raises(ValueError, match="no selection images"):
        selection.selection_table(
            pd.DataFrame(columns=["train_set", "method", "dataset", "error", "seconds"])
        )


def test_shipped_card_records_the_winner_and_the_probe_scores(shipped):
    p, models = shipped
    model = models["ship", "svm"]
    entry = selection.model_entry(model, "svm_patches.npz", {"train_dataset": "x"})
    raw = dcsi.decision_values(probe_image(), model)
    assert entry["probe_raw_scores"] == [float(raw[r, c]) for r, c in PROBE_POINTS]
    assert entry["file"] == "svm_patches.npz" and entry["training"] == {"train_dataset": "x"}
    table = pd.DataFrame(
        {"train_set": ["b", "a"], "method": ["cnn-mdcsi+msee", "svm-dcsi"], "score": [1.5, 2.0]}
    )
    card = selection.shipped_card(table, {"svm": entry}, p, p, ("ch1",), "9.9")
    assert card["train_set"] == "b" and card["parameters"]["method"] == "cnn-mdcsi+msee"
    assert card["skyline_version"] == "9.9" and card["selection_datasets"] == ["ch1"]
    assert card["parameters"]["m"] == p["m"] and card["parameters"]["msee"] == p["msee"]
    assert card["selection"][1] == {"train_set": "a", "method": "svm-dcsi", "score": 2.0}
    assert card["models"] == {"svm": entry}


def test_verifier_paths_are_the_unverified_detections(shipped):
    from skyline.detection import detect

    p, models = shipped
    models = {"svm": models["ship", "svm"], "cnn": models["ship", "cnn"]}
    params = selection.card_params(p, None)
    assert (params.m, params.delta, params.link_weight, params.max_work_pixels) == (
        p["m"],
        p["delta"],
        p["link_weight"],
        None,
    )
    img, gt = scene(11)
    methods = ["svm-mdcsi+msee", "cnn-dcsi+canny", "cnn-dcsi"]
    recs = selection.verifier_paths(
        img, gt, methods, models, p, params, image_id="x", labels={"dataset": "d"}
    )
    assert [r["method"] for r in recs] == methods
    assert list(recs[0])[:2] == ["image_id", "method"] and list(recs[0])[-2:] == [
        "dataset",
        "error",
    ]
    for r in recs:
        # the DCSI and the edges shared between methods give the paths detect() finds alone
        det = detect(img, r["method"], params, model=models[r["method"][:3]], verifier=None)
        np.testing.assert_array_equal(r["rows"], det.rows)
        assert r["image_id"] == "x" and r["dataset"] == "d" and np.isnan(r["confidence"])
        assert r["error"] == pytest.approx(mean_abs_error(det.rows, gt)) and r["error"] <= 5.0
    # no horizon: no error
    recs = selection.verifier_paths(
        img, np.full(img.shape[1], np.nan), methods[:1], models, p, params
    )
    assert np.isnan(recs[0]["error"]) and recs[0]["image_id"] == ""
    assert np.isnan(selection.verifier_paths(img, None, methods[:1], models, p, params)[0]["error"])
