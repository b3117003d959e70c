"""Constructed inputs with a known answer shared by several tests: score maps with a known
horizon (confidence, partial), ridge photos (collections), a DEM of peaks (localize, locate)."""

import numpy as np

# higher = more horizon-like
H, W = 48, 96


def band_map(rng, cols=None, noise=0.3, sigma=1.5, h=H, w=W):
    """A score map with a clean horizon band (a smooth ridge line) in columns ``cols``
    (inclusive range, default all) on uniform noise in [0, noise]; returns (score, rows)."""
    i = np.arange(h)[:, None]
    j = np.arange(w)
    rows = h * 0.4 + 6 * np.sin(j / w * 2 * np.pi * rng.uniform(0.5, 1.5) + rng.uniform(0, 6))
    s = np.exp(-((i - rows[None, :]) ** 2) / (2 * sigma**2))
    if cols is not None:
        s = s * ((j >= cols[0]) & (j <= cols[1]))[None, :]
        rows = np.where((j >= cols[0]) & (j <= cols[1]), rows, np.nan)
    return np.clip(s + noise * rng.random((h, w)), 0, 1), rows


def noise_map(rng, h=H, w=W):
    """No horizon: uniform noise, no band."""
    return rng.random((h, w))


def ridge_photo(rng, h=128, w=320):
    """A cheap constructed mountain photo: a sky gradient over a ridge line (random sines
    and a smoothed random walk) over textured ground. Returns ``(rgb uint8 (h, w, 3),
    mask uint8 (h, w): 0 = sky, 255 = ground, rows float (w,): the first ground row)``."""
    j = np.arange(w)
    walk = np.cumsum(rng.normal(0, 1.0, w))
    walk = np.convolve(walk - walk.mean(), np.ones(9) / 9, mode="same")
    ridge = h * rng.uniform(0.3, 0.55) + walk
    for _ in range(3):
        ridge = ridge + rng.uniform(1, max(2.0, 0.08 * h)) * np.sin(
            j / w * 2 * np.pi * rng.uniform(0.5, 3) + rng.uniform(0, 6)
        )
    ridge = np.clip(ridge, 4, h - 5)
    i = np.arange(h)[:, None]
    ground = i >= np.ceil(ridge)[None, :]
    sky_top, sky_low = rng.uniform(0.35, 0.6), rng.uniform(0.75, 0.95)
    t = i / h
    sky = np.stack(
        [
            sky_top + (sky_low - sky_top) * t * 0.8,
            sky_top + (sky_low - sky_top) * t * 0.9,
            np.full_like(t, 0.95, dtype=float),
        ],
        axis=-1,
    ) * np.ones((1, w, 1))
    base = rng.uniform(0.15, 0.4, 3) * np.array([1.0, 1.1, 0.8])
    tex = rng.normal(0, 0.05, (h, w, 1)) + 0.08 * (i / h)[..., None]
    img = np.where(
        ground[..., None], np.clip(base + tex, 0, 1), sky + rng.normal(0, 0.01, (h, w, 3))
    )
    rgb = np.clip(img * 255, 0, 255).round().astype(np.uint8)
    mask = np.where(ground, 255, 0).astype(np.uint8)
    rows = np.argmax(ground, axis=0).astype(np.float64)
    return rgb, mask, rows


def write_ridge_collection(folder, n, seed=0, h=128, w=320, start=0):
    """Write ``n`` :func:`ridge_photo` photos in the CH1 layout (``NAME.png`` beside
    ``NAME-mask.png``) into ``folder``, spread over sub-folders of 50 photos; returns
    their paths relative to ``folder``. Photo ``k`` is the same for the same ``seed``."""
    from pathlib import Path

    import cv2

    folder = Path(folder)
    out = []
    for k in range(start, start + n):
        rgb, mask, _ = ridge_photo(np.random.default_rng([seed, k]), h, w)
        rel = Path(f"part{k // 50:02d}") / f"ridge_{k:04d}.png"
        (folder / rel.parent).mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(folder / rel), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        cv2.imwrite(str(folder / rel.with_name(rel.stem + "-mask.png")), mask)
        out.append(rel.as_posix())
    return out


def peaks_dem(lat0=46.5, lon0=8.5, n=601, seed=3):
    """N46E008 at 6 arc-second cells: low hills and a ring of 70 Gaussian peaks 9 to 28 km
    from ``(lat0, lon0)`` at every bearing, 700 to 1800 m high (a geographic DEM)."""
    from skyline.geoloc.dem import DEM, latlon_to_local

    rng = np.random.default_rng(seed)
    lat = 47.0 - np.arange(n)[:, None] / (n - 1)
    lon = 8.0 + np.arange(n)[None, :] / (n - 1)
    e, nn = latlon_to_local(lat, lon, lat0, lon0)
    z = 400.0 + 80.0 * np.sin(e / 1500.0) * np.cos(nn / 1900.0)
    for _ in range(70):
        az = rng.uniform(0, 2 * np.pi)
        d = rng.uniform(9_000, 28_000)
        h = rng.uniform(700, 1800)
        s = rng.uniform(800, 3000)
        z = z + h * np.exp(-((e - d * np.sin(az)) ** 2 + (nn - d * np.cos(az)) ** 2) / (2 * s * s))
    step = 1.0 / (n - 1)
    return DEM(np.round(z).astype(np.float32), 8.0, 47.0, step, -step)


def write_peaks_folder(folder):
    """A DEM folder of two GeoTIFF tiles: the peaks DEM (:func:`peaks_dem`, N46E008) and a
    second draw of it moved one degree east (N46E009)."""
    from pathlib import Path

    from skyline.geoloc.dem import DEM, write_geotiff

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    a = peaks_dem()
    b = peaks_dem(seed=4)
    write_geotiff(a, folder / "N46E008.tif")
    write_geotiff(DEM(b.elevation, a.x0 + 1.0, a.y0, a.dx, a.dy), folder / "N46E009.tif")
    return folder
