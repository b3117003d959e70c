"""The sky context network's forward pass without torch (OpenCV's DNN module; numpy).

:class:`SkyContextNet` (:mod:`skyline.context.network`) is trained in torch; to classify a
photo it needs none. :func:`load_arrays` reads a network file into a :class:`ContextNet`
(its convolutions with their batch normalizations folded in, as float32 arrays), and
:func:`logits` evaluates it on OpenCV's DNN module (the graph written as ONNX by
:mod:`skyline.context.dnn`): a photo and its mirror image in 20 ms, where torch took 47 ms.
:func:`reference_forward` is the same network in numpy (each 3x3 convolution a sum over its
nine taps of one matrix product, the bilinear upsamplings OpenCV's ``resize`` with the
half-pixel convention of torch's ``align_corners=False``): the definition the DNN graph is
tested against, itself tested against torch to 1e-4. Importing torch costs about 1.2 s,
ten times a photo's detection: :func:`skyline.detection.default_context_model` loads the
shipped network with :func:`load_arrays`.

:func:`work_shape`, :func:`normalize_rgb` and :func:`sky_probability` live here so that a
detection imports no torch; :mod:`skyline.context.network` re-exports them.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import cv2
import numpy as np

from skyline.data.image import to_rgb8

__all__ = [
    "ContextNet",
    "from_arrays",
    "check_state",
    "read_state",
    "from_bytes",
    "load_arrays",
    "logits",
    "reference_forward",
    "work_shape",
    "normalize_rgb",
    "sky_probability",
]

STRIDE = 32  # the network downsamples 5 times: inputs are padded to a multiple
_BN_EPS = 1e-5  # torch's BatchNorm2d default, which every block of the network uses

# the blocks in order: (name, stride, dilation); each a 3x3 convolution, batch norm, ReLU
_ENCODER = (
    ("enc0.0", 2, 1),
    ("enc0.1", 1, 1),
    ("enc1.0", 2, 1),
    ("enc1.1", 1, 1),
    ("enc2.0", 2, 1),
    ("enc2.1", 1, 1),
    ("enc3.0", 2, 1),
    ("enc3.1", 1, 1),
    ("enc4.0", 2, 1),
    ("enc4.1", 1, 2),
    ("enc4.2", 1, 4),
)
_DECODER = ("dec3", "dec2", "dec1", "dec0")


@dataclass(frozen=True, eq=False)
class ContextNet:
    """A :class:`~skyline.context.network.SkyContextNet`'s weights for :func:`logits`.

    Attributes
    ----------
    blocks : dict of str to (ndarray, ndarray, int, int)
        Per block (``enc0.0`` ... ``enc4.2``, ``dec3`` ... ``dec0``): the convolution's
        kernels ``(3, 3, c_in, c_out)`` with its batch normalization folded in (a decoder
        block's split in two: the upsampled map's channels and the skip's), the folded
        bias, the stride and the dilation.
    glob : (ndarray, ndarray)
        The image-level linear layer ``(c, c)`` (transposed) and its bias.
    head : (ndarray, float)
        The 1x1 output convolution ``(c,)`` and its bias.
    config : dict
        The network's arguments (``widths``, and ``work_width`` when stored).
    meta : dict
        The file's training facts.
    """

    blocks: dict
    glob: tuple
    head: tuple
    config: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    # the OpenCV DNN network of the graph, made on first use (:func:`logits`), and the lock
    # that lets one run at a time (a cv2.dnn.Net holds its buffers between calls)
    _dnn: dict = field(default_factory=dict, repr=False)
    _lock: object = field(default_factory=threading.Lock, repr=False)

    def __getstate__(self):
        # the DNN network and the lock are a process's own: a copy or a pickle makes its own
        state = dict(self.__dict__)
        state.update(_dnn={}, _lock=None)
        return state

    def __setstate__(self, state):
        state = dict(state, _dnn={}, _lock=threading.Lock())
        for k, v in state.items():
            object.__setattr__(self, k, v)

    @property
    def work_width(self):
        """The width it was trained at (None: a file from before it was stored)."""
        w = self.config.get("work_width")
        return None if w is None else int(w)


def _fold(arrays, name):
    """The ``(3, 3, c_in, c_out)`` kernels and the bias of block ``name``'s convolution with its
    batch normalization (eval mode: running statistics) folded in, computed in float64."""
    w = np.asarray(arrays[f"{name}.0.weight"], dtype=np.float64)  # (out, in, 3, 3)
    gamma = np.asarray(arrays[f"{name}.1.weight"], dtype=np.float64)
    beta = np.asarray(arrays[f"{name}.1.bias"], dtype=np.float64)
    mean = np.asarray(arrays[f"{name}.1.running_mean"], dtype=np.float64)
    var = np.asarray(arrays[f"{name}.1.running_var"], dtype=np.float64)
    scale = gamma / np.sqrt(var + _BN_EPS)
    kernels = (w * scale[:, None, None, None]).transpose(2, 3, 1, 0)
    return np.ascontiguousarray(kernels, dtype=np.float32), (beta - mean * scale).astype(np.float32)


def check_state(arrays, config):
    """Raise unless ``arrays`` are the ``state_dict`` of a SkyContextNet of ``config``:
    the widths, the work width and every weight's shape (what :func:`from_arrays` and
    :func:`skyline.context.network.from_bytes` both rely on).

    Parameters
    ----------
    arrays : dict of str to ndarray
    config : dict
        ``widths`` (5 entries), optionally ``work_width``.

    Returns
    -------
    tuple of 5 int
        The widths.

    Raises
    ------
    ValueError
        Naming the first weight that does not fit.
    """
    widths = tuple(int(v) for v in config.get("widths", ()))
    if len(widths) != 5:
        raise ValueError(f"widths must have 5 entries, got {widths}")
    if config.get("work_width") is not None and int(config["work_width"]) < 32:
        raise ValueError(f"work_width must be at least 32, got {config['work_width']}")
    w = widths
    ins = {
        "enc0.0": 3,
        "enc0.1": w[0],
        "enc1.0": w[0],
        "enc1.1": w[1],
        "enc2.0": w[1],
        "enc2.1": w[2],
        "enc3.0": w[2],
        "enc3.1": w[3],
        "enc4.0": w[3],
        "enc4.1": w[4],
        "enc4.2": w[4],
        "dec3": w[4] + w[3],
        "dec2": w[3] + w[2],
        "dec1": w[2] + w[1],
        "dec0": w[1] + w[0],
    }
    outs = dict(zip(ins, (w[0], w[0], w[1], w[1], w[2], w[2], w[3], w[3], w[4], w[4], w[4])))
    outs.update(dec3=w[3], dec2=w[2], dec1=w[1], dec0=w[0])
    expected = {"glob.weight": (w[4], w[4]), "glob.bias": (w[4],)}
    expected.update({"head.weight": (1, w[0], 1, 1), "head.bias": (1,)})
    for name in ins:
        c = outs[name]
        expected[f"{name}.0.weight"] = (c, ins[name], 3, 3)
        for p in ("weight", "bias", "running_mean", "running_var"):
            expected[f"{name}.1.{p}"] = (c,)
    for key, shape in expected.items():
        if key not in arrays or tuple(np.shape(arrays[key])) != shape:
            raise ValueError(f"weights do not fit a SkyContextNet{w} ({key})")
    return w


def from_arrays(arrays, config, meta=None):
    """A :class:`ContextNet` from a SkyContextNet ``state_dict``'s arrays and its config.

    Parameters
    ----------
    arrays : dict of str to ndarray
        The ``state_dict`` (:func:`skyline.data.files.state_arrays_from_bytes`).
    config : dict
        The file header's ``config`` (``widths``, optionally ``work_width``).
    meta : dict, optional

    Returns
    -------
    ContextNet

    Raises
    ------
    ValueError
        When the arrays are not those of a network with these widths.
    """
    w = check_state(arrays, config)
    blocks = {}
    for name, stride, dilation in _ENCODER:
        kernels, bias = _fold(arrays, name)
        blocks[name] = ((kernels,), bias, stride, dilation)
    for name, up in zip(_DECODER, (w[4], w[3], w[2], w[1])):
        # the block sees cat([upsampled, skip]): its kernels split by those channels, so
        # that the two maps are convolved where they are, never concatenated
        kernels, bias = _fold(arrays, name)
        split = (np.ascontiguousarray(kernels[:, :, :up]), np.ascontiguousarray(kernels[:, :, up:]))
        blocks[name] = (split, bias, 1, 1)
    glob = (
        np.ascontiguousarray(np.asarray(arrays["glob.weight"], dtype=np.float32).T),
        np.asarray(arrays["glob.bias"], dtype=np.float32),
    )
    head = (
        np.asarray(arrays["head.weight"], dtype=np.float32).reshape(-1),
        float(np.asarray(arrays["head.bias"]).reshape(-1)[0]),
    )
    return ContextNet(blocks, glob, head, config=dict(config), meta=dict(meta or {}))


def read_state(data, source="<bytes>"):
    """The arrays, config and meta of a context network file (:func:`skyline.context.
    network.to_bytes`), read without torch and checked (:func:`check_state`): what
    :func:`from_bytes` and :func:`skyline.context.network.from_bytes` build on.

    Parameters
    ----------
    data : bytes
    source : str
        What an error names (the file).

    Returns
    -------
    arrays : dict of str to ndarray
    config : dict
    meta : dict

    Raises
    ------
    ValueError
        Naming ``source`` when the data is not a context network's.
    """
    from skyline.data.files import state_arrays_from_bytes
    from skyline.errors import SchemaError

    try:
        arrays, header = state_arrays_from_bytes(data)
    except SchemaError as exc:
        raise ValueError(f"{source}: not a sky context network file ({exc})") from None
    if header.get("kind") != "sky-context-net":
        raise ValueError(
            f"{source}: not a sky context network file (header kind {header.get('kind')!r})"
        )
    config = header.get("config")
    if not isinstance(config, dict):
        raise ValueError(f"{source}: header config is not a SkyContextNet ({config!r})")
    try:
        check_state(arrays, config)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: {exc}") from None
    return arrays, config, header.get("meta", {})


def from_bytes(data, source="<bytes>"):
    """A :class:`ContextNet` from the bytes of a network file
    (:func:`skyline.context.network.to_bytes`), without torch (:func:`read_state`).

    Parameters
    ----------
    data : bytes
    source : str
        What an error names (the file).

    Returns
    -------
    model : ContextNet
    meta : dict

    Raises
    ------
    ValueError
        Naming ``source`` when the data is not a context network's.
    """
    model = from_arrays(*read_state(data, source))
    return model, model.meta


def load_arrays(path):
    """Read a context network file (:func:`skyline.context.network.save`) for
    :func:`logits`, without torch.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    model : ContextNet
    meta : dict
    """
    from pathlib import Path

    return from_bytes(Path(path).read_bytes(), source=str(path))


def _conv(maps, kernels, bias, stride=1, dilation=1):
    """A 3x3 convolution (zero padding ``dilation``, as torch's ``padding=dilation``) of the
    channel-wise concatenation of channels-last ``(h, w, c_k)`` maps, ReLU applied.

    Each tap is one matrix product of a whole zero-padded map, ``(pixels, c) @ (c, c_out)``,
    added to the output at the tap's offset: no im2col copies (whose small, strided inner
    rows cost three times the products). A stride-2 convolution takes the padded map's four
    phases (even / odd rows and columns), each tap a product of one phase.
    """
    h, w = maps[0].shape[:2]
    d, s = dilation, stride
    ho, wo = (h - 1) // s + 1, (w - 1) // s + 1
    out = np.empty((ho, wo, bias.shape[0]), dtype=np.float32)
    out[...] = bias
    for x, k in zip(maps, kernels):
        c = x.shape[2]
        xp = np.zeros((h + 2 * d, w + 2 * d, c), dtype=np.float32)
        xp[d : d + h, d : d + w] = x
        if s == 1:
            flat = xp.reshape(-1, c)
            for i in range(3):
                for j in range(3):
                    y = (flat @ k[i, j]).reshape(h + 2 * d, w + 2 * d, -1)
                    out += y[i * d : i * d + ho, j * d : j * d + wo]
            continue
        if s != 2 or d != 1:
            raise ValueError(f"stride {s} with dilation {d} is not a SkyContextNet layer")
        for pi in (0, 1):
            for pj in (0, 1):
                phase = np.ascontiguousarray(xp[pi::2, pj::2])
                hp, wp = phase.shape[:2]
                flat = phase.reshape(-1, c)
                for i in range(pi, 3, 2):
                    for j in range(pj, 3, 2):
                        y = (flat @ k[i, j]).reshape(hp, wp, -1)
                        out += y[i // 2 : i // 2 + ho, j // 2 : j // 2 + wo]
    return np.maximum(out, 0.0, out=out)


def _resize(x, shape):
    """Bilinear resize of a channels-last map to ``shape`` (h, w), half-pixel centres (torch's
    ``interpolate(mode="bilinear", align_corners=False)``); OpenCV takes up to 512 channels."""
    h, w = shape
    if x.shape[:2] == (h, w):
        return x
    out = cv2.resize(x, (w, h), interpolation=cv2.INTER_LINEAR)
    return out.reshape(h, w, -1)


def logits(model, batch):
    """Sky logits of photos at the work resolution (``SkyContextNet.forward``), by OpenCV's
    DNN module (:mod:`skyline.context.dnn`; equal to :func:`reference_forward` to float32
    rounding, about 4x faster).

    Parameters
    ----------
    model : ContextNet
    batch : ndarray of float32 (n, h, w, 3)
        Normalized photos (:func:`normalize_rgb`), ``h`` and ``w`` multiples of 32.

    Returns
    -------
    ndarray of float32 (n, h, w)
    """
    blob = np.ascontiguousarray(np.asarray(batch, np.float32).transpose(0, 3, 1, 2))
    with model._lock:
        if "net" not in model._dnn:
            from skyline.context.dnn import dnn_net

            model._dnn["net"] = dnn_net(model)
        net = model._dnn["net"]
        net.setInput(blob)
        out = net.forward()
    return np.array(out[:, 0], dtype=np.float32)


def reference_forward(model, x):
    """Sky logits of one photo at the work resolution (``SkyContextNet.forward``) in numpy:
    the definition :func:`logits` is tested against.

    Parameters
    ----------
    model : ContextNet
    x : ndarray of float32 (h, w, 3)
        The normalized photo (:func:`normalize_rgb`), ``h`` and ``w`` multiples of 32.

    Returns
    -------
    ndarray of float32 (h, w)
        One sky logit per pixel.
    """
    x = np.ascontiguousarray(x, dtype=np.float32)
    shape = x.shape[:2]
    skips = []
    for name, stride, dilation in _ENCODER:
        kernels, bias, _, _ = model.blocks[name]
        if stride == 2 and name != "enc0.0":
            skips.append(x)  # the last map of each stride: the decoder's skip connection
        x = _conv((x,), kernels, bias, stride, dilation)
    g_w, g_b = model.glob
    x = x + np.maximum(x.mean(axis=(0, 1)) @ g_w + g_b, 0.0)
    for name, skip in zip(_DECODER, reversed(skips)):
        kernels, bias, _, _ = model.blocks[name]
        x = _conv((_resize(x, skip.shape[:2]), skip), kernels, bias)
    head_w, head_b = model.head
    logits = x @ head_w + head_b
    return _resize(np.ascontiguousarray(logits[:, :, None]), shape)[:, :, 0]


def work_shape(shape, work_width=320):
    """The size a photo is classified at by the context network: width ``work_width``, aspect
    kept (at least 16 rows).

    Parameters
    ----------
    shape : tuple of int
        ``(H, W[, C])`` of the photo.
    work_width : int

    Returns
    -------
    h, w : int
    """
    H, W = int(shape[0]), int(shape[1])
    w = int(work_width)
    h = max(16, int(round(H * w / float(W))))
    return h, w


def normalize_rgb(rgb_float):
    """The network's input scaling, in training and in :func:`sky_probability` alike.

    Parameters
    ----------
    rgb_float : ndarray of float (..., 3)
        RGB in [0, 1].

    Returns
    -------
    ndarray
        Roughly zero mean and unit spread: ``(rgb - 0.45) / 0.25``.
    """
    return (rgb_float - 0.45) / 0.25


def _padded_input(rgb_small):
    """The normalized photo, edge-padded (torch's ``replicate``) to multiples of 32."""
    x = normalize_rgb(rgb_small.astype(np.float32) / 255.0)
    h, w = x.shape[:2]
    ph, pw = (-h) % STRIDE, (-w) % STRIDE
    if ph or pw:
        x = np.pad(x, ((0, ph), (0, pw), (0, 0)), mode="edge")
    return x, h, w


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-np.clip(x, -80.0, 80.0)))


