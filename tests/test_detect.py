"""skyline.detect() and the `skyline detect` command."""

import json

import cv2
import numpy as np
import pandas as pd
import pytest
import torch
from test_dcsi import keypoints, scene

from skyline.cli import main
from skyline.data.metrics import mean_abs_error
from skyline.detection import (
    METHODS,
    PROBE_POINTS,
    THESIS_METHODS,
    DetectParams,
    default_model,
    detect,
    model_card,
    parse_method,
    probe_image,
)
from skyline.edgeless import cnn, dcsi
from skyline.edgeless.patches import extract_patches

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def models():
    img, gt = scene(10)
    pts, labels = keypoints(gt, img.shape[0], n_neg=200)
    x = extract_patches(img, pts)
    return {
        "svm": dcsi.train_svm(x, labels),
        "cnn": cnn.train(x, labels, epochs=25, seed=0, threads=1).model,
    }


@pytest.mark.parametrize("method", THESIS_METHODS)
def test_every_method_detects_constructed_skyline(models, method):
    img, gt = scene(11)
    params = DetectParams(score_norm="sigmoid" if method.startswith("cnn") else "minmax", m=10)
    det = detect(img, method, params, model=models[parse_method(method)[0]])
    assert det.method == method
    assert det.rows.shape == (img.shape[1],) and det.rows.dtype == np.float32
    assert mean_abs_error(det.rows, gt) <= 1.0
    assert det.seconds > 0 and np.isfinite(det.cost_mean) and det.cost_std >= 0
    assert (det.start_col, det.end_col) == (0, img.shape[1] - 1)


def test_parse_method():
    assert parse_method("svm-dcsi+canny") == ("svm", "dcsi", "canny")
    assert parse_method("cnn-mdcsi") == ("cnn", "mdcsi", None)
    with pytest.raises(ValueError, match="unknown method"):
        parse_method("svm-canny")


def test_wrong_model_for_method(models):
    with pytest.raises(ValueError, match="needs a cnn model"):
        detect(scene(1)[0], method="cnn-dcsi", model=models["svm"])


def test_shipped_model_reproduces_recorded_scores():
    card = model_card()
    assert card["parameters"]["method"] in METHODS
    for kind, entry in card["models"].items():
        model = default_model(kind)
        raw = dcsi.decision_values(probe_image(), model)
        got = [raw[r, c] for r, c in PROBE_POINTS]
        np.testing.assert_allclose(got, entry["probe_raw_scores"], atol=1e-5, rtol=0)
        assert entry["training"]["train_dataset"]
        assert entry["training"]["n_keypoints"] > 0


def test_cli_on_real_photo(shared_data, tmp_path):
    photo = shared_data / "web-dev10" / "images" / "R_GImag0001.png"
    out = tmp_path / "res.parquet"
    assert (
        main(
            ["detect", str(photo), "--out", str(out), "--overlay", str(tmp_path / "ov"), "--quiet"]
        )
        == 0
    )
    df = pd.read_parquet(out)
    assert len(df) == 1 and df["image_id"][0] == "R_GImag0001" and df["verdict"][0] == "horizon"
    assert len(df["rows"][0]) == df["width"][0] == 1388
    assert (tmp_path / "ov" / "R_GImag0001_skyline.png").is_file()
    # the truth of this photo: topmost pixel where the red-line copy differs
    from skyline.data.image import load_image
    from skyline.data.thesis_gt import red_line_rows

    gt, _ = red_line_rows(
        load_image(photo),
        load_image(shared_data / "web-dev10" / "ground_truth" / "GT_GoogleImage001_Edge.png"),
    )
    assert mean_abs_error(np.asarray(df["rows"][0], np.float32), gt) < 10


