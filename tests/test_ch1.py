"""The CH1 adapter, place groups for cross-validation, and the real photo set."""

import math

import cv2
import numpy as np
import pandas as pd
import pytest

from skyline.data import build_manifest
from skyline.data.ch1 import fov_from_focal, mask_truth, read_meta
from skyline.data.io import read_manifest, write_manifest
from skyline.data.real import canonical_name, photo_set
from skyline.data.split import group_folds, location_groups
from skyline.errors import BadInputError


def _ch1_photo(root, name, h=40, w=50, rgb_mask=False, focal=800.0, lat=46.5, lon=8.0, meta=True):
    rng = np.random.default_rng(abs(hash(name)) % 1000)
    photo = rng.integers(0, 255, (h, w, 3), dtype=np.uint8)
    cv2.imwrite(str(root / f"{name}.png"), photo)
    rows = (15 + 5 * np.sin(np.arange(w) / 5)).round().astype(int)
    mask = np.where(np.arange(h)[:, None] >= rows[None, :], 255, 0).astype(np.uint8)
    mask[:, -1] = 0  # the annotation border: an all-sky column
    mask[rows[3], 3] = 127  # below the threshold: still sky
    if rgb_mask:
        mask = np.repeat(mask[..., None], 3, axis=2)
    cv2.imwrite(str(root / f"{name}-mask.png"), mask)
    if meta:
        # the height written is one less than the photo's (as in 9 CH1 files)
        (root / f"{name}.png.txt").write_text(
            f"{focal}\n{lat}\n{lon}\n-1\n{w}\n{h - 1}\n{name}.png\n"
        )
    return rows


def test_ch1_reader(tmp_path):
    rows_a = _ch1_photo(tmp_path, "IMG_0001_01024")
    _ch1_photo(tmp_path, "IMG_0002_01024", rgb_mask=True, focal=1000.0, lat=46.51, lon=8.01)
    df, bad = build_manifest(
        dict(name="c", kind="ch1", path=str(tmp_path), split={"mode": "all_test"}), tmp_path
    )
    assert bad == [] and list(df.image_id) == ["IMG_0001_01024", "IMG_0002_01024"]
    a = df.iloc[0]
    gt = np.asarray(a.gt_rows)
    assert np.isnan(gt[-1])  # all-sky column: no truth
    assert gt[3] == rows_a[3] + 1  # 127 < 128 is sky
    np.testing.assert_array_equal(gt[:-1][np.arange(49) != 3], rows_a[:-1][np.arange(49) != 3])
    assert a.height == 40 and a.width == 50  # the photo's size, not the file's
    assert a.focal_px == 800.0 and a.lat == 46.5 and a.lon == 8.0
    assert math.isclose(a.fov_deg, math.degrees(2 * math.atan(25 / 800.0)))
    assert bool(a.has_horizon)
    b = df.iloc[1]
    assert np.isnan(np.asarray(b.gt_rows)[-1]) and b.focal_px == 1000.0  # RGB mask read too
    write_manifest(df, tmp_path / "m.parquet")  # the manifest contract holds
    back = read_manifest(tmp_path / "m.parquet")
    assert back.focal_px.tolist() == [800.0, 1000.0]


def test_mask_truth_threshold():
    mask = np.array([[0, 0, 0], [127, 128, 0], [255, 255, 0]], np.uint8)
    rows, sky = mask_truth(mask, 128)
    np.testing.assert_array_equal(rows[:2], [2, 1])
    assert np.isnan(rows[2])
    assert sky[1, 0] and not sky[1, 1]


def test_ch1_bad_files_are_named(tmp_path):
    _ch1_photo(tmp_path, "good_01024")
    _ch1_photo(tmp_path, "nometa_01024", meta=False)
    cfg = dict(name="c", kind="ch1", path=str(tmp_path), split={"mode": "all_test"})
    with pytest.raises(BadInputError, match="nometa_01024.png.txt"):
        build_manifest(cfg, tmp_path)
    df, bad = build_manifest(cfg, tmp_path, on_bad_input="skip")
    assert list(df.image_id) == ["good_01024"] and "nometa_01024.png.txt" in bad[0].path
    (tmp_path / "nometa_01024.png.txt").write_text("not a number\n1\n2\n")
    with pytest.raises(BadInputError, match="focal length, latitude and longitude"):
        read_meta(tmp_path / "nometa_01024.png.txt")
    (tmp_path / "nometa_01024.png.txt").write_text("800\n")
    with pytest.raises(BadInputError, match="first three lines"):
        read_meta(tmp_path / "nometa_01024.png.txt")
    (tmp_path / "nometa_01024-mask.png").unlink()
    with pytest.raises(BadInputError, match="nometa_01024-mask.png"):
        build_manifest(cfg, tmp_path)
    (tmp_path / "good_01024-mask.png").write_bytes(b"garbage")
    with pytest.raises(BadInputError, match="good_01024-mask.png"):
        build_manifest(cfg, tmp_path, on_bad_input="error")


def test_fov_from_focal():
    assert math.isclose(fov_from_focal(512, 1024), 90.0)


def test_location_groups_and_folds():
    # three places: two photos 500 m apart (one place), one 1.9 km from the second
    # (chained into the same place), one 20 km away, and one without a position
    lat = np.array([46.0, 46.0045, 46.0216, 46.2, np.nan])
    lon = np.array([8.0, 8.0, 8.0, 8.0, np.nan])
    g = location_groups(lat, lon, radius_m=2000)
    assert g[0] == g[1] == g[2] and len({g[0], g[3], g[4]}) == 3
    folds = group_folds(np.array([0, 0, 0, 1, 2, 3, 3]), n_folds=3)
    for grp in (0, 3):
        sel = np.array([0, 0, 0, 1, 2, 3, 3]) == grp
        assert len(set(folds[sel])) == 1  # a place never spans folds
    assert sorted(np.bincount(folds).tolist()) == [2, 2, 3]


def test_photo_set_dedupes_and_excludes():
    m1 = pd.DataFrame(
        dict(
            image_id=["2011-10-01_17.13.12_01024"],
            path=["x"],
            gt_rows=[np.zeros(3)],
            lat=[46.0],
            lon=[8.0],
        )
    )
    m2 = pd.DataFrame(
        dict(
            image_id=["eth_ch1_2011-10-01_171312_01024", "eth_ch1_99_01024", "weisshorn"],
            path=["x", "y", "z"],
            gt_rows=[np.zeros(3)] * 3,
        )
    )
    assert canonical_name(m2.image_id[0]) == canonical_name(m1.image_id[0])
    photos = photo_set({"ch1": m1, "alps": m2}, load=False)
    assert [(p.dataset, p.image_id) for p in photos] == [
        ("ch1", "2011-10-01_17.13.12_01024"),
        ("alps", "weisshorn"),
    ]
    assert photos[0].group != photos[1].group


def test_ch1_dev_reads(shared_data, tmp_path):
    df, bad = build_manifest(
        dict(
            name="ch1-dev",
            kind="ch1",
            path=str(shared_data / "ch1-dev"),
            split={"mode": "all_test"},
        ),
        tmp_path,
    )
    assert len(df) == 98 and bad == []
    assert df.has_horizon.all()
    assert ((df.height >= 683) & (df.width == 1024)).all()
    n_nan = df.gt_rows.map(lambda r: int(np.isnan(r).sum()))
    assert (n_nan <= 1).all() and (n_nan == 1).sum() >= 90  # only the annotation border
    assert df.lat.between(46.0, 47.3).all() and df.focal_px.between(700, 5200).all()
