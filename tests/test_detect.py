"""skyline.detect() and the `skyline detect` command."""

import json

import cv2
import numpy as np
import pandas as pd
import pytest
import torch

from skyline import cnn, dcsi
from skyline.cli import main
from skyline.detect import (METHODS, PROBE_POINTS, default_model, detect, model_card,
                            parse_method, probe_image)
from skyline.metrics import mean_abs_error
from skyline.patches import extract_patches

from test_dcsi import keypoints, scene

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def models():
    img, gt = scene(10)
    pts, labels = keypoints(gt, img.shape[0], n_neg=200)
    x = extract_patches(img, pts)
    return {"svm": dcsi.train_svm(x, labels),
            "cnn": cnn.train(x, labels, epochs=25, seed=0, threads=1).model}


@pytest.mark.parametrize("method", METHODS)
def test_every_method_detects_constructed_skyline(models, method):
    img, gt = scene(11)
    det = detect(img, method=method, model=models[parse_method(method)[0]],
                 score_norm="sigmoid" if method.startswith("cnn") else "minmax", m=10)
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
    assert main(["detect", str(photo), "--out", str(out), "--overlay", str(tmp_path / "ov"),
                 "--quiet"]) == 0
    df = pd.read_parquet(out)
    assert len(df) == 1 and df["image_id"][0] == "R_GImag0001"
    assert len(df["rows"][0]) == df["width"][0] == 1388
    assert (tmp_path / "ov" / "R_GImag0001_skyline.png").is_file()
    # the truth of this photo: topmost pixel where the red-line copy differs
    from skyline.datasets.thesis_gt import red_line_rows
    from skyline.image import load_image

    gt, _ = red_line_rows(load_image(photo), load_image(shared_data / "web-dev10" / "ground_truth"
                                                         / "GT_GoogleImage001_Edge.png"))
    assert mean_abs_error(np.asarray(df["rows"][0], np.float32), gt) < 10


def test_cli_names_unreadable_files(tmp_path, capsys):
    img, _ = scene(11)
    good = tmp_path / "good.png"
    cv2.imwrite(str(good), img)
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"\x89PNG not really")
    missing = tmp_path / "missing.jpg"
    out = tmp_path / "res.json"
    status = main(["detect", str(good), str(bad), str(missing), "--out", str(out), "--quiet",
                   "--method", "svm-mdcsi"])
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
