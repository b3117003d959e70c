"""The sky context network (ours, beyond the thesis) in torch: :class:`SkyContextNet`, its
files, and the sky probability by a torch network (:func:`torch_sky_probability`).

A 16x16 patch cannot tell the bright top of a cloud from a snowy ridge; the whole image
can. :class:`SkyContextNet` is a small encoder-decoder (U-Net style, with dilated
convolutions and an image-level pooled feature at the bottom, so every output pixel sees
the whole photo) that predicts the sky probability ``p_sky`` of every pixel of the photo
downscaled to ``work_width`` columns (:func:`work_shape`).

Models are saved as a ``state_dict`` with a JSON header (:func:`save` / :func:`load`; read
by :func:`skyline.data.files.state_arrays_from_bytes`, which runs no pickled code). A photo is
classified by the same network in numpy (:mod:`skyline.context.forward`), without torch.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from skyline.context.forward import STRIDE as _STRIDE
from skyline.context.forward import normalize_rgb, sky_probability, work_shape

__all__ = [
    "SkyContextNet",
    "work_shape",
    "normalize_rgb",
    "sky_probability",
    "torch_sky_probability",
    "save",
    "load",
    "to_bytes",
    "from_bytes",
]


def _block(cin, cout, stride=1, dilation=1):
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride=stride, padding=dilation, dilation=dilation, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


class SkyContextNet(nn.Module):
    """Encoder-decoder sky segmenter: one sky logit per pixel of the input.

    The first convolution has stride 2 and the decoder stops at half the input
    resolution (its logits are upsampled bilinearly): the band cost needs the right
    ridge, not the exact pixel, which the DCSI and the edges give; this costs a third of
    a full-resolution decoder.

    Parameters
    ----------
    widths : tuple of 5 int
        Channels at strides 2, 4, 8, 16 and 32.
    work_width : int, optional
        The photo width it was trained at and is to be run at (``ContextTrainParams.
        work_width``; :func:`train_context_net` sets it). It travels in the file's header,
        so :func:`skyline.detection.detect` runs a network of one's own at its width;
        None for a file written before it was stored (the shipped card gives that width).
    """

    def __init__(self, widths=(12, 24, 32, 48, 64), work_width=None):
        super().__init__()
        w = tuple(int(v) for v in widths)
        if len(w) != 5:
            raise ValueError(f"widths must have 5 entries, got {w}")
        if work_width is not None and int(work_width) < 32:
            raise ValueError(f"work_width must be at least 32, got {work_width}")
        self.work_width = None if work_width is None else int(work_width)
        self.config = dict(
            widths=list(w), **({} if work_width is None else {"work_width": self.work_width})
        )
        self.enc0 = nn.Sequential(_block(3, w[0], 2), _block(w[0], w[0]))
        self.enc1 = nn.Sequential(_block(w[0], w[1], 2), _block(w[1], w[1]))
        self.enc2 = nn.Sequential(_block(w[1], w[2], 2), _block(w[2], w[2]))
        self.enc3 = nn.Sequential(_block(w[2], w[3], 2), _block(w[3], w[3]))
        self.enc4 = nn.Sequential(
            _block(w[3], w[4], 2), _block(w[4], w[4], dilation=2), _block(w[4], w[4], dilation=4)
        )
        self.glob = nn.Linear(w[4], w[4])  # image-level context, added to every position
        self.dec3 = _block(w[4] + w[3], w[3])
        self.dec2 = _block(w[3] + w[2], w[2])
        self.dec1 = _block(w[2] + w[1], w[1])
        self.dec0 = _block(w[1] + w[0], w[0])
        self.head = nn.Conv2d(w[0], 1, 1)

    def sky_probability_small(self, small, flip=False):
        """``p_sky`` of a photo already at the work size (:func:`torch_sky_probability`;
        what :func:`skyline.context.forward.sky_probability` calls for a torch network).

        Parameters
        ----------
        small : ndarray of uint8 (h, w, 3)
        flip : bool

        Returns
        -------
        ndarray of float32 (h, w)
        """
        return torch_sky_probability(small, self, flip)

    @staticmethod
    def _up(x, ref):
        return F.interpolate(x, size=ref.shape[-2:], mode="bilinear", align_corners=False)

    def forward(self, x):
        """Sky logits of a batch of photos.

        Parameters
        ----------
        x : torch.Tensor (n, 3, h, w)
            Photos at the work resolution (:func:`work_shape`), normalized as in training.

        Returns
        -------
        torch.Tensor (n, h, w)
            One sky logit per pixel.
        """
        e0 = self.enc0(x)
        e1 = self.enc1(e0)
        e2 = self.enc2(e1)
        e3 = self.enc3(e2)
        e4 = self.enc4(e3)
        e4 = e4 + torch.relu(self.glob(e4.mean(dim=(2, 3))))[:, :, None, None]
        d = self.dec3(torch.cat([self._up(e4, e3), e3], 1))
        d = self.dec2(torch.cat([self._up(d, e2), e2], 1))
        d = self.dec1(torch.cat([self._up(d, e1), e1], 1))
        d = self.dec0(torch.cat([self._up(d, e0), e0], 1))
        return F.interpolate(self.head(d), size=x.shape[-2:], mode="bilinear", align_corners=False)[
            :, 0
        ]


def _to_input(rgb_small):
    x = torch.from_numpy(normalize_rgb(rgb_small.astype(np.float32) / 255.0)).permute(2, 0, 1)[None]
    h, w = x.shape[-2:]
    ph, pw = (-h) % _STRIDE, (-w) % _STRIDE
    if ph or pw:
        x = F.pad(x, (0, pw, 0, ph), mode="replicate")
    return x, h, w


def torch_sky_probability(small, model, flip=False):
    """``p_sky`` of a photo already at the work size by a torch :class:`SkyContextNet`
    (:func:`skyline.context.forward.sky_probability` with a network being trained or
    evaluated; the shipped one runs in numpy).

    Parameters
    ----------
    small : ndarray of uint8 (h, w, 3)
        The photo at the work size.
    model : SkyContextNet
    flip : bool
        Average with the mirrored photo's map.

    Returns
    -------
    ndarray of float32 (h, w)
    """
    x, h, w = _to_input(small)
    model.eval()
    with torch.no_grad():
        p = torch.sigmoid(model(x))[0, :h, :w].numpy().astype(np.float32)
        if flip:
            xf, _, _ = _to_input(np.ascontiguousarray(small[:, ::-1]))
            pf = torch.sigmoid(model(xf))[0, :h, :w].numpy().astype(np.float32)
            p = 0.5 * (p + pf[:, ::-1])
    return p


def to_bytes(model, meta=None):
    """Serialize a context network as a ``state_dict`` file whose header holds JSON ``meta``
    (:func:`skyline.data.io.state_dict_to_bytes`).

    Parameters
    ----------
    model : SkyContextNet
    meta : dict, optional

    Returns
    -------
    bytes
    """
    from skyline.data.files import state_dict_to_bytes

    return state_dict_to_bytes(
        model.state_dict(), {"kind": "sky-context-net", "config": model.config, "meta": meta or {}}
    )


def from_bytes(data, source="<bytes>"):
    """Inverse of :func:`to_bytes`, read and checked by
    :func:`skyline.context.forward.read_state` (no pickled code runs).

    Parameters
    ----------
    data : bytes
    source : str
        What an error names (the file).

    Returns
    -------
    model : SkyContextNet
    meta : dict

    Raises
    ------
    ValueError
        Naming ``source`` when the data is not a context network's.
    """
    from skyline.context.forward import read_state

    # the file's checks (header, kind, config, every weight's shape) are the numpy reader's
    state, config, meta = read_state(data, source=source)
    try:
        model = SkyContextNet(**config)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: header config is not a SkyContextNet ({exc})") from None
    try:
        model.load_state_dict({k: torch.from_numpy(v) for k, v in state.items()})
    except RuntimeError:
        raise ValueError(
            f"{source}: weights do not fit a SkyContextNet{tuple(config['widths'])}"
        ) from None
    model.eval()
    return model, meta


def save(model, path, meta=None):
    """Write a context network atomically (see :func:`to_bytes`).

    Parameters
    ----------
    model : SkyContextNet
    path : str or Path
    meta : dict, optional
    """
    from skyline.data.files import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_bytes(to_bytes(model, meta))


def load(path):
    """Read a context network written by :func:`save`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    model : SkyContextNet
    meta : dict
    """
    from pathlib import Path

    return from_bytes(Path(path).read_bytes(), source=str(path))
