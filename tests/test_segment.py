"""Sky segmentation (thesis 6): masks <-> skylines, post-processing I / II, scoring, ALE."""

import numpy as np
import pandas as pd
import pytest

from skyline.segment import (
    column_horizon,
    fill_holes,
    labels_from_sky,
    postprocess_1,
    postprocess_2,
    remove_small_objects,
    resize_sky,
    rows_from_sky,
    sky_from_labels,
    sky_from_rows,
)
from skyline.segment.evaluate import score_segmentation, summarize


def _monotone_mask(rng, h=40, w=60):
    rows = rng.integers(0, h + 1, size=w).astype(np.float32)
    return np.arange(h)[:, None] < rows[None, :], rows


# --------------------------------------------------------------------------- conversions
def test_rows_from_sky_first_non_sky_pixel():
    sky = np.ones((5, 4), bool)
    sky[2:, 0] = False  # skyline at row 2
    sky[0:, 1] = False  # all ground -> row 0
    sky[3, 2] = False  # a single ground pixel at row 3 (below is sky again)
    # column 3 all sky -> NaN
    rows = rows_from_sky(sky)
    assert rows.dtype == np.float32
    np.testing.assert_array_equal(rows[:3], [2, 0, 3])
    assert np.isnan(rows[3])
    np.testing.assert_array_equal(rows_from_sky(sky, all_sky=5), [2, 0, 3, 5])


def test_round_trip_mask_rows_mask():
    rng = np.random.default_rng(1)
    for _ in range(20):
        sky, rows = _monotone_mask(rng)
        back = rows_from_sky(sky)
        expect = np.where(rows == sky.shape[0], np.nan, rows)
        np.testing.assert_array_equal(back, expect)
        np.testing.assert_array_equal(sky_from_rows(back, sky.shape[0]), sky)


def test_round_trip_rows_mask_rows_rounds():
    rows = np.array([0.2, 3.5, 3.49, np.nan, 7.0, 9.7], dtype=np.float32)
    sky = sky_from_rows(rows, 10)
    np.testing.assert_array_equal(sky.sum(axis=0), [0, 4, 3, 10, 7, 10])
    back = rows_from_sky(sky)
    np.testing.assert_array_equal(back[[0, 1, 2, 4]], [0, 4, 3, 7])
    assert np.isnan(back[3]) and np.isnan(back[5])  # all-sky columns have no skyline
    assert sky_from_rows(rows, 10, nan_as="ground")[:, 3].sum() == 0
    with pytest.raises(ValueError):
        sky_from_rows(rows, 10, nan_as="maybe")


def test_ch1_labels_convention():
    labels = np.array([[0, 0], [255, 0], [255, 255]], np.uint8)
    sky = sky_from_labels(labels)
    np.testing.assert_array_equal(sky, [[True, True], [False, True], [False, False]])
    np.testing.assert_array_equal(labels_from_sky(sky), labels)
    rgb = np.repeat(labels[..., None], 3, axis=2)
    np.testing.assert_array_equal(sky_from_labels(rgb), sky)


def test_resize_sky_nearest():
    sky = np.zeros((4, 4), bool)
    sky[:2] = True
    big = resize_sky(sky, (8, 12))
    assert big.shape == (8, 12)
    np.testing.assert_array_equal(big.sum(axis=0), np.full(12, 4))
    np.testing.assert_array_equal(resize_sky(big, (4, 4)), sky)


# --------------------------------------------------------------------------- post-processing
def _scene():
    """20x30: sky above row 10, a sky hole in the ground, a flying object, a small hill."""
    sky = np.ones((20, 30), bool)
    sky[10:, :] = False  # main ground: 300 px
    sky[14:17, 5:9] = True  # a hole: 12 px of sky surrounded by ground
    sky[2:5, 20:24] = False  # a flying object: 12 px (< 50% of 300)
    sky[18:, 0] = True  # a sky region at the border: not a hole
    sky[9, 25:27] = False  # a bump joined to the ground (8-connected): kept
    return sky


def test_fill_holes_only_fills_enclosed_sky():
    sky = _scene()
    before = sky.copy()
    out = fill_holes(sky)
    np.testing.assert_array_equal(sky, before)  # input not modified
    assert not out[14:17, 5:9].any()  # hole filled with non-sky
    assert out[18:, 0].all()  # sky touching the border stays
    assert out[:9].sum() == before[:9].sum()  # nothing else changes
    np.testing.assert_array_equal(out[2:5, 20:24], before[2:5, 20:24])


