"""Camera and sensor model turning linear scene radiance into a photo-like 8-bit image.

Order (as in a camera pipeline): vignetting -> white balance -> exposure (auto-exposure
on the median luminance, then an EV offset) -> optical blur (Gaussian PSF) -> filmic tone
curve with highlight roll-off and sRGB gamma -> sensor noise (signal-dependent) ->
sharpening (unsharp mask, which gives the bright/dark halos real skylines show) ->
8-bit quantization -> JPEG compression (decoded again). The tone curve is linear up to
0.6 with an exponential shoulder above (so bright skies saturate gently, as in phone
photos), applied through a lookup table. All randomness comes from the
parameters; the function is deterministic.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["apply_camera", "sample_camera_fx"]


def sample_camera_fx(rng, strength=1.0):
    """Draw camera-model parameters; ``strength`` scales how far they stray from ideal.

    Parameters
    ----------
    rng : numpy.random.Generator
    strength : float
        0: an ideal camera; 1: the presets' usual spread.

    Returns
    -------
    dict
        The camera model: exposure ``ev``, ``key``, white balance ``wb``, ``vignette``,
        ``blur``, ``noise``, ``sharpen``, ``jpeg`` quality (0 = none), ``contrast`` ...
    """
    s = float(strength)
    return dict(
        ev=float(rng.normal(0.0, 0.35 * s)),
        key=float(rng.uniform(0.16, 0.26)),
        wb=tuple(float(v) for v in np.exp(rng.normal(0.0, 0.05 * s, 3))),
        vignette=float(rng.uniform(0.0, 0.45 * s)),
        blur=float(rng.uniform(0.35, 0.6 + 0.6 * s)),
        noise=float(rng.uniform(0.002, 0.004 + 0.012 * s)),
        sharpen=float(rng.uniform(0.0, 0.9 * s)) if rng.uniform() < 0.7 else 0.0,
        jpeg=int(rng.integers(int(90 - 35 * s), 97)) if rng.uniform() < 0.85 else 0,
        contrast=float(rng.uniform(0.95, 1.2)),
        saturation=float(rng.uniform(0.95, 1.3)),
        noise_seed=int(rng.integers(0, 2**31 - 1)),
    )


def _srgb(x):
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(np.maximum(x, 0), 1 / 2.4) - 0.055)


_LUT_X = np.linspace(0.0, 8.0, 8193, dtype=np.float32)


def _tone_curve(x):
    """Linear up to 0.6, then a soft shoulder to 1 (highlight roll-off), then sRGB."""
    y = np.where(x < 0.6, x, 0.6 + 0.4 * (1.0 - np.exp(-(x - 0.6) / 0.4)))
    return _srgb(np.clip(y, 0, 1))


_LUT_Y = _tone_curve(_LUT_X.astype(np.float64)).astype(np.float32)


def _tone_lut(img):
    idx = np.rint(img * 1024.0).astype(np.int32)
    return _LUT_Y[idx]


def apply_camera(linear, fx):
    """Apply a camera model (exposure, white balance, vignetting, blur, noise, sharpening,
    tone curve, JPEG) to a linear RGB image.

    Parameters
    ----------
    linear : array_like (H, W, 3)
        Linear scene radiance (float).
    fx : dict
        A camera model of :func:`sample_camera_fx`.

    Returns
    -------
    ndarray of uint8 (H, W, 3)
    """
    img = np.asarray(linear, np.float32).copy()
    h, w = img.shape[:2]
    if fx["vignette"] > 0:
        xx = ((np.arange(w, dtype=np.float32) - (w - 1) / 2) ** 2)[None, :]
        yy = ((np.arange(h, dtype=np.float32) - (h - 1) / 2) ** 2)[:, None]
        r2 = (xx + yy) / np.float32((w / 2) ** 2 + (h / 2) ** 2)
        img *= (1.0 - np.float32(fx["vignette"]) * r2**1.5)[..., None]
    img *= np.asarray(fx["wb"], np.float32)
    lum = img.reshape(-1, 3)[::7] @ np.array([0.2126, 0.7152, 0.0722], np.float32)
    med = float(np.median(lum))
    img *= fx["key"] / max(med, 1e-4) * 2.0 ** fx["ev"]
    if fx["blur"] > 0:
        img = cv2.GaussianBlur(img, (0, 0), fx["blur"])
    # tone curve with highlight shoulder and sRGB gamma, then contrast around mid-grey
    out = _tone_lut(np.clip(img, 0.0, 8.0))
    out = np.clip(0.5 + fx["contrast"] * (out - 0.5), 0, 1)
    # (= out.mean(axis=-1, keepdims=True), bit for bit: the same summation order,
    # and a float32 division by 3 rounds as the float64 one cast back to float32)
    grey = (((out[..., 0] + out[..., 1]) + out[..., 2]) / 3)[..., None]
    out = np.clip(grey + fx.get("saturation", 1.0) * (out - grey), 0, 1)
    if fx["noise"] > 0:
        rng = np.random.default_rng(fx["noise_seed"])
        sigma = fx["noise"] * np.sqrt(0.25 + out)
        grain = rng.standard_normal(out.shape[:2] + (1,), dtype=np.float32)
        chroma = rng.standard_normal(out.shape, dtype=np.float32)
        out = out + sigma * (0.7 * grain + 0.5 * chroma)
    if fx["sharpen"] > 0:
        soft = cv2.GaussianBlur(out.astype(np.float32), (0, 0), 1.2)
        out = out + fx["sharpen"] * (out - soft)
    u8 = np.clip(np.rint(out * 255.0), 0, 255).astype(np.uint8)
    if fx["jpeg"]:
        ok, buf = cv2.imencode(
            ".jpg", cv2.cvtColor(u8, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, int(fx["jpeg"])]
        )
        u8 = cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    return u8
