"""The chapter-6 methods on tiny scenes: ALE-style DP, FCN-8s and SegNet training, DCSI + DP."""

import numpy as np
import pandas as pd
import pytest
import torch

from skyline.data.metrics import mean_abs_error, pixel_accuracy
from skyline.segment import ale, sky_from_rows
from skyline.segment.fcn import FCN8s, bilinear_kernel
from skyline.segment.segnet import SegNet
from skyline.segment.training import (
    TrainParams,
    build_network,
    load_network,
    predict_sky,
    prepare_batch,
    save_network,
    train_network,
)


@pytest.fixture(autouse=True)
def _one_torch_thread():
    """Small, single-threaded tests (the machine is shared); restore afterwards."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def _scenes(n, h=48, w=64, seed=0):
    """Blue-ish smooth sky over a brown textured ridge with a known skyline."""
    rng = np.random.default_rng(seed)
    images, skies, rows_all = [], [], []
    for _ in range(n):
        cols = np.arange(w)
        rows = h * (
            0.45 + 0.15 * np.sin(cols / w * 2 * np.pi * rng.uniform(0.5, 1.5) + rng.uniform(0, 6))
        )
        rows = np.round(rows).astype(np.float32)
        sky = sky_from_rows(rows, h)
        img = np.empty((h, w, 3), np.float64)
        grad = np.linspace(0, 30, h)[:, None]
        img[..., 0] = np.where(sky, 110 + grad, 95)
        img[..., 1] = np.where(sky, 150 + grad, 80)
        img[..., 2] = np.where(sky, 220, 60)
        img += np.where(sky, 3.0, 25.0)[..., None] * rng.standard_normal((h, w, 1))
        images.append(np.clip(img, 0, 255).astype(np.uint8))
        skies.append(sky)
        rows_all.append(rows)
    return images, skies, rows_all


def test_boundary_cost_data_term():
    p = np.full((6, 3), 0.1)
    p[:2, 0] = 0.9  # column 0: sky above row 2
    p[:4, 1] = 0.9  # column 1: sky above row 4
    p[:, 2] = 0.9  # column 2: all sky
    c = ale.boundary_cost(p, grad_weight=0)
    assert c.shape == (7, 3)
    np.testing.assert_array_equal(np.argmin(c, axis=0), [2, 4, 6])
    # the data term of r is the cost of rows < r sky and rows >= r ground
    r = 3
    expect = -np.log(p[:r, 0]).sum() - np.log(1 - p[r:, 0]).sum()
    assert c[r, 0] == pytest.approx(expect)


def test_ale_recovers_skyline():
    images, skies, rows = _scenes(5)
    params = ale.ALEParams(
        work_width=64, n_rectangles=20, samples_per_image=400, n_trees=20, delta=4
    )
    clf, info = ale.train_classifier(images[:3], skies[:3], params)
    assert info["n_features"] == len(ale.feature_names(params))
    for image, sky, gt in zip(images[3:], skies[3:], rows[3:]):
        before = image.copy()
        pred, prow = ale.segment_ale(clf, image, params)
        np.testing.assert_array_equal(image, before)
        assert pred.shape == sky.shape and pred.dtype == bool
        assert pixel_accuracy(pred, sky) > 0.97
        assert mean_abs_error(prow, gt) < 1.5


def test_ale_full_size_rows_from_working_size():
    images, skies, rows = _scenes(3, h=60, w=80)
    params = ale.ALEParams(
        work_width=40, n_rectangles=10, samples_per_image=300, n_trees=10, delta=4
    )
    clf, _ = ale.train_classifier(images[:2], skies[:2], params)
    pred, prow = ale.segment_ale(clf, images[2], params)
    assert pred.shape == (60, 80) and prow.shape == (80,)
    assert mean_abs_error(prow, rows[2]) < 3.0


def test_bilinear_kernel_upsamples_constant():
    up = torch.nn.ConvTranspose2d(1, 1, 4, stride=2, padding=1, bias=False)
    with torch.no_grad():
        up.weight.copy_(bilinear_kernel(1, 4))
    out = up(torch.ones(1, 1, 5, 5))
    assert out.shape[-2:] == (10, 10)
    assert torch.allclose(out[..., 1:-1, 1:-1], torch.ones(1, 1, 8, 8))


@pytest.mark.parametrize("arch", ["fcn8s", "fcn16s", "fcn32s", "segnet"])
def test_network_shapes(arch):
    torch.manual_seed(0)
    if arch == "segnet":
        net = build_network(arch, dict(widths=(4, 8, 8), convs=(1, 1, 1), input_size=(37, 50)))
    else:
        net = build_network(arch, dict(widths=(4, 4, 8, 8, 8), head=8))
        assert net.fusion_stride == int(arch[3:-1])
    x = torch.rand(2, 3, 37, 50)
    assert net(x).shape == (2, 2, 37, 50)  # FCN crops, SegNet unpools to odd sizes
    if arch != "segnet":
        with pytest.raises(ValueError):
            build_network(arch, dict(fusion_stride=4))


@pytest.mark.parametrize("arch", ["fcn8s", "segnet"])
def test_network_overfits_tiny_set(arch, tmp_path):
    images, skies, _ = _scenes(4, h=32, w=48)
    if arch == "fcn8s":
        net = FCN8s(widths=(8, 8, 16, 16, 16), head=16, dropout=0.0)
    else:
        net = SegNet(widths=(8, 16, 16), convs=(1, 1, 1), input_size=(32, 48))
    x, y = prepare_batch(images, skies, (32, 48))
    params = TrainParams(epochs=40, batch_size=4, learning_rate=1e-2, val_fraction=0.0, flip=False)
    hist = train_network(net, x, y, params)
    losses = [h["train_loss"] for h in hist]
    assert losses[-1] < 0.35 * losses[0]
    assert losses[-1] < 0.25
    acc = np.mean([pixel_accuracy(predict_sky(net, im), sk) for im, sk in zip(images, skies)])
    assert acc > 0.95
    # save / load (weights_only) gives the same predictions
    path = tmp_path / f"{arch}.pt"
    save_network(net, path, arch, hist)
    net2, blob = load_network(path)
    assert blob["arch"] == arch and len(blob["history"]) == 40
    np.testing.assert_array_equal(predict_sky(net2, images[0]), predict_sky(net, images[0]))


def test_dcsi_dp_sky_is_above_the_path():
    from skyline.edgeless.dcsi import SVMModel
    from skyline.segment.dcsi_dp import segment_dcsi

    # a linear "horizon" detector: bright 8 rows above the pixel, dark from it down
    coef = np.vstack([np.ones((8, 16)), -np.ones((8, 16))]).ravel() / 256.0
    model = SVMModel(coef=coef, intercept=0.0)
    images, skies, rows = _scenes(1, h=48, w=64, seed=3)
    gray_image = images[0].mean(axis=2).astype(np.uint8)
    sky, prow = segment_dcsi(gray_image, model, delta=2, link_weight=0.1)
    assert mean_abs_error(prow, rows[0]) < 1.0
    np.testing.assert_array_equal(sky, sky_from_rows(prow, 48))
    assert pixel_accuracy(sky, skies[0]) > 0.98


def test_saved_network_bytes_do_not_depend_on_the_file_name(tmp_path):
    """Same network, same history -> same bytes, whatever the path (same config and seed,
    byte-identical results); the file loads back with weights_only=True."""
    import torch

    from skyline.segment.training import build_network, load_network, save_network

    torch.manual_seed(0)
    net = build_network("segnet", {"widths": [4], "convs": [1]})
    hist = [{"epoch": 1, "train_loss": 0.5}]
    save_network(net, tmp_path / "a.pt", "segnet", hist)
    save_network(net, tmp_path / "b.pt", "segnet", hist)
    assert (tmp_path / "a.pt").read_bytes() == (tmp_path / "b.pt").read_bytes()
    back, blob = load_network(tmp_path / "a.pt")
    assert blob["history"] == hist
    for k, v in net.state_dict().items():
        assert torch.equal(back.state_dict()[k], v)
    assert not list(tmp_path.glob(".*.tmp"))


def test_split_config_and_training_input_size():
    from skyline.segment.training import split_config, training_input_size

    cfg = {"epochs": 3, "learning_rate": 0.01, "work_width": 64, "widths": [4, 8], "head": 8}
    params, net = split_config(cfg, seed=7)
    assert (params.epochs, params.learning_rate, params.seed) == (3, 0.01, 7)
    assert params.batch_size == TrainParams().batch_size  # not in the config: the default
    assert net == {"widths": [4, 8], "head": 8} and "epochs" in cfg
    # FCN: the median aspect (0.5, 0.5, 0.75 -> 0.5) at the work width
    assert training_input_size("fcn8s", cfg, [50, 100, 75], [100, 200, 100]) == ((32, 64), 64)
    assert training_input_size("fcn8s", {"work_width": 200}, [60], [100]) == ((120, 200), 200)
    # a thin panorama: at least 32 rows
    assert training_input_size("fcn32s", {"work_width": 64}, [10], [400]) == ((32, 64), 64)
    # SegNet: its fixed input size whatever the images
    assert training_input_size("segnet", {"input_size": [37, 50]}, [10], [400]) == ((37, 50), None)


def test_training_card_records_the_final_epoch():
    from skyline.segment.training import training_card

    net = build_network("segnet", {"widths": [4], "convs": [1]})
    hist = [
        dict(epoch=1, train_loss=0.9, val_loss=1.0, val_accuracy=0.5),
        dict(epoch=2, train_loss=0.4, val_loss=0.6, val_accuracy=0.8),
    ]
    card = training_card(
        net, "segnet", {"widths": [4], "epochs": 2}, TrainParams(epochs=2), hist, "web", 5, (37, 50)
    )
    assert (
        card["model"] == "segment_segnet"
        and card["method"] == "segnet"
        and card["train_dataset"] == "web"
    )
    assert (card["input_height"], card["input_width"], card["n_train_images"], card["epochs"]) == (
        37,
        50,
        5,
        2,
    )
    assert (card["final_train_loss"], card["final_val_loss"], card["final_val_accuracy"]) == (
        0.4,
        0.6,
        0.8,
    )
    assert card["n_parameters"] == sum(p.numel() for p in net.parameters()) > 0
    assert card["params"] == '{"epochs": 2, "widths": [4]}' and card["pretrained"] is False


def test_read_truth_sky_prefers_the_mask_file(tmp_path):
    import cv2

    from skyline.data.sky_mask import read_truth_sky

    rows = np.array([2, np.nan, 0], np.float32)
    np.testing.assert_array_equal(read_truth_sky(rows, True, None, (4, 3)).sum(axis=0), [2, 4, 0])
    np.testing.assert_array_equal(
        read_truth_sky(rows, False, float("nan"), (4, 3)).sum(axis=0), [2, 0, 0]
    )
    labels = np.full((4, 3), 255, np.uint8)
    labels[0, :] = 0  # 0 = sky: the top row
    cv2.imwrite(str(tmp_path / "mask.png"), labels)
    sky = read_truth_sky(rows, True, str(tmp_path / "mask.png"), (4, 3, 3))
    assert sky.dtype == bool and sky.sum() == 3 and sky[0].all()


def test_figure_training_curve_draws_validation_only_when_measured():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from skyline.experiments.report.segment import figure_training_curve

    h = pd.DataFrame(
        {
            "epoch": [1, 2],
            "train_loss": [0.9, 0.4],
            "val_loss": [1.0, 0.6],
            "val_accuracy": [0.5, 0.8],
        }
    )
    fig = figure_training_curve(h, "fcn8s", "web", 5, 2)
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 2 and fig.axes[0].get_yscale() == "log"
    assert "fcn8s trained from scratch on web (5 images, 2 epochs)" == fig.axes[0].get_title()
    fig2 = figure_training_curve(
        h.assign(val_loss=np.nan, val_accuracy=np.nan), "segnet", "web", 5, 2
    )
    assert len(fig2.axes) == 1 and len(fig2.axes[0].lines) == 1
    plt.close("all")


def test_segment_sky_dispatches_to_each_method():
    from skyline.segment.predict import segment_sky

    images, skies, rows = _scenes(5)
    settings = dict(work_width=64, n_rectangles=20, samples_per_image=400, n_trees=20, delta=4)
    clf, _ = ale.train_classifier(images[:3], skies[:3], ale.ALEParams(**settings, seed=0))
    sky, prow = segment_sky(images[3], "ale", clf, settings, seed=0)
    ref_sky, ref_rows = ale.segment_ale(clf, images[3], ale.ALEParams(**settings, seed=0))
    np.testing.assert_array_equal(sky, ref_sky)
    np.testing.assert_array_equal(prow, ref_rows)
    assert prow.dtype == np.float32 and mean_abs_error(prow, rows[3]) < 1.5
    # a network: the first non-sky row of its mask
    net = build_network("fcn8s", dict(widths=(4, 4, 8, 8, 8), head=8))
    sky, prow = segment_sky(images[3], "fcn8s", net, work_width=32)
    assert sky.shape == images[3].shape[:2] and prow.shape == (64,)
    from skyline.segment import rows_from_sky

    np.testing.assert_array_equal(prow, rows_from_sky(sky).astype(np.float32))
    with pytest.raises(ValueError, match="unknown segmentation method"):
        segment_sky(images[3], "svm", clf)
