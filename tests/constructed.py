"""Constructed score maps with a known horizon, shared by the confidence and partial tests."""

import numpy as np

# higher = more horizon-like
H, W = 48, 96


def band_map(rng, cols=None, noise=0.3, sigma=1.5, h=H, w=W):
    """A score map with a clean horizon band (a smooth ridge line) in columns ``cols``
    (inclusive range, default all) on uniform noise in [0, noise]; returns (score, rows)."""
    i = np.arange(h)[:, None]
    j = np.arange(w)
    rows = h * 0.4 + 6 * np.sin(j / w * 2 * np.pi * rng.uniform(0.5, 1.5) + rng.uniform(0, 6))
    s = np.exp(-(i - rows[None, :]) ** 2 / (2 * sigma ** 2))
    if cols is not None:
        s = s * ((j >= cols[0]) & (j <= cols[1]))[None, :]
        rows = np.where((j >= cols[0]) & (j <= cols[1]), rows, np.nan)
    return np.clip(s + noise * rng.random((h, w)), 0, 1), rows


def noise_map(rng, h=H, w=W):
    """No horizon: uniform noise, no band."""
    return rng.random((h, w))
