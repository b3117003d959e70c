"""Synthetic data sets: scene sampling per preset and :func:`generate_dataset`.

A *preset* (``config.yaml: synth.presets.NAME``) describes the distribution of scenes
that plays the role of one of the thesis's data sets (4.1, 5.1, 5.2, 7.2.1). Every value
given as ``[lo, hi]`` is drawn uniformly per scene; dictionaries of weights
(``biomes``, ``skies``) are drawn categorically. Missing keys take :data:`DEFAULTS`.

Keys
----
name             image id prefix
kind             normal | nohorizon | partial | geoloc
terrain          source (procedural | dem), size (grid nodes, power of 2), spacing_m,
                 relief_m, base_m, ridged, roughness, warp, terraces, feature_m (size
                 of the largest landforms), images_per_terrain;
                 for ``dem``: path (SRTM .hgt / GeoTIFF), radius_m, spacing_m,
                 lat_range, lon_range (where cameras stand)
camera           height_m (above ground), fov_deg, roll_sigma_deg, skyline_at (fraction
                 of the image height where the median skyline row is put), pitch_limit_deg,
                 viewpoint (elevation quantile range of the camera position),
                 nohorizon_margin_deg, partial_fraction (range of columns without skyline)
prior_sigma_deg  {yaw, pitch, roll}: noise of the prior orientation (geoloc)
biomes, skies    categorical weights over :data:`skyline.synth.scene.BIOMES` / ``SKIES``
treeline, snowline  fraction of the terrain's elevation range (or treeline_m /
                 snowline_m absolute, which win when given); snow_slope, rock_slope (deg),
                 forest_density, tree_height_m, dryness
weather          cloud_cover, cloud_prob, cirrus_prob, ridge_cloud_prob, fog_prob,
                 fog_density, visibility_km, sun_el_deg
camera_fx        strength (0 = ideal camera .. 1 = strong effects)
render           max_distance_m, refraction (0.13 standard atmosphere)

Ground truth (exact by construction): ``gt_rows`` = first terrain row from the top in
each column of the sky mask (NaN where a column shows no sky-to-terrain boundary), the
mask PNG (0 = sky, 255 = ground, like CH1), the camera pose, and for ``geoloc`` the DEM
path, the camera's latitude / longitude / altitude and a noisy prior orientation.
"""

from __future__ import annotations

import copy
import hashlib
import logging
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from skyline.geoloc.camera import Camera
from skyline.geoloc.dem import fill_voids, local_dem, local_to_latlon, read_dem
from skyline.synth.camera_fx import apply_camera, sample_camera_fx
from skyline.synth.raycast import HeightField, cast, horizon_tangents, skyline_rows
from skyline.synth.scene import BIOMES, SKIES, forest_cover, render, shadow_map
from skyline.synth.terrain import make_terrain, slope_degrees, value_noise

__all__ = ["DEFAULTS", "generate_dataset", "render_one", "merge_preset"]

_log = logging.getLogger(__name__)

DEFAULTS = {
    "name": "synth",
    "kind": "normal",
    "terrain": {
        "source": "procedural",
        "size": 1024,
        "spacing_m": 40.0,
        "relief_m": [800.0, 2000.0],
        "base_m": [300.0, 900.0],
        "ridged": [0.3, 0.8],
        "roughness": [0.3, 0.7],
        "warp": [0.05, 0.2],
        "terraces": 0,
        "images_per_terrain": 4,
        "feature_m": 12000.0,
        "path": None,
        "radius_m": 40000.0,
        "lat_range": None,
        "lon_range": None,
    },
    "camera": {
        "height_m": [1.6, 25.0],
        "fov_deg": [45.0, 70.0],
        "roll_sigma_deg": 1.5,
        "skyline_at": [0.18, 0.55],
        "pitch_limit_deg": 20.0,
        "viewpoint": [0.45, 0.95],
        "openness": 1.0,
        "nohorizon_margin_deg": [2.0, 20.0],
        "partial_fraction": [0.15, 0.7],
    },
    "prior_sigma_deg": {"yaw": 5.0, "pitch": 2.0, "roll": 2.0},
    "biomes": {"alpine": 1, "meadow": 1, "arid": 1, "autumn": 0.5, "desert": 0.5},
    "skies": {"clear": 2, "deep": 1, "pale": 2, "hazy": 1, "sunset": 0.5, "overcast": 0.5},
    "treeline": [0.3, 0.6],
    "snowline": [0.75, 1.1],
    "snow_slope": [38.0, 50.0],
    "rock_slope": [25.0, 33.0],
    "forest_density": [0.3, 0.9],
    "tree_height_m": [6.0, 16.0],
    "dryness": [0.0, 0.7],
    "weather": {
        "cloud_prob": 0.6,
        "cloud_cover": [0.1, 0.6],
        "cirrus_prob": 0.3,
        "ridge_cloud_prob": 0.2,
        "fog_prob": 0.15,
        "fog_density": [2e-4, 1e-3],
        "visibility_km": [25.0, 150.0],
        "sun_el_deg": [8.0, 60.0],
    },
    "camera_fx": {"strength": 0.8},
    "render": {"max_distance_m": 45000.0, "refraction": 0.13},
}


