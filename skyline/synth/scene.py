"""Shading and compositing of one synthetic mountain photograph.

From the ray-cast hits (:mod:`skyline.synth.raycast`) every pixel gets a terrain colour
and a sky colour, composited with sub-pixel coverage at the skyline (anti-aliasing: the
pixel's signed distance to the skyline), then passed through a camera model:

* **Sky**: zenith-to-horizon gradient with a bright horizon band, Mie-like sun glow and
  sun disc, cumulus / stratus on a cloud layer seen in perspective (clouds shrink and
  thin towards the horizon), cirrus streaks, and thin cloud wisps hugging the ridge.
* **Terrain**: materials by elevation and slope (rock on steep slopes, scree above the
  tree line, grass / dry grass, forest as individual tree crowns, snow above a noisy
  snow line on slopes that hold it), world-space texture at several scales, Lambert
  sun light with cast shadows (a shadow map marched towards the sun) and sky ambient.
* **Atmosphere**: aerial perspective (exponential extinction towards the horizon sky
  colour of the pixel's azimuth, so distant ridges are paler and bluer) and
  height-dependent fog banks (analytic optical depth of an exponential fog layer).
* **Camera**: exposure (auto-exposure with a jittered EV), white balance, vignetting,
  optical blur, filmic tone curve and sRGB gamma, sensor noise, sharpening halos and
  JPEG compression.

The ground truth never depends on any of this: the mask is the geometric terrain test
of the pixel centres.
"""

from __future__ import annotations

import math

import cv2
import numba
import numpy as np

from skyline.geoloc.camera import Camera
from skyline.synth.raycast import HeightField, RayHits, bilinear_at, cast, cell_hash, skyline_rows

__all__ = ["render", "shadow_map", "world_noise", "forest_cover", "BIOMES", "SKIES"]

# linear-RGB albedos per biome
BIOMES = {
    "alpine": dict(
        rock=(0.17, 0.16, 0.15),
        scree=(0.28, 0.26, 0.23),
        grass=(0.075, 0.10, 0.04),
        dry=(0.18, 0.15, 0.08),
        forest=(0.025, 0.045, 0.022),
        snow=(0.86, 0.89, 0.94),
    ),
    "arid": dict(
        rock=(0.10, 0.08, 0.065),
        scree=(0.24, 0.18, 0.12),
        grass=(0.24, 0.19, 0.11),
        dry=(0.30, 0.24, 0.15),
        forest=(0.07, 0.075, 0.04),
        snow=(0.8, 0.82, 0.86),
    ),
    "desert": dict(
        rock=(0.36, 0.21, 0.12),
        scree=(0.50, 0.36, 0.22),
        grass=(0.46, 0.35, 0.21),
        dry=(0.55, 0.42, 0.27),
        forest=(0.12, 0.12, 0.06),
        snow=(0.8, 0.82, 0.86),
    ),
    "meadow": dict(
        rock=(0.20, 0.19, 0.17),
        scree=(0.26, 0.24, 0.2),
        grass=(0.075, 0.11, 0.04),
        dry=(0.17, 0.15, 0.07),
        forest=(0.03, 0.06, 0.025),
        snow=(0.85, 0.88, 0.92),
    ),
    "autumn": dict(
        rock=(0.2, 0.18, 0.16),
        scree=(0.26, 0.23, 0.19),
        grass=(0.16, 0.13, 0.05),
        dry=(0.22, 0.14, 0.05),
        forest=(0.16, 0.06, 0.02),
        snow=(0.85, 0.88, 0.92),
    ),
    "japan": dict(
        rock=(0.13, 0.125, 0.115),
        scree=(0.22, 0.21, 0.19),
        grass=(0.05, 0.085, 0.03),
        dry=(0.13, 0.12, 0.06),
        forest=(0.028, 0.055, 0.025),
        snow=(0.86, 0.89, 0.94),
    ),
}

