"""Panoramic skyline of a terrain seen from a viewpoint (thesis section 7.1.3).

The thesis renders a synthetic skyline from the DEM for every candidate orientation
(eq. 7.2). The terrain horizon seen from a fixed position does not depend on the
orientation, so we compute it once per camera position as a *panoramic profile*: for
every azimuth, the elevation angle of the highest terrain point along that bearing.
Every candidate orientation then only projects this profile (:mod:`skyline.geoloc.projection`),
which is what makes a PSO run take a fraction of a second (``bench/bench_pso.py``).

Conventions
-----------
* The terrain is a regular height grid in a local east-north-up metre frame:
  ``elevation[i, j]`` is the height (metres) at ``x = x0 + j * dx`` (east) and
  ``y = y0 + i * dy`` (north); ``dy`` is negative for north-up rasters.
  ``transform = (x0, dx, y0, dy)``. NaN elevations are voids (no terrain there).
  :func:`grid_of` reads these from a :class:`skyline.geoloc.dem.LocalDEM`.
* The viewpoint is ``(x, y, z)`` in the same frame (``z`` in metres, same datum).
* Azimuth is in degrees clockwise from north (the yaw convention of
  :mod:`skyline.geoloc.camera`): bearing ``a`` points to ``(east, north) = (sin a, cos a)``.
* Elevation angle is in degrees above the viewpoint's horizontal plane.
* Earth curvature and refraction: a point at horizontal distance ``d`` appears lowered
  by ``d**2 / (2 R) * (1 - k)`` (``R`` the earth radius, ``k`` the refraction
  coefficient, default :data:`skyline.geoloc.camera.REFRACTION` = 0.13, the standard
  atmosphere; 0 = geometric), the model of :func:`skyline.geoloc.camera.curvature_drop`.

Two implementations, which the tests require to agree within 0.1 degree:

* :func:`panorama` -- the fast height-field march (compiled with numba). By default
  (``method="exact"``) it walks the grid cells each bearing crosses; within a cell the
  terrain height along the bearing is a quadratic of the distance (bilinear cells, or
  the linear pieces of the mesh's two triangles) and so is the curvature drop, so the
  largest elevation angle in the cell has a closed form: no sampling error and one step
  per cell. ``method="sampled"`` samples every ``step`` metres instead (finer near the
  eye). Both stop early once no terrain could rise above the current maximum; the exact
  walk knows the highest terrain ahead per quarter degree of bearing and kilometre of
  distance (:func:`_polar_bound`), so a bearing over low ground stops where it leaves
  the last ridge that could matter, not at the patch's edge.
* :func:`panorama_raycast` -- the reference: the terrain as a triangle mesh (with the
  curvature drop applied to its vertices) in an open3d ``RaycastingScene``; for every
  bearing the horizon angle is the supremum of the elevation angles whose rays hit the
  terrain, found by bisection (rays below the horizon always hit, rays above never do).

The synthetic scenes have their own renderer (:mod:`skyline.synth.raycast`): it renders
whole photos pixel by pixel (visibility, trees, periodic terrain), which this module,
made for the horizon angle per bearing of a DEM only, does not need to do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skyline.geoloc.camera import EARTH_RADIUS_M, EYE_HEIGHT_M, REFRACTION
from skyline.geoloc.dem import DEM, degree_lengths, fill_voids, ground_height, local_dem, stitch

try:  # numba is a hard dependency of the fast path; keep import errors readable
    from numba import njit, prange
except ImportError:  # pragma: no cover
    njit = None

__all__ = [
    "EARTH_RADIUS_M",
    "Panorama",
    "grid_of",
    "panorama",
    "panorama_raycast",
    "terrain_mesh",
    "horizon_elevation",
    "camera_panorama",
    "camera_height",
    "photo_panorama",
    "native_patch",
    "prepared_dem",
]


@dataclass(frozen=True)
class Panorama:
    """The terrain horizon around a viewpoint.

    azimuth_deg : float64 (n,), increasing, uniformly spaced over [0, 360)
    elevation_deg : float64 (n,), horizon elevation angle per azimuth (NaN where no
        terrain was found along the bearing)
    distance_m : float64 (n,), horizontal distance of the horizon point
    viewpoint : (x, y, z) in the terrain's local frame
    refraction : the refraction coefficient used
    """

    azimuth_deg: np.ndarray
    elevation_deg: np.ndarray
    distance_m: np.ndarray
    viewpoint: tuple
    refraction: float = 0.0

    @property
    def step_deg(self):
        return 360.0 / self.azimuth_deg.size


def grid_of(dem):
    """The elevation grid and its transform of a DEM on a regular metre grid.

    Parameters
    ----------
    dem : skyline.geoloc.dem.LocalDEM or compatible
        An object with ``elevation`` (H, W) and either ``transform`` ``(x0, dx, y0, dy)``
        or coordinate vectors ``x`` (W,) and ``y`` (H,) of a regular grid (metres).

    Returns
    -------
    elevation : ndarray (H, W)
    transform : tuple of 4 float
        ``(x0, dx, y0, dy)``: the east / north coordinate of the first cell and the steps.
    """
    elevation = np.asarray(dem.elevation)
    if hasattr(dem, "transform") and dem.transform is not None:
        return elevation, tuple(float(v) for v in dem.transform)
    x = np.asarray(dem.x, dtype=np.float64)
    y = np.asarray(dem.y, dtype=np.float64)
    return elevation, (float(x[0]), float(x[1] - x[0]), float(y[0]), float(y[1] - y[0]))


def _check_grid(elevation, transform):
    # C order always: a window of a larger DEM (a strided view) would otherwise compile a
    # second ('A' layout) copy of each march kernel, about 3 CPU s each on a cold cache, for
    # the same values (the two layouts give the same bytes)
    elevation = np.ascontiguousarray(elevation, dtype=np.float64)
    if elevation.ndim != 2 or min(elevation.shape) < 2:
        raise ValueError(f"elevation must be a 2-D grid of at least 2x2, got {elevation.shape}")
    x0, dx, y0, dy = (float(v) for v in transform)
    if dx == 0 or dy == 0:
        raise ValueError(f"grid spacing must be non-zero, got dx={dx}, dy={dy}")
    return elevation, (x0, dx, y0, dy)


def _azimuths(n_azimuths):
    n = int(n_azimuths)
    if n < 4:
        raise ValueError(f"n_azimuths must be at least 4, got {n}")
    return np.arange(n, dtype=np.float64) * (360.0 / n)


# the stopping bound of the exact march (_polar_bound): blocks of 8 x 8 cells, sectors of
# a quarter degree, rings of 1 km
_BOUND_BLOCK = 8
_BOUND_SECTORS = 1440
_BOUND_RING_M = 1000.0


def _default_step(transform):
    return 0.5 * min(abs(transform[1]), abs(transform[3]))


def _distances(step, max_distance, min_distance=None, relative_step=0.002):
    """Sample distances along a bearing: steps of ``relative_step * d`` near the eye
    (where the elevation angle changes fastest), never longer than ``step``, never
    shorter than ``step / 50``."""
    fine = step / 50.0
    d0 = fine if min_distance is None else max(float(min_distance), 1e-6)
    if max_distance <= d0:
        return np.array([d0])
    # geometric part up to where relative_step * d reaches step, then uniform
    d_switch = step / relative_step
    out = []
    d = d0
    if d < d_switch:
        ks = np.arange(
            int(math.log(min(d_switch, max_distance) / d0) / math.log1p(relative_step)) + 1
        )
        geo = d0 * (1.0 + relative_step) ** ks
        geo = np.maximum(geo, d0 + fine * ks)  # the lower bound of the step
        geo = geo[geo <= min(d_switch, max_distance)]
        out.append(geo)
        d = geo[-1] + step if geo[-1] >= d_switch else geo[-1]
    if d < max_distance:
        out.append(np.arange(d, max_distance + 0.5 * step, step))
    return np.unique(np.concatenate(out))


def _default_max_distance(elevation, transform, viewpoint):
    x0, dx, y0, dy = transform
    h, w = elevation.shape
    xs = (x0, x0 + dx * (w - 1))
    ys = (y0, y0 + dy * (h - 1))
    vx, vy = viewpoint[0], viewpoint[1]
    return max(math.hypot(x - vx, y - vy) for x in xs for y in ys)


# --------------------------------------------------------------------------- fast march
if njit is not None:

    @njit(cache=True, nogil=True)
    def _march(elev, x0, dx, y0, dy, vx, vy, vz, sin_a, cos_a, dists, drops, hmax, triangles):
        h, w = elev.shape
        n = sin_a.size
        out_t = np.full(n, np.nan)
        out_d = np.full(n, np.nan)
        for a in range(n):
            s = sin_a[a]
            c = cos_a[a]
            best = -np.inf
            bestd = np.nan
            for k in range(dists.size):
                d = dists[k]
                # no terrain can beat the current maximum any more (drop only grows)
                if (hmax - drops[k] - vz) / d <= best:
                    break
                fj = (vx + s * d - x0) / dx
                fi = (vy + c * d - y0) / dy
                if fj < 0.0 or fi < 0.0 or fj > w - 1 or fi > h - 1:
                    break
                j = min(int(fj), w - 2)
                i = min(int(fi), h - 2)
                u = fj - j
                v = fi - i
                z00 = elev[i, j]
                z01 = elev[i, j + 1]
                z10 = elev[i + 1, j]
                z11 = elev[i + 1, j + 1]
                if triangles:
                    # the mesh's split of each cell along the (i, j)-(i+1, j+1) diagonal
                    if u >= v:
                        z = z00 + u * (z01 - z00) + v * (z11 - z01)
                    else:
                        z = z00 + v * (z10 - z00) + u * (z11 - z10)
                else:
                    z = (
                        z00 * (1 - u) * (1 - v)
                        + z01 * u * (1 - v)
                        + z10 * (1 - u) * v
                        + z11 * u * v
                    )
                if z != z:  # void
                    continue
                t = (z - drops[k] - vz) / d
                if t > best:
                    best = t
                    bestd = d
            if bestd == bestd:
                out_t[a] = best
                out_d[a] = bestd
        return out_t, out_d


if njit is not None:

    @njit(cache=True, nogil=True, inline="always")
    def _z_at(elev, i, j, u, v, triangles):
        if u < 0.0:
            u = 0.0
        elif u > 1.0:
            u = 1.0
        if v < 0.0:
            v = 0.0
        elif v > 1.0:
            v = 1.0
        z00 = elev[i, j]
        z01 = elev[i, j + 1]
        z10 = elev[i + 1, j]
        z11 = elev[i + 1, j + 1]
        if triangles:
            if u >= v:
                return z00 + u * (z01 - z00) + v * (z11 - z01)
            return z00 + v * (z10 - z00) + u * (z11 - z10)
        return z00 * (1 - u) * (1 - v) + z01 * u * (1 - v) + z10 * (1 - u) * v + z11 * u * v

    @njit(cache=True, nogil=True, inline="always")
    def _piece(elev, i, j, pu, qu, pv, qv, a, b, vz, kappa, triangles, best, bestd):
        """Largest elevation tangent on [a, b] inside cell (i, j), where the terrain
        along the bearing is exactly quadratic in the distance (bilinear cell, or a
        linear triangle), minus the quadratic curvature drop."""
        m = 0.5 * (a + b)
        za = _z_at(elev, i, j, pu + qu * a, pv + qv * a, triangles)
        zm = _z_at(elev, i, j, pu + qu * m, pv + qv * m, triangles)
        zb = _z_at(elev, i, j, pu + qu * b, pv + qv * b, triangles)
        if za != za or zm != zm or zb != zb:
            return best, bestd
        h = b - a
        ta = (za - vz - kappa * a * a) / a
        if ta > best:
            best, bestd = ta, a
        tb = (zb - vz - kappa * b * b) / b
        if tb > best:
            best, bestd = tb, b
        if h > 1e-3:  # (shorter pieces, at cell corners: their ends suffice)
            z1 = (zb - za) / h
            z2 = 4.0 * (za - 2.0 * zm + zb) / (h * h)
            cc = 0.5 * z2 - kappa
            aa = zm - z1 * m + 0.5 * z2 * m * m - vz
            if aa < 0.0 and cc < 0.0:  # t = A/d + B + C d has an interior maximum
                ds = math.sqrt(aa / cc)
                if a < ds < b:
                    ts = aa / ds + (z1 - z2 * m) + cc * ds
                    if ts > best:
                        best, bestd = ts, ds
        return best, bestd

    @njit(cache=True, nogil=True)
    def _polar_bound(elev, x0, dx, y0, dy, vx, vy, block, n_sectors, ring_m, n_rings):
        """``bound[s, r]``: an upper bound of the terrain any bearing of sector ``s``
        (``[s, s + 1) * 2 pi / n_sectors`` from north) crosses at distances from ring
        ``r`` (``r * ring_m``) on.

        The grid is cut into blocks of ``block`` x ``block`` cells; a block's highest
        node bounds its bilinear and triangle surfaces (both interpolate the corners).
        A bearing crossing the block passes within its circumscribed circle (centre
        ``c``, radius ``rho``), so at a distance of at most ``|c| + rho`` and at an angle
        of at most ``asin(rho / |c|)`` from ``c``'s bearing: the block's height enters
        every sector that angle reaches, in the ring of ``|c| + rho``; each ring then
        holds the highest of itself and every farther ring. Blocks around the eye
        (``|c| <= rho``) enter every sector.
        """
        h, w = elev.shape
        bound = np.full((n_sectors, n_rings), -np.inf)
        sector = 2.0 * math.pi / n_sectors
        for bi in range(0, h - 1, block):
            i1 = min(bi + block, h - 1)
            for bj in range(0, w - 1, block):
                j1 = min(bj + block, w - 1)
                zmax = -np.inf
                for i in range(bi, i1 + 1):
                    for j in range(bj, j1 + 1):
                        z = elev[i, j]
                        if z > zmax:  # (False for a void)
                            zmax = z
                if zmax == -np.inf:
                    continue
                cx = x0 + 0.5 * (bj + j1) * dx - vx
                cy = y0 + 0.5 * (bi + i1) * dy - vy
                # the circumscribed radius, widened against rounding at the sectors' edges
                rho = 0.5 * math.hypot((j1 - bj) * dx, (i1 - bi) * dy) * 1.001 + 1e-6
                dc = math.hypot(cx, cy)
                r = min(int((dc + rho) / ring_m), n_rings - 1)
                if dc <= rho:
                    for s in range(n_sectors):
                        if zmax > bound[s, r]:
                            bound[s, r] = zmax
                    continue
                half = math.asin(rho / dc)
                az = math.atan2(cx, cy)
                s0 = int(math.floor((az - half) / sector))
                s1 = int(math.floor((az + half) / sector))
                if s1 - s0 >= n_sectors:
                    s0, s1 = 0, n_sectors - 1
                for s in range(s0, s1 + 1):
                    k = s % n_sectors
                    if k < 0:
                        k += n_sectors
                    if zmax > bound[k, r]:
                        bound[k, r] = zmax
        for s in range(n_sectors):
            for r in range(n_rings - 2, -1, -1):
                if bound[s, r + 1] > bound[s, r]:
                    bound[s, r] = bound[s, r + 1]
        return bound

    @njit(cache=True, nogil=True, parallel=True)  # the azimuths on every core
    def _traverse(
        elev,
        x0,
        dx,
        y0,
        dy,
        vx,
        vy,
        vz,
        sin_a,
        cos_a,
        d_min,
        d_max,
        kappa,
        bound,
        sector_of,
        ring_m,
        triangles,
    ):
        h, w = elev.shape
        n = sin_a.size
        n_rings = bound.shape[1]
        out_t = np.full(n, np.nan)
        out_d = np.full(n, np.nan)
        pj = (vx - x0) / dx
        pi = (vy - y0) / dy
        for a_idx in prange(n):
            qj = sin_a[a_idx] / dx
            qi = cos_a[a_idx] / dy
            far = bound[sector_of[a_idx]]
            best = -np.inf
            bestd = np.nan
            d = d_min
            fj = pj + qj * d
            fi = pi + qi * d
            j = int(math.floor(fj))
            i = int(math.floor(fi))
            step_j = 1 if qj > 0 else -1
            step_i = 1 if qi > 0 else -1
            while d < d_max:
                if j < 0 or i < 0 or j > w - 2 or i > h - 2:
                    break
                # no terrain ahead can rise above the current maximum: the elevation
                # tangent (H - vz) / d' - kappa d' of the highest terrain H ahead is at
                # most this for every d' in [d, d_max]
                rise = far[min(int(d / ring_m), n_rings - 1)] - vz
                if (rise / d if rise >= 0.0 else rise / d_max) - kappa * d <= best:
                    break
                # distance to the next grid line in j and in i
                if qj != 0.0:
                    dj = ((j + (1 if qj > 0 else 0)) - pj) / qj
                else:
                    dj = np.inf
                if qi != 0.0:
                    di = ((i + (1 if qi > 0 else 0)) - pi) / qi
                else:
                    di = np.inf
                d_next = min(dj, di, d_max)
                if d_next < d:
                    d_next = d
                pu = pj - j
                pv = pi - i
                if triangles and qj != qi:
                    dd = -(pu - pv) / (qj - qi)  # the diagonal u = v
                    if d < dd < d_next:
                        best, bestd = _piece(
                            elev, i, j, pu, qj, pv, qi, d, dd, vz, kappa, True, best, bestd
                        )
                        best, bestd = _piece(
                            elev, i, j, pu, qj, pv, qi, dd, d_next, vz, kappa, True, best, bestd
                        )
                    else:
                        best, bestd = _piece(
                            elev, i, j, pu, qj, pv, qi, d, d_next, vz, kappa, True, best, bestd
                        )
                else:
                    best, bestd = _piece(
                        elev, i, j, pu, qj, pv, qi, d, d_next, vz, kappa, triangles, best, bestd
                    )
                d = d_next
                if dj <= di:
                    j += step_j
                if di <= dj:
                    i += step_i
            if bestd == bestd:
                out_t[a_idx] = best
                out_d[a_idx] = bestd
        return out_t, out_d


def panorama(
    elevation,
    transform,
    viewpoint,
    n_azimuths=3600,
    max_distance=None,
    step=None,
    refraction=REFRACTION,
    earth_radius=EARTH_RADIUS_M,
    min_distance=None,
    interpolation="bilinear",
    relative_step=0.002,
    method="exact",
):
    """Horizon elevation angle for every azimuth by a height-field march (thesis 7.1.3).

    Parameters
    ----------
    elevation : (H, W) float array, metres, NaN for voids (see the module conventions)
    transform : ``(x0, dx, y0, dy)`` of the grid
    viewpoint : ``(x, y, z)`` of the eye in the grid's frame
    n_azimuths : number of bearings, uniformly over [0, 360)
    max_distance : farthest terrain considered (metres); default: the whole grid
    step : (``method="sampled"``) longest sampling step along a bearing (metres);
        default half the grid spacing. Near the eye the step is ``relative_step *
        distance`` (so the angular sampling error stays below ~0.1 degree even on
        45-degree slopes).
    refraction : refraction coefficient ``k`` of the curvature drop (default 0.13; 0 = none)
    earth_radius : the earth's radius of the curvature drop (m, default
        :data:`skyline.geoloc.camera.EARTH_RADIUS_M`)
    min_distance : nearest terrain considered; default ``step / 50`` (1/100 of the grid
        spacing)
    interpolation : ``"bilinear"`` (as :meth:`skyline.geoloc.dem.LocalDEM.elevation_at`) or
        ``"triangle"`` (exactly the surface of :func:`terrain_mesh`)
    method : ``"exact"`` walks the grid cells the bearing crosses (Amanatides-Woo);
        inside a cell the terrain along the bearing is a quadratic of the distance
        (bilinear; linear pieces for triangles) and so is the curvature drop, so the
        largest elevation angle of each cell is found in closed form -- no sampling
        error, one step per cell. ``"sampled"`` samples every ``step`` metres (finer
        near the eye, ``relative_step``), the straightforward march.

    Returns
    -------
    Panorama
    """
    if njit is None:  # pragma: no cover
        raise ImportError("skyline.geoloc.panorama.panorama needs numba")
    elevation, transform = _check_grid(elevation, transform)
    if interpolation not in ("bilinear", "triangle"):
        raise ValueError(f"interpolation must be 'bilinear' or 'triangle', got {interpolation!r}")
    vx, vy, vz = (float(v) for v in viewpoint)
    step = float(step) if step is not None else _default_step(transform)
    if step <= 0:
        raise ValueError(f"step must be positive, got {step}")
    if max_distance is None:
        max_distance = _default_max_distance(elevation, transform, (vx, vy))
    dists = _distances(step, float(max_distance), min_distance, relative_step)
    drops = dists**2 / (2.0 * earth_radius) * (1.0 - refraction)
    az = _azimuths(n_azimuths)
    rad = np.deg2rad(az)
    if method == "exact":
        kappa = (1.0 - refraction) / (2.0 * earth_radius)
        # where each bearing may stop: the highest terrain ahead of it, per sector of
        # bearings and ring of distances (a global maximum would march nearly every
        # bearing of an Alpine panorama out to the patch's edge)
        bound = _polar_bound(
            elevation,
            *transform,
            vx,
            vy,
            _BOUND_BLOCK,
            _BOUND_SECTORS,
            _BOUND_RING_M,
            int(max_distance / _BOUND_RING_M) + 1,
        )
        sector_of = np.floor(rad / (2.0 * math.pi / _BOUND_SECTORS)).astype(np.int64)
        t, d = _traverse(
            elevation,
            *transform,
            vx,
            vy,
            vz,
            np.sin(rad),
            np.cos(rad),
            float(dists[0]),
            float(max_distance),
            kappa,
            bound,
            sector_of % _BOUND_SECTORS,
            _BOUND_RING_M,
            interpolation == "triangle",
        )
    elif method == "sampled":
        finite = np.isfinite(elevation)
        hmax = float(elevation[finite].max()) if finite.any() else -np.inf
        t, d = _march(
            elevation,
            *transform,
            vx,
            vy,
            vz,
            np.sin(rad),
            np.cos(rad),
            dists,
            drops,
            hmax,
            interpolation == "triangle",
        )
    else:
        raise ValueError(f"method must be 'exact' or 'sampled', got {method!r}")
    return Panorama(az, np.rad2deg(np.arctan(t)), d, (vx, vy, vz), float(refraction))


# --------------------------------------------------------------------------- reference
def terrain_mesh(
    elevation,
    transform,
    viewpoint,
    max_distance=None,
    refraction=REFRACTION,
    earth_radius=EARTH_RADIUS_M,
):
    """The terrain as triangles, for the ray-casting reference (:func:`panorama_raycast`).

    Vertices are relative to the viewpoint (so the eye is the origin), lowered by the
    curvature drop of their horizontal distance (7.1.3). Each grid cell is split along its
    ``(i, j)-(i+1, j+1)`` diagonal; cells touching a void are left out.

    Parameters
    ----------
    elevation : array_like (H, W)
        Heights (m), NaN = void.
    transform : tuple of 4 float
        ``(x0, dx, y0, dy)`` of the grid (m, :func:`grid_of`).
    viewpoint : sequence of 3 float
        The eye's east, north, height (m).
    max_distance : float, optional
        Mesh only the grid's window of this radius (m) around the eye.
    refraction : float
        Refraction coefficient of the curvature drop.
    earth_radius : float
        Earth radius (m).

    Returns
    -------
    vertices : ndarray of float32 (n, 3)
    triangles : ndarray of int32 (m, 3)
    """
    elevation, (x0, dx, y0, dy) = _check_grid(elevation, transform)
    vx, vy, vz = (float(v) for v in viewpoint)
    h, w = elevation.shape
    i0, i1, j0, j1 = 0, h, 0, w
    if max_distance is not None:
        jc, ic = (vx - x0) / dx, (vy - y0) / dy
        rj, ri = max_distance / abs(dx) + 2, max_distance / abs(dy) + 2
        j0, j1 = max(0, int(jc - rj)), min(w, int(jc + rj) + 2)
        i0, i1 = max(0, int(ic - ri)), min(h, int(ic + ri) + 2)
    sub = elevation[i0:i1, j0:j1]
    hh, ww = sub.shape
    xs = x0 + dx * np.arange(j0, j1) - vx
    ys = y0 + dy * np.arange(i0, i1) - vy
    gx, gy = np.meshgrid(xs, ys)
    drop = (gx**2 + gy**2) / (2.0 * earth_radius) * (1.0 - refraction)
    verts = np.stack([gx, gy, sub - drop - vz], axis=-1).reshape(-1, 3)
    idx = np.arange(hh * ww).reshape(hh, ww)
    a, b = idx[:-1, :-1], idx[:-1, 1:]
    c, d = idx[1:, :-1], idx[1:, 1:]
    tris = np.concatenate(
        [np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)]
    )
    valid = np.isfinite(verts[:, 2])
    tris = tris[valid[tris].all(axis=1)]
    verts = np.where(valid[:, None], verts, 0.0)
    return verts.astype(np.float32), tris.astype(np.int32)


def _scene(vertices, triangles):
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(
        o3d.core.Tensor(np.ascontiguousarray(vertices, dtype=np.float32)),
        o3d.core.Tensor(np.ascontiguousarray(triangles, dtype=np.uint32)),
    )
    return scene


def _cast(scene, directions):
    """Ray parameter of the first hit for rays from the origin (inf where none)."""
    import open3d as o3d

    rays = np.zeros((directions.shape[0], 6), dtype=np.float32)
    rays[:, 3:] = directions
    return scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy().astype(np.float64)


def panorama_raycast(
    elevation,
    transform,
    viewpoint,
    n_azimuths=3600,
    max_distance=None,
    refraction=REFRACTION,
    earth_radius=EARTH_RADIUS_M,
    tolerance_deg=1e-4,
    scene=None,
):
    """Reference horizon profile by ray casting against the terrain mesh (open3d).

    For every bearing, rays from the eye at elevation angles in [-89.9, 89.9] degrees are
    bisected: a ray that hits the terrain within ``max_distance`` horizontally is below
    the horizon, one that does not is above it. The horizon distance is that of the last
    hit. The reference that :func:`panorama` is tested against.

    Parameters
    ----------
    elevation, transform, viewpoint, n_azimuths, max_distance, refraction, earth_radius
        As :func:`panorama`.
    tolerance_deg : float
        The bisection stops below this elevation interval (degrees).
    scene : open3d.t.geometry.RaycastingScene, optional
        A prebuilt scene of :func:`terrain_mesh` (to reuse the mesh).

    Returns
    -------
    Panorama
        As :func:`panorama`.
    """
    elevation, transform = _check_grid(elevation, transform)
    vx, vy, vz = (float(v) for v in viewpoint)
    if max_distance is None:
        max_distance = _default_max_distance(elevation, transform, (vx, vy))
    if scene is None:
        verts, tris = terrain_mesh(
            elevation, transform, (vx, vy, vz), max_distance, refraction, earth_radius
        )
        scene = _scene(verts, tris)
    az = _azimuths(n_azimuths)
    rad = np.deg2rad(az)
    s, c = np.sin(rad), np.cos(rad)

    def hit_distance(e_deg):
        e = np.deg2rad(e_deg)
        dirs = np.stack([s * np.cos(e), c * np.cos(e), np.sin(e)], axis=1).astype(np.float32)
        d = _cast(scene, dirs) * np.cos(e)
        return np.where(d <= max_distance, d, np.inf)

    lo = np.full(az.size, -89.9)
    hi = np.full(az.size, 89.9)
    ok = np.isfinite(hit_distance(lo))
    while np.max(hi - lo) > tolerance_deg:
        mid = 0.5 * (lo + hi)
        hit = np.isfinite(hit_distance(mid))
        lo = np.where(hit, mid, lo)
        hi = np.where(hit, hi, mid)
    dist = hit_distance(lo)
    elev = np.where(ok, 0.5 * (lo + hi), np.nan)
    dist = np.where(ok & np.isfinite(dist), dist, np.nan)
    return Panorama(az, elev, dist, (vx, vy, vz), float(refraction))


def horizon_elevation(pano, azimuth_deg):
    """Horizon elevation at arbitrary azimuths, linear between the profile's samples.

    Parameters
    ----------
    pano : Panorama
    azimuth_deg : array_like
        Azimuths (degrees clockwise from north); they wrap modulo 360.

    Returns
    -------
    ndarray of float64
        Elevation angles (degrees), of the shape of ``azimuth_deg``; NaN where the profile
        has no terrain.
    """
    az = np.mod(np.asarray(azimuth_deg, dtype=np.float64), 360.0)
    n = pano.azimuth_deg.size
    f = az / (360.0 / n)
    i0 = np.floor(f).astype(np.int64) % n
    i1 = (i0 + 1) % n
    u = f - np.floor(f)
    e = pano.elevation_deg
    return e[i0] * (1.0 - u) + e[i1] * u


def prepared_dem(dems):
    """One void-free DEM from the tiles covering a view (thesis 7.2.1: a mountain may span
    several DEM slices): :func:`skyline.geoloc.dem.stitch` then
    :func:`skyline.geoloc.dem.fill_voids`.

    Parameters
    ----------
    dems : iterable of skyline.geoloc.dem.DEM

    Returns
    -------
    skyline.geoloc.dem.DEM
    """
    dems = list(dems)
    d = stitch(dems) if len(dems) > 1 else dems[0]
    if d.has_voids:
        d = DEM(fill_voids(d.elevation), d.x0, d.y0, d.dx, d.dy, d.crs, d.source)
    return d


def native_patch(dem: DEM, lat, lon, radius_m):
    """The DEM's own grid around ``(lat, lon)`` as ``(elevation, transform)`` in an
    equirectangular metre frame (camera at the origin), without resampling.

    ``east = N cos(lat0) (lon - lon0)``, ``north = M (lat - lat0)`` (``M``, ``N`` the
    WGS84 radii of curvature at the camera) is an affine map of longitude and latitude,
    so a geographic grid stays a regular grid in it: only the window of half-width
    ``radius_m`` is cut out (a view, no copy). It is exact at the camera but bends
    bearings far from it (0.10 degree at 20 km, 0.42 degree at 80 km on diagonals at
    46.9 N): use it for speed on short reaches only; :func:`camera_panorama`'s default
    (``resample=True``, the tangent-plane frame of :mod:`skyline.geoloc.dem`) has true
    bearings. Projected DEMs (``crs == "projected"``) are cut the same way, with ``lat``
    / ``lon`` their northing / easting. Returns ``None`` when the window misses the DEM.

    Parameters
    ----------
    dem : skyline.geoloc.dem.DEM
    lat, lon : float
        The camera (degrees; northing / easting of a projected DEM).
    radius_m : float
        Half-width of the window (m).

    Returns
    -------
    (elevation, transform) or None
        The window (a view of ``dem.elevation``) and its ``(x0, dx, y0, dy)`` in metres.
    """
    if dem.crs == "EPSG:4326":
        sy, sx = degree_lengths(lat)
        x0, y0 = (dem.x0 - lon) * sx, (dem.y0 - lat) * sy
        dx, dy = dem.dx * sx, dem.dy * sy
    else:
        x0, y0, dx, dy = dem.x0 - lon, dem.y0 - lat, dem.dx, dem.dy
    h, w = dem.shape
    jc, ic = -x0 / dx, -y0 / dy
    rj, ri = radius_m / abs(dx) + 1, radius_m / abs(dy) + 1
    j0, j1 = max(0, int(np.floor(jc - rj))), min(w, int(np.ceil(jc + rj)) + 1)
    i0, i1 = max(0, int(np.floor(ic - ri))), min(h, int(np.ceil(ic + ri)) + 1)
    if j1 - j0 < 2 or i1 - i0 < 2:
        return None
    return dem.elevation[i0:i1, j0:j1], (x0 + j0 * dx, dx, y0 + i0 * dy, dy)


def camera_panorama(
    dem: DEM,
    lat,
    lon,
    alt_m,
    radius_m=40_000.0,
    n_azimuths=7200,
    refraction=REFRACTION,
    spacing_m=None,
    interpolation="bilinear",
    max_distance_m=None,
    resample=True,
    method="exact",
    min_distance_m=None,
):
    """Panoramic horizon profile seen from a GPS position (thesis 7.1.3).

    The restricted DEM patch ``P`` of 7.1.3 -- half-width ``radius_m`` around the camera
    in the tangent-plane frame of :mod:`skyline.geoloc.dem` (camera at the origin, true
    bearings) -- is marched (:func:`skyline.geoloc.panorama.panorama`) from height ``alt_m``
    (same datum as the DEM) from ``min_distance_m`` (default: from the eye; ~300 m
    ignores the one or two 90 m cells around a camera on a slope, which a coarse DEM
    puts too high and which then hide the view) up to ``max_distance_m`` (default: the
    patch's corners). Earth curvature and refraction: terrain at distance ``d`` drops
    by ``(1 - k) d^2 / (2 R)`` (:func:`skyline.geoloc.camera.curvature_drop`, ``k =
    refraction``, default 0.13). ``dem`` must be stitched and void-filled as needed
    (:func:`skyline.geoloc.dem.load_tiles`); NaN cells are no terrain. With ``resample``
    (default) the patch is :func:`skyline.geoloc.dem.local_dem` resampled at ``spacing_m`` --
    the surface the geoloc photos were rendered from, which matters next to a camera
    standing 1.7 m above it; otherwise the DEM's own grid (:func:`native_patch`:
    faster, but its bearings bend far from the camera). For a projected DEM pass the
    camera's northing / easting as ``lat`` / ``lon``.

    Parameters
    ----------
    dem : skyline.geoloc.dem.DEM
    lat, lon : float
        The camera (degrees).
    alt_m : float
        Its height (m, the DEM's datum).
    radius_m : float
        Half-width of the patch (m).
    n_azimuths : int
        Profile samples over the circle.
    refraction : float
        Refraction coefficient.
    spacing_m : float, optional
        Cell size of the resampled patch (m).
    interpolation : {"bilinear", "triangle"}
        The terrain surface between grid nodes.
    max_distance_m, min_distance_m : float, optional
        Farthest and nearest terrain marched (m).
    resample : bool
        Resample onto the tangent-plane grid (true bearings), else :func:`native_patch`.
    method : str
        The :func:`skyline.geoloc.panorama.panorama` engine.

    Returns
    -------
    skyline.geoloc.panorama.Panorama
    """
    patch = None if resample else native_patch(dem, lat, lon, radius_m)
    if patch is None:
        ldem = local_dem(dem, lat, lon, radius_m=radius_m, spacing_m=spacing_m, fill=False)
        patch = grid_of(ldem)
    elevation, transform = patch
    return panorama(
        elevation,
        transform,
        (0.0, 0.0, float(alt_m)),
        n_azimuths=n_azimuths,
        max_distance=max_distance_m,
        refraction=refraction,
        interpolation=interpolation,
        method=method,
        min_distance=min_distance_m,
    )


def camera_height(dem: DEM, lat, lon, eye_height_m=EYE_HEIGHT_M):
    """Camera height above the DEM datum: the DEM's height at the GPS position plus the eye
    height (CH1 and most phone photos give no usable altitude).

    Parameters
    ----------
    dem : skyline.geoloc.dem.DEM
    lat, lon : float
        The GPS position (degrees).
    eye_height_m : float
        Above the ground (m, default :data:`skyline.geoloc.camera.EYE_HEIGHT_M`).

    Returns
    -------
    float
        Metres.
    """
    return ground_height(dem, lat, lon) + float(eye_height_m)


def photo_panorama(row, dem: DEM, refraction=REFRACTION, **kwargs):
    """:func:`camera_panorama` at a manifest row's GPS position.

    The row's own ``refraction`` (synthetic scenes record the one they were rendered with)
    wins over ``refraction`` when it is finite.

    Parameters
    ----------
    row : namedtuple
        A manifest row with ``lat``, ``lon``, ``alt_m`` (and optionally ``refraction``).
    dem : skyline.geoloc.dem.DEM
    refraction : float
    **kwargs
        :func:`camera_panorama` keywords.

    Returns
    -------
    skyline.geoloc.panorama.Panorama
    """
    own = getattr(row, "refraction", None)
    if own is not None and np.isfinite(own):
        refraction = own
    return camera_panorama(dem, row.lat, row.lon, row.alt_m, refraction=float(refraction), **kwargs)
