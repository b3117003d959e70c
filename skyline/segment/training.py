"""Training and inference of the segmentation networks (thesis 6.2.3, 6.2.4), in torch on the CPU.

The thesis fine-tuned published FCN / SegNet weights on CH1 with Caffe; no pretrained
weights are available here, so :func:`train_network` trains from scratch with Adam on
the softmax (cross-entropy) loss, with random horizontal flips, and records a training
curve (loss per epoch on the training images and on a held-out validation share).

Models are saved as a plain dict ``{"arch", "config", "state_dict", "history"}`` that
loads with ``torch.load(..., weights_only=True)`` (no pickled objects).
"""

import json
import time
from dataclasses import dataclass

import cv2
import numpy as np
import torch
import torch.nn.functional as F

from skyline.data.image import to_rgb8
from skyline.data.masks import resize_sky
from skyline.segment.fcn import FCN
from skyline.segment.segnet import SegNet

__all__ = [
    "TrainParams",
    "ARCHITECTURES",
    "build_network",
    "prepare_batch",
    "train_network",
    "predict_sky_probability",
    "predict_sky",
    "save_network",
    "load_network",
    "network_input_shape",
    "TRAIN_KEYS",
    "split_config",
    "training_input_size",
    "training_card",
]

ARCHITECTURES = {"fcn8s": FCN, "fcn16s": FCN, "fcn32s": FCN, "segnet": SegNet}
_FCN_STRIDE = {"fcn8s": 8, "fcn16s": 16, "fcn32s": 32}


@dataclass(frozen=True)
class TrainParams:
    """Training parameters (ours: the thesis kept the original nets' Caffe solvers)."""

    epochs: int = 30
    batch_size: int = 8
    learning_rate: float = 2e-3
    weight_decay: float = 1e-4
    val_fraction: float = 0.15
    flip: bool = True
    seed: int = 0


#: The keys of a network's configuration that are training parameters (:class:`TrainParams`).
TRAIN_KEYS = ("epochs", "batch_size", "learning_rate", "weight_decay", "val_fraction")


def split_config(config, seed=0):
    """A network's configuration split into its training parameters and its architecture's.

    Parameters
    ----------
    config : dict
        The config section of one network (thesis 6.2.3 / 6.2.4): :data:`TRAIN_KEYS`,
        ``work_width`` (FCN) and the keyword arguments of the network.
    seed : int
        The training seed.

    Returns
    -------
    params : TrainParams
        The training parameters (defaults where ``config`` has none).
    network : dict
        The keyword arguments of :func:`build_network` (``config`` without the training
        keys and ``work_width``).
    """
    params = TrainParams(**{k: config[k] for k in TRAIN_KEYS if k in config}, seed=int(seed))
    return params, {k: v for k, v in config.items() if k not in TRAIN_KEYS + ("work_width",)}


def training_input_size(arch, config, heights, widths):
    """The size the training images are fed at.

    SegNet works at one fixed input size (thesis 6.2.4, ``config["input_size"]``); FCN
    takes any size (6.2.3), and is trained at ``config["work_width"]`` with the median
    aspect ratio of the training images.

    Parameters
    ----------
    arch : str
        ``"segnet"`` or an FCN (``"fcn8s"``, ``"fcn16s"``, ``"fcn32s"``).
    config : dict
        The network's config section.
    heights, widths : array of int
        The training images' sizes.

    Returns
    -------
    input_size : tuple of int
        ``(h, w)``, ``h`` at least 32.
    work_width : int or None
        The width FCN works at (None for SegNet, whose input size is fixed).
    """
    if arch == "segnet":
        return tuple(int(v) for v in config["input_size"]), None
    work_width = int(config["work_width"])
    aspect = float(np.median(np.asarray(heights) / np.asarray(widths)))
    return (max(32, int(round(aspect * work_width))), work_width), work_width


def training_card(model, arch, config, params, history, train_dataset, n_train_images, input_size):
    """The model card of a trained segmentation network (thesis 6.2.3 / 6.2.4).

    Parameters
    ----------
    model : torch.nn.Module
        The trained network.
    arch : str
        Its architecture.
    config : dict
        Its config section (recorded as sorted JSON).
    params : TrainParams
        Its training parameters.
    history : list of dict
        :func:`train_network`'s curve without the wall-clock ``seconds`` (``train_loss``,
        ``val_loss``, ``val_accuracy`` per epoch).
    train_dataset : str
    n_train_images : int
    input_size : tuple of int
        ``(h, w)`` it was trained at.

    Returns
    -------
    dict
        ``model``, ``method``, ``train_dataset``, ``n_train_images``, ``input_height``,
        ``input_width``, ``n_parameters``, ``epochs``, the final training / validation loss
        and validation pixel accuracy, ``pretrained`` (False: no published weights here)
        and ``params`` (the config as JSON).
    """
    last = history[-1]
    return {
        "model": f"segment_{arch}",
        "method": arch,
        "train_dataset": train_dataset,
        "n_train_images": int(n_train_images),
        "input_height": int(input_size[0]),
        "input_width": int(input_size[1]),
        "n_parameters": int(sum(p.numel() for p in model.parameters())),
        "epochs": int(params.epochs),
        "final_train_loss": float(last["train_loss"]),
        "final_val_loss": float(last["val_loss"]),
        "final_val_accuracy": float(last["val_accuracy"]),
        "pretrained": False,
        "params": json.dumps(config, sort_keys=True),
    }


