"""Partial horizon detection (thesis 5.2)."""

import numpy as np
import pytest
from constructed import H, W, band_map, noise_map  # noqa: E402

from skyline.confidence import partial
from skyline.edgeless.dcsi import mdcsi


def test_column_profile_and_1x3_smoothing_by_hand():
    score = np.array([[0.0, 1.0, 0.0, 0.0, 0.5], [0.0, 1.0, 0.0, 1.0, 0.5]])
    p = partial.column_profile(score)
    np.testing.assert_allclose(p, [0.0, 1.0, 0.0, 0.5, 0.5])
    np.testing.assert_allclose(partial.smooth_profile(p, 3), [0.5, 1 / 3, 0.5, 1 / 3, 0.5])
    assert partial.column_profile(np.array([[np.nan, 1.0], [np.nan, 0.0]]))[0] == 0.0
    with pytest.raises(ValueError):
        partial.smooth_profile(p, 2)


def test_local_maxima():
    np.testing.assert_array_equal(partial.local_maxima([3, 1, 2, 2, 0, 5]), [0, 2, 3, 5])
    np.testing.assert_array_equal(partial.local_maxima([0, 1, 2]), [2])


@pytest.mark.parametrize("cols", [(0, 47), (40, 95), (20, 70)])
def test_band_over_part_of_the_width_gives_its_extent(rng, cols):
    for _ in range(3):
        score, _rows = band_map(rng, cols=cols)
        s, e = partial.visible_extent(mdcsi(score, m=12))
        assert abs(s - cols[0]) <= 6 and abs(e - cols[1]) <= 6, (s, e, cols)
        s2, e2 = partial.visible_extent(mdcsi(score, m=12), snap="level")
        assert s2 <= s and e2 >= e
        assert abs(s2 - cols[0]) <= 3 and abs(e2 - cols[1]) <= 3, (s2, e2, cols)


def test_full_band_spans_the_width(rng):
    score, _ = band_map(rng)
    assert partial.visible_extent(mdcsi(score, m=12)) == (0, W - 1)
    assert partial.visible_extent(np.zeros((10, 20))) == (-1, -1)


def test_partial_path_follows_the_band_inside_the_extent_only(rng):
    cols = (0, 55)
    score, rows = band_map(rng, cols=cols)
    res = partial.partial_path(mdcsi(score, m=12))
    assert abs(res.end_col - cols[1]) <= 6 and res.start_col <= 6
    inside = np.arange(res.start_col, res.end_col + 1)
    assert np.isnan(res.rows[res.end_col + 1 :]).all()
    assert np.nanmean(np.abs(res.rows[inside] - rows[inside])) < 1.0
    # the statistics over the extent are those of a clean path (eq. 4.4)
    full = partial.partial_path(mdcsi(score, m=12), min_contrast=2.0)  # forced full width
    assert full.start_col == 0 and full.end_col == W - 1
    assert res.cost_mean < 0.5 * full.cost_mean


def test_partial_path_of_an_empty_map():
    res = partial.partial_path(np.zeros((8, 12)))
    assert not res.found and res.start_col == -1 and np.isnan(res.rows).all()


def test_extent_helpers():
    gt = np.full(10, np.nan)
    gt[2:7] = 3.0
    assert partial.true_extent(gt) == (2, 6)
    assert partial.true_extent(np.full(4, np.nan)) == (-1, -1)
    assert partial.endpoint_errors((1, 8), (2, 6)) == (1.0, 2.0)
    assert np.isnan(partial.endpoint_errors((-1, -1), (2, 6))[0])
    assert partial.extent_overlap((2, 6), (2, 6)) == 1.0
    assert partial.extent_overlap((0, 4), (5, 9)) == 0.0
    assert partial.extent_overlap((0, 9), (0, 4)) == pytest.approx(0.5)


def test_inputs_are_not_modified(rng):
    score = noise_map(rng)
    before = score.copy()
    partial.partial_path(score)
    np.testing.assert_array_equal(score, before)


def test_evaluate_partial():
    gt = np.full(40, np.nan)
    gt[:25] = 10.0
    rows = np.full(40, np.nan, np.float32)
    rows[:22] = 11.0
    r = partial.evaluate_partial(rows, gt)
    assert r["found"] and r["end_error"] == 3.0 and r["start_error"] == 0.0
    assert r["error"] == pytest.approx(1.0) and r["missed_cols"] == 3 and r["extra_cols"] == 0
    rows[:22] = 20.0
    assert not partial.evaluate_partial(rows, gt)["found"]  # too far off
    rows[:] = np.nan
    rows[20:40] = 10.0
    r = partial.evaluate_partial(rows, gt)
    assert not r["found"] and r["overlap"] == pytest.approx(5 / 40)  # wrong extent


def test_horizon_ending_in_a_steep_rise_to_the_top_edge(rng):
    """The synthetic partial scenes (and 5.2's examples): a near hill rises above the top
    edge, so the skyline climbs steeply out of the image and the column mean peaks at the
    end point (Figure 5.3 e)."""
    h, w, end = H, W, 60
    i = np.arange(h)[:, None]
    rows = np.full(w, 30.0)
    rows[end - 6 : end + 1] = np.linspace(30.0, 0.0, 7)  # climbs 30 rows in 6 columns
    rows[end + 1 :] = np.nan  # hill above the top edge
    s = np.zeros((h, w))
    for j in range(w):
        if j <= end:
            lo = rows[j] if j == 0 else min(rows[j], rows[j - 1])
            hi = rows[j] if j == 0 else max(rows[j], rows[j - 1])
            d = np.where(i[:, 0] < lo, lo - i[:, 0], np.where(i[:, 0] > hi, i[:, 0] - hi, 0.0))
            s[:, j] = np.exp(-(d**2) / (2 * 1.5**2))
    s = np.clip(s + 0.3 * rng.random((h, w)), 0, 1)
    ms = mdcsi(s, m=12)
    prof = partial.smooth_profile(partial.column_profile(ms))
    assert abs(int(np.argmax(prof)) - (end - 3)) <= 4  # the peak of Figure 5.3 (e)
    st, en = partial.visible_extent(ms)
    assert st <= 3 and abs(en - end) <= 3
    res = partial.partial_path(ms)
    ok = np.isfinite(rows) & np.isfinite(res.rows)
    assert np.mean(np.abs(res.rows[ok] - rows[ok])) < 2.0
