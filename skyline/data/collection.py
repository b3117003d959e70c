"""A folder of photos as a collection: the photos found in it, their truth where a sky
mask lies beside them, and the detection of a shard of them (workflow target
``detect_collection``, ``rules/collection.smk``).

Photos are found recursively: every file with a suffix of :data:`PHOTO_SUFFIXES`
(case-insensitive), except hidden files and folders and the truth files themselves.
Truth is taken, where present, from the layouts the data set adapters read:

- CH1 (:mod:`.ch1`): ``NAME-mask.png`` beside ``NAME.png`` (0 = sky, >= 128 ground);
- sky-mask folders (:mod:`.sky_mask`): ``mask.png`` beside a photo named
  ``original.png`` / ``photo.jpg`` / ... (0 = sky).

A photo without such a file has no truth; the collection is still detected.
"""

from __future__ import annotations

from pathlib import Path, PurePosixPath

import numpy as np
import pandas as pd

from skyline.errors import BadInputError, ConfigError, SkylineError
from skyline.data.image import load_image
from skyline.data.metrics import mean_abs_error
from skyline.data.ch1 import mask_truth
from skyline.data.sky_mask import PHOTO_NAMES

__all__ = ["PHOTO_SUFFIXES", "find_photos", "truth_file", "plan_collection", "shard_files", "detect_photos",
           "BAD_COLUMNS"]

#: image formats OpenCV reads (what ``skyline detect`` accepts)
PHOTO_SUFFIXES = (".png", ".jpg", ".jpeg", ".jpe", ".bmp", ".dib", ".tif", ".tiff", ".webp",
                  ".pgm", ".ppm", ".pbm", ".pnm", ".jp2", ".sr", ".ras")
_CH1_MASK = "-mask"
_FOLDER_MASK = "mask.png"
#: columns of the list of photos that could not be processed
BAD_COLUMNS = ["path", "reason"]


def _is_photo(path):
    return path.suffix.lower() in PHOTO_SUFFIXES


def truth_file(root, photo):
    """The truth mask beside ``photo`` (relative to ``root``), or None.

    Parameters
    ----------
    root : path-like
        The collection folder.
    photo : str
        The photo's POSIX path relative to ``root``.

    Returns
    -------
    str or None
        The mask's POSIX path relative to ``root``.
    """
    rel = PurePosixPath(photo)
    ch1 = rel.with_name(rel.stem + _CH1_MASK + ".png")
    if (Path(root) / ch1).is_file():
        return str(ch1)
    if rel.name.lower() in PHOTO_NAMES:
        folder = rel.with_name(_FOLDER_MASK)
        if (Path(root) / folder).is_file():
            return str(folder)
    return None


def _is_truth(root, rel):
    """Whether ``rel`` is the truth mask of another photo of the folder (so not a photo)."""
    p = PurePosixPath(rel)
    if p.stem.endswith(_CH1_MASK) and p.suffix.lower() == ".png":
        stem = p.stem[: -len(_CH1_MASK)]
        if any((Path(root) / p.with_name(stem + s)).is_file() for s in (".png", ".jpg", ".jpeg")):
            return True
    if p.name.lower() == _FOLDER_MASK:
        return any((Path(root) / p.with_name(n)).is_file() for n in PHOTO_NAMES)
    return False


def find_photos(root):
    """The photos of a folder, recursively, as sorted POSIX paths relative to it.

    Hidden files and folders (a leading ``.``) are skipped, and so are the truth masks of
    other photos (see the module docstring).

    Parameters
    ----------
    root : path-like

    Returns
    -------
    list of str

    Raises
    ------
    BadInputError
        When ``root`` is not a folder.
    """
    root = Path(root)
    if not root.is_dir():
        raise BadInputError(root, "collection folder does not exist")
    found = []
    for path in root.rglob("*"):
        rel = path.relative_to(root)
        if any(part.startswith(".") for part in rel.parts) or not _is_photo(path) or not path.is_file():
            continue
        found.append(rel.as_posix())
    return sorted(r for r in found if not _is_truth(root, r))


