"""Nodal costs of the edge-based method (thesis 3.3)."""

import numpy as np
import pytest

from skyline.dp import shortest_path
from skyline.edges.costs import (
    classified_edge_cost,
    gradient_cost,
    normalize_scores,
    score_cost,
    score_gradient_cost,
)


def _step_image():
    img = np.full((40, 80), 0.8)  # bright sky
    rows = (20 + 6 * np.sin(np.arange(80) / 9)).round().astype(int)
    for j, r in enumerate(rows):
        img[r:, j] = 0.2  # dark ground
    return img, rows


def test_gradient_cost_range_and_minimum_on_the_boundary():
    img, rows = _step_image()
    gr = gradient_cost(img, w1=0.5, sigma=1.0)
    assert gr.shape == img.shape and gr.min() >= 0 and gr.max() <= 1
    # far from the boundary the gradient is ~0: cost ~ (1 - w1) = 0.5
    assert gr[2, 40] == pytest.approx(0.5, abs=0.02)
    # the strongest, continuous curve is the skyline (with cheap links: eq. 2.3's
    # |i - k| at full weight would favour a straighter path on this wavy boundary)
    res = shortest_path(gr, delta=1, link_weight=0.1)
    assert np.all(np.abs(res.rows - rows) <= 1.5)


def test_gradient_cost_weights():
    img, _ = _step_image()
    only_grad = gradient_cost(img, w1=0.0, sigma=1.0)
    only_diff = gradient_cost(img, w1=1.0, sigma=1.0)
    np.testing.assert_allclose(
        0.5 * only_grad + 0.5 * only_diff, gradient_cost(img, w1=0.5, sigma=1.0)
    )
    assert only_grad.min() == 0.0  # 1 - normalized max gradient
    np.testing.assert_array_equal(only_diff[:, -1], 0.0)  # last stage has no next node


def test_normalize_scores_reversed_on_edges_only():
    edges = np.zeros((3, 4), bool)
    edges[1, :] = True
    dec = np.array([[9, 9, 9, 9], [-2.0, 0.0, 2.0, 1.0], [9, 9, 9, 9]])
    s = normalize_scores(dec, edges)
    np.testing.assert_allclose(s[1], [1.0, 0.5, 0.0, 0.25])
    assert np.isnan(s[0]).all() and np.isnan(s[2]).all()


def test_classified_variants_prefer_scored_line_and_fill_gaps():
    h, w = 20, 30
    ep = np.zeros((h, w), bool)
    ep[5, 1:-1] = True
    ep[12, 1:-1] = True
    ep[12, 14:17] = False  # a 3-column gap in the lower line
    scores = np.full((h, w), np.nan)
    scores[5] = 0.9  # upper line: unlikely horizon
    scores[12] = 0.05  # lower line: likely horizon
    # binary edges: the gap-free upper line wins (no dummy nodes)
    r_bin = shortest_path(classified_edge_cost(ep, tog=4, dummy_cost=10.0), link_weight=1.0)
    np.testing.assert_array_equal(r_bin.rows[1:-1], 5)
    # scores: the lower line wins despite its gap, which dummy nodes fill
    r_sc = shortest_path(score_cost(ep, scores, tog=4, dummy_cost=1.0), link_weight=1.0)
    np.testing.assert_array_equal(r_sc.rows[1:-1], 12)
    assert r_sc.found
    gr = np.zeros((h, w))
    r_mix = shortest_path(
        score_gradient_cost(ep, scores, gr, w2=0.5, tog=4, dummy_cost=1.0), link_weight=1.0
    )
    np.testing.assert_array_equal(r_mix.rows[1:-1], 12)
    # border columns are dummy nodes (Canny has no edges there)
    c = classified_edge_cost(ep, dummy_cost=7.0)
    assert np.all(c[:, 0] == 7.0) and np.all(c[:, -1] == 7.0)


LIE = dict(
    delta=1,
    tog=4,
    edge_cost=1.0,
    dummy_cost=10.0,
    fallback_cost=1e6,
    canny_sigma=2**0.5,
    canny_percent_not_edges=0.7,
)
COSTS = dict(w1=0.5, w2=0.5, gradient_sigma=2.0, tog=4, edge_cost=1.0, dummy_cost=10.0)
DP = dict(delta=1, link_weight=0.0, intra_stage=False)  # no smoothing: the paths follow the sine


def test_edge_method_paths_follow_the_step_and_fall_back_without_edges():
    from skyline.data.metrics import mean_abs_error
    from skyline.edges.paths import EDGE_METHODS, edge_method_paths

    img, rows = _step_image()
    eplus = np.zeros(img.shape, bool)
    eplus[rows, np.arange(80)] = True  # the classified edges lie on the skyline
    scores = np.where(eplus, 1.0, 0.0)
    before = img.copy()
    out = edge_method_paths(img, eplus, scores, LIE, COSTS, DP)
    assert tuple(out) == EDGE_METHODS and np.array_equal(img, before)
    for name, (r, seconds, fell_back) in out.items():
        assert mean_abs_error(r.rows, rows) <= 1.0, name
        assert seconds > 0 and fell_back is False, name
    # the classified paths: exactly the edges they are given, at the edge cost
    r = out["cls_edges"][0]
    np.testing.assert_array_equal(r.rows, rows)
    # no classified edge at all: the classified methods cross the image at the fallback cost
    out = edge_method_paths(img, np.zeros(img.shape, bool), np.zeros(img.shape), LIE, COSTS, DP)
    assert all(out[m][2] for m in ("cls_edges", "cls_scores", "cls_scores_gr"))
    assert not out["lie"][2] and not out["gr"][2]
    assert out["cls_edges"][0].total_cost >= LIE["fallback_cost"]
