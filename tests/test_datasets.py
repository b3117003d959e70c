from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest

from skyline.data import assign_split, build_manifest
from skyline.data.geopose3k import parse_info
from skyline.data.io import read_manifest, write_manifest
from skyline.data.sky_mask import mask_rows
from skyline.data.thesis_gt import red_line_rows
from skyline.errors import BadInputError, ConfigError


def _write(path, rgb):
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))


def _thesis_set(root, n=3, h=30, w=40, gap_cols=(5, 6)):
    rng = np.random.default_rng(0)
    truths = []
    for i in range(1, n + 1):
        photo = rng.integers(0, 200, (h, w, 3), dtype=np.uint8)
        rows = (10 + 5 * np.sin(np.arange(w) / 6 + i)).round().astype(int)
        marked = photo.copy()
        for c, r in enumerate(rows):
            if c not in gap_cols:
                marked[r, c] = (255, 0, 0)
        _write(root / "images" / f"R_GImag{i:04d}.png", photo)
        _write(root / "ground_truth" / f"GT_GoogleImage{i:03d}_Edge.png", marked)
        truths.append(rows)
    return truths


def test_thesis_gt_adapter_interpolates_gaps(tmp_path):
    truths = _thesis_set(tmp_path)
    df, bad = build_manifest(dict(name="t", kind="thesis-gt", path=str(tmp_path)), tmp_path / "out")
    assert bad == [] and len(df) == 3
    rec = df.iloc[0]
    gt = rec["gt_rows"]
    drawn = np.ones(40, bool)
    drawn[[5, 6]] = False
    np.testing.assert_array_equal(gt[drawn], truths[0][drawn])
    # Interpolated linearly between the neighbouring drawn columns.
    expected = np.interp([5, 6], [4, 7], [truths[0][4], truths[0][7]])
    np.testing.assert_allclose(gt[[5, 6]], expected, atol=1e-5)
    assert rec["gt_gaps"] == 2 and rec["split"] == "test" and rec["has_horizon"]
    write_manifest(df, tmp_path / "m.parquet")
    assert len(read_manifest(tmp_path / "m.parquet")) == 3


def test_thesis_gt_without_red_line_names_file(tmp_path):
    _thesis_set(tmp_path, n=1)
    gt = tmp_path / "ground_truth" / "GT_GoogleImage001_Edge.png"
    photo = cv2.imread(str(tmp_path / "images" / "R_GImag0001.png"))
    cv2.imwrite(str(gt), photo)
    with pytest.raises(BadInputError, match="GT_GoogleImage001_Edge.png.*no red"):
        build_manifest(dict(name="t", kind="thesis-gt", path=str(tmp_path)), tmp_path / "o")


def test_bad_inputs_error_or_skip(tmp_path):
    _thesis_set(tmp_path, n=3)
    (tmp_path / "images" / "R_GImag0002.png").write_bytes(b"not an image")
    truncated = tmp_path / "images" / "R_GImag0003.png"
    truncated.write_bytes(truncated.read_bytes()[:200])
    ds = dict(name="t", kind="thesis-gt", path=str(tmp_path))
    with pytest.raises(BadInputError, match="R_GImag0002.png"):
        build_manifest(ds, tmp_path / "o")
    df, bad = build_manifest(ds, tmp_path / "o", on_bad_input="skip")
    assert list(df["image_id"]) == ["R_GImag0001"]
    assert sorted(Path(b.path).name for b in bad) == ["R_GImag0002.png", "R_GImag0003.png"]


def test_missing_ground_truth_is_named(tmp_path):
    _thesis_set(tmp_path, n=2)
    (tmp_path / "ground_truth" / "GT_GoogleImage002_Edge.png").unlink()
    with pytest.raises(BadInputError, match="R_GImag0002.png.*no ground-truth"):
        build_manifest(dict(name="t", kind="thesis-gt", path=str(tmp_path)), tmp_path / "o")


def test_red_line_size_mismatch():
    with pytest.raises(BadInputError, match="differs"):
        red_line_rows(np.zeros((5, 5, 3), np.uint8), np.zeros((5, 6, 3), np.uint8), "gt.png")


def _mask_set(root, shapes=((20, 30), (24, 32))):
    for k, (h, w) in enumerate(shapes):
        folder = root / f"scene{k}"
        folder.mkdir(parents=True)
        photo = np.full((h, w, 3), 120, np.uint8)
        mask = np.full((h, w), 255, np.uint8)
        mask[: 8 + k, :] = 0  # sky on top
        mask[:, -3:] = 0  # the last three columns are all sky: no skyline there
        _write(folder / "original.png", photo)
        cv2.imwrite(str(folder / "mask.png"), mask)


def test_sky_mask_adapter(tmp_path):
    _mask_set(tmp_path)
    df, _ = build_manifest(dict(name="m", kind="sky-mask", path=str(tmp_path)), tmp_path / "o")
    gt = df.iloc[1]["gt_rows"]
    assert np.all(gt[:-3] == 9) and np.all(np.isnan(gt[-3:]))
    assert df.iloc[1]["sky_mask_path"].endswith("mask.png")