def build_network(arch, config=None):
    """A fresh segmentation network of chapter 6.

    Parameters
    ----------
    arch : {"fcn8s", "fcn16s", "fcn32s", "segnet"}
    config : dict, optional
        The network's keyword arguments.

    Returns
    -------
    torch.nn.Module

    Raises
    ------
    ValueError
        An unknown network or an FCN fusion stride not its own.
    """
    if arch not in ARCHITECTURES:
        raise ValueError(f"unknown network {arch!r}; choose one of {sorted(ARCHITECTURES)}")
    config = dict(config or {})
    if arch in _FCN_STRIDE:
        stride = config.setdefault("fusion_stride", _FCN_STRIDE[arch])
        if stride != _FCN_STRIDE[arch]:
            raise ValueError(f"{arch} needs fusion_stride {_FCN_STRIDE[arch]}, got {stride}")
    return ARCHITECTURES[arch](**config)


def network_input_shape(model, shape, work_width=None):
    """The size an image is fed to a network at: SegNet's fixed size, or FCN's width (aspect
    kept).

    Parameters
    ----------
    model : FCN or SegNet
    shape : tuple of int
        ``(H, W[, C])``.
    work_width : int, optional

    Returns
    -------
    h, w : int
    """
    if isinstance(model, SegNet):
        return tuple(model.config["input_size"])
    h, w = int(shape[0]), int(shape[1])
    if work_width and w != work_width:
        return max(1, int(round(h * work_width / w))), int(work_width)
    return h, w


def _resize_rgb(image, shape):
    rgb = to_rgb8(image)
    h, w = shape
    if rgb.shape[:2] != (h, w):
        interp = cv2.INTER_AREA if h < rgb.shape[0] else cv2.INTER_LINEAR
        rgb = cv2.resize(rgb, (w, h), interpolation=interp)
    return rgb


def prepare_batch(images, skies, shape):
    """Stack images and sky masks resized to one size as training tensors.

    Parameters
    ----------
    images : sequence of ndarray (H, W[, C])
    skies : sequence of array_like of bool (H, W)
    shape : (int, int)
        ``(h, w)``.

    Returns
    -------
    x : torch.Tensor of float32 (n, 3, h, w)
        In [0, 1].
    y : torch.Tensor of int64 (n, h, w)
        1 = sky.
    """
    xs, ys = [], []
    for image, sky in zip(images, skies):
        xs.append(_resize_rgb(image, shape).astype(np.float32) / 255.0)
        ys.append(resize_sky(sky, shape).astype(np.int64))
    x = torch.from_numpy(np.stack(xs)).permute(0, 3, 1, 2).contiguous()
    y = torch.from_numpy(np.stack(ys))
    return x, y


