"""Context-aware nodal costs: a small fully convolutional sky network (ours, beyond the thesis).

A 16x16 patch cannot tell the bright top of a cloud from a snowy ridge; the whole image
can. :class:`SkyContextNet` is a small encoder-decoder (U-Net style, with dilated
convolutions and an image-level pooled feature at the bottom, so every output pixel sees
the whole photo) that predicts the sky probability ``p_sky`` of every pixel of the photo
downscaled to ``work_width`` columns. It is trained from scratch on real photos with sky
masks (:func:`train_context_net`), with random crops, scales, flips and colour changes.

Its use in the thesis's multi-stage graph (3.5.3) is a nodal cost. For a candidate
skyline row ``r`` of column ``j`` the segmentation it implies (rows above ``r`` sky, rows
from ``r`` ground) has the negative log-likelihood

    S(r, j) = - sum_{i < r} log p_sky(i, j) - sum_{i >= r} log (1 - p_sky(i, j))

(the column-split cost, as the ALE-style boundary cost of chapter 6,
:func:`skyline.segment.ale.boundary_cost`). :func:`context_cost` turns it into a band
cost in [0, 1], ``clip((S - min_r S - margin) / tau, 0, 1)`` in units of work-resolution pixels: 0
at the network's best split, 1 where the split is ``tau`` nats worse. Added to the DCSI /
edge fusion cost (4.5.5) it keeps the DP on the ridge the whole image supports (with a flat
``margin`` around the best split), while the DCSI and edges place it to the pixel inside that band
(:func:`skyline.detection.detect` with a method ``ctx+...``).

The network's map also gives evidence for the verdict (:func:`column_evidence`): a
column whose pixels are all sky (or all ground) to the network has no skyline.

Models are saved as a ``state_dict`` with a JSON header (:func:`save` / :func:`load`);
:func:`load_arrays` reads one for the numpy forward pass without torch (what
:func:`skyline.detection.detect` runs).

The modules, each re-exported here:

- :mod:`skyline.context.network`: the network in torch and its files;
- :mod:`skyline.context.forward`: its forward pass in numpy (no torch), ``p_sky`` of a photo;
- :mod:`skyline.context.training`: its training (:class:`ContextTrainParams`);
- :mod:`skyline.context.weather`: clouds and haze painted on training crops;
- :mod:`skyline.context.cost`: the split and band costs, the evidence region, the
  column evidence of the verdict.
"""

from skyline.context.cost import (
    ColumnEvidence,
    band_cost,
    column_evidence,
    context_cost,
    evidence_region,
    relative_split_cost,
    split_cost,
)
from skyline.context.forward import (
    ContextNet,
    load_arrays,
    normalize_rgb,
    sky_probability,
    work_shape,
)
from skyline.context.weather import augment_weather, paint_clouds, paint_haze

# the torch side (the network's training and its torch files), imported on first use: a
# detection runs the shipped network in numpy (skyline.context.forward) and imports no torch
_LAZY = {
    "SkyContextNet": "network",
    "from_bytes": "network",
    "load": "network",
    "save": "network",
    "to_bytes": "network",
    "torch_sky_probability": "network",
    "ContextTrainParams": "training",
    "train_context_net": "training",
}


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'skyline.context' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later look-ups skip this hook
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "SkyContextNet",
    "ContextNet",
    "load_arrays",
    "torch_sky_probability",
    "ContextTrainParams",
    "work_shape",
    "sky_probability",
    "split_cost",
    "relative_split_cost",
    "band_cost",
    "context_cost",
    "evidence_region",
    "column_evidence",
    "ColumnEvidence",
    "train_context_net",
    "paint_clouds",
    "paint_haze",
    "augment_weather",
    "normalize_rgb",
    "save",
    "load",
    "to_bytes",
    "from_bytes",
]