def test_fill_holes_connectivity_4_vs_8():
    sky = np.zeros((5, 5), bool)
    sky[2, 2] = True
    sky[1, 1] = True  # diagonal neighbour of the centre ...
    sky[0, 0] = True  # ... chained diagonally to the border
    # 4-connected sky: the centre pixel cannot reach the border -> filled (MATLAB imfill)
    assert not fill_holes(sky, connectivity=4)[2, 2]
    assert fill_holes(sky, connectivity=8)[2, 2]


def test_remove_small_objects_half_of_largest():
    sky = _scene()
    out = remove_small_objects(sky)
    assert out[2:5, 20:24].all()  # flying object becomes sky
    assert not out[10:, 10:].any()  # the ground stays
    assert not out[9, 25:27].any()  # the connected bump stays
    # exactly 50% is kept, below is removed
    m = np.ones((10, 20), bool)
    m[0:4, 0:5] = False  # 20 px, the largest
    m[6:8, 10:15] = False  # 10 px = 50%: kept
    m[6:9, 18:20] = False  # 6 px: removed
    r = remove_small_objects(m)
    assert not r[6:8, 10:15].any() and r[6:9, 18:20].all()
    assert not remove_small_objects(m, min_ratio=0.6)[0:4, 0:5].any()
    assert remove_small_objects(m, min_ratio=0.6)[6:8, 10:15].all()


def test_postprocess_1_known_result():
    sky = _scene()
    out = postprocess_1(sky)
    expect = np.ones((20, 30), bool)
    expect[10:, :] = False
    expect[18:, 0] = True
    expect[9, 25:27] = False
    np.testing.assert_array_equal(out, expect)


def test_postprocess_2_known_result():
    sky = _scene()
    out = postprocess_2(sky)
    expect = np.ones((20, 30), bool)
    expect[10:, :] = False  # the hole and the border sky below row 10 vanish
    expect[9:, 25:27] = False
    np.testing.assert_array_equal(out, expect)
    np.testing.assert_array_equal(column_horizon(out), out)  # idempotent


def test_postprocess_without_ground_is_identity():
    sky = np.ones((6, 7), bool)
    np.testing.assert_array_equal(postprocess_1(sky), sky)
    np.testing.assert_array_equal(postprocess_2(sky), sky)


# --------------------------------------------------------------------------- scoring
def test_score_segmentation_and_summary():
    gt_rows = np.full(30, 10, np.float32)
    gt_sky = sky_from_rows(gt_rows, 20)
    sky = _scene()
    recs, masks = score_segmentation(sky, gt_sky, gt_rows)
    by = {r["postprocessing"]: r for r in recs}
    n = 20 * 30
    # raw: 12 hole px + 12 flying px + 2 border px + 2 bump px are wrong
    assert by["raw"]["accuracy"] == pytest.approx(1 - 28 / n)
    assert by["pp1"]["accuracy"] == pytest.approx(1 - 4 / n)
    assert by["pp2"]["accuracy"] == pytest.approx(1 - 2 / n)  # only the bump remains
    assert by["pp2"]["accuracy"] == pytest.approx(np.mean(masks["pp2"] == gt_sky))
    # raw skyline: 4 columns hit the flying object at row 2 (error 8), 2 columns at 9
    assert by["raw"]["pixel_distance"] == pytest.approx((4 * 8 + 2 * 1) / 30)
    assert by["pp1"]["pixel_distance"] == pytest.approx(2 / 30)
    assert by["pp2"]["pixel_distance"] == by["pp1"]["pixel_distance"]
    # an all-sky prediction is scored at the bottom edge, not skipped
    recs, _ = score_segmentation(np.ones((20, 30), bool), gt_sky, gt_rows)
    assert recs[0]["pixel_distance"] == pytest.approx(10.0)

    df = pd.DataFrame(
        [
            dict(dataset="d", method="m", image_id=str(i), **r)
            for i, rr in enumerate([recs, recs])
            for r in rr
        ]
    )
    s = summarize(df)
    assert len(s) == 3 and (s["n_images"] == 2).all()
    assert s.loc[s.postprocessing == "raw", "pd_mean"].item() == pytest.approx(10.0)
    assert s.loc[s.postprocessing == "raw", "pd_std"].item() == pytest.approx(0.0)


def test_truth_sky_from_mask_or_rows():
    from skyline.data.masks import truth_sky

    rows = np.array([2, np.nan, 0], np.float32)
    np.testing.assert_array_equal(truth_sky(rows, 4).sum(axis=0), [2, 4, 0])
    # an image without a horizon: columns without a skyline are ground
    np.testing.assert_array_equal(truth_sky(rows, 4, has_horizon=False).sum(axis=0), [2, 0, 0])
    mask = np.zeros((4, 3), bool)
    out = truth_sky(rows, 4, mask=mask)
    assert out is not mask and not out.any()
    with pytest.raises(ValueError):
        truth_sky(rows, 5, mask=mask)
