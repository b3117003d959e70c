"""GeoPose3K folders: ``NAME/photo.jpg`` (or ``original.png``), a sky mask, ``info.txt``.

``info.txt`` is read as GeoPose3K distributes it: an optional first line with the
image name, then the numbers ``lat lon elevation``, ``yaw pitch roll`` and ``fov``,
the angles in radians (values whose magnitude exceeds 2*pi are taken as degrees). The
sky mask (``mask.png``, 0 = sky unless ``sky_value`` says otherwise) gives the
per-column truth as in :mod:`.sky_mask`; without a mask the image has no ground truth
(all NaN) but keeps its camera, which is enough for geo-localization.
"""

import math
import re
from pathlib import Path

import numpy as np

from skyline.data.image import load_image

# the same layout as a sky-mask set (one folder per photo): the same listing
from skyline.data.sky_mask import find_photo, list_items, mask_rows, read_mask
from skyline.errors import BadInputError

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def parse_info(path):
    """Camera of a GeoPose3K ``info.txt``.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    dict
        ``lat``, ``lon`` (degrees), ``alt_m``, ``yaw_deg``, ``pitch_deg``, ``roll_deg``,
        ``fov_deg`` (degrees).

    Raises
    ------
    BadInputError
        Naming the file when it holds fewer than seven numbers or an impossible angle.
    """
    text = Path(path).read_text(errors="replace")
    lines = [ln for ln in text.splitlines() if ln.strip()]
    numbers = []
    for ln in lines:
        tokens = ln.replace(",", " ").split()
        # A line with any non-numeric token (the image name) carries no pose numbers.
        if all(_NUMBER.fullmatch(t) for t in tokens):
            numbers.extend(float(t) for t in tokens)
    if len(numbers) < 7:
        raise BadInputError(
            path, f"expected lat lon elevation yaw pitch roll fov, found {len(numbers)} numbers"
        )
    lat, lon, alt, yaw, pitch, roll, fov = numbers[:7]
    angles = [yaw, pitch, roll, fov]
    if all(abs(a) <= 2 * math.pi for a in angles):
        angles = [math.degrees(a) for a in angles]
    yaw, pitch, roll, fov = angles
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise BadInputError(path, f"latitude/longitude {lat}, {lon} out of range")
    return dict(
        lat=lat, lon=lon, alt_m=alt, yaw_deg=yaw, pitch_deg=pitch, roll_deg=roll, fov_deg=fov
    )


def read(dataset, repo_root, on_bad_input="error"):
    """Manifest rows of a GeoPose3K data set (a folder per photo with its sky mask and
    ``info.txt``) (thesis 4.1's data sets read where they lie).

    Parameters
    ----------
    dataset : dict
        Its ``datasets[]`` config entry (``path``, ``mask_name``, ``sky_value``, ``image_name``).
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
    mask_name = dataset.get("mask_name", "mask.png")
    sky_value = int(dataset.get("sky_value", 0))
    rows, bad = [], []
    for folder in list_items(dataset):
        try:
            photo_path = find_photo(folder, dataset.get("image_name"))
            photo = load_image(photo_path)
            h, w = photo.shape[:2]
            info = folder / "info.txt"
            if not info.is_file():
                raise BadInputError(info, "camera file info.txt does not exist")
            camera = parse_info(info)
            mask_path = folder / mask_name
            if mask_path.is_file():
                sky = read_mask(mask_path, (h, w), sky_value)
                gt, has, mask_str = mask_rows(sky), bool(sky.any()), str(mask_path)
            else:
                gt, has, mask_str = np.full(w, np.nan, np.float32), True, None
        except BadInputError as exc:
            if on_bad_input == "skip":
                bad.append((str(exc.path), exc.reason))
                continue
            raise
        rows.append(
            dict(
                image_id=folder.name,
                path=str(photo_path),
                height=h,
                width=w,
                has_horizon=has,
                gt_rows=gt,
                gt_gaps=0,
                sky_mask_path=mask_str,
                **camera,
            )
        )
    return rows, bad