def test_sky_mask_wrong_size_names_mask(tmp_path):
    _mask_set(tmp_path, shapes=((20, 30),))
    cv2.imwrite(str(tmp_path / "scene0" / "mask.png"), np.zeros((10, 10), np.uint8))
    with pytest.raises(BadInputError, match="scene0/mask.png.*differs"):
        build_manifest(dict(name="m", kind="sky-mask", path=str(tmp_path)), tmp_path / "o")


def test_mask_rows():
    sky = np.array([[1, 1, 1], [1, 0, 1], [0, 0, 1]], bool)
    np.testing.assert_array_equal(mask_rows(sky), np.array([2, 1, np.nan], np.float32))


def test_csv_adapter(tmp_path):
    for i in range(2):
        _write(tmp_path / "images" / f"p{i}.png", np.zeros((10, 6, 3), np.uint8))
    pd.DataFrame(
        {
            "image": ["p0.png"] * 4 + ["p1"] * 6,
            "col": [0, 1, 2, 3] + list(range(6)),
            "row": [1, 2, 3, 4] + [5] * 6,
        }
    ).to_csv(tmp_path / "ground_truth.csv", index=False)
    df, _ = build_manifest(dict(name="c", kind="csv", path=str(tmp_path)), tmp_path / "o")
    np.testing.assert_array_equal(
        df.iloc[0]["gt_rows"], np.array([1, 2, 3, 4, np.nan, np.nan], np.float32)
    )
    assert np.all(df.iloc[1]["gt_rows"] == 5)


def test_geopose3k_adapter(tmp_path):
    _mask_set(tmp_path, shapes=((20, 30),))
    (tmp_path / "scene0" / "info.txt").write_text(
        "scene0\n46.5 7.9 3100.5\n1.5708 0.05 -0.01\n0.9\n"
    )
    df, _ = build_manifest(dict(name="g", kind="geopose3k", path=str(tmp_path)), tmp_path / "o")
    rec = df.iloc[0]
    assert rec["lat"] == 46.5 and rec["alt_m"] == 3100.5
    assert rec["yaw_deg"] == pytest.approx(90.0, abs=1e-3)
    assert rec["fov_deg"] == pytest.approx(np.degrees(0.9))
    (tmp_path / "scene0" / "info.txt").write_text("scene0\n1 2\n")
    with pytest.raises(BadInputError, match="info.txt"):
        parse_info(tmp_path / "scene0" / "info.txt")


def test_split_rules():
    ids = [f"i{k:02d}" for k in range(45)]
    s = assign_split(ids, {"mode": "random", "n_train": 9}, seed=3)
    assert s.count("train") == 9
    assert s == assign_split(list(reversed(ids))[::-1], {"mode": "random", "n_train": 9}, seed=3)
    assert assign_split(ids, {"mode": "random", "fraction": 0.2}, seed=3).count("train") == 9
    assert assign_split(ids[:3], {"mode": "list", "train_ids": ["i01"]}) == [
        "test",
        "train",
        "test",
    ]
    assert set(assign_split(ids, {"mode": "all_test"})) == {"test"}
    with pytest.raises(ConfigError, match="n_train"):
        assign_split(ids[:3], {"mode": "random", "n_train": 5})


def test_web_dev10_truth_on_red_line(shared_data, tmp_path):
    """The manifest's rows lie within 0.5 px of the red line wherever it is drawn."""
    from skyline.data.image import load_image

    ds = dict(name="web-dev10", kind="thesis-gt", path=str(shared_data / "web-dev10"))
    df, bad = build_manifest(ds, tmp_path)
    assert len(df) == 10 and bad == []
    for rec in df.itertuples():
        n = int(rec.image_id[-3:])
        photo = load_image(rec.path)
        marked = load_image(
            shared_data / "web-dev10" / "ground_truth" / f"GT_GoogleImage{n:03d}_Edge.png"
        )
        red = (
            (marked[..., 0] == 255)
            & (marked[..., 1] == 0)
            & (marked[..., 2] == 0)
            & np.any(marked != photo, axis=2)
        )
        drawn = np.flatnonzero(red.any(axis=0))
        assert len(drawn) > 0.99 * rec.width
        for c in drawn:
            line_rows = np.flatnonzero(red[:, c])
            assert np.min(np.abs(line_rows - rec.gt_rows[c])) <= 0.5
        assert np.isfinite(rec.gt_rows).all()


def test_alps5_masks(shared_data, tmp_path):
    df, _ = build_manifest(
        dict(name="alps5", kind="sky-mask", path=str(shared_data / "alps5")), tmp_path
    )
    assert len(df) == 5
    for rec in df.itertuples():
        assert len(rec.gt_rows) == rec.width and np.isfinite(rec.gt_rows).mean() > 0.9
