import numpy as np
import pytest

from skyline.data.metrics import dice, extent_errors, mean_abs_error, pixel_accuracy, share_below


def test_mean_abs_error_eq_4_1():
    gt = np.array([10, 10, 12, 14], np.float32)
    d = np.array([11, 8, 12, 17], np.float32)
    assert mean_abs_error(d, gt) == pytest.approx((1 + 2 + 0 + 3) / 4)


def test_mean_abs_error_excludes_nan_columns_partial_extent():
    gt = np.array([np.nan, 5, 5, 5, np.nan])
    d = np.array([1, 6, np.nan, 5, 9])
    assert mean_abs_error(d, gt) == pytest.approx(0.5)
    assert extent_errors(d, gt) == (2, 1)
    assert np.isnan(mean_abs_error(np.full(3, np.nan), np.ones(3)))
    with pytest.raises(ValueError):
        mean_abs_error(np.ones(3), np.ones(4))


def test_pixel_accuracy_and_dice():
    gt = np.zeros((4, 4), bool)
    gt[:2] = True
    pred = gt.copy()
    pred[2, 0] = True  # one false positive of 16 pixels
    assert pixel_accuracy(pred, gt) == pytest.approx(15 / 16)
    assert dice(pred, gt) == pytest.approx(2 * 8 / (9 + 8))
    assert dice(np.zeros((2, 2)), np.zeros((2, 2))) == 1.0


def test_share_below():
    e = np.array([0.5, 1.0, 4.9, 5.0, np.nan])
    assert share_below(e, 5.0) == pytest.approx(3 / 5)
    assert share_below(e, 5.0, inclusive=True) == pytest.approx(4 / 5)
    assert share_below(e, 1.0) == pytest.approx(1 / 5)
