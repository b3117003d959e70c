"""Pinhole camera: pose, rotations, projection and earth curvature.

Used by the synthetic scene renderer (:mod:`skyline.synth`) and by geo-localization
(thesis ch. 7: the rendered skyline ``r = f(P, K, X)`` of a DEM patch ``P`` through the
intrinsics ``K`` at orientation ``X = [yaw, pitch, roll]``, section 7.1.3).

Conventions (binding for every module that uses cameras)
--------------------------------------------------------
World frame
    Local east-north-up (ENU), metres: ``x`` east, ``y`` north, ``z`` up (height above
    the DEM datum, i.e. above sea level for SRTM). The camera centre is
    ``(camera.x, camera.y, camera.z)``.
Orientation (degrees)
    ``yaw_deg``   azimuth of the optical axis, clockwise from north (0 = north,
                  90 = east).
    ``pitch_deg`` elevation of the optical axis above the horizontal (up positive).
    ``roll_deg``  rotation about the optical axis; positive = the camera turns
                  clockwise as seen from behind it (its right side goes down), so the
                  scene appears rotated counter-clockwise in the image.
    The rotation is applied as yaw, then pitch, then roll (intrinsic z-x'-y'').
Camera frame
    OpenCV style: ``X`` right, ``Y`` down, ``Z`` forward (the optical axis).
    :func:`rotation_matrix` returns ``R`` whose columns are the camera's right, down
    and forward axes written in world (ENU) coordinates, so
    ``p_world = C + R @ p_cam`` and ``p_cam = R.T @ (p_world - C)``.
Image
    ``(row, col)`` with row 0 at the top; pixel ``(i, j)`` covers ``[i-0.5, i+0.5] x
    [j-0.5, j+0.5]``, its centre has integer coordinates. The principal point is the
    image centre ``cx = (width-1)/2``, ``cy = (height-1)/2``; square pixels; the focal
    length in pixels follows from the horizontal field of view:
    ``f = (width/2) / tan(fov_deg/2)``. A point in the camera frame projects to
    ``col = cx + f X/Z``, ``row = cy + f Y/Z``.
Earth curvature and refraction (one model everywhere)
    Terrain at horizontal distance ``d`` appears lower by
    ``curvature_drop(d, refraction) = (1 - k) d^2 / (2 R)`` with ``R = 6371 km`` and
    refraction coefficient ``k``: the light ray bends down with radius ``R / k``, which is
    the same as a straight ray over an earth of radius ``R / (1 - k)``. The default is
    :data:`REFRACTION` ``= 0.13``, the standard terrestrial coefficient (Gauss's value,
    used by surveyors; 0 = geometric curvature only). At 50 km this lowers terrain by
    ``0.87 * 50000^2 / (2 * 6371000) = 170.7 m``, i.e. 0.196 degree.
Camera height
    A photo's camera stands :data:`EYE_HEIGHT_M` (1.7 m, a standing person's eyes, as in
    the synthetic geoloc scenes) above the DEM at its GPS position unless told otherwise.
Focal length
    :func:`fov_from_focal` turns a focal length in pixels into the horizontal field of
    view (CH1 gives focal lengths).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from skyline.geoloc.constants import EYE_HEIGHT_M

__all__ = [
    "EARTH_RADIUS_M",
    "Camera",
    "rotation_matrix",
    "project_points",
    "pixel_rays",
    "ray_angles",
    "curvature_drop",
    "fov_from_focal",
    "REFRACTION",
    "EYE_HEIGHT_M",
]

EARTH_RADIUS_M = 6_371_000.0
#: Standard terrestrial refraction coefficient, the one default of every renderer.
REFRACTION = 0.13

#: The orientation angles of a camera pose, in the order of an orientation vector (7.1.3).
ANGLES = ("yaw", "pitch", "roll")


@dataclass(frozen=True)
class Camera:
    """A pinhole camera (conventions in the module docstring).

    ``height`` / ``width`` in pixels, ``fov_deg`` the horizontal field of view,
    ``yaw_deg`` / ``pitch_deg`` / ``roll_deg`` the orientation, ``x`` / ``y`` / ``z``
    the position in metres in a local ENU frame.
    """

    height: int
    width: int
    fov_deg: float
    yaw_deg: float = 0.0
    pitch_deg: float = 0.0
    roll_deg: float = 0.0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0

    def __post_init__(self):
        if int(self.height) < 1 or int(self.width) < 1:
            raise ValueError(f"camera size must be positive, got {self.height}x{self.width}")
        if not 0.0 < float(self.fov_deg) < 180.0:
            raise ValueError(f"fov_deg must be in (0, 180), got {self.fov_deg}")

    @property
    def focal_px(self) -> float:
        """Focal length in pixels, ``(width/2) / tan(fov/2)``."""
        return 0.5 * self.width / np.tan(np.radians(self.fov_deg) / 2.0)

    @property
    def principal_point(self):
        """``(cx, cy)`` = the image centre in pixel coordinates."""
        return (self.width - 1) / 2.0, (self.height - 1) / 2.0

    @property
    def K(self) -> np.ndarray:
        """The 3x3 intrinsic matrix."""
        f = self.focal_px
        cx, cy = self.principal_point
        return np.array([[f, 0.0, cx], [0.0, f, cy], [0.0, 0.0, 1.0]])

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z], dtype=np.float64)

    @property
    def vfov_deg(self) -> float:
        """Vertical field of view in degrees."""
        return float(np.degrees(2.0 * np.arctan(0.5 * self.height / self.focal_px)))

    @property
    def R(self) -> np.ndarray:
        """:func:`rotation_matrix` of this camera (camera -> world)."""
        return rotation_matrix(self.yaw_deg, self.pitch_deg, self.roll_deg)

    def with_pose(self, **changes) -> Camera:
        """A copy of the camera with some fields changed (``cam.with_pose(yaw_deg=10)``).

        Parameters
        ----------
        **changes
            Field name -> new value (``yaw_deg``, ``pitch_deg``, ``roll_deg`` in degrees,
            ``position`` ENU metres, ...).

        Returns
        -------
        Camera
            The new camera; this one is unchanged (frozen).
        """
        return replace(self, **changes)


def rotation_matrix(yaw_deg, pitch_deg, roll_deg) -> np.ndarray:
    """Camera-to-world rotation ``R`` of an orientation (thesis 7.1.3's ``X = [yaw, pitch, roll]``).

    ``forward = (sin y cos p, cos y cos p, sin p)``; with zero roll ``right`` is
    horizontal, ``(cos y, -sin y, 0)``; roll turns right/up about forward (module
    docstring).

    Parameters
    ----------
    yaw_deg, pitch_deg, roll_deg : float
        Yaw clockwise from north, pitch up from the horizontal, roll (degrees).

    Returns
    -------
    ndarray of float64 (3, 3)
        Columns: the camera's right, down and forward axes in ENU.
    """
    y, p, r = np.radians([yaw_deg, pitch_deg, roll_deg])
    fwd = np.array([np.sin(y) * np.cos(p), np.cos(y) * np.cos(p), np.sin(p)])
    right0 = np.array([np.cos(y), -np.sin(y), 0.0])
    up0 = np.cross(right0, fwd)
    right = np.cos(r) * right0 - np.sin(r) * up0
    up = np.sin(r) * right0 + np.cos(r) * up0
    return np.stack([right, -up, fwd], axis=1)


def project_points(camera: Camera, points):
    """Project world points into the image (the pinhole model of eq. 7.2).

    Points are not clipped to the image. Earth curvature is not applied here: lower far
    points by :func:`curvature_drop` first when needed.

    Parameters
    ----------
    camera : Camera
    points : array_like (N, 3)
        World points, ENU metres.

    Returns
    -------
    cols, rows, depth : ndarray of float64 (N,)
        Pixel coordinates and the coordinate along the optical axis (metres); ``cols`` /
        ``rows`` are NaN for points with ``depth <= 0`` (behind the camera).
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    pc = (pts - camera.position) @ camera.R  # (R.T @ v) for each row v
    depth = pc[:, 2]
    f = camera.focal_px
    cx, cy = camera.principal_point
    with np.errstate(divide="ignore", invalid="ignore"):
        cols = np.where(depth > 0, cx + f * pc[:, 0] / depth, np.nan)
        rows = np.where(depth > 0, cy + f * pc[:, 1] / depth, np.nan)
    return cols, rows, depth


def pixel_rays(camera: Camera, rows=None, cols=None) -> np.ndarray:
    """Unit ray directions (ENU) through pixels of the camera.

    Parameters
    ----------
    camera : Camera
    rows, cols : array_like, optional
        Broadcastable pixel coordinates (may be fractional); default every pixel centre.

    Returns
    -------
    ndarray of float64
        ``(H, W, 3)`` by default, else ``broadcast(rows, cols).shape + (3,)``: unit vectors.
    """
    if rows is None and cols is None:
        rows, cols = np.meshgrid(
            np.arange(camera.height, dtype=np.float64),
            np.arange(camera.width, dtype=np.float64),
            indexing="ij",
        )
    rows, cols = np.broadcast_arrays(np.asarray(rows, np.float64), np.asarray(cols, np.float64))
    f = camera.focal_px
    cx, cy = camera.principal_point
    d_cam = np.stack([(cols - cx) / f, (rows - cy) / f, np.ones_like(cols)], axis=-1)
    d = d_cam @ camera.R.T
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def ray_angles(rays):
    """Azimuth (clockwise from north) and elevation of unit rays.

    Parameters
    ----------
    rays : array_like (..., 3)
        Unit ENU directions.

    Returns
    -------
    azimuth, elevation : ndarray of float64 (...)
        Radians; azimuth in ``(-pi, pi]``, elevation in ``[-pi/2, pi/2]``.
    """
    rays = np.asarray(rays, dtype=np.float64)
    az = np.arctan2(rays[..., 0], rays[..., 1])
    el = np.arcsin(np.clip(rays[..., 2], -1.0, 1.0))
    return az, el


def curvature_drop(distance_m, refraction=REFRACTION):
    """Apparent drop of terrain due to the earth's curvature, reduced by refraction (7.1.3).

    ``(1 - k) d^2 / (2 R)`` with ``R`` :data:`EARTH_RADIUS_M`; 0.13 is the standard
    terrestrial refraction coefficient.

    Parameters
    ----------
    distance_m : array_like
        Horizontal distance from the camera (m).
    refraction : float
        The refraction coefficient ``k`` (0: geometric curvature only).

    Returns
    -------
    ndarray of float64
        The drop (m), of the shape of ``distance_m``.
    """
    d = np.asarray(distance_m, dtype=np.float64)
    return (1.0 - float(refraction)) * d * d / (2.0 * EARTH_RADIUS_M)


def fov_from_focal(focal_px, width):
    """Horizontal field of view of a pinhole camera: ``2 atan(width / (2 f))``, the inverse
    of :attr:`Camera.focal_px`.

    Parameters
    ----------
    focal_px : float
        Focal length in pixels (> 0).
    width : int
        Image width in pixels.

    Returns
    -------
    float
        The field of view in degrees.

    Raises
    ------
    ValueError
        When ``focal_px`` is not positive.
    """
    f = float(focal_px)
    if not f > 0:
        raise ValueError(f"focal length must be positive, got {focal_px}")
    return float(np.degrees(2.0 * np.arctan(0.5 * float(width) / f)))


def angle_errors(estimate, truth):
    """Absolute yaw, pitch, roll errors, wrapped to [0, 180] degrees (Table 7.2).

    Parameters
    ----------
    estimate, truth : array_like (..., 3)
        Orientations (degrees).

    Returns
    -------
    ndarray of float64 (..., 3)
    """
    d = np.asarray(estimate, dtype=np.float64) - np.asarray(truth, dtype=np.float64)
    d = (d + 180.0) % 360.0 - 180.0
    return np.abs(d)
