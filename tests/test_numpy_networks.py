"""The shipped networks without torch: a torch state_dict file read into numpy arrays
(skyline.data.files.state_arrays_from_bytes), the sky context network's forward pass
(skyline.context.forward) and the patch CNN's (skyline.edgeless.patch_net) against torch's,
on networks with random weights and batch-norm statistics (so a wrong fold, tap order or
resize convention would show)."""

import io
import subprocess
import sys

import numpy as np
import pytest
import torch

from skyline.context import forward, network
from skyline.data.files import state_arrays_from_bytes, state_dict_to_bytes
from skyline.edgeless import cnn, dcsi, patch_net
from skyline.edgeless.patches import pad
from skyline.errors import SchemaError


def _randomized(net, seed):
    """``net`` with every weight and batch-norm statistic drawn at random (eval mode)."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name, t in net.state_dict().items():
            if t.is_floating_point():
                if name.endswith("running_var"):
                    t.copy_(0.5 + torch.rand(t.shape, generator=g))
                else:
                    t.copy_(0.4 * torch.randn(t.shape, generator=g))
    return net.eval()


def test_state_arrays_equal_torch_load_and_refuse_foreign_objects():
    net = _randomized(network.SkyContextNet(widths=(4, 6, 8, 10, 12)), 1)
    data = network.to_bytes(net, {"note": "x"})
    arrays, header = state_arrays_from_bytes(data)
    state = torch.load(io.BytesIO(data), weights_only=True)
    state.pop("__header__")
    assert sorted(arrays) == sorted(state)
    for k, v in state.items():
        assert arrays[k].dtype == v.numpy().dtype and np.array_equal(arrays[k], v.numpy()), k
    assert header["kind"] == "sky-context-net" and header["meta"] == {"note": "x"}
    # a non-contiguous tensor (a transposed view) is rebuilt by its strides
    t = torch.arange(12.0).reshape(3, 4).t()
    back, _ = state_arrays_from_bytes(state_dict_to_bytes({"t": t}, {}))
    assert np.array_equal(back["t"], t.numpy())
    # anything but tensors, a mapping and the storage types is refused, never called
    buf = io.BytesIO()
    torch.save({"__header__": torch.zeros(2, dtype=torch.uint8), "f": print}, buf)
    with pytest.raises(SchemaError, match=r"it pickles (__builtin__|builtins)\.print"):
        state_arrays_from_bytes(buf.getvalue())
    with pytest.raises(SchemaError, match="no zip archive"):
        state_arrays_from_bytes(b"not a zip")


@pytest.mark.parametrize("flip", [False, True])
def test_context_forward_equals_torch(flip):
    net = _randomized(network.SkyContextNet(widths=(8, 12, 16, 20, 24)), 2)
    model, _ = forward.from_bytes(network.to_bytes(net))
    rng = np.random.default_rng(3)
    photo = rng.integers(0, 256, (90, 150, 3), dtype=np.uint8)  # padded to 96 x 160 inside
    for width in (150, 96):  # at the photo's size and downscaled
        ours = forward.sky_probability(photo, model, width, full_size=False, flip=flip)
        theirs = forward.sky_probability(photo, net, width, full_size=False, flip=flip)
        assert ours.shape == theirs.shape and ours.dtype == np.float32
        assert np.ptp(theirs) > 0.1
        np.testing.assert_allclose(ours, theirs, atol=1e-4, rtol=0)
    full = forward.sky_probability(photo, model, 96, full_size=True)
    assert full.shape == photo.shape[:2]


def test_dnn_graph_equals_the_numpy_reference_and_torch():
    """The ONNX graph written by skyline.context.dnn, run by OpenCV, against the numpy
    definition and torch, at several sizes and as a batch."""
    net = _randomized(network.SkyContextNet(widths=(8, 12, 16, 20, 24)), 6)
    model, _ = forward.from_bytes(network.to_bytes(net))
    rng = np.random.default_rng(7)
    batch = rng.standard_normal((2, 64, 96, 3)).astype(np.float32)
    ours = forward.logits(model, batch)
    assert ours.shape == (2, 64, 96) and ours.dtype == np.float32
    with torch.no_grad():
        theirs = net(torch.from_numpy(batch.transpose(0, 3, 1, 2).copy())).numpy()
    assert np.ptp(theirs) > 1.0
    for k in range(2):
        ref = forward.reference_forward(model, batch[k])
        np.testing.assert_allclose(ref, theirs[k], atol=1e-4, rtol=0)
        np.testing.assert_allclose(ours[k], theirs[k], atol=1e-4, rtol=0)
    tall = rng.standard_normal((1, 96, 32, 3)).astype(np.float32)  # another size, same net
    np.testing.assert_allclose(
        forward.logits(model, tall)[0], forward.reference_forward(model, tall[0]), atol=1e-4
    )
    # a pickled or copied network builds its own DNN network and gives the same logits
    import copy
    import pickle

    for other in (pickle.loads(pickle.dumps(model)), copy.deepcopy(model)):
        assert other._dnn == {} and other._lock is not model._lock
        np.testing.assert_array_equal(forward.logits(other, batch), ours)


def test_context_files_are_checked_without_torch(tmp_path):
    net = network.SkyContextNet(widths=(4, 6, 8, 10, 12))
    path = tmp_path / "net.pt"
    network.save(net, path)
    model, _ = forward.load_arrays(path)
    assert model.config["widths"] == [4, 6, 8, 10, 12]
    cnn_file = tmp_path / "cnn.pt"
    cnn.save(cnn.PatchCNN(), cnn_file)
    with pytest.raises(ValueError, match="cnn.pt: not a sky context network file"):
        forward.load_arrays(cnn_file)
    state = dict(net.state_dict())
    state["dec0.0.weight"] = state["dec0.0.weight"][:, :3]
    bad = tmp_path / "bad.pt"
    bad.write_bytes(state_dict_to_bytes(state, {"kind": "sky-context-net", "config": net.config}))
    with pytest.raises(ValueError, match=r"bad.pt: weights do not fit .*dec0.0.weight"):
        forward.load_arrays(bad)


@pytest.mark.parametrize("activation", ["sigmoid", "tanh", "relu"])
def test_patch_net_equals_torch(activation):
    torch.manual_seed(4)
    net = cnn.PatchCNN(activation=activation)
    with torch.no_grad():  # larger weights than the init, so differences would show
        for p in net.parameters():
            p.mul_(3.0)
    model, _ = patch_net.from_bytes(cnn.to_bytes(net))
    rng = np.random.default_rng(5)
    img = rng.random((45, 70))
    padded = 2.0 * pad(img) - 1.0
    theirs = cnn.dense_logits(net, padded)
    assert np.ptp(theirs) > 0.2
    np.testing.assert_allclose(patch_net.dense_logits(model, padded), theirs, atol=1e-4)
    banded = patch_net.dense_logits(model, padded, chunk_rows=7)
    np.testing.assert_allclose(banded, theirs, atol=1e-4)
    patches = rng.uniform(-1, 1, (300, 256))
    np.testing.assert_allclose(
        patch_net.patch_logits(model, patches, batch=64), cnn.patch_logits(net, patches), atol=1e-4
    )
    # the region path of the DCSI: the windows' values are those of the whole image
    region = np.zeros(img.shape, bool)
    region[10:30, 5:60] = True
    ours = dcsi.decision_values(img, model, region)
    np.testing.assert_allclose(ours[region], theirs[region], atol=1e-4)
    assert np.isnan(ours[~region]).all()


def test_patch_net_file_round_trip(tmp_path):
    net = cnn.PatchCNN()
    cnn.save(net, tmp_path / "c.pt", meta={"epochs": 3})
    model, meta = dcsi.load_model(tmp_path / "c.pt")
    assert isinstance(model, patch_net.PatchNet) and meta == {"epochs": 3}
    dcsi.save_model(model, tmp_path / "again.pt", meta={"note": 1})
    again, meta = dcsi.load_model(tmp_path / "again.pt")
    assert meta == {"epochs": 3, "note": 1}
    for k, v in model.state.items():
        assert np.array_equal(again.state[k], v)


def test_default_detection_imports_no_torch():
    code = (
        "import sys, numpy as np\n"
        "from skyline.detection import detect\n"
        "img = np.zeros((80, 120, 3), np.uint8); img[:30] = (235, 200, 150); img[30:] = 60\n"
        "d = detect(img)\n"
        "print(d.verdict, 'torch' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[-1] == "False"