def test_cli_names_unreadable_files(tmp_path, capsys):
    img, _ = scene(11)
    good = tmp_path / "good.png"
    cv2.imwrite(str(good), img)
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"\x89PNG not really")
    missing = tmp_path / "missing.jpg"
    out = tmp_path / "res.json"
    status = main(
        [
            "detect",
            str(good),
            str(bad),
            str(missing),
            "--out",
            str(out),
            "--quiet",
            "--method",
            "svm-mdcsi",
        ]
    )
    assert status != 0
    err = capsys.readouterr().err
    assert "broken.png" in err and "missing.jpg" in err and "good.png" not in err
    rows = json.loads(out.read_text())
    assert [r["image_id"] for r in rows] == ["good"]
    assert len(rows[0]["rows"]) == img.shape[1]
    csv = tmp_path / "res.csv"
    assert main(["detect", str(good), "--out", str(csv), "--quiet"]) == 0
    assert len(json.loads(pd.read_csv(csv)["rows"][0])) == img.shape[1]
    assert main(["detect", str(good), "--out", str(tmp_path / "x.txt"), "--quiet"]) == 2


def test_any_layout_and_depth_gives_the_same_skyline(models):
    img, gt = scene(11)
    base = detect(img, method="svm-dcsi+canny", model=models["svm"])
    rgb = np.repeat(img[..., None], 3, axis=2)
    rgba = np.concatenate([rgb, np.full(img.shape + (1,), 255, np.uint8)], axis=2)
    deep = rgb.astype(np.uint16) * 257  # 16-bit with the same grey levels
    for variant in (rgb, rgba, deep):
        det = detect(variant, method="svm-dcsi+canny", model=models["svm"])
        np.testing.assert_allclose(det.rows, base.rows, atol=1.0)
    assert mean_abs_error(base.rows, gt) <= 1.0


def clean_scene(h=100, w=260):
    """A bigger analogue of :func:`probe_image`: bright sky over a ridge over textured ground."""
    r, c = np.mgrid[0:h, 0:w].astype(np.float64)
    ridge = 0.45 * h + h / 8 * np.sin(c / (w / 9.0))
    sky = 0.8 + 0.05 * np.cos(c / 5.0) - 0.08 * r / h
    ground = 0.35 + 0.1 * np.sin(1.3 * c + 0.7 * r) * np.cos(0.9 * r)
    return (255 * np.where(r >= ridge, ground, sky)).astype(np.uint8), ridge[0]


def test_shipped_verifiers_match_the_shipped_model():
    from skyline.detection import VERIFIERS, shipped_verifiers

    card = model_card()
    verifiers, meta = shipped_verifiers()
    default = card["parameters"]["method"]
    assert VERIFIERS.is_file() and VERIFIERS.stat().st_size < 100_000
    assert {default, "svm-dcsi+canny"} <= set(verifiers) == set(card["verifiers"]["methods"])
    for clf in verifiers.values():
        assert clf.classes == ("faulty", "good", "no_horizon") and clf.features == (
            "cost_mean",
            "cost_std",
        )
    assert card["verifiers"]["good_error_px"] == 5.0 and card["verifiers"]["nohorizon_datasets"]
    assert card["verifiers"]["per_method"][default]["n_good"] > 0
    with np.load(VERIFIERS, allow_pickle=False) as z:  # plain arrays only
        assert all(z[k].dtype != object for k in z.files)


def test_shipped_detect_on_a_clean_skyline_is_a_confident_horizon():
    img, ridge = clean_scene()
    det = detect(img)
    assert det.verdict == "horizon" and det.confidence > 0.9
    assert (det.start_col, det.end_col) == (0, img.shape[1] - 1)
    assert mean_abs_error(det.rows, ridge) <= 2.0


