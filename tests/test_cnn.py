"""The 3.4.1 CNN: fully convolutional DCSI equals the per-patch reference; seeded
training; state_dict round trip with weights_only=True."""

import numpy as np
import pytest
import torch
from constructed import ridge_photo
from test_dcsi import keypoints, random_points, scene

from skyline.data.metrics import mean_abs_error
from skyline.edgeless import cnn, dcsi
from skyline.edgeless.patches import extract_patches

torch.set_num_threads(1)


def test_architecture_matches_thesis():
    net = cnn.PatchCNN()
    assert net.conv1.out_channels == 4 and net.conv1.kernel_size == (5, 5)
    assert net.conv2.out_channels == 8 and net.conv2.kernel_size == (3, 3)
    assert net.fc.in_features == 8 * 2 * 2
    assert net(torch.zeros(3, 1, 16, 16)).shape == (3,)


@pytest.mark.parametrize("activation", ["sigmoid", "tanh"])
def test_dense_equals_per_patch_reference(activation):
    torch.manual_seed(5)
    net = cnn.PatchCNN(activation=activation)
    with torch.no_grad():  # larger weights than the init, so differences would show
        for p in net.parameters():
            p.mul_(3.0)
    img, _ = scene(4, h=50, w=90)
    rng = np.random.default_rng(2)
    pts = random_points(rng, *img.shape)
    dense = dcsi.decision_values(img, net)
    ref = dcsi.decision_reference(img, net, pts)
    assert np.ptp(ref) > 0.1
    np.testing.assert_allclose(dense[pts[:, 0], pts[:, 1]], ref, atol=1e-5, rtol=0)
    # banded evaluation (chunk_rows) gives the same answer
    from skyline.edgeless.patches import pad

    banded = cnn.dense_logits(net, 2 * pad(img / 255.0) - 1, chunk_rows=7)
    np.testing.assert_allclose(banded, dense, atol=1e-6)


def test_training_is_seeded_and_detects_constructed_skyline(tmp_path):
    img, gt = scene(10)
    pts, labels = keypoints(gt, img.shape[0], n_neg=160)
    x = extract_patches(img, pts)
    a = cnn.train(x, labels, epochs=25, seed=3, threads=1)
    b = cnn.train(x, labels, epochs=25, seed=3, threads=1)
    for pa, pb in zip(a.model.parameters(), b.model.parameters()):
        torch.testing.assert_close(pa, pb, rtol=0, atol=0)
    assert a.train_accuracy > 0.95
    test_img, test_gt = scene(11)
    score = dcsi.dcsi(test_img, a.model, score_norm="sigmoid")
    for s in (score, dcsi.mdcsi(score, m=10)):
        assert mean_abs_error(dcsi.detect_path(s).rows, test_gt) <= 1.0
    # state_dict round trip, weights_only loading
    cnn.save(a.model, tmp_path / "c.pt", meta={"epochs": 25})
    same, _ = cnn.load(tmp_path / "c.pt")
    np.testing.assert_array_equal(
        dcsi.decision_values(test_img, same), dcsi.decision_values(test_img, a.model)
    )
    # read for inference: the numpy network (skyline.edgeless.patch_net), to float32 rounding
    back, meta = dcsi.load_model(tmp_path / "c.pt")
    assert meta == {"epochs": 25} and dcsi.is_cnn(back)
    np.testing.assert_allclose(
        dcsi.decision_values(test_img, back), dcsi.decision_values(test_img, a.model), atol=1e-4
    )
    state = torch.load(tmp_path / "c.pt", weights_only=True)
    assert "conv1.weight" in state


def cloudy_ridge(rng):
    """A constructed photo with a white cloud bank in the sky and a snow field on the
    ground, whose edges are the negatives a patch classifier must learn (real photos'
    cloud tops and snow lines)."""
    rgb, mask, rows = ridge_photo(rng)
    top = int(rng.integers(4, 10))
    rgb = rgb.copy()
    rgb[top : top + 12, 30:290] = 250
    snow = int(rows.max()) + 12 + int(rng.integers(0, 6))
    rgb[snow : snow + 10, 20:300] = 235
    return rgb, mask, rows


def test_keypoint_patches_of_photos():
    from skyline.edgeless.patches import keypoint_patches

    rng = np.random.default_rng(4)
    photos = [cloudy_ridge(rng) for _ in range(2)]
    images, truths = [p[0] for p in photos], [p[2] for p in photos]
    x, y = keypoint_patches(images, truths, n_pos=40, n_neg=30, seed=1)
    assert x.shape == (len(y), 256) and x.min() >= -1 and x.max() <= 1
    # 40 positives and 30 negatives (on the cloud's and the snow's MSEE edges) per photo
    assert y.sum() == 80 and (~y).sum() == 60
    neg = x[~y].reshape(-1, 16, 16)
    assert (neg.max(axis=(1, 2)) > 0.8).all()  # every negative touches the cloud or the snow
    # a positive straddles the ridge: bright sky in its upper half, dark ground below
    pos = x[y].reshape(-1, 16, 16)
    assert (pos[:, :6].mean(axis=(1, 2)) > pos[:, 10:].mean(axis=(1, 2)) + 0.3).mean() > 0.9
    x2, y2 = keypoint_patches(images, truths, n_pos=40, n_neg=30, seed=1)
    np.testing.assert_array_equal(x, x2)
    np.testing.assert_array_equal(y, y2)
    with pytest.raises(ValueError, match="2 images and 1 truths"):
        keypoint_patches(images, truths[:1])
    # with clahe_clip: the same key points (of the photo's own MSEE edges), the patches
    # cut from its equalized grey, where the faint contrasts are stronger
    from skyline.data.image import clahe, to_gray
    from skyline.edges.msee import msee
    from skyline.edges.sampling import sample_keypoints

    xc, yc = keypoint_patches(images, truths, n_pos=40, n_neg=30, seed=1, clahe_clip=2.0)
    np.testing.assert_array_equal(yc, y)
    assert np.abs(xc - x).max() > 0.05
    pts, _ = sample_keypoints(
        truths[0], msee(images[0]), n_pos=40, n_neg=30, margin=5, seed=1 * 1000003
    )
    np.testing.assert_array_equal(
        xc[:70], extract_patches(clahe(to_gray(images[0]), 2.0), pts, "global")
    )


def test_train_on_photos_learns_the_ridges():
    rng = np.random.default_rng(7)
    photos = [cloudy_ridge(rng) for _ in range(4)]
    res = cnn.train_on_photos(
        [p[0] for p in photos[:3]],
        [p[2] for p in photos[:3]],
        n_pos=120,
        n_neg=120,
        max_patches=500,
        epochs=15,
        seed=2,
        threads=1,
    )
    again = cnn.train_on_photos(
        [p[0] for p in photos[:3]],
        [p[2] for p in photos[:3]],
        n_pos=120,
        n_neg=120,
        max_patches=500,
        epochs=15,
        seed=2,
        threads=1,
    )
    for pa, pb in zip(res.model.parameters(), again.model.parameters()):
        torch.testing.assert_close(pa, pb, rtol=0, atol=0)
    assert res.train_accuracy > 0.9
    # the key points of a photo it did not train on: the ridge told from cloud and snow edges
    from skyline.edgeless.patches import keypoint_patches

    x, y = keypoint_patches([photos[3][0]], [photos[3][2]], n_pos=120, n_neg=120, seed=9)
    pred = cnn.patch_logits(res.model, x.astype(np.float32)) > 0
    assert (pred == y).mean() > 0.9 and (~y).sum() > 50
