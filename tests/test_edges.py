"""Canny (MATLAB semantics) and MSEE (thesis eq. 3.1)."""

import numpy as np
import pytest

from skyline.edges.msee import (
    THESIS_HIGH_THRESHOLDS,
    auto_thresholds,
    canny,
    canny_stack,
    canny_sweep,
    gaussian_kernels,
    hysteresis,
    msee,
    msee_from_count,
)


def test_kernels_follow_matlab():
    g, dg = gaussian_kernels(2.0)
    assert g.size == 17  # -ceil(4 sigma) .. ceil(4 sigma)
    assert g.sum() == pytest.approx(1.0)
    assert dg[dg > 0].sum() == pytest.approx(1.0) and dg[dg < 0].sum() == pytest.approx(-1.0)
    assert np.all(dg[:8] > 0) and np.all(dg[9:] < 0) and dg[8] == 0  # MATLAB gradient()


def test_step_edge_is_one_pixel_line_off_border():
    img = np.zeros((40, 60))
    img[:, 30] = 0.5  # the steepest point is column 30 (a symmetric step would
    img[:, 31:] = 1.0  # tie two columns, which MATLAB's >= test keeps both of)
    e = canny(img, sigma=2.0, high=0.5)
    cols = np.unique(np.nonzero(e)[1])
    assert len(cols) == 1 and cols[0] == 30
    rows = np.nonzero(e[:, cols[0]])[0]
    np.testing.assert_array_equal(rows, np.arange(1, 39))  # border rows excluded
    assert not e[0].any() and not e[-1].any()


def _two_edges():
    """A strong edge (contrast 0.8) in the left half and a weak one (0.08) in the right."""
    img = np.full((48, 120), 0.1)
    img[24:, :60] = 0.9
    img[24:, 60:] = 0.18
    return img


def test_msee_keeps_stable_edge_drops_weak_one():
    img = _two_edges()
    count = canny_sweep(img, sigma=2.0)
    left = count[:, 8:52].max(axis=0)
    right = count[:, 68:112].max(axis=0)
    assert np.all(left == 19)  # survives the whole sweep
    assert np.all((right >= 1) & (right <= 2))  # only thresholds 0.05 (and 0.10) keep it
    m = msee(img, sigma=2.0, k=3)
    assert m[:, 8:52].any(axis=0).all()
    assert not m[:, 66:].any()  # (columns 57-63: the vertical step at 60)
    first = canny(img, sigma=2.0, high=0.05)
    assert first[:, 68:112].any(axis=0).all()  # plain Canny keeps the weak edge


def test_weak_segment_connected_to_strong_survives_hysteresis():
    # one horizontal line whose contrast fades from 0.8 (left) to 0.08 (right)
    w = 100
    img = np.full((40, w), 0.1)
    img[20:, :] += np.linspace(0.8, 0.08, w)
    img[20, :] -= 0.02  # break the row tie so NMS keeps one row per column
    st = canny_stack(img)
    e = hysteresis(st.magnitude, st.maxima, 0.05, 0.5)
    assert e[:, 3:97].any(axis=0).all()  # the weak right part hangs on
    cut = st.maxima.copy()
    cut[:, 59:62] = False  # disconnect it at column 60
    e_cut = hysteresis(st.magnitude, cut, 0.05, 0.5)
    assert e_cut[:, 3:58].any(axis=0).all()
    assert not e_cut[:, 62:].any()  # no pixel above 0.5 there: dropped
    assert st.magnitude[:, 62:].max() < 0.5


def test_sweep_equals_per_threshold_hysteresis_and_is_nested():
    rng = np.random.default_rng(3)
    img = rng.random((64, 160))
    st = canny_stack(img, sigma=2.0)
    maps = [hysteresis(st.magnitude, st.maxima, 0.4 * h, h) for h in THESIS_HIGH_THRESHOLDS]
    ref = np.sum(maps, axis=0)
    count = canny_sweep(img, sigma=2.0, stack=st)
    np.testing.assert_array_equal(count, ref)
    for a, b in zip(maps[:-1], maps[1:]):
        assert not (b & ~a).any()  # E_{n+1} subset of E_n
    np.testing.assert_array_equal(msee_from_count(count, 3), maps[3])
    np.testing.assert_array_equal(msee_from_count(count, 3, "consecutive"), maps[2])
    assert count.max() > 3


def test_auto_thresholds_matlab_rule():
    mag = np.linspace(0, 1, 1000).reshape(10, 100)
    low, high = auto_thresholds(mag)
    counts = np.bincount(np.round(mag.ravel() * 63).astype(int), minlength=64)
    first = np.flatnonzero(np.cumsum(counts) > 700)[0]
    assert high == pytest.approx((first + 1) / 64) and low == pytest.approx(0.4 * high)


def test_inputs_any_dtype_not_modified():
    img = (_two_edges() * 255).astype(np.uint8)
    before = img.copy()
    a = msee(img)
    b = msee(np.dstack([img] * 3))
    np.testing.assert_array_equal(img, before)
    np.testing.assert_array_equal(a, b)


def test_msee_keeps_the_horizon_of_a_real_photo(shared_data):
    from skyline.data.image import load_image
    from skyline.data.thesis_gt import red_line_rows

    photo = load_image(shared_data / "web-dev10/images/R_GImag0001.png")
    marked = load_image(shared_data / "web-dev10/ground_truth/GT_GoogleImage001_Edge.png")
    gt, _ = red_line_rows(photo, marked)
    m = msee(photo)
    plain = canny(photo, sigma=np.sqrt(2))  # MATLAB edge(I, 'canny')
    assert m.sum() < 0.6 * plain.sum()  # far fewer edges (Table 4.1)
    r = np.round(gt).astype(int)
    near = [m[max(0, r[j] - 2) : r[j] + 3, j].any() for j in range(2, len(gt) - 2)]
    assert np.mean(near) > 0.9  # while the horizon survives


def test_sweep_highs_and_msee_kwargs_of_the_config():
    from skyline.edges.msee import THESIS_HIGH_THRESHOLDS, msee, msee_kwargs, sweep_highs

    assert tuple(sweep_highs()) == THESIS_HIGH_THRESHOLDS and len(THESIS_HIGH_THRESHOLDS) == 19
    assert sweep_highs(0.1, 0.5, 0.2) == [0.1, 0.3, 0.5]
    edges = {
        "sigma": 1.5,
        "high_min": 0.1,
        "high_max": 0.9,
        "high_step": 0.1,
        "low_ratio": 0.5,
        "k": 2,
    }
    kw = msee_kwargs(edges)
    assert kw == {
        "sigma": 1.5,
        "k": 2,
        "highs": tuple(sweep_highs(0.1, 0.9, 0.1)),
        "ratio": 0.5,
        "variant": "thesis",
    }
    rng = np.random.default_rng(0)
    img = np.clip(
        np.where(np.arange(40)[:, None] < 18, 0.8, 0.3) + rng.normal(0, 0.05, (40, 60)), 0, 1
    )
    np.testing.assert_array_equal(
        msee(img, **kw), msee(img, sigma=1.5, k=2, highs=kw["highs"], ratio=0.5)
    )
    assert not np.array_equal(msee(img, **kw), msee(img))  # the config's values are used
