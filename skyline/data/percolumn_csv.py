"""Photos plus one CSV of per-column skyline rows.

Layout: ``images/`` with the photos and ``ground_truth.csv`` with columns ``image``
(file name or stem), ``col`` and ``row`` (long format, one line per column that has a
skyline; columns without a line get NaN). Rows may be fractional.
"""

from pathlib import Path

import numpy as np
import pandas as pd

from skyline.data.image import load_image
from skyline.data.thesis_gt import IMAGE_SUFFIXES
from skyline.errors import BadInputError


def list_items(dataset):
    """The photos of a csv data set, by listing its image folder (nothing is decoded,
    the CSV is not read).

    Parameters
    ----------
    dataset : dict
        A ``datasets[]`` config entry with ``path`` and optionally ``images`` (the
        sub-folder name).

    Returns
    -------
    list of Path
        The image files, sorted: one per manifest row :func:`read` would try.
    """
    image_dir = Path(dataset["path"]) / dataset.get("images", "images")
    if not image_dir.is_dir():
        raise BadInputError(image_dir, "folder does not exist")
    return sorted(p for p in image_dir.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)


def read(dataset, repo_root, on_bad_input="error"):
    """Manifest rows of a per-column CSV data set (photos and a CSV of ``image``, ``col``, ``row``)
    (thesis 4.1's data sets read where they lie).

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
    root = Path(dataset["path"])
    csv_path = root / dataset.get("ground_truth", "ground_truth.csv")
    photos = list_items(dataset)
    if not csv_path.is_file():
        raise BadInputError(csv_path, "ground-truth CSV does not exist")
    try:
        table = pd.read_csv(csv_path)
    except Exception as exc:  # pandas raises many types for malformed files
        raise BadInputError(csv_path, f"not a readable CSV ({exc})") from exc
    missing = {"image", "col", "row"} - set(table.columns)
    if missing:
        raise BadInputError(csv_path, f"lacks column(s) {sorted(missing)} (need image, col, row)")
    table["stem"] = table["image"].astype(str).map(lambda s: Path(s).stem)
    groups = dict(tuple(table.groupby("stem")))
    rows, bad = [], []
    for img_path in photos:
        try:
            photo = load_image(img_path)
            h, w = photo.shape[:2]
            g = groups.get(img_path.stem)
            if g is None:
                raise BadInputError(img_path, f"no rows for it in {csv_path}")
            cols = g["col"].to_numpy()
            if (cols < 0).any() or (cols >= w).any():
                raise BadInputError(csv_path, f"{img_path.name}: column outside 0..{w - 1}")
            gt = np.full(w, np.nan, dtype=np.float32)
            gt[cols.astype(int)] = g["row"].to_numpy(dtype=np.float32)
        except BadInputError as exc:
            if on_bad_input == "skip":
                bad.append((str(exc.path), exc.reason))
                continue
            raise
        rows.append(
            dict(
                image_id=img_path.stem,
                path=str(img_path),
                height=h,
                width=w,
                has_horizon=bool(np.isfinite(gt).any()),
                gt_rows=gt,
                gt_gaps=0,
                sky_mask_path=None,
            )
        )
    return rows, bad
