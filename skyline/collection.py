"""Photo collections in shards: which photos go into which job, the detection of a shard
and the summary figure (workflow target ``detect_collection``, ``rules/collection.smk``;
the photos of a folder and their truth are found by :mod:`skyline.data.collection`).

Sharding is content-defined, so that adding photos to a folder reruns only the shards
they fall into. The photos are sorted by path and a shard ends after every photo whose
path hash is a *boundary* (:func:`is_boundary`: a 1 in ``size`` chance, so shards hold
``size`` photos on average), or when it reaches ``2 * size`` photos. A shard is named by
the hash of its first photo. A new photo that is not a boundary joins one shard (only
that shard changes); a boundary splits one shard in two; every other shard keeps its
name and its members. (Splitting the sorted list into consecutive runs of ``size``
would instead move every later photo into another shard.)
"""

from __future__ import annotations

import hashlib
from pathlib import Path, PurePosixPath

import numpy as np
import pandas as pd

from skyline.data.ch1 import mask_truth
from skyline.data.collection import BAD_COLUMNS, find_photos, truth_file
from skyline.data.image import load_image
from skyline.data.io import COLLECTION_COLUMNS
from skyline.data.metrics import mean_abs_error
from skyline.errors import BadInputError, ConfigError, SkylineError

__all__ = [
    "is_boundary",
    "shard_photos",
    "plan_collection",
    "shard_files",
    "detect_photos",
    "least_confident",
    "summary_figure",
]


def _hash(photo):
    return hashlib.sha1(str(photo).encode("utf-8")).digest()


def is_boundary(photo, size):
    """Whether a shard ends after a photo: a 1 in ``size`` chance from its path's hash, so a
    photo added to a collection moves only the shard it lands in.

    Parameters
    ----------
    photo : str
        The photo's path relative to the collection.
    size : int
        The mean shard size (>= 1).

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        When ``size < 1``.
    """
    size = int(size)
    if size < 1:
        raise ValueError(f"shard size must be >= 1, got {size}")
    return int.from_bytes(_hash(photo)[:8], "big") % size == 0


def shard_photos(photos, size=200):
    """Split photo paths into shards of about ``size`` (see the module docstring).

    Parameters
    ----------
    photos : iterable of str
        Photo paths (relative to the collection folder, as
        :func:`skyline.data.collection.find_photos` gives them); duplicates are dropped.
    size : int
        The mean shard size; no shard holds more than ``2 * size`` photos.

    Returns
    -------
    dict of str -> list of str
        Shard name (``"s"`` and 12 hex digits of the hash of its first photo) -> its
        photos in sorted order; shards in the order of their photos.
    """
    size = int(size)
    if size < 1:
        raise ValueError(f"shard size must be >= 1, got {size}")
    shards, current = {}, []

    def close():
        shards[f"s{_hash(current[0]).hex()[:12]}"] = list(current)
        current.clear()

    for photo in sorted(set(map(str, photos))):
        current.append(photo)
        if is_boundary(photo, size) or len(current) >= 2 * size:
            close()
    if current:
        close()
    return shards


def least_confident(detections, n):
    """The least confident rows of a collection's detections (its summary figure shows them).

    An unverified (NaN) confidence counts as the least; ties are broken by
    ``source_path``.

    Parameters
    ----------
    detections : pandas.DataFrame
        A collection detections table (``confidence``, ``source_path`` ...).
    n : int

    Returns
    -------
    pandas.DataFrame
        At most ``n`` rows, least confident first.
    """
    key = detections["confidence"].astype(float).fillna(-1.0)
    order = np.lexsort((detections["source_path"].astype(str).to_numpy(), key.to_numpy()))
    return detections.iloc[order[: int(n)]]