def plan_collection(root, size):
    """The shards of the collection in folder ``root``: :func:`find_photos` split by
    :func:`skyline.collection.shard_photos` into shards of about ``size`` photos.

    Parameters
    ----------
    root : str or Path
        The collection's folder.
    size : int
        Photos per shard, about.

    Returns
    -------
    dict of str to list of str
        Shard name -> its photos' paths relative to ``root``
        (:func:`skyline.collection.shard_photos`).

    Raises
    ------
    ConfigError
        When ``root`` is not given (the config key ``collection``).
    BadInputError
        When ``root`` is not a folder or holds no photo.
    """
    from skyline.collection import shard_photos

    if not root:
        raise ConfigError("config key 'collection' is not set: run "
                          "`snakemake detect_collection --config collection=DIR`")
    photos = find_photos(root)
    if not photos:
        raise BadInputError(root, "no photos in the collection folder")
    return shard_photos(photos, size)


def shard_files(root, photos):
    """The files a shard is detected from: its photos and their truth masks (paths joined to
    ``root``), so that a changed file reruns its shard.

    Parameters
    ----------
    root : str or Path
    photos : sequence of str
        The shard's photos relative to ``root``.

    Returns
    -------
    list of str
    """
    files = []
    for photo in photos:
        files.append(str(Path(root) / photo))
        truth = truth_file(root, photo)
        if truth is not None:
            files.append(str(Path(root) / truth))
    return files


def _record(det, photo, path, image, shard):
    rec = det.as_record(str(PurePosixPath(photo).with_suffix("")))
    rec.update(path=str(path), height=int(image.shape[0]), width=int(image.shape[1]),
               source_path=photo, shard=shard)
    return rec


def detect_photos(root, photos, method="default", shard="", progress=None):
    """Detect the skyline of each photo of a collection (``skyline.detect``), scoring it
    against its truth where there is one (thesis eq. 4.1).

    A photo that cannot be read or processed does not stop the others: it is listed in
    the second table with the reason. A truth mask that cannot be read (or has another
    size than its photo) is listed too; its photo keeps its detection, with no error.

    Parameters
    ----------
    root : path-like
        The collection folder.
    photos : sequence of str
        POSIX paths relative to ``root`` (:func:`find_photos`).
    method : str
        The ``skyline.detect`` method (``"default"``: the shipped default).
    shard : str
        Recorded in the ``shard`` column.
    progress : callable, optional
        Called with a message every 25 photos.

    Returns
    -------
    detections : DataFrame
        One row per processed photo: the collection detections schema of
        :mod:`skyline.data.io` (``write_collection``) plus ``seconds``, the wall time of the
        detection (kept out of the written file: :func:`skyline.data.io.split_timings`).
    bad : DataFrame
        ``path`` (relative to ``root``), ``reason``: what could not be processed.
    """
    from skyline.detection import detect
    from skyline.data.io import COLLECTION_COLUMNS

    root = Path(root)
    records, bad = [], []
    for i, photo in enumerate(photos):
        path = root / photo
        try:
            image = load_image(path)
            det = detect(image, method=method)
        except (SkylineError, OSError, ValueError) as exc:
            reason = exc.reason if isinstance(exc, BadInputError) else f"{type(exc).__name__}: {exc}"
            bad.append(dict(path=photo, reason=reason))
            continue
        rec = _record(det, photo, path, image, shard)
        rec.update(truth_path=None, error=float("nan"))
        truth = truth_file(root, photo)
        if truth is not None:
            try:
                mask = load_image(root / truth)
                if mask.shape[:2] != image.shape[:2]:
                    raise BadInputError(root / truth, f"mask size {mask.shape[1]}x{mask.shape[0]} differs "
                                                      f"from its photo's {image.shape[1]}x{image.shape[0]}")
                gt_rows, _ = mask_truth(mask)
                rec.update(truth_path=truth, error=mean_abs_error(det.rows, gt_rows))
            except BadInputError as exc:
                bad.append(dict(path=truth, reason=f"truth of {photo}: {exc.reason}"))
        records.append(rec)
        if progress is not None and (i + 1) % 25 == 0:
            progress(f"{i + 1} of {len(photos)} photos")
    detections = pd.DataFrame.from_records(records, columns=list(COLLECTION_COLUMNS) + ["seconds"])
    return detections, pd.DataFrame.from_records(bad, columns=BAD_COLUMNS)
