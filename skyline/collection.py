"""Photo collections in shards: which photos go into which job, and the summary figure
(workflow target ``detect_collection``; the photos are found and detected by
:mod:`skyline.data.collection`).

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

import numpy as np

__all__ = ["is_boundary", "shard_photos", "least_confident", "summary_figure"]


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
        Photo paths (relative to the collection folder, as :func:`skyline.data.collection.find_photos`
        gives them); duplicates are dropped.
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
        ax.set_title(f"{err.size} photos with truth: median {np.median(err):.2f} px, "
                     f"{100 * np.mean(err < 5):.0f} % < 5 px", fontsize=9)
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
    fig.suptitle("Collection: confidence, error where truth exists, the least confident photos",
                 fontsize=10)
    fig.tight_layout()
    return fig
