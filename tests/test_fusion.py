"""Fusion of DCSI and edges / gradients (thesis 4.5.5, eqs. 4.2, 4.3, 3.11)."""

import numpy as np
import pytest
from test_dcsi import keypoints, scene

from skyline.data.metrics import mean_abs_error
from skyline.dp import shortest_path
from skyline.edgeless import dcsi, fusion
from skyline.edgeless.patches import extract_patches
from skyline.edges.msee import canny


def test_boost_equations():
    s = np.array([[0.2, 0.9], [0.5, 0.1]])
    e = np.array([[True, False], [False, True]])
    before = s.copy()
    np.testing.assert_allclose(fusion.boosted_score(s, e, 0.3), [[0.5, 0.9], [0.5, 0.4]])
    np.testing.assert_allclose(
        fusion.boosted_cost(s, e, 0.3), 1.3 - np.array([[0.5, 0.9], [0.5, 0.4]])
    )
    np.testing.assert_array_equal(s, before)
    assert fusion.boosted_cost(s, e, 0.3).min() >= 0
    with pytest.raises(ValueError):
        fusion.boosted_score(s, e[:1], 0.3)


def test_gradient_fusion_is_eq_3_11():
    rng = np.random.default_rng(0)
    s, gr = rng.random((5, 6)), rng.random((5, 6))
    np.testing.assert_allclose(fusion.gradient_fused_cost(s, gr, 0.5), 0.5 * (1 - s) + 0.5 * gr)
    np.testing.assert_allclose(fusion.gradient_fused_cost(s, gr, 1.0), 1 - s)
    np.testing.assert_allclose(
        fusion.fused_cost("gr", s, gr=gr, w2=0.25), 0.25 * (1 - s) + 0.75 * gr
    )
    with pytest.raises(ValueError):
        fusion.fused_cost("canny", s)


def test_edge_boost_overrides_a_stronger_decoy_band():
    """A DCSI whose strongest band is a cloud decoy: DP on the DCSI follows the decoy,
    the Canny-boosted DCSI (eq. 4.2) follows the edge-supported true skyline."""
    h, w = 40, 60
    true_rows = (25 + 3 * np.sin(np.arange(w) / 6)).round().astype(int)
    decoy = np.full(w, 10)
    s = np.full((h, w), 0.1)
    s[true_rows, np.arange(w)] = 0.7
    s[decoy, np.arange(w)] = 0.9
    edges = np.zeros((h, w), bool)
    edges[true_rows, np.arange(w)] = True
    plain = shortest_path(dcsi.score_to_cost(s), delta=1, link_weight=0.0)
    assert mean_abs_error(plain.rows, decoy.astype(np.float32)) == 0
    fused = shortest_path(fusion.boosted_cost(s, edges, 0.5), delta=1, link_weight=0.0)
    assert mean_abs_error(fused.rows, true_rows.astype(np.float32)) == 0
    # too small a boost keeps the decoy
    weak = shortest_path(fusion.boosted_cost(s, edges, 0.1), delta=1, link_weight=0.0)
    assert mean_abs_error(weak.rows, decoy.astype(np.float32)) == 0


def test_fused_detection_on_constructed_scene():
    train_img, train_gt = scene(10)
    pts, labels = keypoints(train_gt, train_img.shape[0])
    model = dcsi.train_svm(extract_patches(train_img, pts), labels)
    img, gt = scene(12)
    gray = img / 255.0
    s = dcsi.dcsi(gray, model)
    e = canny(gray)
    assert e.dtype == bool and e.shape == gray.shape
    res = shortest_path(fusion.boosted_cost(s, e, 0.5), delta=1, link_weight=0.0)
    assert mean_abs_error(res.rows, gt) <= 1.0
    e2 = fusion.edge_map(gray, "msee")
    res = shortest_path(fusion.boosted_cost(s, e2, 0.5), delta=1, link_weight=0.0)
    assert mean_abs_error(res.rows, gt) <= 1.0