def sky_probability(image, model, work_width=320, full_size=True, flip=False):
    """``p_sky`` of every pixel of ``image``.

    Parameters
    ----------
    image : ndarray
        A photo of any layout and dtype (:func:`skyline.data.image.to_rgb8`).
    model : ContextNet or skyline.context.network.SkyContextNet
        The numpy network (:func:`load_arrays`), or a torch one (training, evaluation of
        a network just trained).
    work_width : int
        The photo is resized to this width (aspect kept) before the network.
    full_size : bool
        True: the map is resized back bilinearly to the photo's size; False: the map at
        the working size.
    flip : bool
        Also classify the mirrored photo and average the two maps (test-time
        augmentation; measured on the largest cross-validation fold: mean error 8.5 ->
        8.0 px).

    Returns
    -------
    p_sky : ndarray of float32, (H, W) or the working size
    """
    rgb = to_rgb8(image)
    H, W = rgb.shape[:2]
    h, w = work_shape((H, W), work_width)
    small = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
    if isinstance(model, ContextNet):
        x, h, w = _padded_input(small)
        # the mirrored photo (padded on its own right, as it is alone) in the same pass
        batch = np.stack([x, _padded_input(small[:, ::-1])[0]]) if flip else x[None]
        out = _sigmoid(logits(model, batch))[:, :h, :w].astype(np.float32)
        p = 0.5 * (out[0] + out[1][:, ::-1]) if flip else out[0]
    else:  # a torch SkyContextNet: its own method (this module imports no torch)
        p = model.sky_probability_small(small, flip)
    if full_size and p.shape != (H, W):
        p = cv2.resize(p, (W, H), interpolation=cv2.INTER_LINEAR)
    return p
