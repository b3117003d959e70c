"""CH1 data sets in their native layout (Baatz et al., ECCV 2012; thesis 4.1, 6.2, 7.2).

Per photo, in one folder::

    NAME.png          the photo
    NAME-mask.png     its segmentation: 0 = sky, 255 = ground (grey or RGB)
    NAME.png.txt      seven lines: focal length (px), latitude (deg), longitude (deg),
                      an unused field, width, height, file name

The truth of a column is the first row whose mask value is >= ``threshold`` (128) from
the top; a column that is all sky has no truth (NaN: in CH1 such columns are an
annotation border, not a photo without a horizon). The metadata file gives the focal
length, latitude and longitude; the width and height written there are not trusted (in
some files the height is one less than the photo's), the photo's own size is used, and
the horizontal field of view follows from the focal length and the photo's width.
"""

import math
from pathlib import Path

import numpy as np

from skyline.data.image import load_image
from skyline.errors import BadInputError

MASK_SUFFIX = "-mask.png"
META_SUFFIX = ".txt"


def mask_truth(mask, threshold=128):
    """Per-column truth of a CH1 mask (0 = sky, 255 = ground).

    Parameters
    ----------
    mask : ndarray (H, W) or (H, W, C)
        The segmentation; a colour mask is read from its first channel.
    threshold : int
        Values ``>= threshold`` are ground.

    Returns
    -------
    rows : ndarray of float32 (W,)
        The first ground row of each column from the top; NaN where the column is all sky.
    sky : ndarray of bool (H, W)
        True where the mask is sky.
    """
    mask = np.asarray(mask)
    if mask.ndim == 3:
        mask = mask[..., 0]
    ground = mask >= threshold
    rows = np.argmax(ground, axis=0).astype(np.float32)
    rows[~ground.any(axis=0)] = np.nan
    return rows, ~ground


def read_meta(path):
    """The metadata of a CH1 ``NAME.png.txt``: ``dict(focal_px, lat, lon)``.

    Raises :class:`BadInputError` naming the file when it is missing, has fewer than
    three numeric lines, or holds an impossible value.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    dict
        ``focal_px`` (pixels), ``lat``, ``lon`` (degrees).
    """
    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "metadata file does not exist")
    lines = [ln.strip() for ln in path.read_text(errors="replace").splitlines() if ln.strip()]
    try:
        focal, lat, lon = (float(v) for v in lines[:3])
    except ValueError:  # a non-number, or fewer than three lines
        raise BadInputError(
            path, "expected focal length, latitude and longitude on the first three lines"
        ) from None
    if not (math.isfinite(focal) and focal > 0):
        raise BadInputError(path, f"focal length {focal} is not positive")
    if not (-90 <= lat <= 90 and -180 <= lon <= 360):
        raise BadInputError(path, f"latitude / longitude {lat}, {lon} out of range")
    return dict(focal_px=focal, lat=lat, lon=lon)


def fov_from_focal(focal_px, width):
    """Horizontal field of view of a pinhole camera: ``2 atan(W / 2f)``.

    Parameters
    ----------
    focal_px : float
        Focal length (pixels).
    width : int
        Image width (pixels).

    Returns
    -------
    float
        Degrees.
    """
    return math.degrees(2.0 * math.atan(0.5 * float(width) / float(focal_px)))


def list_items(dataset):
    """The photos of a CH1 folder, by listing it (nothing is decoded).

    Parameters
    ----------
    dataset : dict
        A ``datasets[]`` config entry with ``path``.

    Returns
    -------
    list of Path
        One photo per manifest row :func:`read` would try, sorted; its mask and
        metadata files are not listed.
    """
    root = Path(dataset["path"])
    if not root.is_dir():
        raise BadInputError(root, "folder does not exist")
    return sorted(
        p
        for p in root.iterdir()
        if p.is_file()
        and p.suffix.lower() in (".png", ".jpg", ".jpeg")
        and not p.name.endswith(MASK_SUFFIX)
    )


def read(dataset, repo_root, on_bad_input="error"):
    """Manifest rows of a CH1 folder (photo, sky mask and metadata per image; module docstring)
    (thesis 4.1's data sets read where they lie).

    Parameters
    ----------
    dataset : dict
        Its ``datasets[]`` config entry (``path``, ``mask_threshold``).
    repo_root : str or Path
        The repository (relative paths are resolved from it).
    on_bad_input : {"error", "skip"}
        A bad photo or truth file: raise naming it, or skip it and list it.

    Returns
    -------
    rows : list of dict
        One manifest row per image (``image_id``, ``path``, ``height``, ``width``,
        ``has_horizon``, ``gt_rows`` ...; the manifest contract of :mod:`skyline.data.io`).
    bad : list of (str, str)
        ``(path, reason)`` of what was skipped.

    Raises
    ------
    BadInputError
        Naming the file, with ``on_bad_input="error"``.
    """
    threshold = int(dataset.get("mask_threshold", 128))
    rows, bad = [], []
    for photo_path in list_items(dataset):
        stem = photo_path.name[: -len(photo_path.suffix)]
        mask_path = photo_path.with_name(stem + MASK_SUFFIX)
        meta_path = photo_path.with_name(photo_path.name + META_SUFFIX)
        try:
            photo = load_image(photo_path)
            if not mask_path.is_file():
                raise BadInputError(mask_path, "mask of the photo does not exist")
            mask = load_image(mask_path)
            if mask.shape[:2] != photo.shape[:2]:
                raise BadInputError(
                    mask_path,
                    f"mask size {mask.shape[1]}x{mask.shape[0]} differs "
                    f"from its photo's {photo.shape[1]}x{photo.shape[0]}",
                )
            meta = read_meta(meta_path)
        except BadInputError as exc:
            if on_bad_input == "skip":
                bad.append((str(exc.path), exc.reason))
                continue
            raise
        gt, sky = mask_truth(mask, threshold)
        h, w = photo.shape[:2]
        rows.append(
            dict(
                image_id=stem,
                path=str(photo_path),
                height=h,
                width=w,
                has_horizon=bool(np.isfinite(gt).any() and sky.any()),
                gt_rows=gt,
                gt_gaps=0,
                sky_mask_path=str(mask_path),
                lat=meta["lat"],
                lon=meta["lon"],
                focal_px=meta["focal_px"],
                fov_deg=fov_from_focal(meta["focal_px"], w),
            )
        )
    return rows, bad
