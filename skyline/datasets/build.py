"""Build the manifest of one configured data set."""

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..errors import BadInputError, ConfigError
from .split import assign_split


@dataclass(frozen=True)
class BadItem:
    """An input skipped under ``on_bad_input: skip``: its file and why."""

    path: str
    reason: str


def _reader(kind):
    if kind == "thesis-gt":
        from . import thesis_gt as mod
    elif kind == "sky-mask":
        from . import sky_mask as mod
    elif kind == "ch1":
        from . import ch1 as mod
    elif kind == "csv":
        from . import percolumn_csv as mod
    elif kind == "geopose3k":
        from . import geopose3k as mod
    else:
        raise ConfigError(f"config key 'datasets[].kind': unknown kind {kind!r}")
    return mod.read


def build_manifest(dataset, out_dir, seed=0, synth=None, on_bad_input="error", progress=False):
    """Manifest rows of ``dataset`` (a ``datasets[]`` config entry) as a DataFrame.

    Synthetic sets are rendered into ``out_dir`` (images and masks); real sets are
    read where they lie. Returns ``(manifest, bad_items)``; ``bad_items`` lists what
    ``on_bad_input: skip`` skipped. Raises :class:`BadInputError` naming the file
    otherwise, and when no image is left.
    """
    kind = dataset["kind"]
    name = dataset["name"]
    if kind == "synthetic":
        from ..synth import generate_dataset

        synth = synth or {}
        presets = synth.get("presets", {})
        if dataset["preset"] not in presets:
            raise ConfigError(f"config key 'datasets.{name}.preset': unknown preset {dataset['preset']!r}")
        df = generate_dataset(presets[dataset["preset"]], n_images=int(dataset["n_images"]),
                              height=int(synth.get("height", 519)), width=int(synth.get("width", 1388)),
                              seed=int(seed), out_dir=Path(out_dir), progress=progress)
        bad = []
    else:
        rows, bad_pairs = _reader(kind)(dataset, Path("."), on_bad_input=on_bad_input)
        bad = [BadItem(p, r) for p, r in bad_pairs]
        df = pd.DataFrame.from_records(rows)
    if df.empty:
        raise BadInputError(dataset.get("path", out_dir), f"data set {name!r} has no usable image")
    df = df.sort_values("image_id", kind="stable").reset_index(drop=True)
    df.insert(1, "split", assign_split(df["image_id"], dataset.get("split"), seed=seed))
    if "source" not in df.columns:
        df["source"] = dataset.get("source", name)
    if "license" not in df.columns:
        df["license"] = dataset.get("license", "synthetic (CC0)" if kind == "synthetic"
                                    else "owners' rights; research use only")
    return df, bad
