"""The patch CNN of thesis 3.4.1 evaluated in numpy and OpenCV, without torch.

:class:`PatchNet` holds the weights of a :class:`skyline.edgeless.cnn.PatchCNN` file as
arrays; :func:`dense_logits` and :func:`patch_logits` are the forward passes of
:mod:`skyline.edgeless.cnn` (the same network, the same fully convolutional evaluation
with dilated layers), equal to them to float32 rounding (tested to 1e-5). Torch is needed
to train a patch CNN, not to use one: importing it costs about 1.2 s, ten times a photo's
detection, so :func:`skyline.edgeless.dcsi.load_model` reads a CNN file into a
:class:`PatchNet` (:func:`skyline.data.files.state_arrays_from_bytes`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from skyline.edgeless.patches import PATCH_SIZE

__all__ = ["PatchNet", "from_arrays", "from_bytes", "to_bytes", "dense_logits", "patch_logits"]


def _sigmoid(x):
    # in place (the maps are temporaries of the forward pass); OpenCV's exp is several
    # times numpy's and saturates instead of warning of an overflow
    cv2.exp(np.negative(x, out=x), dst=x)
    x += 1.0
    return np.reciprocal(x, out=x)


def _tanh(x):
    return np.tanh(x, out=x)


def _relu(x):
    return np.maximum(x, 0.0, out=x)


_ACTS = {"sigmoid": _sigmoid, "tanh": _tanh, "relu": _relu}


@dataclass(frozen=True, eq=False)
class PatchNet:
    """A patch CNN's weights as float32 arrays (thesis 3.4.1: C(maps1@k1)-S(2)-C(maps2@k2)-
    S(2)-linear), with the two mean poolings' 1/4 folded into the layer after each.

    Attributes
    ----------
    conv1 : ndarray (k1, k1, maps1)
        First layer's kernels, one per map (correlation, as torch's ``conv2d``).
    bias1 : ndarray (maps1,)
    conv2 : ndarray (k2 * k2 * maps1, maps2)
        Second layer as a matrix over (tap row, tap column, input map), times 1/4.
    bias2 : ndarray (maps2,)
    fc : ndarray (final, final, maps2)
        The linear layer over the last pooled maps, times 1/4.
    fc_bias : float
    activation : str
        ``sigmoid``, ``tanh`` or ``relu``.
    config : dict
        The :class:`~skyline.edgeless.cnn.PatchCNN` arguments it was built with.
    meta : dict
        The file's training facts.
    state : dict of str to ndarray
        The ``state_dict`` it was built from (to write it again, :func:`to_bytes`).
    dense2 : tuple of tuple of ndarray
        ``conv2`` for :func:`dense_logits`, per output and input map a kernel with its taps
        2 apart (made once here, not per window of an image).
    dense3 : tuple of ndarray
        ``fc`` for :func:`dense_logits`, per map a kernel with its taps 4 apart.
    """

    conv1: np.ndarray
    bias1: np.ndarray
    conv2: np.ndarray
    bias2: np.ndarray
    fc: np.ndarray
    fc_bias: float
    activation: str
    config: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    state: dict = field(default_factory=dict, repr=False)
    dense2: tuple = field(default=(), repr=False)
    dense3: tuple = field(default=(), repr=False)

    @property
    def final(self):
        """Side of the last pooled maps (2 for the thesis network)."""
        return self.fc.shape[0]


def from_arrays(arrays, config, meta=None):
    """A :class:`PatchNet` from a PatchCNN ``state_dict``'s arrays and its header config.

    Parameters
    ----------
    arrays : dict of str to ndarray
        ``conv1.weight`` (maps1, 1, k1, k1), ``conv1.bias``, ``conv2.weight`` (maps2,
        maps1, k2, k2), ``conv2.bias``, ``fc.weight`` (1, maps2 * final * final),
        ``fc.bias``.
    config : dict
        ``maps1``, ``kernel1``, ``maps2``, ``kernel2``, ``activation``.
    meta : dict, optional

    Returns
    -------
    PatchNet

    Raises
    ------
    ValueError
        When the arrays do not fit the config (naming what is wrong).
    """
    cfg = dict(maps1=4, kernel1=5, maps2=8, kernel2=3, activation="sigmoid")
    cfg.update(config or {})
    m1, k1, m2, k2 = (int(cfg[k]) for k in ("maps1", "kernel1", "maps2", "kernel2"))
    act = cfg["activation"]
    if act not in _ACTS:
        raise ValueError(f"activation must be one of {sorted(_ACTS)}, got {act!r}")
    s1 = PATCH_SIZE - k1 + 1
    s2 = s1 // 2 - k2 + 1
    if s1 % 2 or s2 <= 0 or s2 % 2:
        raise ValueError(f"header config {cfg!r} is not a PatchCNN")
    final = s2 // 2
    shapes = {
        "conv1.weight": (m1, 1, k1, k1),
        "conv1.bias": (m1,),
        "conv2.weight": (m2, m1, k2, k2),
        "conv2.bias": (m2,),
        "fc.weight": (1, m2 * final * final),
        "fc.bias": (1,),
    }
    for name, shape in shapes.items():
        got = np.shape(arrays.get(name)) if name in arrays else None
        if got != shape:
            raise ValueError(f"weights {sorted(arrays)} do not fit a PatchCNN({cfg})")
    f32 = {k: np.asarray(arrays[k], dtype=np.float32) for k in shapes}
    w2 = 0.25 * f32["conv2.weight"].transpose(2, 3, 1, 0).reshape(k2 * k2 * m1, m2)
    fc = np.ascontiguousarray(
        0.25 * f32["fc.weight"].reshape(m2, final, final).transpose(1, 2, 0), dtype=np.float32
    )
    w4 = w2.reshape(k2, k2, m1, m2)
    return PatchNet(
        conv1=np.ascontiguousarray(f32["conv1.weight"][:, 0].transpose(1, 2, 0)),
        bias1=f32["conv1.bias"].copy(),
        conv2=np.ascontiguousarray(w2, dtype=np.float32),
        bias2=f32["conv2.bias"].copy(),
        fc=fc,
        dense2=tuple(tuple(_dilated(w4[:, :, i, o], 2) for i in range(m1)) for o in range(m2)),
        dense3=tuple(_dilated(np.ascontiguousarray(fc[:, :, o]), 4) for o in range(m2)),
        fc_bias=float(f32["fc.bias"][0]),
        activation=act,
        config=cfg,
        meta=dict(meta or {}),
        state={k: np.array(arrays[k]) for k in shapes},
    )


def from_bytes(data):
    """A :class:`PatchNet` from the bytes of a patch CNN file
    (:func:`skyline.edgeless.cnn.to_bytes`), without torch.

    Parameters
    ----------
    data : bytes

    Returns
    -------
    model : PatchNet
    meta : dict

    Raises
    ------
    ValueError
        When the data is not a patch CNN's.
    """
    from skyline.data.files import state_arrays_from_bytes

    arrays, header = state_arrays_from_bytes(data)
    if header.get("kind") not in (None, "patch-cnn"):
        raise ValueError(f"a {header['kind']} file, not a patch CNN")
    config = header.get("config")
    if not isinstance(config, dict):
        raise ValueError(f"header config {config!r} is not a PatchCNN")
    model = from_arrays(arrays, config, header.get("meta", {}))
    return model, model.meta


def to_bytes(model, meta=None):
    """The file of a :class:`PatchNet` (the format of :func:`skyline.edgeless.cnn.to_bytes`;
    writing it needs torch).

    Parameters
    ----------
    model : PatchNet
    meta : dict, optional
        Merged over the model's own.

    Returns
    -------
    bytes
    """
    import torch

    from skyline.data.files import state_dict_to_bytes

    state = {k: torch.from_numpy(np.array(v)) for k, v in model.state.items()}
    header = {"config": model.config, "meta": {**model.meta, **(meta or {})}}
    return state_dict_to_bytes(state, header)


def _correlate(plane, kernel, h, w):
    """Valid correlation of a float32 plane with a kernel anchored at its top-left tap,
    the first ``h`` x ``w`` outputs (one OpenCV ``filter2D``: SIMD, no im2col copies)."""
    k0, k1 = kernel.shape
    full = cv2.filter2D(
        plane,
        cv2.CV_32F,
        kernel,
        anchor=(k1 // 2, k0 // 2),
        borderType=cv2.BORDER_CONSTANT,
    )
    return full[k0 // 2 : k0 // 2 + h, k1 // 2 : k1 // 2 + w]


def _dilated(kernel, dilation):
    """A k x k kernel with taps ``dilation`` apart as a dense kernel (zeros between)."""
    k = kernel.shape[0]
    out = np.zeros((dilation * (k - 1) + 1,) * 2, dtype=np.float32)
    out[::dilation, ::dilation] = kernel
    return out


def _pool(plane, step):
    """2x2 sum pooling with stride 1 whose taps are ``step`` apart (the 1/4 is in the next
    layer's weights)."""
    x = plane[:-step] + plane[step:]
    return x[:, :-step] + x[:, step:]


def dense_logits(model, padded, chunk_rows=256):
    """Logits of ``model`` at every pixel of a :func:`skyline.edgeless.patches.pad`-ded image
    (:func:`skyline.edgeless.cnn.dense_logits` in numpy and OpenCV).

    The stride-2 poolings become dense ones and each later layer is dilated by the
    product of the strides before it (thesis 3.4.1 evaluated fully convolutionally):
    conv2 with taps 2 apart, the second pooling with taps 2 apart and the linear layer
    as a 2x2 correlation with taps 4 apart. Output pixel ``(r, c)`` is the network applied
    to the patch of pixel ``(r, c)``. The maps are planes, one per channel, each layer a
    sum of OpenCV correlations (few channels: faster than one im2col product).

    Parameters
    ----------
    model : PatchNet
    padded : array_like (H + 15, W + 15)
        Normalized intensities of the padded image.
    chunk_rows : int
        Output rows per band (bounds the memory).

    Returns
    -------
    ndarray of float64 (H, W)

    Raises
    ------
    ValueError
        When ``padded`` is smaller than one patch.
    """
    padded = np.asarray(padded, dtype=np.float32)
    h = padded.shape[0] - PATCH_SIZE + 1
    w = padded.shape[1] - PATCH_SIZE + 1
    if h <= 0 or w <= 0:
        raise ValueError("padded image is smaller than one patch")
    act = _ACTS[model.activation]
    k1, m1 = model.conv1.shape[0], model.conv1.shape[2]
    k2 = (model.dense2[0][0].shape[0] + 1) // 2  # taps 2 apart: 2 (k2 - 1) + 1 wide
    m2 = model.conv2.shape[1]
    kernels2, kernels3 = model.dense2, model.dense3
    out = np.empty((h, w), dtype=np.float64)
    for r0 in range(0, h, int(chunk_rows)):
        r1 = min(h, r0 + int(chunk_rows))
        band = np.ascontiguousarray(padded[r0 : r1 + PATCH_SIZE - 1])
        # sizes after each layer: conv1 (k1), pool (1 apart), conv2 (2 apart), pool (2 apart)
        h1, w1 = band.shape[0] - k1 + 1, band.shape[1] - k1 + 1
        h2, w2_ = h1 - 1 - 2 * (k2 - 1), w1 - 1 - 2 * (k2 - 1)
        first = []
        for m in range(m1):
            x = _correlate(band, model.conv1[:, :, m], h1, w1) + model.bias1[m]
            first.append(np.ascontiguousarray(_pool(act(x), 1)))
        logit = np.full((r1 - r0, w), model.fc_bias, dtype=np.float32)
        for o in range(m2):
            y = np.full((h2, w2_), model.bias2[o], dtype=np.float32)
            for i in range(m1):
                y += _correlate(first[i], kernels2[o][i], h2, w2_)
            y = np.ascontiguousarray(_pool(act(y), 2))
            logit += _correlate(y, kernels3[o], r1 - r0, w)
        out[r0:r1] = logit
    return out


def patch_logits(model, patches, batch=8192):
    """The network on each patch (:func:`skyline.edgeless.cnn.patch_logits` in numpy): the
    strided layers of thesis 3.4.1 literally, batched.

    Parameters
    ----------
    model : PatchNet
    patches : array_like (n, 256)
        Normalized patches, row-major.
    batch : int
        Patches per pass.

    Returns
    -------
    ndarray of float64 (n,)
    """
    from numpy.lib.stride_tricks import sliding_window_view

    patches = np.asarray(patches, dtype=np.float32).reshape(-1, PATCH_SIZE, PATCH_SIZE)
    act = _ACTS[model.activation]
    k1, m1 = model.conv1.shape[0], model.conv1.shape[2]
    k2 = int(round((model.conv2.shape[0] / m1) ** 0.5))
    w1 = model.conv1.reshape(k1 * k1, m1)
    fc = model.fc.reshape(-1)
    out = np.empty(len(patches), dtype=np.float64)
    for i in range(0, len(patches), int(batch)):
        x = patches[i : i + int(batch)]
        n = len(x)
        cols = sliding_window_view(x, (k1, k1), axis=(1, 2))  # (n, s1, s1, k1, k1)
        s1 = cols.shape[1]
        y = act(cols.reshape(n * s1 * s1, k1 * k1) @ w1 + model.bias1).reshape(n, s1, s1, m1)
        # 2x2 sum pooling with stride 2 (the 1/4 is in conv2)
        y = y.reshape(n, s1 // 2, 2, s1 // 2, 2, m1).sum(axis=(2, 4))
        cols = sliding_window_view(y, (k2, k2), axis=(1, 2))  # (n, s2, s2, m1, k2, k2)
        s2 = cols.shape[1]
        cols = cols.transpose(0, 1, 2, 4, 5, 3).reshape(n * s2 * s2, k2 * k2 * m1)
        z = act(cols @ model.conv2 + model.bias2).reshape(n, s2, s2, -1)
        z = z.reshape(n, s2 // 2, 2, s2 // 2, 2, z.shape[-1]).sum(axis=(2, 4))
        out[i : i + n] = z.reshape(n, -1) @ fc + model.fc_bias
    return out
