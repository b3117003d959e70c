"""Train / test split rules of the ``datasets[].split`` config entry."""

import numpy as np

from ..errors import ConfigError


def assign_split(image_ids, rule, seed=0):
    """Return ``"train"`` / ``"test"`` for each id, by ``rule`` (a dict with ``mode``).

    Modes: ``all_test``, ``all_train``, ``random`` (``n_train`` images, or a
    ``fraction``, drawn with ``seed`` from the ids sorted, so the split does not depend
    on file-system order), ``list`` (``train_ids``).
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
            raise ConfigError(f"config key 'split.n_train': {n_train} exceeds the {len(ids)} images")
        order = sorted(ids)
        rng = np.random.default_rng(seed)
        train = set(np.asarray(order)[rng.permutation(len(order))[:n_train]].tolist())
        return ["train" if i in train else "test" for i in ids]
    raise ConfigError(f"config key 'split.mode': unknown mode {mode!r}")
