"""Exact height-field ray casting for synthetic scenes and DEM skylines.

The renderer works in *vertical planes*: for each azimuth ``a`` (clockwise from north)
the terrain profile along the horizontal ray from the camera is sampled at distances
``d_k`` (fine near the camera, geometric far away), lowered by the earth's curvature
(:func:`skyline.geoloc.camera.curvature_drop`), and turned into the running maximum
``M_k = max_{l<=k} tan(elev_l)`` of the tangent of the elevation angle under which each
sample is seen. A ray of elevation ``e`` in that plane hits the terrain at the first
``d_k`` with ``M_k >= tan e`` (the ray is above every earlier sample and below this one),
so per-pixel visibility is a binary search and the *skyline* of the azimuth is
``atan(M_last)``: a pixel is terrain exactly when its elevation is at most the skyline
elevation of its azimuth. This is the classic "horizon / voxel-space" marcher made exact
for any camera roll and pitch: every pixel ray is mapped to its own azimuth and
elevation (:func:`skyline.geoloc.camera.ray_angles`), and the skyline between two sampled
azimuths is linearly interpolated (they are sampled at 1.2x the pixel pitch).

The terrain is a :class:`HeightField`: a grid (optionally periodic, for procedural
terrain that tiles the plane) sampled bilinearly, plus optional trees (cones of a given
height on a jittered lattice where the ``cover`` grid says there is forest) that give
tree-lined ridges their pixel-scale jagged silhouette.

open3d's ``RaycastingScene`` on the triangulated grid is the reference implementation
(:func:`raycast_open3d`); the tests check that both give the same skyline.

Why a second terrain-horizon engine beside :func:`skyline.geoloc.panorama.panorama`:
this one renders *photos* (per-pixel visibility for labels and shading, trees, periodic
procedural terrain, sampled finely near the camera), while geo-localization (thesis
7.1.3) needs only the horizon angle per bearing of a real DEM, exactly per grid cell and
fast enough for thousands of candidate orientations: that is
:mod:`skyline.geoloc.panorama`, which chapter 7 uses. Both apply
:func:`skyline.geoloc.camera.curvature_drop` and both are checked against open3d.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np

from skyline.geoloc.camera import Camera, curvature_drop, pixel_rays, ray_angles

__all__ = [
    "HeightField",
    "RayHits",
    "sample_distances",
    "horizon_tangents",
    "cast",
    "skyline_rows",
    "subpixel_skyline",
    "raycast_open3d",
    "bilinear_at",
    "cell_hash",
]


@dataclass(frozen=True)
class HeightField:
    """Terrain for ray casting.

    ``elevation[i, j]`` (float32 m) is at east ``x0 + j*spacing``, north ``y0 + i*spacing``.
    ``periodic``: the grid tiles the plane (period ``W*spacing`` east, ``H*spacing``
    north); otherwise points outside take ``outside`` metres. ``cover`` (same shape,
    [0, 1]) is the forest cover; trees are cones of ``tree_height`` m on a lattice of
    ``tree_cell`` m, present in a cell with probability ``cover`` (hash of ``seed``).
    """

    elevation: np.ndarray
    spacing: float
    x0: float = 0.0
    y0: float = 0.0
    periodic: bool = False
    outside: float = -1.0e4
    cover: np.ndarray | None = None
    tree_height: float = 0.0
    tree_cell: float = 6.0
    seed: int = 0

    def _cover(self):
        if self.cover is None or self.tree_height <= 0:
            return np.zeros((2, 2), np.float32), 0.0
        return np.ascontiguousarray(self.cover, np.float32), float(self.tree_height)

    def surface_info(self, x, y):
        """For 1-D point arrays: float32 (n, 5) of terrain height, terrain gradient
        (d/dx, d/dy), tree height and tree-crown slope magnitude.

        Parameters
        ----------
        x, y : array_like (n,)
            East / north (m).

        Returns
        -------
        ndarray of float32 (n, 5)
        """
        cover, th = self._cover()
        return _surface_info(
            np.ascontiguousarray(self.elevation, np.float32),
            cover,
            float(self.x0),
            float(self.y0),
            float(self.spacing),
            bool(self.periodic),
            float(self.outside),
            th,
            float(self.tree_cell),
            int(self.seed),
            np.ascontiguousarray(x, np.float64),
            np.ascontiguousarray(y, np.float64),
        )

    def elevation_at(self, x, y, trees=True):
        """Height at east / north coordinates, trees included when ``trees``.

        Parameters
        ----------
        x, y : array_like
            Broadcastable east / north (m).
        trees : bool

        Returns
        -------
        ndarray of float32
            Metres, of the broadcast shape.
        """
        x = np.asarray(x, np.float64)
        y = np.asarray(y, np.float64)
        shape = np.broadcast(x, y).shape
        xb, yb = np.broadcast_to(x, shape).ravel(), np.broadcast_to(y, shape).ravel()
        cover, th = self._cover()
        out = _surface_heights(
            np.ascontiguousarray(self.elevation, np.float32),
            cover,
            float(self.x0),
            float(self.y0),
            float(self.spacing),
            bool(self.periodic),
            float(self.outside),
            th if trees else 0.0,
            float(self.tree_cell),
            int(self.seed),
            np.ascontiguousarray(xb),
            np.ascontiguousarray(yb),
        )
        return out.reshape(shape)


@dataclass(frozen=True)
class RayHits:
    """Result of :func:`cast` for every pixel of a camera image.

    ``margin`` (float32 (H, W)): signed distance in pixels (small-angle) between the
    skyline and the pixel centre, positive = terrain. ``terrain`` = ``margin >= 0``.
    ``distance`` horizontal distance (m) of the terrain point the pixel sees (for sky
    pixels: of the skyline point of its azimuth). ``x``, ``y`` (float64) that point;
    ``azimuth`` / ``elevation`` the pixel ray angles (radians).
    """

    margin: np.ndarray
    distance: np.ndarray
    x: np.ndarray
    y: np.ndarray
    azimuth: np.ndarray
    elevation: np.ndarray
    rays: np.ndarray | None = None  # (H, W, 3) unit pixel rays (ENU)

    @property
    def terrain(self):
        return self.margin >= 0


# --------------------------------------------------------------------------- numba kernels
@numba.njit(cache=True)
def bilinear_at(grid, gx0, gy0, inv_s, periodic, outside, x, y):
    """Bilinear value of ``grid`` at one point (numba; the terrain lookup of the ray
    caster and of the renderer's shadows).

    Parameters
    ----------
    grid : ndarray (H, W)
        Values at east ``gx0 + j / inv_s``, north ``gy0 + i / inv_s``.
    gx0, gy0 : float
        Position of ``grid[0, 0]`` (m).
    inv_s : float
        One over the grid spacing (1/m).
    periodic : bool
        The grid tiles the plane (wrap around); otherwise a point off the grid gets
        ``outside``.
    outside : float
        Value off a non-periodic grid.
    x, y : float
        The point (east, north; m).

    Returns
    -------
    float
    """
    h, w = grid.shape
    c = (x - gx0) * inv_s
    r = (y - gy0) * inv_s
    if periodic:
        c = c - w * math.floor(c / w)
        r = r - h * math.floor(r / h)
        c0 = int(c)
        r0 = int(r)
        if c0 >= w:
            c0 = w - 1
        if r0 >= h:
            r0 = h - 1
        c1 = c0 + 1 if c0 + 1 < w else 0
        r1 = r0 + 1 if r0 + 1 < h else 0
    else:
        if c < 0.0 or r < 0.0 or c > w - 1 or r > h - 1:
            return outside
        c0 = int(c)
        r0 = int(r)
        if c0 > w - 2:
            c0 = w - 2
        if r0 > h - 2:
            r0 = h - 2
        c1 = c0 + 1
        r1 = r0 + 1
    fc = c - c0
    fr = r - r0
    return (1.0 - fr) * ((1.0 - fc) * grid[r0, c0] + fc * grid[r0, c1]) + fr * (
        (1.0 - fc) * grid[r1, c0] + fc * grid[r1, c1]
    )


@numba.njit(cache=True)
def cell_hash(ix, iy, seed):
    """A 32-bit integer hash of a lattice cell (numba): the same cell and seed always
    give the same value, neighbouring cells unrelated ones (tree placement, value noise).

    Parameters
    ----------
    ix, iy : int
        The cell's column and row on the lattice.
    seed : int

    Returns
    -------
    int
        In ``0 .. 2**32 - 1``.
    """
    h = (ix * 374761393 + iy * 668265263 + seed * 2147483647) & 0xFFFFFFFF
    h = ((h ^ (h >> 13)) * 1274126177) & 0xFFFFFFFF
    h = h ^ (h >> 16)
    return h


@numba.njit(cache=True)
def _tree(x, y, cover_val, tree_h, cell, seed):
    """Height of the tree cone (0 where none) at (x, y); one tree at most per cell."""
    if cover_val <= 0.0 or tree_h <= 0.0:
        return 0.0
    ix = math.floor(x / cell)
    iy = math.floor(y / cell)
    h1 = cell_hash(ix, iy, seed)
    u1 = (h1 & 0xFFFF) / 65536.0
    if u1 >= cover_val:
        return 0.0
    u2 = ((h1 >> 16) & 0xFFFF) / 65536.0
    h2 = cell_hash(ix, iy, seed + 7919)
    u3 = (h2 & 0xFFFF) / 65536.0
    u4 = ((h2 >> 16) & 0xFFFF) / 65536.0
    radius = 0.5 * cell * (0.65 + 0.35 * u2)
    free = 0.5 * cell - radius
    px = (ix + 0.5) * cell + (2.0 * u3 - 1.0) * free
    py = (iy + 0.5) * cell + (2.0 * u4 - 1.0) * free
    dd = math.sqrt((x - px) ** 2 + (y - py) ** 2) / radius
    if dd >= 1.0:
        return 0.0
    return tree_h * (0.55 + 0.45 * u2) * math.sqrt(1.0 - dd * dd) ** 0.8


@numba.njit(cache=True)
def _surface_heights(grid, cover, gx0, gy0, spacing, periodic, outside, tree_h, cell, seed, xs, ys):
    inv_s = 1.0 / spacing
    out = np.empty(xs.shape[0], np.float64)
    for i in range(xs.shape[0]):
        h = bilinear_at(grid, gx0, gy0, inv_s, periodic, outside, xs[i], ys[i])
        if tree_h > 0.0:
            cv = bilinear_at(cover, gx0, gy0, inv_s, periodic, 0.0, xs[i], ys[i])
            h += _tree(xs[i], ys[i], cv, tree_h, cell, seed)
        out[i] = h
    return out


@numba.njit(cache=True, parallel=True)
def _surface_info(grid, cover, gx0, gy0, spacing, periodic, outside, tree_h, cell, seed, xs, ys):
    """Per point: terrain height, terrain gradient (central differences over half a
    cell), tree height and tree-crown gradient. Returns float32 (n, 5)."""
    inv_s = 1.0 / spacing
    e = 0.5 * spacing
    et = 0.6
    n = xs.shape[0]
    out = np.zeros((n, 5), np.float32)
    for i in numba.prange(n):
        x = xs[i]
        y = ys[i]
        out[i, 0] = bilinear_at(grid, gx0, gy0, inv_s, periodic, outside, x, y)
        out[i, 1] = (
            bilinear_at(grid, gx0, gy0, inv_s, periodic, outside, x + e, y)
            - bilinear_at(grid, gx0, gy0, inv_s, periodic, outside, x - e, y)
        ) / (2 * e)
        out[i, 2] = (
            bilinear_at(grid, gx0, gy0, inv_s, periodic, outside, x, y + e)
            - bilinear_at(grid, gx0, gy0, inv_s, periodic, outside, x, y - e)
        ) / (2 * e)
        if tree_h > 0.0:
            cv = bilinear_at(cover, gx0, gy0, inv_s, periodic, 0.0, x, y)
            if cv > 0.0:
                t = _tree(x, y, cv, tree_h, cell, seed)
                if t > 0.0:
                    out[i, 3] = t
                    out[i, 4] = (
                        abs(
                            _tree(x + et, y, cv, tree_h, cell, seed)
                            - _tree(x - et, y, cv, tree_h, cell, seed)
                        )
                        + abs(
                            _tree(x, y + et, cv, tree_h, cell, seed)
                            - _tree(x, y - et, cv, tree_h, cell, seed)
                        )
                    ) / (2 * et)
    return out


@numba.njit(cache=True)
def _tan_at(
    grid, cover, gx0, gy0, inv_s, periodic, outside, tree_h, cell, seed, cx, cy, cz, sa, ca, d, curv
):
    x = cx + d * sa
    y = cy + d * ca
    h = bilinear_at(grid, gx0, gy0, inv_s, periodic, outside, x, y)
    if tree_h > 0.0:
        cv = bilinear_at(cover, gx0, gy0, inv_s, periodic, 0.0, x, y)
        if cv > 0.0:
            h += _tree(x, y, cv, tree_h, cell, seed)
    return (h - cz - curv * d * d) / d


@numba.njit(cache=True, inline="always")
def _tan_at2(
    grid, cover, gx0, gy0, inv_s, periodic, outside, tree_h, cell, seed, cx, cy, cz, sa, ca, d, curv
):
    """:func:`_tan_at` with the terrain and cover lookups sharing one cell index
    computation (the same arithmetic, so bit-identical results)."""
    x = cx + d * sa
    y = cy + d * ca
    h_, w_ = grid.shape
    c = (x - gx0) * inv_s
    r = (y - gy0) * inv_s
    inside = True
    if periodic:
        c = c - w_ * math.floor(c / w_)
        r = r - h_ * math.floor(r / h_)
        c0 = int(c)
        r0 = int(r)
        if c0 >= w_:
            c0 = w_ - 1
        if r0 >= h_:
            r0 = h_ - 1
        c1 = c0 + 1 if c0 + 1 < w_ else 0
        r1 = r0 + 1 if r0 + 1 < h_ else 0
    else:
        c0 = 0
        r0 = 0
        c1 = 0
        r1 = 0
        if c < 0.0 or r < 0.0 or c > w_ - 1 or r > h_ - 1:
            inside = False
        else:
            c0 = int(c)
            r0 = int(r)
            if c0 > w_ - 2:
                c0 = w_ - 2
            if r0 > h_ - 2:
                r0 = h_ - 2
            c1 = c0 + 1
            r1 = r0 + 1
    h = outside
    if inside:
        fc = c - c0
        fr = r - r0
        h = (1.0 - fr) * ((1.0 - fc) * grid[r0, c0] + fc * grid[r0, c1]) + fr * (
            (1.0 - fc) * grid[r1, c0] + fc * grid[r1, c1]
        )
        if tree_h > 0.0:
            cv = (1.0 - fr) * ((1.0 - fc) * cover[r0, c0] + fc * cover[r0, c1]) + fr * (
                (1.0 - fc) * cover[r1, c0] + fc * cover[r1, c1]
            )
            if cv > 0.0:
                h += _tree(x, y, cv, tree_h, cell, seed)
    return (h - cz - curv * d * d) / d


@numba.njit(cache=True, parallel=True)
def _profiles(
    grid,
    cover,
    gx0,
    gy0,
    spacing,
    periodic,
    outside,
    tree_h,
    cell,
    seed,
    cx,
    cy,
    cz,
    azs,
    dists,
    curv,
):
    """Running max of elevation tangents along each azimuth. Besides the stored
    distances, the terrain is also sampled where the ray crosses grid lines (the kinks
    of the bilinear surface, where its ridges and peaks are), folded into the next
    stored sample, so peaks between samples are not missed."""
    inv_s = 1.0 / spacing
    n_az = azs.shape[0]
    n_d = dists.shape[0]
    out = np.empty((n_az, n_d), np.float32)
    mid_len = 0.3 * spacing  # segments longer than this get a midpoint sample ...
    mid_max = 8000.0  # ... within this distance (farther, the error is < 0.5 px)
    cross_max = 20000.0  # grid-line crossings are sampled up to this distance; beyond,
    # the stored samples (``far_ratio`` apart) alone, which may clip a sharp peak by
    # up to slope * far_ratio / 2 radians (the image and its ground truth are rendered
    # from the same samples, so they stay consistent exactly)
    # early exit: once the running maximum reaches an upper bound of every later
    # sample's tangent ((highest surface - cz) / d, decreasing in d; 0 when the camera
    # is above every surface), the rest of the row is that maximum (exactly the values
    # the full march would give, since no later sample can exceed it)
    top = grid.max()
    if not periodic and outside > top:
        top = outside
    hc = (top + tree_h + 1.0) - cz
    if curv < 0.0:  # (no bound for a negative drop)
        hc = np.inf
    for a in numba.prange(n_az):
        sa = math.sin(azs[a])
        ca = math.cos(azs[a])
        # distance to the next grid-line crossing in x and y, and the period
        if abs(sa) > 1e-9:
            stx = spacing / abs(sa)
            fx = (cx - gx0) * inv_s
            nxt = math.floor(fx) + 1.0 if sa > 0 else math.ceil(fx) - 1.0
            tx = abs((nxt - fx) * spacing / sa)
        else:
            stx = 1e30
            tx = 1e30
        if abs(ca) > 1e-9:
            sty = spacing / abs(ca)
            fy = (cy - gy0) * inv_s
            nyt = math.floor(fy) + 1.0 if ca > 0 else math.ceil(fy) - 1.0
            ty = abs((nyt - fy) * spacing / ca)
        else:
            sty = 1e30
            ty = 1e30
        m = -1.0e30
        prev = dists[0]
        for k in range(n_d):
            d = dists[k]
            while (tx < d or ty < d) and d < cross_max:
                if tx < ty:
                    dc = tx
                    tx += stx
                else:
                    dc = ty
                    ty += sty
                if dc > prev:
                    # the crossing, and the middle of the segment since the last sample
                    # (bilinear cells are quadratic along a ray: interior maxima)
                    t = _tan_at2(
                        grid,
                        cover,
                        gx0,
                        gy0,
                        inv_s,
                        periodic,
                        outside,
                        tree_h,
                        cell,
                        seed,
                        cx,
                        cy,
                        cz,
                        sa,
                        ca,
                        dc,
                        curv,
                    )
                    if t > m:
                        m = t
                    if dc - prev > mid_len and dc < mid_max:
                        t = _tan_at2(
                            grid,
                            cover,
                            gx0,
                            gy0,
                            inv_s,
                            periodic,
                            outside,
                            tree_h,
                            cell,
                            seed,
                            cx,
                            cy,
                            cz,
                            sa,
                            ca,
                            0.5 * (prev + dc),
                            curv,
                        )
                        if t > m:
                            m = t
                    prev = dc
            if d - prev > mid_len and d < mid_max:
                t = _tan_at2(
                    grid,
                    cover,
                    gx0,
                    gy0,
                    inv_s,
                    periodic,
                    outside,
                    tree_h,
                    cell,
                    seed,
                    cx,
                    cy,
                    cz,
                    sa,
                    ca,
                    0.5 * (prev + d),
                    curv,
                )
                if t > m:
                    m = t
            t = _tan_at2(
                grid,
                cover,
                gx0,
                gy0,
                inv_s,
                periodic,
                outside,
                tree_h,
                cell,
                seed,
                cx,
                cy,
                cz,
                sa,
                ca,
                d,
                curv,
            )
            if t > m:
                m = t
            prev = d
            out[a, k] = m
            if hc > 0.0:
                if m >= hc / d:
                    for kk in range(k + 1, n_d):
                        out[a, kk] = m
                    break
            elif m >= 0.0:
                for kk in range(k + 1, n_d):
                    out[a, kk] = m
                break
    return out


@numba.njit(cache=True, parallel=True)
def _lookup(M, dists, az_pos, tan_el, el, f_px):
    n_az, n_d = M.shape
    n = az_pos.shape[0]
    margin = np.empty(n, np.float32)
    dist = np.empty(n, np.float32)
    for i in numba.prange(n):
        p = az_pos[i]
        if p < 0.0:
            p = 0.0
        if p > n_az - 1:
            p = n_az - 1.0
        j0 = int(p)
        if j0 > n_az - 2:
            j0 = max(n_az - 2, 0)
        j1 = min(j0 + 1, n_az - 1)
        fr = p - j0
        s = (1.0 - fr) * math.atan(M[j0, n_d - 1]) + fr * math.atan(M[j1, n_d - 1])
        margin[i] = (s - el[i]) * f_px
        j = j0 if fr < 0.5 else j1
        top = M[j, n_d - 1]
        t = tan_el[i]
        if t > top:
            t = top
        # first k with M[j, k] >= t
        lo = 0
        hi = n_d - 1
        while lo < hi:
            mid = (lo + hi) // 2
            if M[j, mid] >= t:
                hi = mid
            else:
                lo = mid + 1
        k = lo
        if k == 0:
            dist[i] = dists[0]
        else:
            m0 = M[j, k - 1]
            m1 = M[j, k]
            w = (t - m0) / (m1 - m0) if m1 > m0 else 1.0
            dist[i] = dists[k - 1] + w * (dists[k] - dists[k - 1])
    return margin, dist


# --------------------------------------------------------------------------- public API
def sample_distances(spacing, max_distance, min_distance=0.5, near_ratio=0.02, far_ratio=0.003):
    """Sample distances along a horizontal ray: geometric with ``near_ratio`` near the
    camera, at most ``spacing/4`` apart at medium range, and geometric with
    ``far_ratio`` far away (there the grid-line crossings, which :func:`horizon_tangents`
    samples as well, are denser than these stored samples).

    Parameters
    ----------
    spacing : float
        The grid spacing (m).
    max_distance, min_distance : float
        The range (m).
    near_ratio, far_ratio : float
        Geometric growth of the steps near and far.

    Returns
    -------
    ndarray of float64 (n_d,)
        Ascending distances (m).
    """
    # (cached: every cast and horizon query of a data set asks for the same samples;
    # typed, so the arithmetic stays that of the argument types)
    return _sample_distances(spacing, max_distance, min_distance, near_ratio, far_ratio).copy()


@functools.lru_cache(maxsize=64, typed=True)
def _sample_distances(spacing, max_distance, min_distance, near_ratio, far_ratio):
    d = [float(min_distance)]
    cap = spacing / 4.0
    while d[-1] < max_distance:
        x = d[-1]
        d.append(x + max(min(near_ratio * x, cap), far_ratio * x))
    return np.asarray(d, np.float64)


def horizon_tangents(
    field: HeightField,
    position,
    azimuths,
    max_distance=60_000.0,
    curvature=True,
    refraction=0.13,
    distances=None,
):
    """Running-maximum elevation tangents ``M`` (float32 ``(n_az, n_d)``) and the sample
    distances ``d`` (float64 ``(n_d,)``) seen from ``position`` (x, y, z) along each
    azimuth (radians, clockwise from north). ``np.arctan(M[:, -1])`` is the panoramic
    skyline elevation (radians) of each azimuth.

    Parameters
    ----------
    field : HeightField
        The terrain.
    position : sequence of 3 float
        The eye's east, north, height (m).
    azimuths : array_like (n_az,)
        Radians clockwise from north.
    max_distance : float
        Farthest terrain (m).
    curvature : bool
        Lower far terrain by the earth's curvature (with ``refraction``).
    refraction : float
    distances : array_like, optional
        The sample distances (default :func:`sample_distances`).

    Returns
    -------
    M : ndarray of float32 (n_az, n_d)
    d : ndarray of float64 (n_d,)
    """
    if distances is None:
        distances = sample_distances(field.spacing, max_distance)
    distances = np.asarray(distances, np.float64)
    curv = float(curvature_drop(1.0, refraction)) if curvature else 0.0
    cover, th = field._cover()
    cx, cy, cz = (float(v) for v in position)
    M = _profiles(
        np.ascontiguousarray(field.elevation, np.float32),
        cover,
        float(field.x0),
        float(field.y0),
        float(field.spacing),
        bool(field.periodic),
        float(field.outside),
        th,
        float(field.tree_cell),
        int(field.seed),
        cx,
        cy,
        cz,
        np.ascontiguousarray(azimuths, np.float64),
        distances,
        curv,
    )
    return M, distances


def _pixel_rays(camera: Camera):
    """:func:`skyline.geoloc.camera.pixel_rays` of all pixel centres, bit-identical (the same
    matrix product on the same array; the norm summed in the same order), without
    the meshgrid / stack / ``linalg.norm`` temporaries."""
    h, w = camera.height, camera.width
    f = camera.focal_px
    cx, cy = camera.principal_point
    d_cam = np.empty((h, w, 3), np.float64)
    d_cam[..., 0] = ((np.arange(w, dtype=np.float64) - cx) / f)[None, :]
    d_cam[..., 1] = ((np.arange(h, dtype=np.float64) - cy) / f)[:, None]
    d_cam[..., 2] = 1.0
    d = d_cam @ camera.R.T
    s = d * d
    n = s[..., 0] + s[..., 1]
    n += s[..., 2]
    np.sqrt(n, out=n)
    d /= n[..., None]
    return d


def cast(
    field: HeightField,
    camera: Camera,
    max_distance=60_000.0,
    curvature=True,
    refraction=0.13,
    oversample=1.2,
):
    """Ray-cast every pixel of ``camera`` against ``field``; returns :class:`RayHits`.

    Exact up to the sampling of the terrain profiles (module docstring): a pixel is
    terrain iff its elevation is at most the skyline elevation of its azimuth.

    Parameters
    ----------
    field : HeightField
        The terrain.
    camera : skyline.geoloc.camera.Camera
    max_distance : float
        Farthest terrain (m).
    curvature : bool
    refraction : float
    oversample : float
        Azimuth samples per pixel of the horizon profile.

    Returns
    -------
    RayHits
    """
    rays = _pixel_rays(camera)
    az, el = ray_angles(rays)
    yaw = np.radians(camera.yaw_deg)
    rel = np.angle(np.exp(1j * (az - yaw)))  # wrapped to (-pi, pi]
    lo, hi = float(rel.min()), float(rel.max())
    step = 1.0 / (camera.focal_px * oversample)
    n_az = int(min(max(np.ceil((hi - lo) / step) + 3, 4), 8000))
    az_samples = yaw + np.linspace(lo - step, hi + step, n_az)
    M, dists = horizon_tangents(
        field, camera.position, az_samples, max_distance, curvature, refraction
    )
    az_pos = (rel - (lo - step)) / (az_samples[1] - az_samples[0])
    tan_el = np.tan(np.clip(el, -1.5, 1.5))
    margin, dist = _lookup(
        M, dists, az_pos.ravel(), tan_el.ravel(), el.ravel(), float(camera.focal_px)
    )
    shape = (camera.height, camera.width)
    margin = margin.reshape(shape)
    dist = dist.reshape(shape)
    x = camera.x + dist * np.sin(az)
    y = camera.y + dist * np.cos(az)
    return RayHits(
        margin=margin,
        distance=dist,
        x=x,
        y=y,
        azimuth=az.astype(np.float32),
        elevation=el.astype(np.float32),
        rays=rays.astype(np.float32),
    )


def skyline_rows(terrain):
    """Per-column skyline row of a terrain mask (True = terrain): the first terrain row
    from the top, NaN where a column has no sky-to-terrain boundary in view (all sky, or
    terrain already in row 0). Returns float32 ``(W,)``.

    Parameters
    ----------
    terrain : array_like of bool (H, W)

    Returns
    -------
    ndarray of float32 (W,)
    """
    terrain = np.asarray(terrain, bool)
    any_t = terrain.any(axis=0)
    first = np.argmax(terrain, axis=0).astype(np.float32)
    first[~any_t | (first == 0)] = np.nan
    return first


def subpixel_skyline(margin):
    """Sub-pixel skyline row per column from a margin map (sign change from sky to
    terrain, linearly interpolated between pixel centres); NaN where none.

    Parameters
    ----------
    margin : array_like (H, W)
        Signed pixel margin, positive = terrain (:class:`RayHits` ``margin``).

    Returns
    -------
    ndarray of float64 (W,)
    """
    margin = np.asarray(margin, np.float64)
    terrain = margin >= 0
    first = skyline_rows(terrain)
    out = np.full(margin.shape[1], np.nan)
    ok = np.isfinite(first)
    cols = np.nonzero(ok)[0]
    r1 = first[ok].astype(int)
    m0 = margin[r1 - 1, cols]
    m1 = margin[r1, cols]
    out[ok] = (r1 - 1) + (-m0) / (m1 - m0)
    return out


def raycast_open3d(field: HeightField, camera: Camera, rows=None, cols=None, subdivide=4):
    """Reference: hit distances of rays through ``(rows, cols)`` (default: all pixel
    centres) against the triangulated grid with open3d's ``RaycastingScene``; ``inf``
    where a ray misses. No trees, no curvature, non-periodic grid. Each grid cell is
    split into ``subdivide**2`` bilinearly interpolated sub-cells, so that the triangle
    mesh follows the bilinear surface the marcher samples.

    Parameters
    ----------
    field : HeightField
        The terrain.
    camera : skyline.geoloc.camera.Camera
    rows, cols : array_like, optional
        Pixel coordinates.
    subdivide : int

    Returns
    -------
    ndarray of float64
        Hit distances along the rays (m), of the shape of the pixels.
    """
    import open3d as o3d

    from skyline.geoloc.dem import bilinear

    base = np.asarray(field.elevation, np.float64)
    k = max(int(subdivide), 1)
    h0, w0 = base.shape
    fr = np.arange((h0 - 1) * k + 1) / k
    fc = np.arange((w0 - 1) * k + 1) / k
    elev = bilinear(base, fr[:, None], fc[None, :])
    spacing = field.spacing / k
    h, w = elev.shape
    jj, ii = np.meshgrid(np.arange(w), np.arange(h))
    verts = np.stack([field.x0 + jj * spacing, field.y0 + ii * spacing, elev], axis=-1).reshape(
        -1, 3
    )
    idx = (ii * w + jj)[:-1, :-1].ravel()
    tri = np.concatenate(
        [np.stack([idx, idx + 1, idx + w + 1], 1), np.stack([idx, idx + w + 1, idx + w], 1)]
    )
    scene = o3d.t.geometry.RaycastingScene()
    mesh = o3d.t.geometry.TriangleMesh()
    mesh.vertex.positions = o3d.core.Tensor(verts.astype(np.float32))
    mesh.triangle.indices = o3d.core.Tensor(tri.astype(np.int32))
    scene.add_triangles(mesh)
    rays = pixel_rays(camera, rows, cols)
    shape = rays.shape[:-1]
    origin = np.broadcast_to(camera.position, rays.shape)
    buf = np.concatenate([origin, rays], axis=-1).reshape(-1, 6).astype(np.float32)
    ans = scene.cast_rays(o3d.core.Tensor(buf))
    return ans["t_hit"].numpy().reshape(shape)
