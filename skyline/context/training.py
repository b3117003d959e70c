"""Training of the sky context network (ours): random crops, scales, flips, colour
changes and painted weather of real photos with sky masks (:func:`train_context_net`)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import cv2
import numpy as np
import torch
import torch.nn.functional as F

from skyline.context.network import SkyContextNet, normalize_rgb, work_shape
from skyline.context.weather import augment_weather
from skyline.data.image import to_rgb8

__all__ = ["ContextTrainParams", "train_context_net"]


@dataclass(frozen=True)
class ContextTrainParams:
    """Training of :class:`SkyContextNet` (all ours).

    ``steps`` Adam steps of ``batch_size`` random crops of ``crop`` (h, w) pixels, taken
    from the photo resized to a random width in ``work_widths`` (so the network sees the
    scale of :func:`skyline.context.network.sky_probability` and some zoom); horizontal flips,
    brightness / contrast / gamma / saturation changes, grey photos and blur at random. A share
    ``pure_share`` of the crops is cut from the band of a photo above its highest or
    below its lowest skyline row (all sky or all ground) and stretched to the crop size,
    so that the network also learns photos without a horizon (5.1), as thin crops look
    at the working width.

    Weather, painted on the photo's own sky and ground so that the labels stay exact
    (:func:`skyline.context.weather.paint_clouds`, :func:`skyline.context.weather.paint_haze`): a
    share ``cloud_share`` of the crops gets bright fractal clouds in its sky, often banked on the
    ridge, and a share ``haze_share`` gets aerial haze that fades the ground below the skyline
    towards the sky's colour. They teach the network what the real-photo failures were made of: the
    bright top of a cloud bank is not a ridge, and a pale far ridge is ground (grouped
    cross-validation on the largest real fold, docs/experiments.md).

    ``precision``: ``"float32"``, or ``"bfloat16"`` to run the forward pass under CPU
    autocast (the weights, the loss and the optimizer stay float32): 1.8x faster steps
    on a CPU with bfloat16 matrix units (AMX / AVX512-BF16), and still deterministic.
    """

    work_width: int = 320
    pure_share: float = 0.2
    scale_range: tuple = (0.8, 1.25)
    crop: tuple = (160, 256)
    batch_size: int = 12
    steps: int = 1500
    learning_rate: float = 3e-3
    weight_decay: float = 1e-4
    widths: tuple = (12, 24, 32, 48, 64)
    cloud_share: float = 0.0
    haze_share: float = 0.0
    seed: int = 0
    threads: int = 0
    precision: str = "float32"
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.precision not in ("float32", "bfloat16"):
            raise ValueError(f"precision must be 'float32' or 'bfloat16', got {self.precision!r}")


def _augment_colour(rgb, rng):
    x = rgb.astype(np.float32) / 255.0
    if rng.random() < 0.15:
        x = np.repeat(x.mean(axis=2, keepdims=True), 3, axis=2)
    else:
        grey = x.mean(axis=2, keepdims=True)
        x = grey + (x - grey) * rng.uniform(0.5, 1.5)
    x = (x - 0.5) * rng.uniform(0.7, 1.3) + 0.5 + rng.uniform(-0.15, 0.15)
    x = np.clip(x, 0.0, 1.0) ** rng.uniform(0.7, 1.4)
    if rng.random() < 0.2:
        k = int(rng.choice([3, 5]))
        x = cv2.GaussianBlur(x, (k, k), 0)
    if rng.random() < 0.2:
        x = x + rng.normal(0.0, 0.02, x.shape).astype(np.float32)
    return np.clip(x, 0.0, 1.0)


def _pure_bands(sky, valid, margin=2, min_rows=8):
    """Row ranges ``(kind, r0, r1)`` of a photo that are all sky (above its highest
    skyline row) or all ground (below its lowest), at least ``min_rows`` tall."""
    s = np.asarray(sky, dtype=np.float64) >= 0.5
    cols = np.asarray(valid).any(axis=0)
    if not cols.any():
        return []
    ground = ~s[:, cols]
    first = np.where(ground.any(axis=0), np.argmax(ground, axis=0), s.shape[0])
    top, bottom = int(first.min()) - margin, int(first.max()) + margin + 1
    out = []
    if top >= min_rows:
        out.append((True, 0, top))
    if s.shape[0] - bottom >= min_rows:
        out.append((False, bottom, s.shape[0]))
    return out


def _sample_pure(images, bands, params, rng):
    """A crop without a horizon: a band of all sky or all ground, stretched to the crop."""
    i = int(rng.choice([k for k, b in enumerate(bands) if b]))
    kind, r0, r1 = bands[i][int(rng.integers(len(bands[i])))]
    rgb = images[i][r0:r1]
    W = rgb.shape[1]
    cw = int(rng.integers(max(8, W // 3), W + 1))
    c0 = int(rng.integers(0, W - cw + 1))
    ch, cwo = params.crop
    small = cv2.resize(rgb[:, c0 : c0 + cw], (cwo, ch), interpolation=cv2.INTER_AREA)
    if rng.random() < 0.5:
        small = small[:, ::-1]
    x = normalize_rgb(_augment_colour(small, rng)).transpose(2, 0, 1)
    s = np.full((ch, cwo), 1.0 if kind else 0.0, dtype=np.float32)
    return np.ascontiguousarray(x), s, np.ones((ch, cwo), dtype=np.float32)


def _sample(images, skies, valid, params, rng, bands=None):
    """One random training crop: ``(x (3, h, w), sky (h, w), weight (h, w))``."""
    if bands is not None and any(bands) and rng.random() < params.pure_share:
        return _sample_pure(images, bands, params, rng)
    i = int(rng.integers(len(images)))
    rgb, sky, ok = images[i], skies[i], valid[i]
    H, W = rgb.shape[:2]
    ww = int(round(params.work_width * rng.uniform(*params.scale_range)))
    h, w = work_shape((H, W), ww)
    small = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
    s = cv2.resize(sky.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
    v = cv2.resize(ok.astype(np.float32), (w, h), interpolation=cv2.INTER_NEAREST)
    ch, cw = params.crop
    # pad photos smaller than the crop (replicate: a wide, short photo keeps its context)
    if h < ch or w < cw:
        ph, pw = max(0, ch - h), max(0, cw - w)
        small = cv2.copyMakeBorder(small, 0, ph, 0, pw, cv2.BORDER_REPLICATE)
        s = cv2.copyMakeBorder(s, 0, ph, 0, pw, cv2.BORDER_REPLICATE)
        v = cv2.copyMakeBorder(v, 0, ph, 0, pw, cv2.BORDER_CONSTANT, value=0.0)
        h, w = small.shape[:2]
    r0 = int(rng.integers(0, h - ch + 1))
    c0 = int(rng.integers(0, w - cw + 1))
    small = small[r0 : r0 + ch, c0 : c0 + cw]
    s = s[r0 : r0 + ch, c0 : c0 + cw]
    v = v[r0 : r0 + ch, c0 : c0 + cw]
    if rng.random() < 0.5:
        small, s, v = small[:, ::-1], s[:, ::-1], v[:, ::-1]
    small = augment_weather(
        np.ascontiguousarray(small),
        np.ascontiguousarray(s),
        rng,
        params.cloud_share,
        params.haze_share,
    )
    x = normalize_rgb(_augment_colour(small, rng)).transpose(2, 0, 1)
    return np.ascontiguousarray(x), np.ascontiguousarray(s), np.ascontiguousarray(v)


def train_context_net(images, skies, valid=None, params=ContextTrainParams(), log=None):
    """Train a :class:`SkyContextNet` from photos and their sky masks.

    Parameters
    ----------
    images : sequence of ndarray
        Photos (any layout / dtype).
    skies : sequence of ndarray of bool
        Sky masks (True = sky), each of its photo's size.
    valid : sequence of ndarray of bool, optional
        Pixels with truth (False: ignored by the loss, e.g. columns without ground truth).
    params : ContextTrainParams
    log : callable, optional
        Called with a progress dict every 100 steps.

    Returns
    -------
    model : SkyContextNet
    history : list of dict
        Loss per 100 steps and seconds.
    """
    if len(images) == 0 or len(images) != len(skies):
        raise ValueError("images and skies must be non-empty and of equal length")
    rgbs = [to_rgb8(im) for im in images]
    skies = [np.asarray(s, dtype=bool) for s in skies]
    valid = (
        [np.ones(s.shape, bool) for s in skies]
        if valid is None
        else [np.asarray(v, bool) for v in valid]
    )
    for k, (im, s, v) in enumerate(zip(rgbs, skies, valid)):
        if s.shape != im.shape[:2] or v.shape != im.shape[:2]:
            raise ValueError(
                f"image {k}: mask shape {s.shape} differs from the photo's {im.shape[:2]}"
            )
    # photos are shrunk once to the largest training width (resizing full photos per crop
    # would cost more than the network's step)
    top = int(np.ceil(params.work_width * params.scale_range[1]))
    for k, im in enumerate(rgbs):
        H, W = im.shape[:2]
        if W > top:
            h, w = work_shape((H, W), top)
            rgbs[k] = cv2.resize(im, (w, h), interpolation=cv2.INTER_AREA)
            skies[k] = cv2.resize(skies[k].astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
            valid[k] = (
                cv2.resize(valid[k].astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST) > 0
            )
    old_threads = torch.get_num_threads()
    if params.threads:
        torch.set_num_threads(int(params.threads))
    rng = np.random.default_rng(int(params.seed))
    torch.manual_seed(int(params.seed))
    # channels-last convolutions train ~1.8x faster on the CPU than the default layout
    model = SkyContextNet(params.widths, work_width=params.work_width).to(
        memory_format=torch.channels_last
    )
    opt = torch.optim.AdamW(
        model.parameters(), lr=params.learning_rate, weight_decay=params.weight_decay
    )
    sched = torch.optim.lr_scheduler.OneCycleLR(
        opt, max_lr=params.learning_rate, total_steps=int(params.steps), pct_start=0.15
    )
    bands = [_pure_bands(s, v) for s, v in zip(skies, valid)]
    bf16 = params.precision == "bfloat16"
    history, running, t0 = [], 0.0, time.perf_counter()
    try:
        model.train()
        for step in range(int(params.steps)):
            batch = [
                _sample(rgbs, skies, valid, params, rng, bands)
                for _ in range(int(params.batch_size))
            ]
            x = torch.from_numpy(np.stack([b[0] for b in batch])).contiguous(
                memory_format=torch.channels_last
            )
            y = torch.from_numpy(np.stack([b[1] for b in batch]))
            wt = torch.from_numpy(np.stack([b[2] for b in batch]))
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                logits = model(x)
            loss = (
                F.binary_cross_entropy_with_logits(logits.float(), y, reduction="none") * wt
            ).sum() / wt.sum().clamp(min=1.0)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            running += loss.item()
            if (step + 1) % 100 == 0:
                rec = dict(step=step + 1, loss=running / 100.0, seconds=time.perf_counter() - t0)
                history.append(rec)
                running = 0.0
                if log:
                    log(rec)
    finally:
        torch.set_num_threads(old_threads)
    model = model.to(memory_format=torch.contiguous_format).eval()
    return model, history
