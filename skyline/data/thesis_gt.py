"""The thesis's ground-truth format: a photo and a copy with the skyline drawn in red.

``images/R_GImagNNNN.png`` pairs with ``ground_truth/GT_GoogleImageNNN_Edge.png`` by the
number in the name. The per-column truth is the topmost pixel where the copy differs
from the photo and is pure red; columns where the line is absent are interpolated
linearly between their neighbours (nearest value beyond the ends) and counted in
``gt_gaps``.
"""

import re
from pathlib import Path

import numpy as np

from skyline.data.image import load_image
from skyline.errors import BadInputError

IMAGE_SUFFIXES = {".png", ".bmp", ".jpg", ".jpeg", ".tif", ".tiff"}


def _number(name):
    digits = re.findall(r"\d+", name)
    return int(digits[-1]) if digits else None


def pair_files(image_dir, gt_dir):
    """Pair photos with their red-line copies by the last number in the file name (the
    thesis's layout, ``GT_*_Edge.bmp``).

    Parameters
    ----------
    image_dir, gt_dir : str or Path

    Returns
    -------
    list of (Path, Path or None)
        Per photo, its ground-truth image (None when none has its number).
    """
    images = sorted(p for p in Path(image_dir).iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    gts = {}
    for p in sorted(Path(gt_dir).iterdir()):
        if p.suffix.lower() in IMAGE_SUFFIXES and _number(p.stem) is not None:
            gts[_number(p.stem)] = p
    pairs = []
    for img in images:
        n = _number(img.stem)
        pairs.append((img, gts.get(n)))
    return pairs


def red_line_rows(photo, marked, gt_path="ground truth"):
    """Per-column skyline rows from a photo and its copy with the skyline drawn in red.

    Returns ``(rows float32 (W,), n_interpolated)``. Raises :class:`BadInputError` when
    the sizes differ or no red line is found.

    Parameters
    ----------
    photo : array_like (H, W, C)
    marked : array_like (H, W, 3+)
        The copy with the skyline drawn in red.
    gt_path : str
        What an error names.

    Returns
    -------
    rows : ndarray of float32 (W,)
    n_interpolated : int
        Columns without red filled by interpolation.
    """
    photo = np.asarray(photo)
    marked = np.asarray(marked)
    if photo.shape[:2] != marked.shape[:2]:
        raise BadInputError(
            gt_path,
            f"size {marked.shape[1]}x{marked.shape[0]} differs from "
            f"its photo's {photo.shape[1]}x{photo.shape[0]}",
        )
    if marked.ndim != 3 or marked.shape[2] < 3:
        raise BadInputError(
            gt_path, "ground-truth image must be colour (the skyline is drawn in red)"
        )
    rgb = marked[..., :3].astype(np.int64)
    top = np.iinfo(marked.dtype).max if np.issubdtype(marked.dtype, np.integer) else 1.0
    red = (rgb[..., 0] == top) & (rgb[..., 1] == 0) & (rgb[..., 2] == 0)
    p = photo if photo.ndim == 3 else np.repeat(photo[..., None], 3, axis=2)
    differs = np.any(p[..., :3] != marked[..., :3], axis=2)
    line = red & differs
    has = line.any(axis=0)
    if not has.any():
        raise BadInputError(gt_path, "no red skyline line found (expected pure red 1-pixel line)")
    width = line.shape[1]
    rows = np.full(width, np.nan, dtype=np.float64)
    rows[has] = np.argmax(line[:, has], axis=0)
    cols = np.arange(width)
    missing = ~has
    rows[missing] = np.interp(cols[missing], cols[has], rows[has])
    return rows.astype(np.float32), int(missing.sum())


def list_items(dataset):
    """The (photo, red-line copy) pairs of a thesis-gt data set, by listing its two
    folders (nothing is decoded).

    Parameters
    ----------
    dataset : dict
        A ``datasets[]`` config entry with ``path`` and optionally ``images`` /
        ``ground_truth`` (the sub-folder names).

    Returns
    -------
    list of (Path, Path or None)
        One pair per photo, as :func:`pair_files` gives them.
    """
    root = Path(dataset["path"])
    image_dir = root / dataset.get("images", "images")
    gt_dir = root / dataset.get("ground_truth", "ground_truth")
    for d in (image_dir, gt_dir):
        if not d.is_dir():
            raise BadInputError(d, "folder does not exist")
    return pair_files(image_dir, gt_dir)


def read(dataset, repo_root, on_bad_input="error"):
    """Manifest rows of a thesis-layout data set (photos and red-line ground-truth images) (thesis
    4.1's data sets read where they lie).

    Parameters
    ----------
    dataset : dict
        Its ``datasets[]`` config entry (``path``, ``ground_truth``).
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
    gt_dir = Path(dataset["path"]) / dataset.get("ground_truth", "ground_truth")
    rows, bad = [], []
    for img_path, gt_path in list_items(dataset):
        try:
            if gt_path is None:
                raise BadInputError(img_path, f"no ground-truth image with its number in {gt_dir}")
            photo = load_image(img_path)
            marked = load_image(gt_path)
            gt_rows, gaps = red_line_rows(photo, marked, gt_path)
        except BadInputError as exc:
            if on_bad_input == "skip":
                bad.append((str(exc.path), exc.reason))
                continue
            raise
        h, w = photo.shape[:2]
        rows.append(
            dict(
                image_id=img_path.stem,
                path=str(img_path),
                height=h,
                width=w,
                has_horizon=True,
                gt_rows=gt_rows,
                gt_gaps=gaps,
                sky_mask_path=None,
            )
        )
    return rows, bad
