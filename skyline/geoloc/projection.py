"""The rendered skyline of an orientation, from the panoramic profile (thesis eq. 7.2).

The thesis renders ``r = Proj(P, K, X)``: the skyline of the DEM patch ``P`` seen
through the intrinsics ``K`` at orientation ``X = [yaw, pitch, roll]`` (section 7.1.3).
Because the terrain horizon seen from a fixed camera position does not depend on the
orientation, ``P`` enters only through its panoramic profile
(:class:`skyline.geoloc.panorama.Panorama`, computed once per position), and each orientation only
*projects* that profile:

1. every profile sample (azimuth ``a``, horizon elevation ``e``) is the world direction
   ``(sin a cos e, cos a cos e, sin e)`` (ENU);
2. it is rotated into the camera frame with :func:`skyline.geoloc.camera.rotation_matrix` and
   projected with the pinhole model of :mod:`skyline.geoloc.camera` (same conventions);
3. the projected polyline is rasterized onto the image columns, keeping in each column
   the topmost (smallest) row -- the sky lies above the skyline, so where the curve
   folds over (large roll, steep profile steps) the highest terrain wins.

Rows are fractional (sub-pixel), NaN in columns the profile does not reach (behind the
camera, or no terrain along those bearings). Rows outside ``[0, height-1]`` are kept
(the skyline is above or below the image there).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from skyline.geoloc.camera import Camera

__all__ = [
    "profile_directions",
    "rotation_matrices",
    "skyline_rows",
    "camera_skyline_rows",
    "pixel_rows",
    "ProfileProjector",
]


def profile_directions(pano):
    """Unit ENU directions of the horizon points of a panorama (the points eq. 7.2 projects).

    Parameters
    ----------
    pano : skyline.geoloc.panorama.Panorama

    Returns
    -------
    ndarray of float64 (n, 3)
        One direction per azimuth sample; NaN where the profile has no terrain.
    """
    a = np.deg2rad(pano.azimuth_deg)
    e = np.deg2rad(pano.elevation_deg)
    return np.stack([np.sin(a) * np.cos(e), np.cos(a) * np.cos(e), np.sin(e)], axis=1)


def rotation_matrices(orientations):
    """Camera-to-world rotations of many orientations.

    Vectorized form of :func:`skyline.geoloc.camera.rotation_matrix` (the tests check they
    agree).

    Parameters
    ----------
    orientations : array_like (P, 3) or (3,)
        Yaw, pitch, roll in degrees.

    Returns
    -------
    ndarray of float64 (P, 3, 3)
    """
    o = np.radians(np.atleast_2d(np.asarray(orientations, dtype=np.float64)))
    y, p, r = o[:, 0], o[:, 1], o[:, 2]
    fwd = np.stack([np.sin(y) * np.cos(p), np.cos(y) * np.cos(p), np.sin(p)], axis=1)
    right0 = np.stack([np.cos(y), -np.sin(y), np.zeros_like(y)], axis=1)
    up0 = np.cross(right0, fwd)
    right = np.cos(r)[:, None] * right0 - np.sin(r)[:, None] * up0
    up = np.sin(r)[:, None] * right0 + np.cos(r)[:, None] * up0
    return np.stack([right, -up, fwd], axis=2)


@njit(cache=True, nogil=True, parallel=True)  # the orientations on every core
def _rasterize(dirs, valid, rots, k_first, k_count, width, fs, cx, cy, out):
    n = dirs.shape[0]
    for p in prange(rots.shape[0]):
        r = rots[p]
        f = fs[p]
        prev_ok = False
        pc = 0.0
        pr = 0.0
        for kk in range(k_first[p], k_first[p] + k_count[p]):  # the profile is closed
            k = kk % n
            ok = False
            c = 0.0
            rw = 0.0
            if valid[k]:
                dx, dy, dz = dirs[k, 0], dirs[k, 1], dirs[k, 2]
                zc = r[0, 2] * dx + r[1, 2] * dy + r[2, 2] * dz
                if zc > 1e-6:
                    xc = r[0, 0] * dx + r[1, 0] * dy + r[2, 0] * dz
                    yc = r[0, 1] * dx + r[1, 1] * dy + r[2, 1] * dz
                    c = cx + f * xc / zc
                    rw = cy + f * yc / zc
                    ok = -4.0 * width < c < 5.0 * width
            if ok and prev_ok:
                c0, r0, c1, r1 = pc, pr, c, rw
                if c0 > c1:
                    c0, r0, c1, r1 = c1, r1, c0, r0
                j0 = max(int(np.ceil(c0)), 0)
                j1 = min(int(np.floor(c1)), width - 1)
                if c1 > c0:
                    slope = (r1 - r0) / (c1 - c0)
                else:
                    slope = 0.0
                for j in range(j0, j1 + 1):
                    row = r0 + slope * (j - c0)
                    if c1 == c0:
                        row = min(r0, r1)
                    cur = out[p, j]
                    if cur != cur or row < cur:
                        out[p, j] = row
            prev_ok = ok
            pc = c
            pr = rw


def _border_directions(height, width, f, cx, cy, samples=12):
    """Camera-frame directions ``(K, 3)`` of ``samples`` points along each image side."""
    t = np.linspace(0.0, 1.0, samples)
    xs = np.concatenate(
        [t * (width - 1), np.full(samples, width - 1.0), t[::-1] * (width - 1), np.zeros(samples)]
    )
    ys = np.concatenate(
        [
            np.zeros(samples),
            t * (height - 1),
            np.full(samples, height - 1.0),
            t[::-1] * (height - 1),
        ]
    )
    return np.stack([(xs - cx) / f, (ys - cy) / f, np.ones_like(xs)], axis=1)


def _azimuth_spans(rots, n, height, width, f, cx, cy, samples=12, margin_deg=1.0):
    """Profile index ranges ``(first, count)`` per orientation covering every azimuth
    the image sees (the extremes lie on the image border; a margin of 1 degree and one
    sample either side keep the segments that cross the image edges). The whole profile
    when the view contains a pole. A span only bounds the work of :func:`_rasterize`:
    any span covering the view draws the same skyline."""
    d_cam = _border_directions(height, width, f, cx, cy, samples)
    return _spans_kernel(np.ascontiguousarray(rots), d_cam, int(n), float(margin_deg))


@njit(cache=True, nogil=True)
def _spans_kernel(rots, d_cam, n, margin_deg):
    # compiled: in the refinement's pattern search it ran once per batch of 27 points,
    # a third of each batch's time as NumPy temporaries
    n_p, n_k = rots.shape[0], d_cam.shape[0]
    first = np.empty(n_p, np.int64)
    count = np.empty(n_p, np.int64)
    step = 360.0 / n
    for p in range(n_p):
        r = rots[p]
        yaw = math.degrees(math.atan2(r[0, 2], r[1, 2]))
        lo = np.inf
        hi = -np.inf
        horiz = np.inf
        for k in range(n_k):
            ex = r[0, 0] * d_cam[k, 0] + r[0, 1] * d_cam[k, 1] + r[0, 2] * d_cam[k, 2]
            ny = r[1, 0] * d_cam[k, 0] + r[1, 1] * d_cam[k, 1] + r[1, 2] * d_cam[k, 2]
            rel = (math.degrees(math.atan2(ex, ny)) - yaw + 180.0) % 360.0 - 180.0
            lo = min(lo, rel)
            hi = max(hi, rel)
            horiz = min(horiz, math.hypot(ex, ny))
        lo -= margin_deg
        hi += margin_deg
        if hi - lo >= 300.0 or horiz < 1e-3 or abs(r[2, 2]) > 0.999:
            first[p] = 0
            count[p] = n + 1
        else:
            first[p] = (int(math.floor((yaw + lo) / step)) - 1) % n
            count[p] = min(int(math.ceil((hi - lo) / step)) + 3, n + 1)
    return first, count


def skyline_rows(pano, orientations, height, width, fov_deg, directions=None):
    """Rendered skyline rows for one or many orientations (thesis eq. 7.2).

    Parameters
    ----------
    pano : :class:`skyline.geoloc.panorama.Panorama` from the camera position
    orientations : ``(3,)`` or ``(P, 3)`` yaw, pitch, roll in degrees
        (:mod:`skyline.geoloc.camera` conventions)
    height, width, fov_deg : the intrinsics (horizontal field of view)
    directions : optional precomputed :func:`profile_directions` (speed)

    Returns
    -------
    rows : float32 ``(W,)`` for one orientation or ``(P, W)`` for many; NaN where the
        profile does not reach a column.
    """
    o = np.asarray(orientations, dtype=np.float64)
    single = o.ndim == 1
    cam = Camera(height=int(height), width=int(width), fov_deg=float(fov_deg))
    f = cam.focal_px
    cx, cy = cam.principal_point
    dirs = profile_directions(pano) if directions is None else directions
    valid = np.isfinite(dirs).all(axis=1)
    dirs = np.where(valid[:, None], dirs, 0.0)
    rots = rotation_matrices(o)
    k_first, k_count = _azimuth_spans(rots, dirs.shape[0], int(height), int(width), f, cx, cy)
    out = np.full((rots.shape[0], int(width)), np.nan)
    _rasterize(
        np.ascontiguousarray(dirs),
        valid,
        np.ascontiguousarray(rots),
        k_first,
        k_count,
        int(width),
        np.full(rots.shape[0], float(f)),
        float(cx),
        float(cy),
        out,
    )
    out = out.astype(np.float32)
    return out[0] if single else out


def camera_skyline_rows(pano, camera):
    """:func:`skyline_rows` for a camera: its orientation and intrinsics.

    Parameters
    ----------
    pano : skyline.geoloc.panorama.Panorama
        The panorama computed from the camera's position.
    camera : skyline.geoloc.camera.Camera

    Returns
    -------
    ndarray of float32 (W,)
        The rendered skyline row per column (NaN where no terrain).
    """
    return skyline_rows(
        pano,
        (camera.yaw_deg, camera.pitch_deg, camera.roll_deg),
        camera.height,
        camera.width,
        camera.fov_deg,
    )


def pixel_rows(rows, height):
    """The skyline as image pixels: per column the first row whose pixel centre lies on or
    below the continuous skyline row (``ceil(rows)``).

    That is the first terrain row of the rendered sky mask, the convention of the ground
    truth ``gt_rows`` (eq. 7.3 compares like with like).

    Parameters
    ----------
    rows : array_like (W,)
        Continuous skyline rows (NaN = none).
    height : int
        Image height.

    Returns
    -------
    ndarray of float32 (W,)
        NaN where the column shows no sky-to-terrain boundary (skyline above the image or
        below it).
    """
    r = np.ceil(np.asarray(rows, dtype=np.float64) - 1e-9)
    ok = np.isfinite(r) & (r >= 1) & (r <= int(height) - 1)
    return np.where(ok, r, np.nan).astype(np.float32)


@njit(cache=True, nogil=True, inline="always")
def _sample(score, r, j):
    h = score.shape[0]
    if r < 0.0 or r > h - 1:
        return 0.0
    i0 = int(r)
    if i0 > h - 2:
        i0 = h - 2
    u = r - i0
    return score[i0, j] * (1.0 - u) + score[i0 + 1, j] * u


@njit(cache=True, nogil=True)
def _score_rows(rows, score, out, below):
    """Eq. 7.1 per orientation (see :func:`skyline.geoloc.fitness.skyline_fitness`); with
    ``below > 0`` the score ``below`` rows under the skyline is subtracted."""
    h, w = score.shape
    for p in range(rows.shape[0]):
        total = 0.0
        n = 0
        for j in range(w):
            r = rows[p, j]
            if r != r:
                continue
            n += 1
            if r < 0.0 or r > h - 1:
                continue
            total += _sample(score, r, j)
            if below > 0.0:
                total -= _sample(score, r + below, j)
        out[p] = total / n if n > 0 else 0.0


class ProfileProjector:
    """:func:`skyline_rows` (and the eq. 7.1 score along them) for many orientations of
    one camera, with the profile's directions and the intrinsics prepared once.

    ``rows(orientations) -> (P, W) float64``; ``fitness(orientations, score) -> (P,)``
    equals :func:`skyline.geoloc.fitness.skyline_fitness` of those rows (compiled, no
    temporaries).
    """

    def __init__(self, pano, height, width, fov_deg):
        cam = Camera(height=int(height), width=int(width), fov_deg=float(fov_deg))
        self.height, self.width = int(height), int(width)
        self.f = float(cam.focal_px)
        self.cx, self.cy = (float(v) for v in cam.principal_point)
        dirs = profile_directions(pano)
        self.valid = np.isfinite(dirs).all(axis=1)
        self.dirs = np.ascontiguousarray(np.where(self.valid[:, None], dirs, 0.0))

    def rows(self, orientations, focal_scale=None):
        """The rendered skylines of many orientations (eq. 7.2), the panorama's directions
        projected and rasterized per column.

        Parameters
        ----------
        orientations : array_like (P, 3) or (3,)
            Yaw, pitch, roll in degrees.
        focal_scale : float or array_like (P,), optional
            Each candidate's focal length as a multiple of the projector's (a camera whose
            focal length is only roughly known, :func:`skyline.geoloc.orient.refine_orientation`
            ``focal_bounds``); default 1.

        Returns
        -------
        ndarray of float64 (P, W)
            The continuous skyline row per column; NaN where no terrain projects into the
            column (rows outside the image are kept).
        """
        rots = np.ascontiguousarray(rotation_matrices(orientations))
        fs = np.broadcast_to(
            self.f * (1.0 if focal_scale is None else np.asarray(focal_scale, np.float64)),
            (rots.shape[0],),
        ).astype(np.float64)
        # the shortest focal length sees the widest span of azimuths: one span for all
        k_first, k_count = _azimuth_spans(
            rots, self.dirs.shape[0], self.height, self.width, float(fs.min()), self.cx, self.cy
        )
        out = np.full((rots.shape[0], self.width), np.nan)
        _rasterize(
            self.dirs,
            self.valid,
            rots,
            k_first,
            k_count,
            self.width,
            np.ascontiguousarray(fs),
            self.cx,
            self.cy,
            out,
        )
        return out

    def fitness(self, orientations, score, below_px=0.0):
        """The fitness of many orientations: eq. 7.1 on ``score`` along their rendered skylines
        (:meth:`rows`), or our contrast variant.

        Parameters
        ----------
        orientations : array_like (P, 3) or (3,)
            Yaw, pitch, roll in degrees.
        score : ndarray of float64 (H, W)
            The DCSI, contiguous.
        below_px : float
            0: eq. 7.1; > 0: the score on the skyline minus the score that many rows below it
            (:func:`skyline.geoloc.fitness.orientation_fitness` ``"contrast"``).

        Returns
        -------
        ndarray of float64 (P,)
        """
        rows = self.rows(orientations)
        out = np.empty(rows.shape[0])
        _score_rows(rows, score, out, float(below_px))
        return out
