"""A folder of photos as a collection: the photos found in it and their truth where a sky
mask lies beside them (the shards and their detection: :mod:`skyline.collection`).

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

from skyline.data.sky_mask import PHOTO_NAMES
from skyline.errors import BadInputError

__all__ = ["PHOTO_SUFFIXES", "find_photos", "truth_file", "BAD_COLUMNS"]

#: image formats OpenCV reads (what ``skyline detect`` accepts)
PHOTO_SUFFIXES = (
    ".png",
    ".jpg",
    ".jpeg",
    ".jpe",
    ".bmp",
    ".dib",
    ".tif",
    ".tiff",
    ".webp",
    ".pgm",
    ".ppm",
    ".pbm",
    ".pnm",
    ".jp2",
    ".sr",
    ".ras",
)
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
        if (
            any(part.startswith(".") for part in rel.parts)
            or not _is_photo(path)
            or not path.is_file()
        ):
            continue
        found.append(rel.as_posix())
    return sorted(r for r in found if not _is_truth(root, r))
