"""Procedural terrain: periodic fractal (fBm) and ridged multifractal height fields.

Both are sums of octaves of *periodic value noise* (a random lattice upsampled by
bicubic interpolation with wrap-around, so every octave, and the terrain, tiles the
plane): fBm (Mandelbrot & Van Ness; Musgrave 1989) adds octaves with amplitudes
``gain**i``; the ridged multifractal (Musgrave, "Texturing and Modeling", ch. 16)
folds each octave into sharp crests ``(offset - |n|)**2`` and weights every octave by
the previous one, which gives the sharp alpine arêtes and smooth valleys real ranges
show. A low-frequency domain warp bends the ridges so that they do not follow the
lattice, and optional terracing gives mesa / basalt-bench landscapes.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["value_noise", "fbm", "ridged_multifractal", "make_terrain", "slope_degrees"]


def value_noise(size, cells, rng):
    """Periodic bicubic value noise on a ``size x size`` grid with ``cells`` lattice
    cells per period; values roughly in [-1, 1], zero mean. ``size`` must be a multiple
    of ``cells`` (or ``cells >= size``, then it is white noise).

    Parameters
    ----------
    size : int
    cells : int
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of float32 (size, size)
    """
    cells = int(cells)
    if cells >= size:
        return rng.uniform(-1.0, 1.0, (size, size)).astype(np.float32)
    lattice = rng.uniform(-1.0, 1.0, (cells, cells)).astype(np.float32)
    pad = 2
    padded = np.pad(lattice, pad, mode="wrap")
    scale = size / cells
    big = cv2.resize(
        padded, (int(round((cells + 2 * pad) * scale)),) * 2, interpolation=cv2.INTER_CUBIC
    )
    o = int(round(pad * scale))
    return np.ascontiguousarray(big[o : o + size, o : o + size])


def _warp(field, amount_px, rng):
    """Periodic domain warp by a low-frequency noise displacement of ``amount_px``."""
    size = field.shape[0]
    dx = value_noise(size, 4, rng) * amount_px
    dy = value_noise(size, 4, rng) * amount_px
    jj, ii = np.meshgrid(np.arange(size, dtype=np.float32), np.arange(size, dtype=np.float32))
    return cv2.remap(field, jj + dx, ii + dy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)


def fbm(size, rng, base_cells=4, octaves=7, gain=0.5):
    """Fractal Brownian motion; ``gain`` (0.35 smooth .. 0.65 rough) is the roughness.
    Normalized to [0, 1].

    Parameters
    ----------
    size : int
    rng : numpy.random.Generator
    base_cells : int
        Lattice cells of the coarsest octave.
    octaves : int
    gain : float

    Returns
    -------
    ndarray of float32 (size, size)
    """
    out = np.zeros((size, size), np.float32)
    amp = 1.0
    cells = base_cells
    for _ in range(octaves):
        out += amp * value_noise(size, min(cells, size), rng)
        amp *= gain
        cells *= 2
    out -= out.min()
    return out / max(out.max(), 1e-9)


def ridged_multifractal(size, rng, base_cells=4, octaves=7, gain=2.0, offset=1.0, H=0.9):
    """Musgrave's ridged multifractal; ``H`` is the fractal increment (larger = smoother).
    Normalized to [0, 1].

    Parameters
    ----------
    size : int
    rng : numpy.random.Generator
    base_cells : int
        Lattice cells of the coarsest octave.
    octaves : int
    gain, offset : float
        Musgrave's weighting gain and ridge offset.
    H : float

    Returns
    -------
    ndarray of float32 (size, size)
    """
    lac = 2.0
    signal = offset - np.abs(value_noise(size, base_cells, rng))
    signal = signal * signal
    result = signal.copy()
    weight = np.clip(signal * gain, 0.0, 1.0)
    cells = base_cells
    for i in range(1, octaves):
        cells *= 2
        n = value_noise(size, min(cells, size), rng)
        signal = offset - np.abs(n)
        signal = signal * signal * weight
        weight = np.clip(signal * gain, 0.0, 1.0)
        result += signal * lac ** (-H * i)
    result -= result.min()
    return (result / max(result.max(), 1e-9)).astype(np.float32)


def make_terrain(
    size,
    spacing,
    rng,
    relief_m=1500.0,
    base_m=500.0,
    ridged=0.6,
    roughness=0.5,
    warp=0.15,
    terraces=0,
    valley_power=1.3,
    feature_m=12_000.0,
):
    """A periodic height field (float32 metres, ``size x size`` at ``spacing`` m).

    ``ridged`` in [0, 1] mixes ridged multifractal with fBm; ``roughness`` in [0, 1]
    sets the fBm gain (0.35..0.65) and the ridged ``H`` (1.2..0.7); ``warp`` is the
    domain warp as a fraction of the tile; ``terraces`` > 0 quantizes elevations into
    that many smooth benches (mesas); ``valley_power`` > 1 flattens valley floors;
    ``feature_m`` is the size of the largest landforms (the coarsest octave).

    Parameters
    ----------
    size : int
        Grid nodes per side.
    spacing : float
        Metres between nodes.
    rng : numpy.random.Generator
    relief_m, base_m : float
        Height range above the base, and the base height (m).
    ridged, roughness, warp : float
    terraces : int
    valley_power : float
    feature_m : float

    Returns
    -------
    ndarray of float32 (size, size)
    """
    base_cells = max(2, int(round(size * spacing / float(feature_m))))
    while size % base_cells:
        base_cells += 1
    octaves = int(np.clip(np.log2(size / base_cells), 3, 9))
    h = np.zeros((size, size), np.float32)
    if ridged > 0:
        h += ridged * ridged_multifractal(size, rng, base_cells, octaves, H=1.2 - 0.5 * roughness)
    if ridged < 1:
        h += (1 - ridged) * fbm(size, rng, base_cells, octaves, gain=0.35 + 0.3 * roughness)
    if warp > 0:
        h = _warp(h, warp * size, rng)
    h -= h.min()
    h /= max(h.max(), 1e-9)
    h = h**valley_power
    if terraces:
        t = h * terraces
        frac = t - np.floor(t)
        h = (np.floor(t) + frac**4) / terraces
    return (base_m + relief_m * h).astype(np.float32)


def slope_degrees(elevation, spacing, periodic=True):
    """Terrain slope in degrees from central differences (periodic or one-sided at the
    edges).

    Parameters
    ----------
    elevation : array_like (H, W)
        Heights (m).
    spacing : float
        Metres between nodes.
    periodic : bool
        Wrap at the edges (a periodic tile).

    Returns
    -------
    ndarray (H, W)
        Degrees.
    """
    e = np.asarray(elevation, np.float32)
    if periodic:
        gx = (np.roll(e, -1, 1) - np.roll(e, 1, 1)) / (2 * spacing)
        gy = (np.roll(e, -1, 0) - np.roll(e, 1, 0)) / (2 * spacing)
    else:
        gy, gx = np.gradient(e, spacing)
    return np.degrees(np.arctan(np.hypot(gx, gy)))
