"""Build the manifest of one configured data set."""

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from skyline.data.split import assign_split
from skyline.errors import BadInputError, ConfigError


@dataclass(frozen=True)
class BadItem:
    """An input skipped under ``on_bad_input: skip``: its file and why."""

    path: str
    reason: str


def _adapter(kind):
    if kind == "thesis-gt":
        from skyline.data import thesis_gt as mod
    elif kind == "sky-mask":
        from skyline.data import sky_mask as mod
    elif kind == "ch1":
        from skyline.data import ch1 as mod
    elif kind == "csv":
        from skyline.data import percolumn_csv as mod
    elif kind == "geopose3k":
        from skyline.data import geopose3k as mod
    else:
        raise ConfigError(f"config key 'datasets[].kind': unknown kind {kind!r}")
    return mod


def count_images(dataset):
    """How many images a real data set offers, by listing its folder(s): no image is
    decoded, so this is cheap enough for a dry run.

    Parameters
    ----------
    dataset : dict
        A ``datasets[]`` config entry of a real kind (not ``synthetic``).

    Returns
    -------
    int
        The number of manifest rows :func:`build_manifest` would try; an upper bound
        of the rows it writes (unreadable inputs are skipped under
        ``on_bad_input: skip``).

    Raises
    ------
    BadInputError
        When a folder of the data set does not exist (named in the message).
    """
    return len(_adapter(dataset["kind"]).list_items(dataset))


def dataset_problems(datasets):
    """What makes the real data sets of a config unusable, found before any work: a
    folder that does not exist (unless the set is ``optional``), and a split that asks
    for more training images than the folder holds (thesis 4.1: the train / test split
    of each set). One line each, naming the key, the folder and the counts.

    Images are counted by listing the folders (:func:`count_images`), so this is cheap.
    Optional sets whose folder is absent are skipped (the workflow leaves them out), as
    are synthetic ones (their size is the ``n_images`` key, checked by
    :func:`skyline.config.cross_field_problems`).

    Parameters
    ----------
    datasets : list of dict
        The ``datasets`` list of the config, in its order (the index names the key).

    Returns
    -------
    list of str
        One message per problem, empty when every split fits.
    """
    out = []
    for i, d in enumerate(datasets):
        if d.get("kind") == "synthetic":
            continue
        if not d.get("path") or not Path(d["path"]).is_dir():
            if not d.get("optional", False):
                out.append(
                    f"config key 'datasets[{i}].path': folder {d.get('path')} of data set "
                    f"{d.get('name')!r} does not exist or is not a folder (set optional: "
                    "true to skip the data set when it is absent)"
                )
            continue
        split = d.get("split") or {}
        if "n_train" not in split:
            continue
        try:
            n = count_images(d)
        except BadInputError as exc:
            out.append(f"config key 'datasets[{i}].path': {exc}")
            continue
        if split["n_train"] > n:
            out.append(
                f"config key 'datasets[{i}].split.n_train': {split['n_train']} exceeds the {n} "
                f"images of data set {d.get('name')!r} in {d['path']}"
            )
    return out


def build_manifest(dataset, out_dir, seed=0, on_bad_input="error"):
    """Manifest rows of the real data set ``dataset`` (a ``datasets[]`` config entry) as a
    DataFrame, read where its photos lie.

    Synthetic sets are rendered by :func:`skyline.synth.synthetic_manifest`, which ends in
    :func:`finish_manifest` as this does. Returns ``(manifest, bad_items)``; ``bad_items``
    lists what ``on_bad_input: skip`` skipped. Raises :class:`BadInputError` naming the
    file otherwise, and when no image is left.

    Parameters
    ----------
    dataset : dict
        The ``datasets[]`` config entry (``name``, ``kind``, ``path``, ...).
    out_dir : str or Path
        The data set's results folder (named when the set has no usable image).
    seed : int
        The seed of the train / test split.
    on_bad_input : {"error", "skip"}

    Returns
    -------
    manifest : pandas.DataFrame
        The manifest contract of :mod:`skyline.data.io`.
    bad_items : list of BadItem
        ``path`` and ``reason`` of each skipped input.

    Raises
    ------
    ConfigError
        An unknown kind, or ``synthetic``.
    BadInputError
        Naming the file, or the data set when no image is left.

    Examples
    --------
    A CH1-style folder of one photo, its sky mask (0 = sky) and its camera file:

    >>> import tempfile
    >>> from pathlib import Path
    >>> import cv2
    >>> import numpy as np
    >>> tmp = tempfile.TemporaryDirectory()
    >>> folder = Path(tmp.name)
    >>> photo = np.full((40, 64, 3), 200, np.uint8)
    >>> photo[25:] = 60
    >>> mask = np.where(np.arange(40)[:, None] >= 25, 255, 0).astype(np.uint8).repeat(64, 1)
    >>> cv2.imwrite(str(folder / "IMG_1.png"), photo)
    True
    >>> cv2.imwrite(str(folder / "IMG_1-mask.png"), mask)
    True
    >>> _ = (folder / "IMG_1.png.txt").write_text("700\\n46.5\\n8.5\\n")
    >>> dataset = {"name": "mine", "kind": "ch1", "path": str(folder)}
    >>> manifest, skipped = build_manifest(dataset, folder)
    >>> manifest[["image_id", "split", "width", "height", "has_horizon"]].to_dict("records")
    [{'image_id': 'IMG_1', 'split': 'test', 'width': 64, 'height': 40, 'has_horizon': True}]
    >>> float(manifest.loc[0, "lat"]), float(manifest.loc[0, "focal_px"])
    (46.5, 700.0)
    >>> float(manifest.loc[0, "gt_rows"][0]), skipped
    (25.0, [])
    >>> tmp.cleanup()
    """
    if dataset["kind"] == "synthetic":
        raise ConfigError(
            f"config key 'datasets.{dataset['name']}.kind': synthetic sets are rendered "
            "by skyline.synth.synthetic_manifest"
        )
    rows, bad_pairs = _adapter(dataset["kind"]).read(dataset, Path("."), on_bad_input=on_bad_input)
    df = finish_manifest(pd.DataFrame.from_records(rows), dataset, out_dir, seed=seed)
    return df, [BadItem(p, r) for p, r in bad_pairs]


def finish_manifest(df, dataset, out_dir, seed=0):
    """The manifest of a data set from its rows: sorted by ``image_id``, with the train /
    test ``split`` of the config (thesis 4.1), ``source`` and ``license``.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per image (the adapters' or the renderer's records).
    dataset : dict
        The ``datasets[]`` config entry.
    out_dir : str or Path
        Named when ``df`` is empty.
    seed : int
        The seed of the random split.

    Returns
    -------
    pandas.DataFrame
        A new frame; ``df`` is not modified.

    Raises
    ------
    BadInputError
        When ``df`` is empty (the data set has no usable image).
    """
    name = dataset["name"]
    if df.empty:
        raise BadInputError(dataset.get("path", out_dir), f"data set {name!r} has no usable image")
    df = df.sort_values("image_id", kind="stable").reset_index(drop=True)
    df.insert(1, "split", assign_split(df["image_id"], dataset.get("split"), seed=seed))
    if "source" not in df.columns:
        df["source"] = dataset.get("source", name)
    if "license" not in df.columns:
        df["license"] = dataset.get(
            "license",
            "synthetic (CC0)"
            if dataset["kind"] == "synthetic"
            else "owners' rights; research use only",
        )
    return df
