"""The sky context network's forward pass in numpy and OpenCV, without torch.

:class:`SkyContextNet` (:mod:`skyline.context.network`) is trained in torch; to classify a
photo it needs none. :func:`load_arrays` reads a network file into a :class:`ContextNet`
(its convolutions with their batch normalizations folded in, as float32 arrays) and
:func:`forward` evaluates it: each 3x3 convolution one matrix product of its im2col
columns (channels-last), the bilinear upsamplings OpenCV's ``resize`` (the half-pixel
convention of torch's ``align_corners=False``). The logits equal torch's to float32
rounding (tested to 1e-4). Importing torch costs about 1.2 s, ten times a photo's
detection: :func:`skyline.detection.default_context_model` uses this one.

:func:`work_shape`, :func:`normalize_rgb` and :func:`sky_probability` live here so that a
detection imports no torch; :mod:`skyline.context.network` re-exports them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from skyline.data.image import to_rgb8

__all__ = [
    "ContextNet",
    "from_arrays",
    "from_bytes",
    "load_arrays",
    "forward",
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
    """A :class:`~skyline.context.network.SkyContextNet`'s weights for :func:`forward`.

    Attributes
    ----------
    blocks : dict of str to (ndarray, ndarray, int, int)
        Per block (``enc0.0`` ... ``enc4.2``, ``dec3`` ... ``dec0``): the convolution as a
        ``(9 * c_in, c_out)`` matrix over (tap row, tap column, channel) with its batch
        normalization folded in, the folded bias, the stride and the dilation.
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

    @property
    def work_width(self):
        """The width it was trained at (None: a file from before it was stored)."""
        w = self.config.get("work_width")
        return None if w is None else int(w)


def _fold(arrays, name):
    """The ``(9 c_in, c_out)`` matrix and bias of block ``name``'s convolution with its batch
    normalization (eval mode: running statistics) folded in, computed in float64."""
    w = np.asarray(arrays[f"{name}.0.weight"], dtype=np.float64)  # (out, in, 3, 3)
    gamma = np.asarray(arrays[f"{name}.1.weight"], dtype=np.float64)
    beta = np.asarray(arrays[f"{name}.1.bias"], dtype=np.float64)
    mean = np.asarray(arrays[f"{name}.1.running_mean"], dtype=np.float64)
    var = np.asarray(arrays[f"{name}.1.running_var"], dtype=np.float64)
    scale = gamma / np.sqrt(var + _BN_EPS)
    k = w.shape[2]
    matrix = (w * scale[:, None, None, None]).transpose(2, 3, 1, 0).reshape(k * k * w.shape[1], -1)
    return np.ascontiguousarray(matrix, dtype=np.float32), (beta - mean * scale).astype(np.float32)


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
    blocks = {}
    for name, stride, dilation in _ENCODER:
        blocks[name] = (*_fold(arrays, name), stride, dilation)
    for name in _DECODER:
        blocks[name] = (*_fold(arrays, name), 1, 1)
    glob = (
        np.ascontiguousarray(np.asarray(arrays["glob.weight"], dtype=np.float32).T),
        np.asarray(arrays["glob.bias"], dtype=np.float32),
    )
    head = (
        np.asarray(arrays["head.weight"], dtype=np.float32).reshape(-1),
        float(np.asarray(arrays["head.bias"]).reshape(-1)[0]),
    )
    return ContextNet(blocks, glob, head, config=dict(config), meta=dict(meta or {}))


def from_bytes(data, source="<bytes>"):
    """A :class:`ContextNet` from the bytes of a network file
    (:func:`skyline.context.network.to_bytes`), without torch.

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
        model = from_arrays(arrays, config, header.get("meta", {}))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: {exc}") from None
    return model, model.meta


def load_arrays(path):
    """Read a context network file (:func:`skyline.context.network.save`) for
    :func:`forward`, without torch.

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


def _conv(x, matrix, bias, stride=1, dilation=1):
    """A 3x3 convolution (zero padding ``dilation``, as torch's ``padding=dilation``) of a
    channels-last ``(h, w, c)`` map: one product of its im2col columns, ReLU applied."""
    h, w, c = x.shape
    d, s = dilation, stride
    xp = np.zeros((h + 2 * d, w + 2 * d, c), dtype=np.float32)
    xp[d : d + h, d : d + w] = x
    ho, wo = (h - 1) // s + 1, (w - 1) // s + 1
    cols = np.empty((ho, wo, 3, 3, c), dtype=np.float32)
    for i in range(3):
        for j in range(3):
            r0, c0 = i * d, j * d
            cols[:, :, i, j] = xp[r0 : r0 + s * (ho - 1) + 1 : s, c0 : c0 + s * (wo - 1) + 1 : s]
    out = cols.reshape(ho * wo, 9 * c) @ matrix
    out += bias
    np.maximum(out, 0.0, out=out)
    return out.reshape(ho, wo, -1)


def _resize(x, shape):
    """Bilinear resize of a channels-last map to ``shape`` (h, w), half-pixel centres (torch's
    ``interpolate(mode="bilinear", align_corners=False)``); OpenCV takes up to 512 channels."""
    h, w = shape
    if x.shape[:2] == (h, w):
        return x
    out = cv2.resize(x, (w, h), interpolation=cv2.INTER_LINEAR)
    return out.reshape(h, w, -1)


def forward(model, x):
    """Sky logits of one photo at the work resolution (``SkyContextNet.forward``).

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
        matrix, bias, _, _ = model.blocks[name]
        if stride == 2 and name != "enc0.0":
            skips.append(x)  # the last map of each stride: the decoder's skip connection
        x = _conv(x, matrix, bias, stride, dilation)
    g_w, g_b = model.glob
    x = x + np.maximum(x.mean(axis=(0, 1)) @ g_w + g_b, 0.0)
    for name, skip in zip(_DECODER, reversed(skips)):
        matrix, bias, _, _ = model.blocks[name]
        up = _resize(x, skip.shape[:2])
        x = _conv(np.concatenate([up, skip], axis=2), matrix, bias)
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
        p = _sigmoid(forward(model, x))[:h, :w].astype(np.float32)
        if flip:
            xf, _, _ = _padded_input(np.ascontiguousarray(small[:, ::-1]))
            pf = _sigmoid(forward(model, xf))[:h, :w].astype(np.float32)
            p = 0.5 * (p + pf[:, ::-1])
    else:  # a torch SkyContextNet: its own method (this module imports no torch)
        p = model.sky_probability_small(small, flip)
    if full_size and p.shape != (H, W):
        p = cv2.resize(p, (W, H), interpolation=cv2.INTER_LINEAR)
    return p
