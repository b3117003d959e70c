"""Train / test split rules of the ``datasets[].split`` config entry."""

import numpy as np

from skyline.errors import ConfigError


def assign_split(image_ids, rule, seed=0):
    """Return ``"train"`` / ``"test"`` for each id, by ``rule`` (a dict with ``mode``).

    Modes: ``all_test``, ``all_train``, ``random`` (``n_train`` images, or a
    ``fraction``, drawn with ``seed`` from the ids sorted, so the split does not depend
    on file-system order), ``list`` (``train_ids``).

    Parameters
    ----------
    image_ids : sequence of str
    rule : dict or None
        ``mode`` and its keys (``n_train`` / ``fraction``, ``train_ids``); None:
        ``all_test``.
    seed : int

    Returns
    -------
    list of str
        ``"train"`` or ``"test"`` per id, in the order of ``image_ids``.
    """
    ids = [str(i) for i in image_ids]
    rule = dict(rule or {"mode": "all_test"})
    mode = rule.get("mode", "all_test")
    if mode == "all_test":
        return ["test"] * len(ids)
    if mode == "all_train":
        return ["train"] * len(ids)
    if mode == "list":
        train = set(rule.get("train_ids", []))
        unknown = sorted(train - set(ids))
        if unknown:
            raise ConfigError(f"config key 'split.train_ids': unknown image id(s) {unknown[:5]}")
        return ["train" if i in train else "test" for i in ids]
    if mode == "random":
        if "n_train" in rule:
            n_train = int(rule["n_train"])
        elif "fraction" in rule:
            n_train = int(round(float(rule["fraction"]) * len(ids)))
        else:
            raise ConfigError("config key 'split': mode random needs n_train or fraction")
        if n_train > len(ids):
            raise ConfigError(
                f"config key 'split.n_train': {n_train} exceeds the {len(ids)} images"
            )
        order = sorted(ids)
        rng = np.random.default_rng(seed)
        train = set(np.asarray(order)[rng.permutation(len(order))[:n_train]].tolist())
        return ["train" if i in train else "test" for i in ids]
    raise ConfigError(f"config key 'split.mode': unknown mode {mode!r}")


def location_groups(lat, lon, radius_m=2000.0):
    """Groups of camera places for cross-validation: photos within ``radius_m`` of each
    other (single linkage, great-circle distance on a sphere of radius 6371 km) share a
    group, so no fold tests on a place it trained on.

    Parameters
    ----------
    lat, lon : array_like (n,)
        Camera positions in degrees; a NaN position is a group of its own.
    radius_m : float

    Returns
    -------
    groups : ndarray of int (n,)
        Group labels ``0 .. k-1``, numbered in order of first appearance.
    """
    lat = np.radians(np.asarray(lat, dtype=np.float64))
    lon = np.radians(np.asarray(lon, dtype=np.float64))
    n = len(lat)
    dlat = lat[:, None] - lat[None, :]
    dlon = lon[:, None] - lon[None, :]
    a = np.sin(dlat / 2) ** 2 + np.cos(lat[:, None]) * np.cos(lat[None, :]) * np.sin(dlon / 2) ** 2
    dist = 2.0 * 6371000.0 * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))
    near = dist <= float(radius_m)  # NaN compares False: unknown places stand alone
    label = np.full(n, -1, dtype=np.int64)
    k = 0
    for i in range(n):
        if label[i] >= 0:
            continue
        stack, label[i] = [i], k
        while stack:
            j = stack.pop()
            for m in np.flatnonzero(near[j] & (label < 0)):
                label[m] = k
                stack.append(m)
        k += 1
    return label


def group_folds(groups, n_folds=5, seed=0):
    """Fold index (0 .. n_folds-1) of every item, whole groups per fold, the folds balanced
    by item count (largest groups first, each to the currently smallest fold; ties of
    equal size ordered by a seeded shuffle).

    Parameters
    ----------
    groups : array_like (n,)
        A group label per item (camera places).
    n_folds : int
        At most the number of groups.
    seed : int

    Returns
    -------
    ndarray of int64 (n,)
    """
    groups = np.asarray(groups)
    uniq, counts = np.unique(groups, return_counts=True)
    n_folds = max(1, min(int(n_folds), len(uniq)))
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(uniq))
    order = order[np.argsort(-counts[order], kind="stable")]
    sizes = np.zeros(n_folds, dtype=np.int64)
    fold_of = {}
    for g in order:
        f = int(np.argmin(sizes))
        fold_of[uniq[g]] = f
        sizes[f] += counts[g]
    return np.array([fold_of[g] for g in groups], dtype=np.int64)
