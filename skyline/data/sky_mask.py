"""Sky-mask data sets (CH1 / GeoPose3K style): ``NAME/original.png`` + ``NAME/mask.png``.

The mask value ``sky_value`` (0 by default) means sky. The per-column truth is the
first non-sky row from the top; a column that is all sky has no skyline (NaN), and an
image with no sky at all has ``has_horizon = False``.
"""

from pathlib import Path

import numpy as np

from skyline.data.image import load_image
from skyline.errors import BadInputError

PHOTO_NAMES = ("original.png", "original.jpg", "photo.jpg", "photo.png", "image.png", "image.jpg")


def mask_rows(sky):
    """First non-sky row per column of a boolean sky mask (NaN where the column is all sky).

    Columns that are all ground have row 0 (the skyline is at the top edge or above the
    image).

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.

    Returns
    -------
    ndarray of float32 (W,)
    """
    sky = np.asarray(sky, dtype=bool)
    ground = ~sky
    rows = np.argmax(ground, axis=0).astype(np.float32)
    rows[~ground.any(axis=0)] = np.nan
    return rows


def read_mask(path, shape, sky_value=0):
    """Read a sky mask and check it has the photo's size.

    Parameters
    ----------
    path : str or Path
    shape : (int, int)
        The photo's ``(H, W)``.
    sky_value : int
        The mask value of sky pixels (0 in CH1 / GeoPose3K).

    Returns
    -------
    ndarray of bool (H, W)
        True = sky.

    Raises
    ------
    BadInputError
        Naming the file when it cannot be read or its size differs.
    """
    mask = load_image(path)
    if mask.ndim == 3:
        mask = mask[..., 0]
    if mask.shape != tuple(shape):
        raise BadInputError(
            path,
            f"mask size {mask.shape[1]}x{mask.shape[0]} differs from its "
            f"photo's {shape[1]}x{shape[0]}",
        )
    return mask == sky_value


def read_truth_sky(gt_rows, has_horizon, sky_mask_path, shape):
    """The true sky mask of a manifest row: its sky mask file if it has one, else drawn
    from its skyline (:func:`skyline.data.masks.truth_sky`; thesis 6.3, the CH1 masks).

    Parameters
    ----------
    gt_rows : array of float (W,)
        The row's true skyline (NaN where none).
    has_horizon : bool
        Whether the image has a horizon (a column without a skyline is then sky).
    sky_mask_path : str or None
        The row's ``sky_mask_path`` (empty, None or NaN: no mask file).
    shape : tuple of int
        ``(H, W)`` of the image.

    Returns
    -------
    ndarray of bool (H, W)
        True = sky.
    """
    from skyline.data.masks import truth_sky

    path = sky_mask_path if isinstance(sky_mask_path, str) and sky_mask_path else None
    mask = read_mask(path, tuple(shape[:2])) if path else None
    return truth_sky(gt_rows, shape[0], bool(has_horizon), mask)


def find_photo(folder, image_name=None):
    """The photo of a data set's folder.

    Parameters
    ----------
    folder : Path
    image_name : str, optional
        Its file name; default the first of :data:`PHOTO_NAMES` present.

    Returns
    -------
    Path

    Raises
    ------
    BadInputError
        Naming the folder when it holds no such photo.
    """
    names = (image_name,) if image_name else PHOTO_NAMES
    for n in names:
        if (folder / n).is_file():
            return folder / n
    raise BadInputError(folder, f"no photo named {' / '.join(names)}")


def list_items(dataset):
    """The per-photo folders of a sky-mask data set, by listing it (nothing is decoded).

    Parameters
    ----------
    dataset : dict
        A ``datasets[]`` config entry with ``path``.

    Returns
    -------
    list of Path
        The sub-folders of ``path``, sorted: one per manifest row :func:`read` would try.
    """
    root = Path(dataset["path"])
    if not root.is_dir():
        raise BadInputError(root, "folder does not exist")
    return sorted(p for p in root.iterdir() if p.is_dir())


def read(dataset, repo_root, on_bad_input="error"):
    """Manifest rows of a sky-mask data set (a folder per photo with its mask) (thesis 4.1's data
    sets read where they lie).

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
            mask_path = folder / mask_name
            sky = read_mask(mask_path, photo.shape[:2], sky_value)
        except BadInputError as exc:
            if on_bad_input == "skip":
                bad.append((str(exc.path), exc.reason))
                continue
            raise
        gt = mask_rows(sky)
        h, w = photo.shape[:2]
        rows.append(
            dict(
                image_id=folder.name,
                path=str(photo_path),
                height=h,
                width=w,
                has_horizon=bool(np.isfinite(gt).any() and sky.any()),
                gt_rows=gt,
                gt_gaps=0,
                sky_mask_path=str(mask_path),
            )
        )
    return rows, bad
