"""DCSI / mDCSI (thesis 3.5): fast paths equal the per-patch reference; border handling;
a constructed skyline is detected within 1 px."""

import numpy as np
import pytest

from skyline.data.metrics import mean_abs_error
from skyline.edgeless import dcsi
from skyline.edgeless.patches import (
    PAD_AFTER,
    PAD_BEFORE,
    PATCH_SIZE,
    extract_patches,
    normalize_patches,
    pad,
)


def scene(seed, h=64, w=160):
    """A constructed mountain photo: bright noisy sky above a known ridge, dark textured
    ground below. Returns (uint8 image, gt_rows = first ground row per column)."""
    rng = np.random.default_rng(seed)
    c = np.arange(w)
    phase = rng.uniform(0, 2 * np.pi)
    gt = np.round(h * 0.45 + 9 * np.sin(c / 17.0 + phase) + 4 * np.sin(c / 5.3)).astype(int)
    r = np.arange(h)[:, None]
    sky = 0.75 + 0.15 * (r / h) + rng.normal(0, 0.02, (h, w))
    ground = 0.35 + 0.12 * rng.standard_normal((h, w))
    img = np.where(r >= gt[None, :], ground, sky)
    return (np.clip(img, 0, 1) * 255).round().astype(np.uint8), gt.astype(np.float32)


def keypoints(gt, h, n_neg=300, seed=0):
    """Positives on the truth, negatives at least 4 rows away (like skyline.edges.sampling)."""
    rng = np.random.default_rng(seed)
    w = len(gt)
    pos = np.stack([gt.astype(int), np.arange(w)], axis=1)
    neg = []
    while len(neg) < n_neg:
        rr, cc = rng.integers(0, h), rng.integers(0, w)
        if abs(rr - gt[cc]) > 4:
            neg.append((rr, cc))
    points = np.concatenate([pos, np.array(neg)])
    labels = np.r_[np.ones(len(pos), bool), np.zeros(n_neg, bool)]
    return points, labels


def random_points(rng, h, w, n=200):
    pts = np.stack([rng.integers(0, h, n), rng.integers(0, w, n)], axis=1)
    corners = np.array([[0, 0], [0, w - 1], [h - 1, 0], [h - 1, w - 1], [3, 5], [h - 2, w - 7]])
    return np.concatenate([pts, corners])


@pytest.mark.parametrize("normalization", ["global", "minmax", "zscore"])
def test_svm_fast_path_equals_reference(normalization):
    rng = np.random.default_rng(1)
    img, _ = scene(3)
    img = img.copy()
    img[:12, :20] = 200  # flat corner: flat patches normalize to zeros in both paths
    model = dcsi.SVMModel(coef=rng.normal(size=256), intercept=-0.4, normalization=normalization)
    before = img.copy()
    fast = dcsi.decision_values(img, model)
    np.testing.assert_array_equal(img, before)  # input not modified
    pts = random_points(rng, *img.shape)
    ref = dcsi.decision_reference(img, model, pts)
    np.testing.assert_allclose(fast[pts[:, 0], pts[:, 1]], ref, atol=1e-5, rtol=0)
    assert fast.shape == img.shape
    # the full per-row reference agrees everywhere, borders included
    np.testing.assert_allclose(fast, dcsi.decision_reference(img, model), atol=1e-5, rtol=0)


def test_border_is_edge_replication():
    gray = np.arange(20 * 30, dtype=float).reshape(20, 30) / 600.0
    p = pad(gray)
    assert p.shape == (20 + PATCH_SIZE - 1, 30 + PATCH_SIZE - 1)
    assert PAD_BEFORE == 8 and PAD_AFTER == 7
    patch = extract_patches(gray, [[0, 0]], "global").reshape(16, 16)
    # pixel (0, 0) sits at (8, 8); everything above/left replicates row/col 0
    assert patch[8, 8] == pytest.approx(2 * gray[0, 0] - 1)
    np.testing.assert_allclose(patch[:9, :9], 2 * gray[0, 0] - 1)
    np.testing.assert_allclose(patch[8, 8:], 2 * gray[0, :8] - 1)
    last = extract_patches(gray, [[19, 29]], "global").reshape(16, 16)
    np.testing.assert_allclose(last[8:, 8:], 2 * gray[19, 29] - 1)  # 7 replicated after
    with pytest.raises(ValueError):
        extract_patches(gray, [[20, 0]])


def test_normalizations_range():
    rng = np.random.default_rng(0)
    x = rng.random((50, 256)) * 0.3 + 0.2
    mm = normalize_patches(x, "minmax")
    np.testing.assert_allclose(mm.min(1), -1)
    np.testing.assert_allclose(mm.max(1), 1)
    g = normalize_patches(x, "global")
    assert g.min() >= -1 and g.max() <= 1
    z = normalize_patches(x, "zscore")
    np.testing.assert_allclose(z.mean(1), 0, atol=1e-12)
    np.testing.assert_allclose(z.std(1), 1, atol=1e-9)
    assert not normalize_patches(np.full((2, 256), 0.5), "minmax").any()
    with pytest.raises(ValueError):
        normalize_patches(x, "bogus")


