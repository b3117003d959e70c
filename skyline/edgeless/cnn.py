"""The patch CNN of thesis 3.4.1, in torch on the CPU.

Architecture (3.4.1: "2 Convolution(C)-Sub-sample(S) layers. The first C-S layer is
comprised of 4 levels with a convolution mask of 5x5 and a sub-sampling mask of 2x2. The
second C-S layer is comprised of 8 levels with a C mask of 3x3 and an S mask of 2x2"),
on a 16x16 patch normalized to [-1, 1] (:mod:`skyline.edgeless.patches`)::

    16x16 -conv 5x5, 4 maps, act-> 12x12 -mean 2x2/2-> 6x6
          -conv 3x3, 8 maps, act-> 4x4   -mean 2x2/2-> 2x2 (x 8 = 32) -linear-> 1 logit

The sub-sampling is mean pooling, the activation a sigmoid (or tanh), as in the
LeNet-style CNN toolbox the thesis cites [27]; the output unit is a logistic
regression, so ``sigmoid(logit)`` is the horizon score in [0, 1].

:func:`dense_logits` evaluates the same network at *every* pixel fully convolutionally:
the stride-2 sub-samplings are replaced by dense (stride-1) poolings and every later
layer is dilated by the product of the strides before it (à trous): conv2 with dilation
2, the second pooling with taps 2 apart, and the linear layer as a 2x2 convolution with
dilation 4. Output pixel ``(r, c)`` then equals the network applied to the patch of
pixel ``(r, c)`` exactly (tested to 1e-5 against :func:`patch_logits`).

Models are saved as a ``state_dict`` plus a JSON header (:func:`save`, :func:`load`);
loading uses ``torch.load(weights_only=True)``: no pickle of arbitrary objects.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from skyline.edgeless.patches import PATCH_SIZE

__all__ = [
    "PatchCNN",
    "TrainResult",
    "train",
    "train_on_photos",
    "patch_logits",
    "dense_logits",
    "save",
    "load",
    "to_bytes",
    "from_bytes",
]

log = logging.getLogger(__name__)

_ACTS = {"sigmoid": torch.sigmoid, "tanh": torch.tanh, "relu": torch.relu}


class PatchCNN(nn.Module):
    """Thesis 3.4.1 CNN: C(4@5x5)-S(2x2)-C(8@3x3)-S(2x2)-linear, one logit per patch."""

    def __init__(self, maps1=4, kernel1=5, maps2=8, kernel2=3, activation="sigmoid"):
        super().__init__()
        if activation not in _ACTS:
            raise ValueError(f"activation must be one of {sorted(_ACTS)}, got {activation!r}")
        self.config = dict(
            maps1=int(maps1),
            kernel1=int(kernel1),
            maps2=int(maps2),
            kernel2=int(kernel2),
            activation=activation,
        )
        self.conv1 = nn.Conv2d(1, maps1, kernel1)
        self.conv2 = nn.Conv2d(maps1, maps2, kernel2)
        s1 = PATCH_SIZE - kernel1 + 1
        if s1 % 2:
            raise ValueError("conv1 output must have an even size for the 2x2 sub-sampling")
        s2 = s1 // 2 - kernel2 + 1
        if s2 <= 0 or s2 % 2:
            raise ValueError("conv2 output must have an even, positive size")
        self.final = s2 // 2
        self.fc = nn.Linear(maps2 * self.final * self.final, 1)
        self.act = _ACTS[activation]

    def forward(self, x):
        """Logits of normalized patches (the per-patch network of 3.4.1).

        Parameters
        ----------
        x : torch.Tensor (n, 1, 16, 16)
            Normalized patches.

        Returns
        -------
        torch.Tensor (n,)
            One logit per patch (> 0 = horizon).
        """
        x = F.avg_pool2d(self.act(self.conv1(x)), 2)
        x = F.avg_pool2d(self.act(self.conv2(x)), 2)
        return self.fc(x.flatten(1))[:, 0]


def _pool_dilated(x, step):
    """2x2 mean pooling with stride 1 whose taps are ``step`` apart (as a sum: the 1/4 is
    folded into the next layer's weights), separably: two additions instead of three."""
    x = x[..., :-step, :] + x[..., step:, :]
    return x[..., :-step] + x[..., step:]


@torch.no_grad()
def dense_logits(model, padded, chunk_rows=256):
    """Logits of ``model`` at every pixel of a :func:`skyline.edgeless.patches.pad`-ded image.

    ``padded``: ``(H + 15, W + 15)`` array of normalized intensities (global
    normalization). Returns float64 ``(H, W)``. Computed fully convolutionally with
    dilated layers (module docstring), in horizontal bands of ``chunk_rows`` output rows
    to bound memory; exact, not an approximation. The feature maps are kept channels-last
    (the layout in which torch's CPU convolutions of few channels are fastest) and the
    pooling's 1/4 factors are folded into the weights of the layer after each pooling.

    Parameters
    ----------
    model : PatchCNN
    padded : array_like (H + 15, W + 15)
        Normalized intensities of the padded image.
    chunk_rows : int
        Output rows per band.

    Returns
    -------
    ndarray of float64 (H, W)
        The logit of the patch of every pixel.

    Raises
    ------
    ValueError
        When ``padded`` is smaller than one patch.
    """
    model.eval()
    padded = np.asarray(padded, dtype=np.float32)
    h = padded.shape[0] - PATCH_SIZE + 1
    w = padded.shape[1] - PATCH_SIZE + 1
    if h <= 0 or w <= 0:
        raise ValueError("padded image is smaller than one patch")
    w2 = 0.25 * model.conv2.weight
    fc_w = 0.25 * model.fc.weight.view(1, model.conv2.out_channels, model.final, model.final)
    out = np.empty((h, w), dtype=np.float64)
    for r0 in range(0, h, chunk_rows):
        r1 = min(h, r0 + chunk_rows)
        band = torch.from_numpy(np.ascontiguousarray(padded[r0 : r1 + PATCH_SIZE - 1]))[None, None]
        x = _pool_dilated(model.act(model.conv1(band)), 1).contiguous(
            memory_format=torch.channels_last
        )
        x = _pool_dilated(model.act(F.conv2d(x, w2, model.conv2.bias, dilation=2)), 2)
        x = F.conv2d(x, fc_w, model.fc.bias, dilation=4)
        out[r0:r1] = x[0, 0].double().numpy()
    return out


@torch.no_grad()
def patch_logits(model, patches, batch=8192):
    """Per-patch reference of :func:`dense_logits`: the network on each patch.

    Parameters
    ----------
    model : PatchCNN
    patches : array_like (n, 256)
        Normalized patches, row-major.
    batch : int
        Patches per forward pass.

    Returns
    -------
    ndarray of float64 (n,)
    """
    model.eval()
    patches = np.asarray(patches, dtype=np.float32).reshape(-1, 1, PATCH_SIZE, PATCH_SIZE)
    out = np.empty(len(patches), dtype=np.float64)
    for i in range(0, len(patches), batch):
        out[i : i + batch] = model(torch.from_numpy(patches[i : i + batch])).double().numpy()
    return out


@dataclass(frozen=True)
class TrainResult:
    """A trained CNN and how it got there."""

    model: PatchCNN
    train_accuracy: float
    losses: tuple
    seconds: float
    seed: int


def train(
    patches,
    labels,
    *,
    epochs=60,
    batch_size=64,
    lr=0.01,
    weight_decay=0.0,
    activation="sigmoid",
    seed=0,
    threads=None,
):
    """Train the 3.4.1 CNN on normalized patches (``(n, 256)``) and bool labels.

    Mini-batch Adam on the logistic loss, a fixed number of ``epochs``. Seeded: the same
    data and seed give the same weights (torch's CPU kernels are deterministic here).
    ``threads`` sets ``torch.set_num_threads`` for the duration of the call.

    Parameters
    ----------
    patches : array_like (n, 256)
        Normalized patches.
    labels : array_like of bool (n,)
        True = horizon.
    epochs, batch_size : int
    lr, weight_decay : float
        Adam's learning rate and weight decay.
    activation : str
        The hidden layers' activation (``"sigmoid"``, the thesis's; ``"tanh"``, ``"relu"``).
    seed : int
    threads : int, optional

    Returns
    -------
    TrainResult
        The model, its training accuracy, the loss per epoch and the seconds.

    Raises
    ------
    ValueError
        When patches and labels are empty or of different lengths.
    """
    x = torch.from_numpy(
        np.asarray(patches, dtype=np.float32).reshape(-1, 1, PATCH_SIZE, PATCH_SIZE)
    )
    y = torch.from_numpy(np.asarray(labels, dtype=np.float32).reshape(-1))
    if len(x) != len(y) or len(x) == 0:
        raise ValueError("patches and labels must be non-empty and of equal length")
    old_threads = torch.get_num_threads()
    if threads:
        torch.set_num_threads(int(threads))
    t0 = time.perf_counter()
    try:
        gen = torch.Generator().manual_seed(int(seed))
        torch.manual_seed(int(seed))
        model = PatchCNN(activation=activation)
        opt = torch.optim.Adam(model.parameters(), lr=lr, weight_decay=weight_decay)
        losses = []
        n = len(x)
        for _epoch in range(int(epochs)):
            model.train()
            perm = torch.randperm(n, generator=gen)
            total = 0.0
            for i in range(0, n, batch_size):
                idx = perm[i : i + batch_size]
                opt.zero_grad()
                loss = F.binary_cross_entropy_with_logits(model(x[idx]), y[idx])
                loss.backward()
                opt.step()
                total += loss.item() * len(idx)
            losses.append(total / n)
        model.eval()
        with torch.no_grad():
            acc = float(((model(x) > 0).float() == y).float().mean())
    finally:
        torch.set_num_threads(old_threads)
    seconds = time.perf_counter() - t0
    log.info(
        "CNN trained: %d patches, %d epochs, loss %.4f, train accuracy %.4f, %.1f s",
        len(x),
        epochs,
        losses[-1] if losses else float("nan"),
        acc,
        seconds,
    )
    return TrainResult(
        model=model, train_accuracy=acc, losses=tuple(losses), seconds=seconds, seed=int(seed)
    )


def train_on_photos(
    images,
    gt_rows,
    *,
    n_pos=343,
    n_neg=343,
    margin=5,
    max_patches=0,
    epochs=40,
    batch_size=64,
    lr=0.01,
    weight_decay=0.0,
    activation="sigmoid",
    msee_params=None,
    seed=0,
    threads=None,
    clahe_clip=None,
):
    """Train the 3.4.1 CNN on the key points of photos with a known skyline (ours: the
    thesis trains it on 9 rendered images; here on real photos).

    The patches are :func:`skyline.edgeless.patches.keypoint_patches` of the photos
    (global normalization, so the model runs fully convolutionally); with
    ``max_patches`` a seeded random subset of them is kept. Training is :func:`train`.

    Parameters
    ----------
    images : sequence of ndarray (H, W[, C])
    gt_rows : sequence of array_like (W,)
        The true skyline of each photo (NaN = none).
    n_pos, n_neg, margin : int
        The key points per photo (:func:`skyline.edges.sampling.sample_keypoints`).
    max_patches : int
        Train on at most this many patches (0: all).
    epochs, batch_size, lr, weight_decay, activation
        :func:`train`'s.
    msee_params : dict, optional
        :func:`skyline.edges.msee.msee`'s keyword arguments (the negatives' edges).
    seed : int
        Seeds the key points, the subset and the training.
    threads : int, optional
    clahe_clip : float, optional
        Patches of the CLAHE-equalized grey (:func:`skyline.data.image.clahe`), as the
        context method's DCSI then sees it; None: of the photo as it is.

    Returns
    -------
    TrainResult
    """
    from skyline.edgeless.patches import keypoint_patches

    x, y = keypoint_patches(
        images,
        gt_rows,
        n_pos=n_pos,
        n_neg=n_neg,
        margin=margin,
        normalization="global",
        msee_params=msee_params,
        seed=seed,
        clahe_clip=clahe_clip,
    )
    if max_patches and len(y) > int(max_patches):
        keep = np.sort(
            np.random.default_rng(int(seed)).choice(len(y), size=int(max_patches), replace=False)
        )
        x, y = x[keep], y[keep]
    return train(
        x,
        y,
        epochs=epochs,
        batch_size=batch_size,
        lr=lr,
        weight_decay=weight_decay,
        activation=activation,
        seed=seed,
        threads=threads,
    )


def to_bytes(model, meta=None):
    """Serialize a model as a torch ``state_dict`` file whose header holds JSON ``meta``
    (:func:`skyline.data.io.state_dict_to_bytes`).

    Parameters
    ----------
    model : PatchCNN
    meta : dict, optional
        JSON-serializable facts to keep beside the weights.

    Returns
    -------
    bytes
    """
    from skyline.data.files import state_dict_to_bytes

    return state_dict_to_bytes(model.state_dict(), {"config": model.config, "meta": meta or {}})


def from_bytes(data):
    """Inverse of :func:`to_bytes`, checked as :func:`skyline.edgeless.patch_net.from_bytes`
    checks a file (no pickled code runs).

    Parameters
    ----------
    data : bytes

    Returns
    -------
    model : PatchCNN
    meta : dict

    Raises
    ------
    ValueError
        When the data is not a patch CNN's.
    """
    from skyline.edgeless import patch_net

    # the checks of the file (header, kind, config, every weight's shape) are the numpy
    # reader's, one place for both
    net, meta = patch_net.from_bytes(data)
    try:
        model = PatchCNN(**net.config)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"header config {net.config!r} is not a PatchCNN ({exc})") from None
    try:
        model.load_state_dict({k: torch.from_numpy(np.array(v)) for k, v in net.state.items()})
    except RuntimeError:
        names = sorted(net.state)
        raise ValueError(f"weights {names} do not fit a PatchCNN({net.config})") from None
    model.eval()
    return model, meta


def save(model, path, meta=None):
    """Write a model atomically (a ``state_dict`` file, see :func:`to_bytes`).

    Parameters
    ----------
    model : PatchCNN
    path : str or Path
    meta : dict, optional
    """
    from skyline.data.files import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_bytes(to_bytes(model, meta))


def load(path):
    """Read a model written by :func:`save`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    model : PatchCNN
    meta : dict
    """
    from pathlib import Path

    return from_bytes(Path(path).read_bytes())
