"""Weather painted on training photos (ours): clouds in their sky, haze over their ground.

The labels stay exact: the paint is weighted by each pixel's sky (or ground) fraction, so
a painted photo keeps its sky mask. :class:`skyline.context.training.ContextTrainParams`
sets the shares of the crops that get each (``cloud_share``, ``haze_share``).
"""

from __future__ import annotations

import cv2
import numpy as np

from skyline.data.masks import rows_from_sky

__all__ = ["paint_clouds", "paint_haze", "augment_weather"]


def _fractal_noise(shape, rng, base=3, octaves=5, persistence=0.55):
    """Value noise in [0, 1] of ``shape``: ``octaves`` bicubic-upsampled random grids,
    the coarsest ``base`` cells tall, each octave twice as fine and ``persistence`` as
    strong."""
    h, w = shape
    f = np.zeros((h, w), np.float32)
    amp = 1.0
    for o in range(octaves):
        gh = base * 2**o
        gw = int(gh * w / h) + 1
        grid = rng.random((gh + 1, gw + 1)).astype(np.float32)
        f += amp * cv2.resize(grid, (w, h), interpolation=cv2.INTER_CUBIC)
        amp *= persistence
    lo, hi = float(f.min()), float(f.max())
    return (f - lo) / (hi - lo + 1e-6)


def paint_clouds(rgb, sky, rng):
    """Paint random clouds into the sky of a photo (training augmentation, ours).

    A fractal noise field thresholded at a random cover gives the cloud opacity; half
    the time it is made denser towards the skyline, so that clouds bank on the ridge as
    in the real failures. The cloud is a shaded near-white (bright cumulus to grey
    overcast). The opacity is multiplied by the sky fraction of each pixel, so ground
    pixels stay as they are and the sky mask remains the truth.

    Parameters
    ----------
    rgb : ndarray of float32, (H, W, 3)
        Photo in [0, 1].
    sky : ndarray of float, (H, W)
        Sky fraction of each pixel (1 sky, 0 ground; a resized mask).
    rng : numpy.random.Generator

    Returns
    -------
    out : ndarray of float32, (H, W, 3)
        The photo with clouds, in [0, 1]; ``rgb`` is not modified.
    """
    x = np.asarray(rgb, dtype=np.float32)
    s = np.clip(np.asarray(sky, dtype=np.float32), 0.0, 1.0)
    h, w = s.shape
    field_ = _fractal_noise((h, w), rng, base=int(rng.integers(2, 5)))
    cover, soft = rng.uniform(0.25, 0.7), rng.uniform(0.03, 0.3)
    alpha = np.clip((field_ - cover) / soft, 0.0, 1.0) * rng.uniform(0.6, 1.0)
    if rng.random() < 0.5:
        # denser low in the sky: within 20-80 rows above the skyline
        above = rows_from_sky(s >= 0.5, all_sky=h)[None] - np.arange(h, dtype=np.float32)[:, None]
        alpha = alpha * np.clip(1.0 - above / rng.uniform(20.0, 80.0), 0.2, 1.0)
    shade = 0.75 + 0.25 * _fractal_noise((h, w), rng, base=4)
    colour = rng.uniform(0.72, 1.0) * np.array(
        [1.0, rng.uniform(0.985, 1.0), rng.uniform(0.99, 1.04)], np.float32
    )
    cloud = np.clip(shade[..., None] * colour[None, None], 0.0, 1.0)
    a = (alpha * s)[..., None].astype(np.float32)
    return np.clip(x * (1.0 - a) + cloud * a, 0.0, 1.0).astype(np.float32)


def paint_haze(rgb, sky, rng):
    """Fade the ground below the skyline towards the sky's colour (aerial haze; training
    augmentation, ours).

    The haze weight is ``A exp(-d / L)`` at ``d`` rows below the column's skyline, with a
    random strength ``A`` in [0.3, 0.85] and depth ``L`` in [8, 60] rows, times the ground
    fraction of each pixel: sky pixels stay as they are and the far ridge becomes pale, as
    in the hazy real photos whose ridges were taken for sky.

    Parameters
    ----------
    rgb : ndarray of float32, (H, W, 3)
        Photo in [0, 1].
    sky : ndarray of float, (H, W)
        Sky fraction of each pixel.
    rng : numpy.random.Generator

    Returns
    -------
    out : ndarray of float32, (H, W, 3)
        The hazy photo, in [0, 1]; ``rgb`` is not modified.
    """
    x = np.asarray(rgb, dtype=np.float32)
    s = np.clip(np.asarray(sky, dtype=np.float32), 0.0, 1.0)
    h, w = s.shape
    is_sky = s >= 0.5
    if is_sky.sum() > 20:
        colour = x[is_sky].mean(axis=0)
    else:
        colour = np.array([0.8, 0.85, 0.9], np.float32) * rng.uniform(0.8, 1.1)
    below = np.clip(
        np.arange(h, dtype=np.float32)[:, None] - rows_from_sky(is_sky, all_sky=h)[None], 0.0, None
    )
    haze = rng.uniform(0.3, 0.85) * np.exp(-below / rng.uniform(8.0, 60.0)) * (1.0 - s)
    a = haze[..., None].astype(np.float32)
    return np.clip(x * (1.0 - a) + colour[None, None] * a, 0.0, 1.0).astype(np.float32)


def augment_weather(rgb8, sky, rng, cloud_share=0.0, haze_share=0.0):
    """Haze then clouds on a uint8 training crop, each with its share (ours).

    No number is drawn from ``rng`` when both shares are 0, so the crops of a training
    without weather stay those it had before the weather existed.

    Parameters
    ----------
    rgb8 : ndarray of uint8 (H, W, 3)
        The crop.
    sky : ndarray of float (H, W)
        Sky fraction of each pixel.
    rng : numpy.random.Generator
    cloud_share, haze_share : float
        Probabilities of clouds (:func:`paint_clouds`) and of haze (:func:`paint_haze`).

    Returns
    -------
    ndarray of uint8 (H, W, 3)
        ``rgb8`` itself when nothing is painted (no share, or no sky in the crop).
    """
    if not (cloud_share or haze_share) or not (sky > 0.5).any():
        return rgb8
    x = rgb8.astype(np.float32) / 255.0
    if rng.random() < haze_share and (sky < 0.5).any():
        x = paint_haze(x, sky, rng)
    if rng.random() < cloud_share:
        x = paint_clouds(x, sky, rng)
    return np.clip(x * 255.0, 0.0, 255.0).astype(np.uint8)