def test_tiny_image_has_a_score_everywhere():
    model = dcsi.SVMModel(coef=np.linspace(-1, 1, 256), intercept=0.0)
    img = np.array([[0.1, 0.9, 0.4]])
    fast = dcsi.decision_values(img, model)
    np.testing.assert_allclose(fast, dcsi.decision_reference(img, model), atol=1e-9)


def test_mdcsi_keeps_m_highest_per_column():
    rng = np.random.default_rng(0)
    s = rng.random((40, 7))
    out = dcsi.mdcsi(s, m=5, c=-1.0)
    assert ((out != -1.0).sum(axis=0) == 5).all()
    for j in range(7):
        kept = np.sort(out[out[:, j] != -1.0, j])
        np.testing.assert_allclose(kept, np.sort(s[:, j])[-5:])
    np.testing.assert_array_equal(dcsi.mdcsi(s, m=100), s)
    # ties: exactly m kept, upper rows first
    t = dcsi.mdcsi(np.ones((10, 2)), m=3, c=0.0)
    assert t[:3].all() and not t[3:].any()


def test_scores_in_unit_interval():
    img, _ = scene(0)
    model = dcsi.SVMModel(
        coef=np.random.default_rng(0).normal(size=256), intercept=0.1, platt_a=0.7, platt_b=-0.2
    )
    for norm in ("minmax", "sigmoid"):
        s = dcsi.dcsi(img, model, score_norm=norm)
        assert s.min() >= 0 and s.max() <= 1
    s = dcsi.dcsi(img, model, "minmax")
    assert s.min() == 0 and s.max() == 1


@pytest.mark.parametrize("normalization", ["global", "minmax"])
def test_constructed_skyline_detected_within_1px(normalization):
    train_img, train_gt = scene(10)
    pts, labels = keypoints(train_gt, train_img.shape[0])
    model = dcsi.train_svm(
        extract_patches(train_img, pts, normalization), labels, normalization=normalization
    )
    img, gt = scene(11)
    score = dcsi.dcsi(img, model)
    for s in (score, dcsi.mdcsi(score, m=10, c=0.0)):
        res = dcsi.detect_path(s, delta=1)
        assert mean_abs_error(res.rows, gt) <= 1.0


def test_svm_model_roundtrip(tmp_path):
    img, gt = scene(10)
    pts, labels = keypoints(gt, img.shape[0], n_neg=100)
    model = dcsi.train_svm(extract_patches(img, pts), labels)
    dcsi.save_model(model, tmp_path / "m.npz")
    back, meta = dcsi.load_model(tmp_path / "m.npz")
    np.testing.assert_array_equal(back.coef, model.coef)
    assert back.platt_a == model.platt_a and meta["n_train"] == len(labels)
    np.testing.assert_array_equal(dcsi.dcsi(img, back, "sigmoid"), dcsi.dcsi(img, model, "sigmoid"))
    (tmp_path / "bad.npz").write_bytes(b"garbage")
    with pytest.raises(ValueError, match="bad.npz"):
        dcsi.load_model(tmp_path / "bad.npz")


def test_region_values_equal_full_image():
    """Inside a region the fast paths give exactly the full image's values (the CNN is run
    on windows, each output pixel still sees its whole patch); NaN outside; the min-max
    DCSI is normalized over the region and scores 0 outside."""
    from skyline.edgeless import cnn

    img, _ = scene(5, h=70, w=200)
    rng = np.random.default_rng(2)
    region = np.zeros(img.shape, bool)
    region[10:40, :70] = True
    region[30:66, 70:150] = True
    region[0:5, 190:] = True
    net = cnn.PatchCNN()
    svm = dcsi.SVMModel(coef=rng.normal(size=256), intercept=0.1)
    for model in (net, svm):
        full = dcsi.decision_values(img, model)
        part = dcsi.decision_values(img, model, region)
        np.testing.assert_allclose(part[region], full[region], atol=1e-5, rtol=0)
        assert np.isnan(part[~region]).all()
        s = dcsi.dcsi(img, model, "minmax", region=region)
        assert s[region].min() == 0.0 and s[region].max() == 1.0 and (s[~region] == 0).all()
    with pytest.raises(ValueError, match="region has shape"):
        dcsi.decision_values(img, net, region[:, :10])


def test_windows_cover_the_block_spans():
    region = np.zeros((50, 300), bool)
    region[10:20, :128] = True  # two blocks with one span: merged
    region[0:50, 128:192] = True  # a tall block: its own window
    region[5:8, 256:] = True
    spans = dcsi.block_spans(region, 64)
    np.testing.assert_array_equal(spans, [[10, 20], [10, 20], [0, 50], [0, 0], [5, 8]])
    wins = dcsi._windows(spans, 64, 300)
    assert wins == [(10, 20, 0, 128), (0, 50, 128, 192), (5, 8, 256, 300)]
    covered = np.zeros_like(region)
    for r0, r1, c0, c1 in wins:
        covered[r0:r1, c0:c1] = True
    assert covered[region].all()
