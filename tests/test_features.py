"""SIFT / LBP (vl_lbp) / HOG (vl_hog UoCTTI) descriptors on 16x16 windows (thesis 3.1.3)."""

import numpy as np
import pytest

from skyline.edges.features import (
    DIMENSIONS,
    descriptor,
    hog_descriptor,
    lbp_descriptor,
    lbp_mapping,
    parse_kind,
    windows,
)


def test_lbp_mapping_hand_cases():
    m = lbp_mapping()
    assert len(set(m.tolist())) == 58
    assert m[0x00] == 56 and m[0xFF] == 56
    assert m[0b00000001] == 0  # one 1 at bit 0: i=0, j=1
    assert m[0b00000011] == 1  # i=0, j=2
    assert m[0b10000001] == 7 * 7 + 1  # run of two wrapping from bit 7
    assert m[0b01111111] == 6  # i=0, j=7
    assert m[0b01010101] == 57  # not uniform


def test_lbp_constant_and_ramps():
    flat = np.full((16, 16), 0.5)
    d = lbp_descriptor(flat)[0]
    assert d.shape == (58,)
    assert d[56] == pytest.approx(1.0) and np.allclose(np.delete(d, 56), 0)
    x = np.tile(np.arange(16.0), (16, 1))
    # brighter neighbours E, SE, NE = bits 0, 1, 7: a run of 3 starting at bit 7
    d = lbp_descriptor(x)[0]
    assert d[7 * 7 + 2] == pytest.approx(1.0)
    # brighter S, SE, SW = bits 1, 2, 3: run of 3 starting at bit 1
    d = lbp_descriptor(x.T)[0]
    assert d[1 * 7 + 2] == pytest.approx(1.0)


def test_lbp_bilinear_cell_weights_and_sqrt_norm():
    # left half brighter-to-the-right ramp, right half constant: two bins with the
    # bilinear weights of columns 1..7 and 8..14 (vlfeat: (x + 0.5) / 16 - 0.5)
    img = np.tile(np.r_[np.arange(8.0), np.full(8, 8.0)], (16, 1))
    d = lbp_descriptor(img)[0]
    w = np.array(
        [((x + 0.5) / 16 + 0.5) if x < 8 else (1.5 - (x + 0.5) / 16) for x in range(1, 15)]
    )
    wy = w.sum()
    h51 = wy * w[:7].sum()  # columns 1..7 have brighter E, NE, SE neighbours
    h56 = wy * w[7:].sum()  # columns 8..14 see no brighter neighbour
    total = h51 + h56
    assert d[51] == pytest.approx(np.sqrt(h51) / np.sqrt(total), rel=1e-6)
    assert d[56] == pytest.approx(np.sqrt(h56) / np.sqrt(total), rel=1e-6)


def test_hog_ramp_hand_computed():
    x = np.tile(np.arange(16.0), (16, 1)) * 0.01
    d = hog_descriptor(x)[0]
    assert d.shape == (31,)
    want = np.zeros(31)
    # every gradient points right (directed bin 0); each of the four block-normalized
    # copies saturates at 0.2 and the UoCTTI projection sums them times 0.5
    want[0] = 0.4
    want[18] = 0.4
    want[27:] = 0.2 / np.sqrt(18)
    np.testing.assert_allclose(d, want, atol=1e-12)
    d = hog_descriptor(x[:, ::-1])[0]  # pointing left: directed bin 9
    assert d[9] == pytest.approx(0.4) and d[18] == pytest.approx(0.4) and d[0] == 0


def test_hog_weak_gradient_not_saturated():
    a = 3e-6
    x = np.tile(np.arange(16.0), (16, 1)) * a
    d = hog_descriptor(x)[0]
    w = np.array(
        [((i + 0.5) / 16 + 0.5) if i < 8 else (1.5 - (i + 0.5) / 16) for i in range(1, 15)]
    )
    h0 = 2 * a * w.sum() ** 2
    f = 1 / np.sqrt(4 * h0**2 + 1e-4)
    v = min(0.2, f * h0)
    assert v < 0.2
    assert d[0] == pytest.approx(0.5 * 4 * v) and d[18] == pytest.approx(0.5 * 4 * v)
    assert d[27] == pytest.approx(v / np.sqrt(18))


def test_dims_determinism_and_fast_path():
    rng = np.random.default_rng(0)
    img = rng.random((48, 64))
    before = img.copy()
    pts = np.array([[0, 0], [10, 20], [47, 63], [24, 3], [30, 60]])
    for kind, dim in DIMENSIONS.items():
        f = descriptor(img, pts, kind)
        assert f.shape == (5, dim) and f.dtype == np.float32
        np.testing.assert_array_equal(f, descriptor(img, pts, kind))
    np.testing.assert_array_equal(img, before)
    w = windows(img, pts)
    np.testing.assert_allclose(descriptor(img, pts, "lbp"), lbp_descriptor(w), atol=1e-6)
    np.testing.assert_allclose(descriptor(img, pts, "hog"), hog_descriptor(w), atol=1e-6)
    both = descriptor(img, pts, "sift-hog")
    np.testing.assert_array_equal(both[:, :128], descriptor(img, pts, "sift"))
    assert parse_kind("HOG+SIFT") == ("sift", "hog")
    with pytest.raises(ValueError):
        parse_kind("surf")


def test_sift_sees_the_window():
    img = np.zeros((64, 64))
    img[:, 32:] = 1.0
    f = descriptor(img, np.array([[32, 32], [32, 8]]), "sift")
    assert f[0].sum() > 0  # an edge in the window
    assert f[1].sum() == 0  # flat window (the edge is 24 px away)


def test_hog_one_cell_shortcut_equals_block_normalization():
    from skyline.edges.features import _hog_cells_from_hist

    hist = (
        np.random.default_rng(5).random((7, 1, 1, 18))
        * np.array([1e-3, 0.1, 5.0])[np.arange(7) % 3, None, None, None]
    )
    np.testing.assert_allclose(
        _hog_cells_from_hist(hist, 9),
        _hog_cells_from_hist(hist, 9, one_cell_shortcut=False),
        rtol=1e-12,
        atol=1e-15,
    )


def test_multi_cell_dimensions():
    img = np.random.default_rng(2).random((16, 16))
    assert hog_descriptor(img, cell_size=8).shape == (1, 4 * 31)
    assert lbp_descriptor(img, cell_size=8).shape == (1, 4 * 58)
