"""Dataset adapters: each builds the manifest rows of one data set (docs/outputs.md).

``build_manifest(dataset, out_dir, ...)`` dispatches on ``dataset["kind"]``:

- ``synthetic``: scenes rendered by :func:`skyline.synth.synthetic_manifest` (exact ground
  truth; the renderer lies above this package, so it is called from there);
- ``thesis-gt``: the thesis's own format, a photo plus a copy with the skyline drawn
  as a 1-pixel pure red line (:mod:`.thesis_gt`);
- ``sky-mask``: a folder per photo with a sky mask, 0 = sky (CH1 / GeoPose3K style,
  :mod:`.sky_mask`);
- ``ch1``: the native CH1 layout, ``NAME.png`` + ``NAME-mask.png`` + ``NAME.png.txt``
  (focal length, latitude, longitude; :mod:`.ch1`);
- ``csv``: photos plus one CSV of per-column rows (:mod:`.percolumn_csv`);
- ``geopose3k``: GeoPose3K folders with ``info.txt`` camera data (:mod:`.geopose3k`).
"""

# Imported on first use (PEP 562): the light modules of this package (image, exif) are
# imported by the command and the detector, which need neither pandas nor the adapters.
_LAZY = {
    "build_manifest": "build",
    "finish_manifest": "build",
    "count_images": "build",
    "dataset_problems": "build",
    "BadItem": "build",
    "assign_split": "split",
}

__all__ = [
    "build_manifest",
    "finish_manifest",
    "count_images",
    "dataset_problems",
    "assign_split",
    "BadItem",
]


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'skyline.data' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later look-ups skip this hook
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