@pytest.mark.parametrize("kind", ["featureless", "all_ground"])
def test_shipped_detect_rejects_images_without_a_horizon(kind):
    img, _ = clean_scene()
    if kind == "featureless":
        img = np.full_like(img, 128)
    else:
        r, c = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
        img = (255 * (0.35 + 0.1 * np.sin(1.3 * c + 0.7 * r) * np.cos(0.9 * r))).astype(np.uint8)
    for method in ("default", "svm-dcsi+canny"):
        det = detect(img, method=method)
        assert det.verdict in ("no_horizon", "unreliable") and det.confidence < 0.5, (method, det)
        if det.verdict == "no_horizon":
            assert np.isnan(det.rows).all() and (det.start_col, det.end_col) == (-1, -1)


def test_unverified_results_have_nan_confidence(models):
    img, _ = scene(11)
    det = detect(img, method="svm-dcsi+canny", model=models["svm"])  # not the shipped model
    assert np.isnan(det.confidence) and det.verdict == "horizon"
    shipped = detect(img, method="svm-dcsi+canny", verifier=None)
    assert np.isnan(shipped.confidence) and shipped.verdict == "horizon"


def test_cli_writes_confidence_verdict_and_extent(tmp_path, capsys):
    img, _ = clean_scene()
    good = tmp_path / "clean.png"
    cv2.imwrite(str(good), img)
    flat = tmp_path / "flat.png"
    cv2.imwrite(str(flat), np.full_like(img, 128))
    assert main(["detect", str(good), str(flat), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "clean.png: horizon (confidence" in out and "flat.png: no_horizon" in out
    for suffix in (".parquet", ".csv", ".json"):
        path = tmp_path / f"res{suffix}"
        assert main(["detect", str(good), str(flat), "--out", str(path), "--quiet"]) == 0
        df = (
            pd.read_parquet(path)
            if suffix == ".parquet"
            else pd.read_csv(path)
            if suffix == ".csv"
            else pd.DataFrame(json.loads(path.read_text()))
        )
        assert {"confidence", "verdict", "start_col", "end_col"} <= set(df.columns)
        assert list(df["verdict"]) == ["horizon", "no_horizon"]
        assert df["confidence"][0] > 0.9 and df["confidence"][1] == 0
        assert list(df["start_col"]) == [0, -1] and list(df["end_col"]) == [img.shape[1] - 1, -1]


def test_package_level_detect_is_callable_in_any_import_order():
    import importlib

    import skyline
    import skyline.cli.detect  # imports the submodule first

    importlib.reload(skyline)
    img = probe_image()
    a = skyline.detect(img, method="svm-dcsi")
    b = detect(img, method="svm-dcsi")
    np.testing.assert_array_equal(a.rows, b.rows)
    assert skyline.detect is detect and skyline.DetectParams is DetectParams
    assert skyline.detection.METHODS == METHODS


def test_detect_params_are_one_frozen_value():
    import dataclasses
    import math

    params = DetectParams(m=75)
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.m = 10
    assert (
        params.overrides_cost() and not DetectParams(partial=False, threshold=0.9).overrides_cost()
    )
    assert DetectParams.from_context({"weight": 0.25, "evidence_nats": None}) == DetectParams(
        ctx_weight=0.25, evidence_nats=math.inf
    )
    # a null basin_nats switches the basins off instead of taking the card's value
    assert DetectParams.from_context({"basin_nats": None}).basin_nats == 0.0
    assert DetectParams.from_context({"basin_nats": 8}).basin_nats == 8
    with pytest.raises(ValueError, match="wieght"):
        DetectParams.from_context({"wieght": 0.25})
    with pytest.raises(ValueError, match="max_work_pixels"):
        DetectParams(max_work_pixels=10)
    with pytest.raises(TypeError, match="DetectParams"):
        detect(probe_image(), "svm-dcsi", {"m": 10})


def test_one_table_names_the_context_parameters_everywhere(repo_root):
    """The table's keys are the context card's and the config's, its fields DetectParams's,
    and the workflow reads the config through it."""
    from dataclasses import fields

    from skyline.config import read_yaml
    from skyline.detection import (
        CONTEXT_PARAMETERS,
        THESIS_PARAMETERS,
        ResolvedParams,
        context_card,
        context_config,
    )

    keys = [p.key for p in CONTEXT_PARAMETERS]
    own = {f.name for f in fields(DetectParams)}
    assert (
        len(set(keys)) == len(keys)
        and {p.field for p in CONTEXT_PARAMETERS + THESIS_PARAMETERS} <= own
    )
    assert set(DetectParams.COST_FIELDS) == {p.field for p in THESIS_PARAMETERS}
    assert own <= {f.name for f in fields(ResolvedParams)}
    if context_card():
        assert set(context_card()["parameters"]) == set(keys)
    section = read_yaml(repo_root / "config.yaml")["context"]
    from_config = context_config(section)
    assert list(from_config) == [p.key for p in CONTEXT_PARAMETERS if p.config is not None]
    assert (
        "work_width" not in from_config
        and from_config["clahe_clip"] == section["patches"]["clahe_clip"]
    )
    assert all(from_config[k] == section[k] for k in from_config if k != "clahe_clip")
    assert 'context_config(config["context"])' in (repo_root / "rules" / "common.smk").read_text()


def test_params_resolve_once_into_a_complete_value():
    import dataclasses
    import math

    from skyline.detection import ResolvedParams, shipped_parameters, verifier_threshold

    card = shipped_parameters()
    may_be_none = {"confident", "max_work_pixels", "classifier", "score_map", "fusion"}
    for method in (
        "default",
        "svm-dcsi+canny",
        "cnn-mdcsi+gr",
        "ctx+cnn-dcsi+msee",
        "ctx+bnd+msee",
    ):
        r = DetectParams().resolve(method)
        assert isinstance(r, ResolvedParams) and r.method in METHODS
        assert all(
            getattr(r, f.name) is not None
            for f in dataclasses.fields(r)
            if f.name not in may_be_none
        )
        with pytest.raises(dataclasses.FrozenInstanceError):
            r.m = 3
    assert DetectParams().resolve().method == card["method"]
    # the value set wins, then the card, then the fallback of a card without it
    r = DetectParams(ctx_weight=0.3, m=10).resolve("ctx+cnn-dcsi+msee")
    assert (r.ctx_weight, r.m, r.context, r.base, r.classifier, r.fusion) == (
        0.3,
        10,
        True,
        "cnn-dcsi+msee",
        "cnn",
        "msee",
    )
    if "context" in card:
        assert (
            r.ctx_tau == card["context"]["tau"]
            and r.ctx_work_width == card["context"]["work_width"]
        )
    old = DetectParams().resolve("ctx+svm-dcsi", {"method": "svm-dcsi"})
    assert (old.ctx_weight, old.ctx_tau, old.ctx_margin, old.ctx_work_width, old.threshold) == (
        1.0,
        4.0,
        0.0,
        256,
        0.5,
    )
    assert (old.evidence_nats, old.basin_nats, old.confident, old.ctx_clahe_clip) == (
        math.inf,
        0.0,
        None,
        0.0,
    )
    assert (old.m, old.c, old.delta, old.score_norm, old.ctx_flip, old.ctx_intra_stage) == (
        75,
        0.0,
        1,
        "minmax",
        False,
        False,
    )
    # a network of one's own runs at its width unless ctx_work_width says otherwise
    assert DetectParams().resolve("ctx+svm-dcsi", net_width=200).ctx_work_width == 200
    assert (
        DetectParams(ctx_work_width=300).resolve("ctx+svm-dcsi", net_width=200).ctx_work_width
        == 300
    )
    # a thesis method's threshold is the shipped verifiers' (read only when it is verified)
    assert DetectParams().resolve("svm-dcsi").threshold == verifier_threshold()
    assert math.isnan(DetectParams().resolve("svm-dcsi", verified=False).threshold)
    assert DetectParams(threshold=0.7).resolve("svm-dcsi", verified=False).threshold == 0.7
    # score_norm by classifier
    by_kind = DetectParams(score_norm={"svm": "sigmoid"})
    assert (by_kind.resolve("svm-dcsi").score_norm, by_kind.resolve("cnn-dcsi").score_norm) == (
        "sigmoid",
        "minmax",
    )
    with pytest.raises(ValueError, match="unknown method"):
        DetectParams().resolve("svm-foo")


def test_shipped_files_are_where_the_cards_say():
    from skyline.detection import MODELS_DIR, shipped_files

    files = shipped_files()
    assert {"model_card", "verifiers", "svm", "cnn"} <= set(files)
    assert all(path.parent == MODELS_DIR and path.is_file() for path in files.values())


def test_a_cost_override_drops_the_shipped_verifier():
    img, _ = clean_scene()
    shipped = detect(img, method="svm-dcsi+canny")
    same_values = detect(
        img, "svm-dcsi+canny", DetectParams(boost=model_card()["parameters"]["boost"])
    )
    assert np.isfinite(shipped.confidence) and np.isnan(same_values.confidence)
    np.testing.assert_array_equal(
        same_values.rows[np.isfinite(shipped.rows)], shipped.rows[np.isfinite(shipped.rows)]
    )


def test_a_large_photo_is_detected_at_the_bounded_working_size():
    from skyline.detection import working_shape

    small, ridge = clean_scene(100, 260)
    # 4x4 blocks of each pixel: area averaging takes the working image back to `small` exactly
    large = np.repeat(np.repeat(small, 4, axis=0), 4, axis=1)
    assert working_shape(large.shape, 100 * 260) == (100, 260)
    assert working_shape(large.shape, None) == working_shape(large.shape, 10**7) == (400, 1040)
    ref = detect(small)
    assert (ref.start_col, ref.end_col) == (0, 259) and ref.verdict == "horizon"
    det = detect(large, params=DetectParams(max_work_pixels=100 * 260))
    assert det.rows.shape == (1040,) and det.rows.dtype == np.float32
    assert (det.start_col, det.end_col, det.verdict) == (0, 1039, ref.verdict)
    assert det.cost_mean == ref.cost_mean
    # each photo column takes the working path at its centre, rows pixel centre to centre
    x = np.arange(1040)
    expected = (np.interp((x + 0.5) / 4 - 0.5, np.arange(260), ref.rows) + 0.5) * 4 - 0.5
    np.testing.assert_allclose(det.rows, expected, atol=1e-3)
    truth = 4 * np.interp((x + 0.5) / 4 - 0.5, np.arange(260), ridge) + 1.5
    assert mean_abs_error(det.rows, truth) <= 4 * mean_abs_error(ref.rows, ridge) + 2.0
    own = detect(large, params=DetectParams(max_work_pixels=None))  # at the photo's own size
    assert mean_abs_error(det.rows, own.rows) <= 4.0
    with pytest.raises(ValueError, match="max_work_pixels"):
        detect(
            large, "svm-dcsi", DetectParams(max_work_pixels=100 * 260), score=np.zeros(large.shape)
        )


def test_cli_max_work_pixels(tmp_path, capsys):
    small, _ = clean_scene(100, 260)
    large = np.repeat(np.repeat(small, 4, axis=0), 4, axis=1)
    photo = tmp_path / "large.png"
    cv2.imwrite(str(photo), large)
    out = tmp_path / "res.parquet"
    assert (
        main(["detect", str(photo), "--out", str(out), "--quiet", "--max-work-pixels", "26000"])
        == 0
    )
    rows = pd.read_parquet(out)["rows"][0]
    lib = detect(large, params=DetectParams(max_work_pixels=26000))
    np.testing.assert_array_equal(np.asarray(rows, np.float32), lib.rows)
    with pytest.raises(SystemExit) as exc:
        main(["detect", str(photo), "--max-work-pixels", "12"])
    assert exc.value.code == 2 and "--max-work-pixels" in capsys.readouterr().err
