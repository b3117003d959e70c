"""Training key points (thesis 3.1.2)."""

import numpy as np

from skyline.edges.sampling import sample_keypoints


def _scene(w=200, h=80):
    gt = (30 + 10 * np.sin(np.arange(w) / 20)).astype(np.float32)
    edges = np.zeros((h, w), bool)
    edges[np.round(gt).astype(int), np.arange(w)] = True  # the horizon edge
    edges[10, :] = True  # a cloud edge
    edges[60:62, ::3] = True  # ground texture
    return gt, edges


def test_counts_labels_and_positions():
    gt, edges = _scene()
    pts, lab = sample_keypoints(gt, edges, n_pos=50, n_neg=60, margin=5, seed=0)
    assert pts.shape == (110, 2) and lab.sum() == 50 and (~lab).sum() == 60
    pos, neg = pts[lab], pts[~lab]
    np.testing.assert_array_equal(pos[:, 0], np.round(gt[pos[:, 1]]))
    gaps = np.diff(pos[:, 1])
    assert gaps.min() >= 3 and gaps.max() <= 5  # uniform along the line
    assert np.all(edges[neg[:, 0], neg[:, 1]])  # negatives are edges
    assert np.all(np.abs(neg[:, 0] - gt[neg[:, 1]]) > 5)  # outside the margin
    assert len(np.unique(neg, axis=0)) == len(neg)


def test_deterministic_seeded_and_short_supply():
    gt, edges = _scene()
    a = sample_keypoints(gt, edges, n_neg=100, seed=1)
    b = sample_keypoints(gt, edges, n_neg=100, seed=1)
    c = sample_keypoints(gt, edges, n_neg=100, seed=2)
    np.testing.assert_array_equal(a[0], b[0])
    assert not np.array_equal(a[0], c[0])
    # 343 positives asked, only 200 columns: one per column; NaN columns skipped
    gt2 = gt.copy()
    gt2[:50] = np.nan
    pts, lab = sample_keypoints(gt2, edges, n_pos=343, n_neg=10**6, margin=5)
    assert lab.sum() == 150 and pts[lab][:, 1].min() == 50
    cand = edges & (np.abs(np.arange(80)[:, None] - np.nan_to_num(gt2, nan=-99)[None, :]) > 5)
    assert (~lab).sum() == cand.sum()  # all candidates taken