def merge_preset(preset):
    """``DEFAULTS`` updated by ``preset`` (nested dictionaries merged key by key).

    Parameters
    ----------
    preset : dict or None
        A ``synth.presets`` config entry.

    Returns
    -------
    dict
        A new dict (``DEFAULTS`` is not modified); ``biomes`` and ``skies`` are replaced,
        not merged.
    """
    out = copy.deepcopy(DEFAULTS)
    for k, v in (preset or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict) and k not in ("biomes", "skies"):
            out[k].update(v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _u(rng, v):
    if isinstance(v, (list, tuple)):
        lo, hi = float(v[0]), float(v[1])
        return float(rng.uniform(lo, hi)) if hi > lo else lo
    return float(v)


def _choice(rng, weights):
    names = sorted(weights)
    p = np.array([float(weights[n]) for n in names])
    return names[int(rng.choice(len(names), p=p / p.sum()))]


def _seed_int(*parts):
    h = hashlib.sha256(repr(parts).encode()).digest()
    return int.from_bytes(h[:4], "little") & 0x7FFFFFFF


# --------------------------------------------------------------------------- terrain
class _Terrain:
    """A terrain with what rendering needs (height field grid, statistics)."""

    def __init__(self, elevation, spacing, x0, y0, periodic, outside, lat0=np.nan, lon0=np.nan):
        self.elevation = elevation
        self.spacing = spacing
        self.x0, self.y0 = x0, y0
        self.periodic = periodic
        self.outside = outside
        self.lat0, self.lon0 = lat0, lon0
        self.zmin = float(np.min(elevation))
        self.zmax = float(np.max(elevation))
        self.slope = slope_degrees(elevation, spacing, periodic)


def _procedural_terrain(p, rng):
    t = p["terrain"]
    size = int(t["size"])
    elev = make_terrain(
        size,
        float(t["spacing_m"]),
        rng,
        relief_m=_u(rng, t["relief_m"]),
        base_m=_u(rng, t["base_m"]),
        ridged=_u(rng, t["ridged"]),
        roughness=_u(rng, t["roughness"]),
        warp=_u(rng, t["warp"]),
        terraces=int(round(_u(rng, t["terraces"]))),
        feature_m=_u(rng, t.get("feature_m", 12_000.0)),
    )
    half = size * float(t["spacing_m"]) / 2
    return _Terrain(elev, float(t["spacing_m"]), -half, -half, True, 0.0)


_DEM_CACHE = {}


def _load_dem(path):
    key = str(Path(path).resolve())
    if key not in _DEM_CACHE:
        dem = read_dem(path)
        if dem.has_voids:
            dem = type(dem)(
                fill_voids(dem.elevation), dem.x0, dem.y0, dem.dx, dem.dy, dem.crs, dem.source
            )
        _DEM_CACHE[key] = dem
    return _DEM_CACHE[key]


# --------------------------------------------------------------------------- style
def _style(p, rng, terr, kind):
    biome_name = _choice(rng, p["biomes"])
    sky_name = _choice(rng, p["skies"])
    w = p["weather"]
    rngz = max(terr.zmax - terr.zmin, 1.0)
    # absolute lines (treeline_m / snowline_m) win over fractions of the relief
    treeline = (
        _u(rng, p["treeline_m"])
        if p.get("treeline_m") is not None
        else terr.zmin + _u(rng, p["treeline"]) * rngz
    )
    snowline = (
        _u(rng, p["snowline_m"])
        if p.get("snowline_m") is not None
        else terr.zmin + _u(rng, p["snowline"]) * rngz
    )
    if biome_name in ("desert", "arid"):
        snowline = max(snowline, terr.zmax + 500.0) if rng.uniform() < 0.85 else snowline
    overcast = sky_name == "overcast"
    clouds = overcast or rng.uniform() < w["cloud_prob"]
    sun_el = np.radians(_u(rng, w["sun_el_deg"]))
    if sky_name == "sunset":
        sun_el = np.radians(rng.uniform(2.0, 8.0))
    vis = _u(rng, w["visibility_km"]) * 1000.0
    if sky_name == "hazy":
        vis *= 0.45
    fog = None
    if rng.uniform() < w["fog_prob"]:
        fog = {
            "density": _u(rng, w["fog_density"]),
            "top": terr.zmin + rng.uniform(0.1, 0.45) * rngz,
            "scale": rng.uniform(60.0, 250.0),
        }
    tint = np.exp(rng.normal(0, 0.08, 3)).astype(np.float32)
    return dict(
        biome_name=biome_name,
        sky_name=sky_name,
        biome=BIOMES[biome_name],
        sky=SKIES[sky_name],
        sun_az=float(rng.uniform(0, 2 * np.pi)),
        sun_el=float(sun_el),
        sun_strength=0.35 if overcast else float(rng.uniform(2.2, 3.2)),
        ambient=float(rng.uniform(0.7, 1.0)) if not overcast else 1.4,
        visibility_m=vis,
        haze_base=terr.zmin,
        airlight=float(rng.uniform(0.85, 1.05)),
        fog=fog,
        cloud_cover=(
            float(rng.uniform(0.75, 1.0))
            if overcast
            else (_u(rng, w["cloud_cover"]) if clouds else 0.0)
        ),
        cloud_height=float(rng.uniform(1200.0, 5000.0)),
        cloud_size=float(rng.uniform(800.0, 3500.0)),
        cirrus=float(rng.uniform(0.2, 0.6)) if rng.uniform() < w["cirrus_prob"] else 0.0,
        cloud_colour=tuple(
            np.clip(rng.normal(0.95, 0.05, 3) * (0.75 if overcast else 1.0), 0.5, 1.2)
        ),
        ridge_cloud=float(rng.uniform(0.25, 0.7)) if rng.uniform() < w["ridge_cloud_prob"] else 0.0,
        ridge_cloud_px=float(rng.uniform(4.0, 20.0)),
        horizon_band=float(rng.uniform(0.0, 0.3)) * (0.3 if sky_name == "deep" else 1.0),
        cloud_softness=float(rng.uniform(0.15, 0.5)),
        cloud_fade_m=float(rng.uniform(40_000.0, 150_000.0)),
        cloud_bright=float(rng.uniform(1.3, 2.2)) if not overcast else 0.9,
        sky_tint=np.exp(rng.normal(0, 0.06, 3)).astype(np.float32),
        sky_falloff=float(rng.uniform(2.5, 7.0)),
        glow=float(rng.uniform(0.2, 0.8)),
        albedo_tint=tint,
        snowline_m=snowline,
        treeline_m=treeline,
        snow_slope=_u(rng, p["snow_slope"]),
        tex=float(rng.uniform(0.9, 2.0)),
        rock_slope=_u(rng, p["rock_slope"]),
        bump=float(rng.uniform(0.1, 0.4)),
        clearing_m=float(rng.uniform(350.0, 800.0)),
        dryness=_u(rng, p["dryness"]),
        forest_density=_u(rng, p["forest_density"]),
        tree_height=_u(rng, p["tree_height_m"]),
        forest_variety=float(rng.uniform(0.3, 0.9)) if biome_name == "autumn" else 0.0,
        max_distance=float(p["render"]["max_distance_m"]),
        refraction=float(p["render"]["refraction"]),
    )


def _cover_noise(terr):
    """Patchiness of the forest on the terrain grid ([-1, 1], ~1 km blobs); computed
    once per terrain (periodic for periodic terrain)."""
    if getattr(terr, "_cover_noise", None) is None:
        h, w = terr.elevation.shape
        rng = np.random.default_rng(int(abs(float(terr.elevation[h // 3, w // 3])) * 1000) % 2**31)
        if terr.periodic and h == w:
            cells = max(2, int(round(h * terr.spacing / 900.0)))
            while h % cells:
                cells += 1
            fine = min(cells * 4, h)
            while h % fine:
                fine += 1
            n = value_noise(h, cells, rng) + 0.4 * value_noise(h, fine, rng)
        else:
            ch = max(2, int(h * terr.spacing / 900.0))
            cw = max(2, int(w * terr.spacing / 900.0))
            n = cv2.resize(
                rng.uniform(-1, 1, (ch, cw)).astype(np.float32),
                (w, h),
                interpolation=cv2.INTER_CUBIC,
            )
        terr._cover_noise = np.clip(n / 1.2, -1, 1).astype(np.float32)
    return terr._cover_noise


def _bare_field(terr):
    """The terrain without trees (enough to place a camera)."""
    return HeightField(terr.elevation, terr.spacing, terr.x0, terr.y0, terr.periodic, terr.outside)


def _field(terr, style, seed, cam=None):
    noise = _cover_noise(terr)
    cover = forest_cover(
        terr.elevation, terr.slope, style["treeline_m"], style["forest_density"], noise
    )
    if cam is not None:  # no trees right in front of the lens: a clearing around the camera
        h, w = cover.shape
        jj = terr.x0 + np.arange(w) * terr.spacing - cam.x
        ii = terr.y0 + np.arange(h) * terr.spacing - cam.y
        if terr.periodic:
            jj = (jj + w * terr.spacing / 2) % (w * terr.spacing) - w * terr.spacing / 2
            ii = (ii + h * terr.spacing / 2) % (h * terr.spacing) - h * terr.spacing / 2
        clear = style.get("clearing_m", 250.0)
        # the factor clip((r - clear) / clear, 0, 1) is exactly 1 where r >= 2 clear:
        # evaluate it only on the rows / columns within that radius (plus a margin)
        lim = 2.0 * clear + 2.0 * terr.spacing
        rows = np.nonzero(np.abs(ii) < lim)[0]
        cols = np.nonzero(np.abs(jj) < lim)[0]
        if len(rows) and len(cols):
            r = np.hypot(jj[cols][None, :], ii[rows][:, None])
            sub = np.ix_(rows, cols)
            cover = cover.copy()
            cover[sub] = cover[sub] * np.clip((r - clear) / clear, 0, 1).astype(np.float32)
    return HeightField(
        terr.elevation,
        terr.spacing,
        terr.x0,
        terr.y0,
        terr.periodic,
        terr.outside,
        cover,
        style["tree_height"],
        6.0,
        seed % 100000,
    )


# --------------------------------------------------------------------------- cameras
def _pick_position(terr, rng, viewpoint, n_cand=16):
    h, w = terr.elevation.shape
    if terr.periodic:
        ii = rng.integers(0, h, n_cand)
        jj = rng.integers(0, w, n_cand)
    else:
        m = h // 8
        ii = rng.integers(m, h - m, n_cand)
        jj = rng.integers(m, w - m, n_cand)
    z = terr.elevation[ii, jj]
    q = (z - terr.zmin) / max(terr.zmax - terr.zmin, 1.0)
    lo, hi = viewpoint
    ok = np.nonzero((q >= lo) & (q <= hi))[0]
    k = int(ok[0]) if len(ok) else int(np.argmin(np.abs(q - 0.5 * (lo + hi))))
    x = terr.x0 + jj[k] * terr.spacing + rng.uniform(-0.5, 0.5) * terr.spacing
    y = terr.y0 + ii[k] * terr.spacing + rng.uniform(-0.5, 0.5) * terr.spacing
    return float(x), float(y)


def _skyline_stats(field, pos, yaw, hfov, style):
    az = np.radians(yaw) + np.radians(np.linspace(-hfov / 2, hfov / 2, 48))
    M, _ = horizon_tangents(field, pos, az, style["max_distance"], refraction=style["refraction"])
    el = np.degrees(np.arctan(M[:, -1]))
    return float(np.median(el)), float(el.min()), float(el.max())


def _choose_yaw(field, pos, fov, style, rng, n_dir=8, openness=1.0):
    """Look where the view is open: of ``n_dir`` candidate directions, prefer the one
    whose skyline is farthest away (a photographer faces the panorama, not the slope
    beside him); ``openness`` 0 = random direction."""
    yaw0 = rng.uniform(0, 360)
    yaws = (yaw0 + np.arange(n_dir) * 360.0 / n_dir) % 360.0
    off = np.radians(np.linspace(-fov / 2, fov / 2, 16))
    az = (np.radians(yaws)[:, None] + off[None, :]).ravel()
    M, d = horizon_tangents(field, pos, az, style["max_distance"], refraction=style["refraction"])
    idx = np.array([np.searchsorted(M[i], M[i, -1]) for i in range(M.shape[0])])
    dist = d[np.minimum(idx, len(d) - 1)].reshape(n_dir, -1)
    score = np.log(np.median(dist, axis=1) + 1.0) * openness + rng.gumbel(0, 0.5, n_dir)
    return float(yaws[int(np.argmax(score))])


def _camera(p, rng, field, terr, style, h, w, kind, pos_xy=None):
    c = p["camera"]
    fov = _u(rng, c["fov_deg"])
    x, y = pos_xy if pos_xy is not None else _pick_position(terr, rng, c["viewpoint"])
    ground = float(field.elevation_at(x, y))
    z = ground + _u(rng, c["height_m"])
    yaw = _choose_yaw(field, (x, y, z), fov, style, rng, openness=float(c.get("openness", 1.0)))
    roll = float(
        np.clip(
            rng.normal(0, c["roll_sigma_deg"]), -3 * c["roll_sigma_deg"], 3 * c["roll_sigma_deg"]
        )
    )
    cam = Camera(h, w, fov, yaw, 0.0, roll, x, y, z)
    med, lo, hi = _skyline_stats(field, (x, y, z), yaw, fov, style)
    f = cam.focal_px
    cy = (h - 1) / 2
    if kind == "nohorizon":
        pitch = lo - cam.vfov_deg / 2 - _u(rng, c["nohorizon_margin_deg"])
        pitch = max(pitch, -80.0)
    else:
        target = _u(rng, c["skyline_at"]) * h
        pitch = med - np.degrees(np.arctan((cy - target) / f))
        # keep the whole skyline inside the frame when it fits (a margin of 4 % of the
        # vertical field of view above its highest and below its lowest point)
        half = cam.vfov_deg / 2
        m = 0.04 * cam.vfov_deg
        lo_p, hi_p = hi - half + m, lo + half - m
        if lo_p <= hi_p:
            pitch = float(np.clip(pitch, lo_p, hi_p))
        lim = float(c["pitch_limit_deg"])
        pitch = float(np.clip(pitch, -lim, lim))
    return cam.with_pose(pitch_deg=float(pitch))


def _valid(kind, gt_rows, p):
    """Does a scene play its preset's role? (a skyline across >= 99 % of the columns;
    none at all for ``nohorizon``; a share of skyless columns in ``partial_fraction``)"""
    finite = np.isfinite(gt_rows)
    if kind == "nohorizon":
        return not finite.any()
    if kind == "partial":
        lo, hi = p["camera"]["partial_fraction"]
        missing = 1.0 - finite.mean()
        return lo <= missing <= hi
    return finite.mean() >= 0.99


def _filled_rows(hits):
    """Skyline rows of a cast's terrain mask filled downwards (as the ground truth)."""
    t = hits.terrain
    h = t.shape[0]
    first = np.where(t.any(axis=0), np.argmax(t, axis=0), h)
    return skyline_rows(np.arange(h)[:, None] >= first[None, :])


def _add_mound(terr, cam, rng):
    """A near hill beside the view direction, tall enough to rise above the top edge
    (partial horizons, thesis 5.2). Returns a new _Terrain."""
    side = rng.choice([-1.0, 1.0])
    a = np.radians(cam.yaw_deg + side * rng.uniform(0.7, 1.2) * cam.fov_deg / 2)
    dist = rng.uniform(250.0, 1200.0)
    mx, my = cam.x + dist * np.sin(a), cam.y + dist * np.cos(a)
    sigma = dist * rng.uniform(0.15, 0.35)
    top_el = np.radians(cam.pitch_deg + cam.vfov_deg / 2 + rng.uniform(3.0, 12.0))
    height = cam.z - _terr_height(terr, mx, my) + dist * np.tan(top_el) + sigma * 0.3
    h, w = terr.elevation.shape
    jj = np.arange(w) * terr.spacing + terr.x0
    ii = np.arange(h) * terr.spacing + terr.y0
    period = w * terr.spacing
    dx = (jj - mx + period / 2) % period - period / 2
    dy = (ii - my + period / 2) % period - period / 2
    # an elongated, rough hill (not a smooth dome): anisotropic Gaussian times noise
    th = rng.uniform(0, np.pi)
    u = dx[None, :] * np.cos(th) + dy[:, None] * np.sin(th)
    v = -dx[None, :] * np.sin(th) + dy[:, None] * np.cos(th)
    elong = rng.uniform(1.0, 2.5)
    bump = height * np.exp(-(u**2 / elong + v**2 * elong) / (2 * sigma**2))
    if h == w and h % 64 == 0:
        rough = value_noise(h, h // 8, rng) * 0.6 + value_noise(h, h // 2, rng) * 0.25
        bump = bump * (1.0 + 0.35 * rough) + 12.0 * rough * (bump > 1.0)
    elev = np.maximum(terr.elevation, terr.elevation + bump.astype(np.float32))
    return _Terrain(
        elev.astype(np.float32), terr.spacing, terr.x0, terr.y0, terr.periodic, terr.outside
    )


def _terr_height(terr, x, y):
    return float(
        HeightField(
            terr.elevation, terr.spacing, terr.x0, terr.y0, terr.periodic, terr.outside
        ).elevation_at(x, y)
    )


# --------------------------------------------------------------------------- one image
def render_one(p, terr, h, w, seed, pos_xy=None, max_tries=8):
    """Render one scene of merged preset ``p`` on terrain ``terr``; returns a dict with
    image (uint8 RGB), mask (uint8, 0 sky / 255 ground), gt_rows, camera, style.

    Parameters
    ----------
    p : dict
        A merged preset (:func:`merge_preset`).
    terr : HeightField
    h, w : int
        Image size.
    seed : int
    pos_xy : (float, float), optional
        The camera's east / north on the first try.
    max_tries : int
        Scenes drawn until one fits the preset's kind.

    Returns
    -------
    dict
    """
    kind = p["kind"]
    rng = np.random.default_rng(seed)
    for attempt in range(max_tries):
        style = _style(p, rng, terr, kind)
        field = _bare_field(terr)
        cam = _camera(
            p,
            rng,
            field,
            terr,
            style,
            h,
            w,
            kind,
            pos_xy if (pos_xy is not None and attempt == 0) else None,
        )
        if kind == "nohorizon" and attempt:  # look further down after a failed try
            cam = cam.with_pose(pitch_deg=max(cam.pitch_deg - 6.0 * attempt, -85.0))
        t_used = terr
        if kind == "partial":
            t_used = _add_mound(terr, cam, rng)
        field = _field(t_used, style, seed, cam)
        if kind == "nohorizon" and rng.uniform() < 0.35:
            # fog hides the terrain (thesis 5.1: no visible skyline)
            style["fog"] = {
                "density": float(rng.uniform(2e-3, 6e-3)),
                "top": t_used.zmax + 500.0,
                "scale": 400.0,
            }
        last = attempt == max_tries - 1
        if not last and kind in ("partial", "nohorizon"):
            # cheap check of the scene's role on a quarter-resolution image first (these
            # kinds fail more often; normal scenes rarely do, thanks to the pitch choice)
            small = cam.with_pose(height=max(h // 4, 8), width=max(w // 4, 16))
            if not _valid(
                kind,
                _filled_rows(
                    cast(field, small, style["max_distance"], refraction=style["refraction"])
                ),
                p,
            ):
                continue
        hits = cast(field, cam, max_distance=style["max_distance"], refraction=style["refraction"])
        if not last and not _valid(kind, _filled_rows(hits), p):
            continue
        stride = 4 if field.periodic else 6  # shadow map every ~160-540 m
        sm = shadow_map(field, style["sun_az"], style["sun_el"], stride=stride)
        linear, terrain, gt_rows = render(
            field, cam, style, seed % 1000003, shadows=(sm, stride), hits=hits
        )
        fx = sample_camera_fx(rng, p["camera_fx"]["strength"])
        image = apply_camera(linear, fx)
        mask = np.where(terrain, 255, 0).astype(np.uint8)
        return dict(
            image=image,
            mask=mask,
            gt_rows=gt_rows,
            camera=cam,
            style=style,
            attempts=attempt + 1,
            valid=_valid(kind, gt_rows, p),
        )
    raise AssertionError("unreachable")


# --------------------------------------------------------------------------- data set
def generate_dataset(preset, n_images, height, width, seed, out_dir, progress=True):
    """Render ``n_images`` scenes of ``preset`` at ``height x width`` into
    ``out_dir/images/{image_id}.png`` and ``out_dir/masks/{image_id}.png`` (0 = sky,
    255 = ground) and return the manifest rows (all manifest columns except ``split``;
    schema in :mod:`skyline.data.io`) plus ``prior_*_deg``, ``dem_path``, ``refraction``,
    ``synth_biome``, ``synth_sky`` and ``terrain_id``.

    Deterministic: the same arguments give byte-identical images (each image has its
    own seed derived from ``seed``, the preset name and its index).

    Parameters
    ----------
    preset : dict
        A ``synth.presets`` entry (with its ``name``).
    n_images, height, width : int
    seed : int
    out_dir : str or Path
    progress : bool
        Log progress.

    Returns
    -------
    pandas.DataFrame
    """
    p = merge_preset(preset)
    out_dir = Path(out_dir)
    (out_dir / "images").mkdir(parents=True, exist_ok=True)
    (out_dir / "masks").mkdir(parents=True, exist_ok=True)
    name = str(p["name"])
    kind = p["kind"]
    per_terrain = max(int(p["terrain"].get("images_per_terrain", 4)), 1)
    rows = []
    it = range(int(n_images))
    if progress:
        try:
            from tqdm import tqdm

            it = tqdm(it, desc=f"synth {name}", unit="img")
        except ImportError:  # pragma: no cover
            pass
    terr = None
    terr_id = None
    dem = None
    for idx in it:
        img_seed = _seed_int(int(seed), name, idx)
        pos_xy = None
        extra = {}
        if p["terrain"]["source"] == "dem":
            dem_path = p["terrain"]["path"]
            dem = _load_dem(dem_path)
            rng = np.random.default_rng(_seed_int(int(seed), name, idx, "pos"))
            lat0, lon0 = _pick_geo_position(dem, p, rng)
            loc = local_dem(
                dem,
                lat0,
                lon0,
                radius_m=float(p["terrain"]["radius_m"]),
                spacing_m=p["terrain"].get("spacing_m"),
                fill=False,
            )
            elev = loc.elevation
            outside = float(np.nanmin(elev)) if np.isfinite(elev).any() else 0.0
            elev = np.where(np.isfinite(elev), elev, outside).astype(np.float32)
            terr = _Terrain(
                elev, loc.spacing, float(loc.x[0]), float(loc.y[0]), False, outside, lat0, lon0
            )
            terr_id = f"{Path(dem_path).stem}@{lat0:.5f},{lon0:.5f}"
            pos_xy = (0.0, 0.0)
            extra["dem_path"] = str(dem_path)
        else:
            tid = idx // per_terrain
            if tid != terr_id:
                terr = _procedural_terrain(
                    p, np.random.default_rng(_seed_int(int(seed), name, "terrain", tid))
                )
                terr_id = tid
        res = render_one(p, terr, int(height), int(width), img_seed, pos_xy=pos_xy)
        if not res["valid"]:
            _log.warning(
                "%s_%04d does not fully play the role of preset kind %r "
                "(its ground truth is exact all the same)",
                name,
                idx,
                kind,
            )
        image_id = f"{name}_{idx:04d}"
        img_path = out_dir / "images" / f"{image_id}.png"
        mask_path = out_dir / "masks" / f"{image_id}.png"
        cv2.imwrite(
            str(img_path),
            cv2.cvtColor(res["image"], cv2.COLOR_RGB2BGR),
            [cv2.IMWRITE_PNG_COMPRESSION, 1],
        )
        cv2.imwrite(str(mask_path), res["mask"], [cv2.IMWRITE_PNG_COMPRESSION, 3])
        cam = res["camera"]
        gt = res["gt_rows"]
        row = dict(
            image_id=image_id,
            path=str(img_path),
            height=int(height),
            width=int(width),
            has_horizon=bool(np.isfinite(gt).any()),
            gt_rows=gt.astype(np.float32),
            sky_mask_path=str(mask_path),
            lat=np.nan,
            lon=np.nan,
            alt_m=float(cam.z),
            yaw_deg=float(cam.yaw_deg),
            pitch_deg=float(cam.pitch_deg),
            roll_deg=float(cam.roll_deg),
            fov_deg=float(cam.fov_deg),
            source=f"synthetic:{name}",
            license="CC0-1.0 (rendered by skyline.synth)"
            + ("; terrain: SRTM, public domain" if kind == "geoloc" else ""),
            gt_gaps=0,
            synth_biome=res["style"]["biome_name"],
            synth_sky=res["style"]["sky_name"],
            terrain_id=str(terr_id),
            refraction=float(res["style"]["refraction"]),
        )
        if p["terrain"]["source"] == "dem":
            lat, lon = local_to_latlon(cam.x, cam.y, terr.lat0, terr.lon0)
            row.update(lat=float(lat), lon=float(lon))
            prng = np.random.default_rng(_seed_int(int(seed), name, idx, "prior"))
            s = p["prior_sigma_deg"]
            row.update(
                prior_yaw_deg=float((cam.yaw_deg + prng.normal(0, s["yaw"])) % 360.0),
                prior_pitch_deg=float(cam.pitch_deg + prng.normal(0, s["pitch"])),
                prior_roll_deg=float(cam.roll_deg + prng.normal(0, s["roll"])),
            )
            row.update(extra)
        rows.append(row)
    df = pd.DataFrame(rows)
    df["height"] = df["height"].astype("int32")
    df["width"] = df["width"].astype("int32")
    df["gt_gaps"] = df["gt_gaps"].astype("int32")
    return df


def _pick_geo_position(dem, p, rng, n_cand=40):
    """A camera position on a ridge or summit (high topographic prominence) inside the
    preset's lat/lon window."""
    t = p["terrain"]
    ys = dem.y0 + dem.dy * (dem.shape[0] - 1)
    lat_range = t.get("lat_range") or [min(dem.y0, ys) + 0.2, max(dem.y0, ys) - 0.2]
    xe = dem.x0 + dem.dx * (dem.shape[1] - 1)
    lon_range = t.get("lon_range") or [min(dem.x0, xe) + 0.2, max(dem.x0, xe) - 0.2]
    lat = rng.uniform(*lat_range, n_cand)
    lon = rng.uniform(*lon_range, n_cand)
    z = dem.elevation_at(lon, lat)
    # prominence: elevation above the mean of a ring ~2 km around
    ring = []
    for a in np.linspace(0, 2 * np.pi, 8, endpoint=False):
        dlat = 2000.0 * np.cos(a) / 111_195.0
        dlon = 2000.0 * np.sin(a) / (111_195.0 * np.cos(np.radians(lat)))
        ring.append(dem.elevation_at(lon + dlon, lat + dlat))
    prom = z - np.nanmean(np.stack(ring), axis=0)
    score = np.where(np.isfinite(prom), prom + 0.05 * z, -np.inf)
    k = int(np.argmax(score))
    return float(lat[k]), float(lon[k])


def synthetic_manifest(dataset, out_dir, seed=0, synth=None, progress=False):
    """Render the synthetic data set ``dataset`` (a ``datasets[]`` config entry of kind
    ``synthetic``) into ``out_dir`` and return its manifest (the real kinds are read by
    :func:`skyline.data.build_manifest`).

    Parameters
    ----------
    dataset : dict
        ``name``, ``preset``, ``n_images``, optional ``split``.
    out_dir : str or Path
        Where the images and masks are written.
    seed : int
        The master seed (scenes and the random split).
    synth : dict, optional
        The config's ``synth`` section: ``presets``, ``height``, ``width``.
    progress : bool
        Log rendering progress.

    Returns
    -------
    manifest : pandas.DataFrame
        The manifest contract of :mod:`skyline.data.io`.
    bad_items : list
        Always empty (rendered scenes cannot be bad); the same pair as
        :func:`skyline.data.build_manifest` returns.

    Raises
    ------
    ConfigError
        An unknown preset.
    """
    from skyline.data.build import finish_manifest
    from skyline.errors import ConfigError

    synth = synth or {}
    presets = synth.get("presets", {})
    if dataset["preset"] not in presets:
        raise ConfigError(
            f"config key 'datasets.{dataset['name']}.preset': unknown preset {dataset['preset']!r}"
        )
    df = generate_dataset(
        presets[dataset["preset"]],
        n_images=int(dataset["n_images"]),
        height=int(synth.get("height", 519)),
        width=int(synth.get("width", 1388)),
        seed=int(seed),
        out_dir=Path(out_dir),
        progress=progress,
    )
    return finish_manifest(df, dataset, out_dir, seed=seed), []