def summary_figure(detections, images, n_bad=0):
    """Figure: the confidence histogram of a collection, the error histogram (thesis eq.
    4.1) where truth exists, and a contact sheet of the least confident photos with their
    skyline in red.

    Parameters
    ----------
    detections : DataFrame
        Collection detections (``skyline.data.io.read_collection``).
    images : dict of str -> ndarray
        The photos of the contact sheet by ``source_path`` (those of
        :func:`least_confident`, in that order).
    n_bad : int
        Photos that could not be processed (shown in the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    from skyline.data.image import to_rgb8

    cols = 4
    sheet = [s for s in images]
    sheet_rows = int(np.ceil(len(sheet) / cols))
    fig = plt.figure(figsize=(12, 3.2 + 1.9 * sheet_rows))
    grid = fig.add_gridspec(1 + sheet_rows, cols, height_ratios=[1.6] + [1.0] * sheet_rows)
    ax = fig.add_subplot(grid[0, :2])
    conf = detections["confidence"].astype(float).to_numpy()
    for verdict in sorted(detections["verdict"].unique()):
        c = conf[(detections["verdict"] == verdict).to_numpy() & np.isfinite(conf)]
        ax.hist(c, bins=np.linspace(0, 1, 21), alpha=0.6, label=f"{verdict} ({len(c)})")
    ax.set_xlabel("confidence")
    ax.set_ylabel("photos")
    ax.legend(fontsize=7)
    ax.set_title(f"{len(detections)} photos, {n_bad} could not be processed", fontsize=9)
    ax = fig.add_subplot(grid[0, 2:])
    err = detections["error"].astype(float).to_numpy()
    err = err[np.isfinite(err)]
    if err.size:
        ax.hist(np.clip(err, 0, 50), bins=np.linspace(0, 50, 26), color="tab:red", alpha=0.7)
        ax.set_xlabel("average absolute error (px, eq. 4.1; >= 50 in the last bin)")
        ax.set_ylabel("photos")
        ax.set_title(
            f"{err.size} photos with truth: median {np.median(err):.2f} px, "
            f"{100 * np.mean(err < 5):.0f} % < 5 px",
            fontsize=9,
        )
    else:
        ax.axis("off")
        ax.text(0.5, 0.5, "no photo has truth (a sky mask beside it)", ha="center", va="center")
    by_path = detections.set_index("source_path")
    for k, source in enumerate(sheet):
        ax = fig.add_subplot(grid[1 + k // cols, k % cols])
        ax.axis("off")
        rec = by_path.loc[source]
        ax.imshow(to_rgb8(images[source]))
        rows = np.asarray(rec["rows"], dtype=float)
        ax.plot(np.arange(rows.size), rows, color="red", lw=0.8)
        err_txt = f", {rec['error']:.1f} px" if np.isfinite(rec["error"]) else ""
        ax.set_title(f"{source}\n{rec['verdict']} ({rec['confidence']:.2f}){err_txt}", fontsize=7)
    fig.suptitle(
        "Collection: confidence, error where truth exists, the least confident photos", fontsize=10
    )
    fig.tight_layout()
    return fig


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
    if not root:
        raise ConfigError(
            "config key 'collection' is not set: run "
            "`snakemake detect_collection --config collection=DIR`"
        )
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
    rec.update(
        path=str(path),
        height=int(image.shape[0]),
        width=int(image.shape[1]),
        source_path=photo,
        shard=shard,
    )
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
    from skyline.detection import detect  # the models: only when photos are detected

    root = Path(root)
    records, bad = [], []
    for i, photo in enumerate(photos):
        path = root / photo
        try:
            image = load_image(path)
            det = detect(image, method=method)
        except (SkylineError, OSError, ValueError) as exc:
            reason = (
                exc.reason if isinstance(exc, BadInputError) else f"{type(exc).__name__}: {exc}"
            )
            bad.append(dict(path=photo, reason=reason))
            continue
        rec = _record(det, photo, path, image, shard)
        rec.update(truth_path=None, error=float("nan"))
        truth = truth_file(root, photo)
        if truth is not None:
            try:
                mask = load_image(root / truth)
                if mask.shape[:2] != image.shape[:2]:
                    raise BadInputError(
                        root / truth,
                        f"mask size {mask.shape[1]}x{mask.shape[0]} differs "
                        f"from its photo's {image.shape[1]}x{image.shape[0]}",
                    )
                gt_rows, _ = mask_truth(mask)
                rec.update(truth_path=truth, error=mean_abs_error(det.rows, gt_rows))
            except BadInputError as exc:
                bad.append(dict(path=truth, reason=f"truth of {photo}: {exc.reason}"))
        records.append(rec)
        if progress is not None and (i + 1) % 25 == 0:
            progress(f"{i + 1} of {len(photos)} photos")
    detections = pd.DataFrame.from_records(records, columns=list(COLLECTION_COLUMNS) + ["seconds"])
    return detections, pd.DataFrame.from_records(bad, columns=BAD_COLUMNS)