# linear-RGB zenith / horizon colours and sun colour per sky type
SKIES = {
    "clear": dict(zenith=(0.025, 0.09, 0.40), horizon=(0.45, 0.60, 0.82), sun=(1.0, 0.96, 0.9)),
    "pale": dict(zenith=(0.09, 0.22, 0.55), horizon=(0.62, 0.72, 0.85), sun=(1.0, 0.97, 0.92)),
    "deep": dict(zenith=(0.012, 0.05, 0.33), horizon=(0.28, 0.48, 0.85), sun=(1.0, 0.97, 0.93)),
    "hazy": dict(zenith=(0.30, 0.42, 0.62), horizon=(0.82, 0.84, 0.86), sun=(1.0, 0.95, 0.88)),
    "sunset": dict(zenith=(0.10, 0.14, 0.35), horizon=(0.95, 0.55, 0.35), sun=(1.0, 0.62, 0.35)),
    "overcast": dict(zenith=(0.52, 0.55, 0.60), horizon=(0.70, 0.72, 0.75), sun=(0.5, 0.5, 0.5)),
}


def _smoothstep(a, b, x):
    t = np.clip((x - a) / (b - a), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


# --------------------------------------------------------------------------- noise
@numba.njit(cache=True)
def _vn(x, y, seed):
    ix = math.floor(x)
    iy = math.floor(y)
    fx = x - ix
    fy = y - iy
    fx = fx * fx * (3.0 - 2.0 * fx)
    fy = fy * fy * (3.0 - 2.0 * fy)
    a = (cell_hash(ix, iy, seed) & 0xFFFF) / 32768.0 - 1.0
    b = (cell_hash(ix + 1, iy, seed) & 0xFFFF) / 32768.0 - 1.0
    c = (cell_hash(ix, iy + 1, seed) & 0xFFFF) / 32768.0 - 1.0
    d = (cell_hash(ix + 1, iy + 1, seed) & 0xFFFF) / 32768.0 - 1.0
    return (a + (b - a) * fx) * (1.0 - fy) + (c + (d - c) * fx) * fy


@numba.njit(cache=True, parallel=True)
def _fbm_points(xs, ys, cell, seed, octaves, gain, stretch):
    n = xs.shape[0]
    out = np.empty(n, np.float32)
    for i in numba.prange(n):
        x = xs[i] / (cell * stretch)
        y = ys[i] / cell
        amp = 1.0
        tot = 0.0
        norm = 0.0
        for o in range(octaves):
            tot += amp * _vn(x, y, seed + o * 101)
            norm += amp
            amp *= gain
            x *= 2.03
            y *= 2.03
        out[i] = tot / norm
    return out


def world_noise(x, y, cell, seed, octaves=3, gain=0.5, stretch=1.0):
    """Value-noise fBm in [-1, 1] at world (or any 2-D) coordinates; ``cell`` = size of
    the coarsest octave, ``stretch`` > 1 elongates features along x.

    Parameters
    ----------
    x, y : array_like
        Coordinates (same shape).
    cell : float
    seed : int
    octaves : int
    gain : float
        Amplitude ratio between octaves.
    stretch : float

    Returns
    -------
    ndarray of float64
        Of the shape of ``x``.
    """
    x = np.asarray(x, np.float64)
    shape = x.shape
    out = _fbm_points(
        np.ascontiguousarray(x.ravel()),
        np.ascontiguousarray(np.asarray(y, np.float64).ravel()),
        float(cell),
        int(seed),
        int(octaves),
        float(gain),
        float(stretch),
    )
    return out.reshape(shape)


@numba.njit(cache=True, parallel=True)
def _shadow_kernel(grid, spacing, x0, y0, periodic, outside, stride, sun_az, sun_el, max_dist):
    h, w = grid.shape
    zmax = grid.max()
    hs = (h + stride - 1) // stride
    ws = (w + stride - 1) // stride
    out = np.ones((hs, ws), np.float32)
    inv_s = 1.0 / spacing
    sx = math.sin(sun_az)
    sy = math.cos(sun_az)
    tz = math.tan(sun_el)
    for i in numba.prange(hs):
        for j in range(ws):
            x = x0 + j * stride * spacing
            y = y0 + i * stride * spacing
            z = grid[min(i * stride, h - 1), min(j * stride, w - 1)] + 1.0
            lit = 1.0
            t = 0.75 * spacing
            while t < max_dist:
                zr = z + t * tz
                if zr > zmax:
                    break
                hz = bilinear_at(grid, x0, y0, inv_s, periodic, outside, x + t * sx, y + t * sy)
                if hz > zr:
                    lit = 0.0
                    break
                t += spacing * (0.75 + t / 1500.0)
            out[i, j] = lit
    return out


def shadow_map(field: HeightField, sun_az, sun_el, stride=4, max_dist=12_000.0):
    """Cast shadows of the terrain: 1 = lit, 0 = in shadow, on the grid every ``stride``
    nodes (slightly blurred: soft penumbrae).

    Parameters
    ----------
    field : HeightField
        The terrain.
    sun_az, sun_el : float
        The sun's azimuth and elevation (radians).
    stride : int
    max_dist : float
        Farthest shadow caster (m).

    Returns
    -------
    ndarray of float32
        The coarse grid of lit shares.
    """
    sm = _shadow_kernel(
        np.ascontiguousarray(field.elevation, np.float32),
        float(field.spacing),
        float(field.x0),
        float(field.y0),
        bool(field.periodic),
        float(field.outside),
        int(stride),
        float(sun_az),
        float(max(sun_el, 0.01)),
        float(max_dist),
    )
    return cv2.GaussianBlur(sm, (0, 0), 0.7)


def forest_cover(elevation, slope_deg, treeline_m, density, noise):
    """Forest cover in [0, 1] on the terrain grid: below the tree line, on slopes under
    ~35 degrees, patchy by ``noise`` ([-1, 1] grid).

    Parameters
    ----------
    elevation, slope_deg : ndarray (H, W)
        Heights (m) and slopes (degrees) of the grid.
    treeline_m : float
    density : float
        Cover in [0, 1] where trees grow.
    noise : ndarray (H, W)

    Returns
    -------
    ndarray of float32 (H, W)
    """
    below = _smoothstep(treeline_m + 120.0, treeline_m - 150.0, elevation + 150.0 * noise)
    gentle = 1.0 - _smoothstep(30.0, 42.0, slope_deg)
    patch = np.clip(0.55 + 0.9 * noise, 0.0, 1.0)
    cover = np.clip(density, 0, 1) * below * gentle * patch
    # forests are stands, not scattered single trees: thin cover becomes open ground
    cover = np.where(cover < 0.25, 0.0, np.minimum(1.0, 0.2 + cover))
    return cover.astype(np.float32)


# --------------------------------------------------------------------------- sky
def _sky_base(rays, sun_dir, sky, style):
    """Clear-sky radiance (n, 3) for unit rays (n, 3): zenith/horizon gradient, horizon
    band, sun glow and disc. Also returns the glow term and cos(angle to sun)."""
    el = np.arcsin(np.clip(rays[:, 2], -1, 1)).astype(np.float32)
    zen = np.asarray(sky["zenith"], np.float32) * style["sky_tint"]
    hor = np.asarray(sky["horizon"], np.float32) * style["sky_tint"]
    sun_col = np.asarray(sky["sun"], np.float32)
    elp = np.maximum(el, 0.0)[:, None]
    w = 1.0 - np.exp(-elp * style["sky_falloff"])
    rgb = hor * (1 - w) + zen * w
    rgb = rgb + style["horizon_band"] * np.exp(-elp / 0.05) * hor
    cosang = np.clip(rays @ sun_dir, -1, 1).astype(np.float32)
    ang = np.arccos(cosang)[:, None]
    glow = style["glow"] * (0.3 * np.exp(-ang / 0.4) + 0.9 * np.exp(-ang / 0.06))
    rgb = rgb + glow * sun_col
    rgb = rgb + 25.0 * (ang < 0.0047) * sun_col
    return rgb, glow, cosang, el


def _clouds(rays, el, cosang, glow, sky, style, cam_pos, seed):
    """Cloud colour (n, 3) and opacity (n,) on a layer ``cloud_height`` m above the
    camera seen in perspective, plus cirrus streaks."""
    n = rays.shape[0]
    alpha = np.zeros(n, np.float32)
    up = el > 0.003
    cover = style["cloud_cover"]
    if (cover > 0 or style["cirrus"] > 0) and up.any():
        hc = style["cloud_height"]
        t = hc / np.sin(el[up])
        ch = np.maximum(np.cos(el[up]), 1e-3)
        ux = cam_pos[0] + t * rays[up, 0] / ch
        uy = cam_pos[1] + t * rays[up, 1] / ch
        a = np.zeros(len(t), np.float32)
        if cover > 0:
            nz = world_noise(ux, uy, style["cloud_size"], seed + 11, octaves=5, gain=0.55)
            thr = 0.9 - 1.6 * cover
            a = _smoothstep(thr - 0.05, thr + style["cloud_softness"], nz)
        if style["cirrus"] > 0:
            c = world_noise(
                ux, uy, style["cloud_size"] * 2.5, seed + 23, octaves=4, gain=0.6, stretch=6.0
            )
            a = np.maximum(a, style["cirrus"] * _smoothstep(0.05, 0.6, c))
        alpha[up] = a * np.exp(-t / style["cloud_fade_m"])
    lit = (0.6 + 0.4 * np.clip(cosang, 0, 1) ** 3)[:, None]
    base = np.asarray(style["cloud_colour"], np.float32)
    shade = (0.72 + 0.28 * np.clip(el / 0.25, 0, 1))[:, None]
    rgb = base * lit * shade * style["cloud_bright"] + 0.4 * glow * np.asarray(
        sky["sun"], np.float32
    )
    return rgb.astype(np.float32), alpha


def _fog_transmittance(dist3d, z0, z1, density, top, scale):
    """exp(-tau) of an exponential height fog ``density * min(1, exp(-(z - top)/scale))``
    along a straight segment from height z0 to z1 of length dist3d (mean density over
    the segment in closed form)."""
    z0 = np.broadcast_to(np.asarray(z0, np.float64), np.shape(z1))
    z1 = np.asarray(z1, np.float64)
    lo = np.minimum(z0, z1)
    hi = np.maximum(z0, z1)
    dz = hi - lo

    def integral(a, b):  # integral of min(1, exp(-(z-top)/scale)) dz from a to b
        a1 = np.minimum(a, top)
        b1 = np.minimum(b, top)
        flat = np.maximum(b1 - a1, 0)
        a2 = np.maximum(a, top)
        b2 = np.maximum(b, top)
        expo = scale * (np.exp(-(a2 - top) / scale) - np.exp(-(b2 - top) / scale))
        return flat + expo

    mean = np.where(
        dz > 1e-3,
        integral(lo, hi) / np.maximum(dz, 1e-3),
        np.minimum(1.0, np.exp(-(lo - top) / scale)),
    )
    return np.exp(-density * np.asarray(dist3d, np.float64) * mean).astype(np.float32)


@numba.njit(cache=True)
def _sstep(a, b, x):
    t = (x - a) / (b - a)
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    return t * t * (3.0 - 2.0 * t)


@numba.njit(cache=True)
def _fbm1(x, y, cell, seed, octaves):
    x = x / cell
    y = y / cell
    amp = 1.0
    tot = 0.0
    norm = 0.0
    for o in range(octaves):
        tot += amp * _vn(x, y, seed + o * 101)
        norm += amp
        amp *= 0.5
        x *= 2.03
        y *= 2.03
    return tot / norm


@numba.njit(cache=True, parallel=True)
def _shade_kernel(
    xs,
    ys,
    info,
    dist,
    airlight,
    cols,
    sun_col,
    amb,
    par,
    sm,
    sx0,
    sy0,
    s_sp,
    periodic,
    use_sh,
    seed,
):
    """Terrain radiance per point: materials by elevation / slope / noise, crown
    normals, Lambert sun with shadow map, sky ambient, aerial perspective, fog."""
    n = xs.shape[0]
    out = np.empty((n, 3), np.float32)
    snowline, snow_slope, treeline, dryness, tex, variety = (
        par[0],
        par[1],
        par[2],
        par[3],
        par[4],
        par[5],
    )
    cam_z, haze_base, vis, air_k = par[6], par[7], par[8], par[9]
    lx, ly, lz, f_px = par[10], par[11], par[12], par[13]
    fog_on, fog_d, fog_top, fog_sc = par[14], par[15], par[16], par[17]
    rock_slope = par[21]
    bump = par[22]
    hs, ws = sm.shape
    for i in numba.prange(n):
        x = xs[i]
        y = ys[i]
        zz = info[i, 0]
        gx = info[i, 1]
        gy = info[i, 2]
        tree = info[i, 3]
        tslope = info[i, 4]
        slope = math.degrees(math.atan(math.sqrt(gx * gx + gy * gy)))
        is_tree = tree > 0.3
        if is_tree:  # crown normal: tilt towards a random direction per crown spot
            ang = math.pi * _vn(x / 2.5, y / 2.5, seed + 4)
            gx += math.cos(ang) * tslope * 0.8
            gy += math.sin(ang) * tslope * 0.8
        else:  # bump mapping: sub-grid relief (gullies, boulders) shades the slopes
            gx += bump * (_vn(x / 9.0, y / 9.0, seed + 13) + 0.5 * _vn(x / 3.0, y / 3.0, seed + 15))
            gy += bump * (_vn(x / 9.0, y / 9.0, seed + 14) + 0.5 * _vn(x / 3.0, y / 3.0, seed + 16))
        nn = math.sqrt(gx * gx + gy * gy + 1.0)
        nx, ny, nz = -gx / nn, -gy / nn, 1.0 / nn
        n_big = _fbm1(x, y, 700.0, seed + 1, 2)
        n_mid = _fbm1(x, y, 45.0, seed + 2, 3)
        n_fine = _fbm1(x, y, 2.5, seed + 3, 2)
        d3 = math.sqrt(dist[i] * dist[i] + (zz - cam_z) ** 2)
        fp = d3 / f_px  # pixel footprint (m): fine texture only where it is resolved
        n_micro = _fbm1(x, y, 0.35, seed + 8, 2) * min(1.0, 0.35 / (3.0 * fp + 1e-6))
        rock_w = _sstep(rock_slope, rock_slope + 15.0, slope + 12.0 * n_mid + 8.0 * n_big)
        snow_w = _sstep(snowline - 100.0, snowline + 100.0, zz + 300.0 * n_big + 80.0 * n_mid)
        snow_w *= 1.0 - _sstep(snow_slope - 5.0, snow_slope + 5.0, slope + 10.0 * n_mid)
        scree_w = (
            _sstep(treeline - 50.0, treeline + 350.0, zz + 150.0 * n_big)
            * (1.0 - rock_w)
            * _sstep(-0.4, 0.5, n_mid)
        )
        dry_w = _sstep(-0.3, 0.6, n_big + 0.4 * n_mid) * dryness
        tree_w = min(max(tree / 1.5, 0.0), 1.0)
        sw = snow_w * (1.0 - 0.75 * tree_w)
        f_noise = 1.0 + 0.35 * _vn(x / 7.0, y / 7.0, seed + 5) if is_tree else 1.0
        hue = 0.0
        if variety > 0.0 and is_tree:
            hue = variety * min(max(_fbm1(x, y, 20.0, seed + 6, 2), 0.0), 1.0)
        strata = 0.8 + 0.2 * (1.0 + math.sin(zz / 6.0 + 5.0 * n_mid))
        texm = 1.0 + tex * (
            0.3 * n_fine + 0.15 * n_mid + 0.35 * n_micro + 0.2 * _vn(x / 12.0, y / 12.0, seed + 12)
        )
        # light
        ndl = nx * lx + ny * ly + nz * lz
        if ndl < 0.0:
            ndl = 0.0
        sh = 1.0
        if use_sh:
            c = (x - sx0) / s_sp
            r = (y - sy0) / s_sp
            if periodic:
                c = c - ws * math.floor(c / ws)
                r = r - hs * math.floor(r / hs)
                c0 = int(c) % ws
                r0 = int(r) % hs
                c1 = (c0 + 1) % ws
                r1 = (r0 + 1) % hs
                fc = c - math.floor(c)
                fr = r - math.floor(r)
                sh = (1 - fr) * ((1 - fc) * sm[r0, c0] + fc * sm[r0, c1]) + fr * (
                    (1 - fc) * sm[r1, c0] + fc * sm[r1, c1]
                )
            elif 0.0 <= c <= ws - 1 and 0.0 <= r <= hs - 1:
                c0 = min(int(c), ws - 2)
                r0 = min(int(r), hs - 2)
                fc = c - c0
                fr = r - r0
                sh = (1 - fr) * ((1 - fc) * sm[r0, c0] + fc * sm[r0, c0 + 1]) + fr * (
                    (1 - fc) * sm[r0 + 1, c0] + fc * sm[r0 + 1, c0 + 1]
                )
        occl = 0.55 + 0.45 * min(max(tree / 8.0, 0.0), 1.0) if is_tree else 1.0
        direct = ndl * sh * occl
        ambf = (0.5 + 0.5 * nz) * occl
        alt = 0.5 * (zz + cam_z) - haze_base
        if alt < 0.0:
            alt = 0.0
        trans = math.exp(-d3 * math.exp(-alt / 8000.0) / vis)
        tf = 1.0
        if fog_on > 0.0:
            lo = min(cam_z, zz)
            hi = max(cam_z, zz)
            dz = hi - lo
            if dz > 1e-3:
                a1 = min(lo, fog_top)
                b1 = min(hi, fog_top)
                a2 = max(lo, fog_top)
                b2 = max(hi, fog_top)
                integ = max(b1 - a1, 0.0) + fog_sc * (
                    math.exp(-(a2 - fog_top) / fog_sc) - math.exp(-(b2 - fog_top) / fog_sc)
                )
                mean = integ / dz
            else:
                mean = min(1.0, math.exp(-(lo - fog_top) / fog_sc))
            tf = math.exp(-fog_d * d3 * mean)
            tf = min(max(tf + 0.3 * (1.0 - tf) * tf * _fbm1(x, y, 350.0, seed + 9, 3), 0.0), 1.0)
        for k in range(3):
            a = cols[0, k] * (1.0 - dry_w) + cols[1, k] * dry_w
            a = a * (1.0 - scree_w) + cols[2, k] * scree_w
            a = (
                a * (1.0 - rock_w)
                + cols[3, k] * (1.0 + 0.4 * n_mid + 0.3 * n_fine) * strata * rock_w
            )
            fo = cols[4, k] * f_noise
            fo = fo + hue * (cols[6, k] - fo)
            a = a * (1.0 - tree_w) + fo * tree_w
            a = a * (1.0 - sw) + cols[5, k] * (1.0 + 0.05 * n_fine) * sw
            a = a * texm
            if a < 0.0:
                a = 0.0
            elif a > 1.0:
                a = 1.0
            rad = a * (sun_col[k] * direct + amb[k] * ambf)
            rad = rad * trans + airlight[i, k] * air_k * (1.0 - trans)
            if fog_on > 0.0:
                rad = rad * tf + par[18 + k] * (1.0 - tf)
            out[i, k] = rad
    return out


# --------------------------------------------------------------------------- render
def render(
    field: HeightField,
    camera: Camera,
    style: dict,
    seed: int,
    shadows=None,
    hits: RayHits | None = None,
):
    """Render one scene. Returns ``(image_linear float32 (H, W, 3), terrain bool (H, W),
    gt_rows float32 (W,))`` -- the image before the camera model (see
    :func:`skyline.synth.camera_fx.apply_camera`).

    ``terrain`` is the geometric terrain test of the pixel centres, filled downwards
    from the first terrain pixel of each column, and ``gt_rows`` its first terrain row
    (:func:`skyline.synth.raycast.skyline_rows`): both agree exactly by construction.
    ``style`` is drawn by :mod:`skyline.synth.dataset`.

    Parameters
    ----------
    field : HeightField
        The terrain.
    camera : skyline.geoloc.camera.Camera
    style : dict
    seed : int
    shadows : ndarray, optional
        A precomputed :func:`shadow_map`.
    hits : RayHits, optional
        A precomputed :func:`skyline.synth.raycast.cast`.

    Returns
    -------
    image_linear : ndarray of float32 (H, W, 3)
    terrain : ndarray of bool (H, W)
    gt_rows : ndarray of float32 (W,)
    """
    from skyline.geoloc.camera import pixel_rays

    if hits is None:
        hits = cast(
            field, camera, max_distance=style["max_distance"], refraction=style["refraction"]
        )
    h, w = camera.height, camera.width
    terrain_c = hits.terrain
    any_t = terrain_c.any(axis=0)
    first = np.where(any_t, np.argmax(terrain_c, axis=0), h)
    terrain = np.arange(h)[:, None] >= first[None, :]
    gt_rows = skyline_rows(terrain)
    cov = np.clip(0.5 + hits.margin, 0.0, 1.0)
    cov = np.where(terrain, np.maximum(cov, 0.5), np.minimum(cov, 0.4999)).ravel()

    sun_az, sun_el = style["sun_az"], style["sun_el"]
    sun_dir = np.array(
        [np.sin(sun_az) * np.cos(sun_el), np.cos(sun_az) * np.cos(sun_el), np.sin(sun_el)],
        np.float32,
    )
    rays = np.asarray(hits.rays if hits.rays is not None else pixel_rays(camera), np.float32)
    rays = rays.reshape(-1, 3)
    sky = style["sky"]
    img = np.zeros((h * w, 3), np.float32)
    fog = style.get("fog")
    fog_col = None
    if fog:
        fog_col = np.asarray(fog.get("colour", (0.8, 0.82, 0.85)), np.float32) * (
            0.55 + 0.25 * min(style["sun_strength"], 3.0)
        )

    # ------------------------------------------------------------------ sky pixels
    s_idx = np.nonzero(cov < 1.0)[0]
    if len(s_idx):
        r = rays[s_idx]
        srgb, glow, cosang, el = _sky_base(r, sun_dir, sky, style)
        crgb, ca = _clouds(r, el, cosang, glow, sky, style, camera.position, seed)
        # thin wisps hugging the ridge, just above (and slightly over) the skyline
        rc = style.get("ridge_cloud", 0.0)
        if rc > 0:
            mg = hits.margin.ravel()[s_idx]
            band = np.exp(-np.maximum(-mg, 0) / style["ridge_cloud_px"])
            wn = world_noise(
                hits.azimuth.ravel()[s_idx] * 300.0,
                hits.elevation.ravel()[s_idx] * 300.0,
                5.0,
                seed + 31,
                4,
                0.6,
                stretch=4.0,
            )
            ca = np.maximum(ca, rc * band * _smoothstep(-0.3, 0.5, wn))
        sky_px = srgb * (1 - ca[:, None]) + crgb * ca[:, None]
        if fog:
            zs = camera.z + 30_000.0 * r[:, 2]
            tfs = _fog_transmittance(
                30_000.0, camera.z, zs, fog["density"], fog["top"], fog["scale"]
            )
            sky_px = sky_px * tfs[:, None] + fog_col * (1 - tfs[:, None])
        img[s_idx] = sky_px * (1 - cov[s_idx, None])

    # ------------------------------------------------------------------ terrain pixels
    g_idx = np.nonzero(cov > 0.0)[0]
    if len(g_idx):
        x = hits.x.ravel()[g_idx]
        y = hits.y.ravel()[g_idx]
        info = field.surface_info(x, y)
        dist = hits.distance.ravel()[g_idx].astype(np.float64)
        # (the horizon sky varies slowly: computed on a 1/8 grid and upsampled)
        coarse = rays.reshape(h, w, 3)[::8, ::8].reshape(-1, 3).copy()
        coarse[:, 2] = 0.03
        coarse /= np.linalg.norm(coarse, axis=-1, keepdims=True)
        air_c, _, _, _ = _sky_base(coarse, sun_dir, sky, dict(style, horizon_band=0.0))
        hc, wc = (h + 7) // 8, (w + 7) // 8
        air_full = cv2.resize(
            air_c.reshape(hc, wc, 3).astype(np.float32),
            (wc * 8, hc * 8),
            interpolation=cv2.INTER_LINEAR,
        )[:h, :w].reshape(-1, 3)
        airlight = np.ascontiguousarray(air_full[g_idx])
        biome = style["biome"]
        tint = np.asarray(style["albedo_tint"], np.float32)
        cols = np.array(
            [biome[k] for k in ("grass", "dry", "scree", "rock", "forest", "snow")]
            + [(0.22, 0.13, 0.03)],
            np.float32,
        )
        cols[:6] *= tint
        sun_col = np.asarray(sky["sun"], np.float32) * style["sun_strength"]
        amb = (
            0.6 * np.asarray(sky["zenith"], np.float32)
            + 0.4 * np.asarray(sky["horizon"], np.float32)
        ) * style["ambient"]
        if shadows is not None and sun_el > 0:
            sm, stride = shadows
            use_sh = True
        else:
            sm, stride, use_sh = np.ones((2, 2), np.float32), 1, False
        fogp = (1.0, fog["density"], fog["top"], fog["scale"], *fog_col) if fog else (0.0,) * 7
        par = np.array(
            [
                style["snowline_m"],
                style["snow_slope"],
                style["treeline_m"],
                style["dryness"],
                style["tex"],
                style.get("forest_variety", 0.0),
                camera.z,
                style["haze_base"],
                style["visibility_m"],
                style["airlight"],
                sun_dir[0],
                sun_dir[1],
                sun_dir[2],
                camera.focal_px,
                *fogp,
                style.get("rock_slope", 27.0),
                style.get("bump", 0.25),
            ],
            np.float64,
        )
        rad = _shade_kernel(
            np.ascontiguousarray(x, np.float64),
            np.ascontiguousarray(y, np.float64),
            info,
            dist,
            airlight,
            cols,
            sun_col,
            amb.astype(np.float32),
            par,
            sm,
            float(field.x0),
            float(field.y0),
            float(field.spacing * stride),
            bool(field.periodic),
            use_sh,
            int(seed),
        )
        img[g_idx] += rad * cov[g_idx, None]
    return img.reshape(h, w, 3), terrain, gt_rows