def train_network(model, x, y, params=TrainParams(), log=None):
    """Train ``model`` on images ``x`` (N, 3, H, W) and labels ``y`` (N, H, W) (1 = sky).

    The last ``val_fraction`` of a seeded permutation is held out for validation (none
    when fewer than 4 images). The input normalization buffers are set from the training
    images. Returns the history: a list of dicts with ``epoch``, ``train_loss``,
    ``val_loss``, ``val_accuracy`` (NaN without validation) and ``seconds``.

    Parameters
    ----------
    model : torch.nn.Module
    x : torch.Tensor (N, 3, H, W)
    y : torch.Tensor (N, H, W)
    params : TrainParams
    log : callable, optional
        Called with each epoch's history record.

    Returns
    -------
    list of dict
    """
    torch.manual_seed(params.seed)
    gen = torch.Generator().manual_seed(params.seed)
    n = x.shape[0]
    perm = torch.randperm(n, generator=gen)
    n_val = int(round(params.val_fraction * n)) if n >= 4 else 0
    val_idx, train_idx = perm[:n_val], perm[n_val:]
    xt, yt = x[train_idx], y[train_idx]
    with torch.no_grad():
        model.mean.copy_(xt.mean(dim=(0, 2, 3), keepdim=True))
        model.std.copy_(xt.std(dim=(0, 2, 3), keepdim=True).clamp_min(1e-3))
    opt = torch.optim.Adam(
        model.parameters(), lr=params.learning_rate, weight_decay=params.weight_decay
    )
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(1, params.epochs))
    history = []
    t0 = time.perf_counter()
    for epoch in range(1, params.epochs + 1):
        model.train()
        order = torch.randperm(len(train_idx), generator=gen)
        total, count = 0.0, 0
        for start in range(0, len(order), params.batch_size):
            b = order[start : start + params.batch_size]
            xb, yb = xt[b], yt[b]
            if params.flip:
                flip = torch.rand(len(b), generator=gen) < 0.5
                xb = torch.where(flip[:, None, None, None], xb.flip(-1), xb)
                yb = torch.where(flip[:, None, None], yb.flip(-1), yb)
            opt.zero_grad()
            loss = F.cross_entropy(model(xb), yb)
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(b)
            count += len(b)
        sched.step()
        val_loss = val_acc = float("nan")
        if n_val:
            model.eval()
            with torch.no_grad():
                out = model(x[val_idx])
                val_loss = float(F.cross_entropy(out, y[val_idx]))
                val_acc = float((out.argmax(1) == y[val_idx]).float().mean())
        rec = dict(
            epoch=epoch,
            train_loss=total / max(count, 1),
            val_loss=val_loss,
            val_accuracy=val_acc,
            seconds=time.perf_counter() - t0,
        )
        history.append(rec)
        if log is not None:
            log(rec)
    model.eval()
    return history


def predict_sky_probability(model, image, work_width=None):
    """``p_sky`` (H, W) float32 at the image's full size.

    The image is resized to the network's input (SegNet: its fixed size; FCN: width
    ``work_width``, aspect kept) and the class probabilities resized back bilinearly.

    Parameters
    ----------
    model : FCN or SegNet
    image : ndarray (H, W[, C])
    work_width : int, optional

    Returns
    -------
    ndarray of float32 (H, W)
    """
    rgb = to_rgb8(image)
    H, W = rgb.shape[:2]
    shape = network_input_shape(model, (H, W), work_width)
    x = torch.from_numpy(_resize_rgb(rgb, shape).astype(np.float32) / 255.0).permute(2, 0, 1)[None]
    model.eval()
    with torch.no_grad():
        p = torch.softmax(model(x), dim=1)[0, 1].numpy().astype(np.float32)
    if p.shape != (H, W):
        p = cv2.resize(p, (W, H), interpolation=cv2.INTER_LINEAR)
    return p


def predict_sky(model, image, work_width=None):
    """Sky mask of one image: ``p_sky > 0.5`` (the softmax argmax).

    Parameters
    ----------
    model : FCN or SegNet
    image : ndarray (H, W[, C])
    work_width : int, optional
        FCN's input width.

    Returns
    -------
    ndarray of bool (H, W)
    """
    return predict_sky_probability(model, image, work_width) > 0.5


def save_network(model, path, arch, history=None, extra=None):
    """Save a segmentation network as ``{"arch", "config", "state_dict", "history",
    "extra"}`` with ``torch.save``, atomically (no half-written file on failure; 6.1).

    Parameters
    ----------
    model : torch.nn.Module
        A network of :func:`build_network` (its ``config`` attribute is saved).
    path : str or Path
        The ``.pt`` file; read it back with :func:`load_network`.
    arch : str
        The architecture name :func:`build_network` rebuilds it from.
    history : list, optional
        Per-epoch training records.
    extra : dict, optional
        Further JSON-like information (training set, seconds, ...).
    """
    import io
    import os

    from skyline.data.files import atomic_path

    if isinstance(model, (str, os.PathLike)):  # the argument order before (path, arch, model)
        raise TypeError("save_network(model, path, arch): the network comes first, then the path")

    blob = {
        "arch": arch,
        "config": model.config,
        "state_dict": model.state_dict(),
        "history": list(history or []),
        "extra": dict(extra or {}),
    }
    buf = io.BytesIO()  # not torch.save(tmp): the archive would be named after the temporary file
    torch.save(blob, buf)
    with atomic_path(path) as tmp:
        tmp.write_bytes(buf.getvalue())


def load_network(path):
    """Load a network saved by :func:`save_network` (``weights_only=True``).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    model : torch.nn.Module
        In eval mode.
    blob : dict
        The file's ``arch``, ``config``, ``state_dict`` and metadata.
    """
    blob = torch.load(path, map_location="cpu", weights_only=True)
    model = build_network(blob["arch"], blob["config"])
    model.load_state_dict(blob["state_dict"])
    model.eval()
    return model, blob
