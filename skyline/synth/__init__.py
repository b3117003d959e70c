"""Synthetic mountain scenes with exact ground truth (the embedded default data).

Terrain (:mod:`.terrain`, or a real DEM via :mod:`skyline.geoloc.dem`) is ray-cast through a
pinhole camera (:mod:`skyline.geoloc.camera`, :mod:`.raycast`), shaded with sky, clouds, haze,
materials and lighting (:mod:`.scene`) and passed through a camera model
(:mod:`.camera_fx`). :func:`generate_dataset` renders a preset's data set and returns its
manifest rows; :func:`synthetic_manifest` makes them the manifest of a configured data set.
"""

from skyline.synth.dataset import (
    DEFAULTS,
    generate_dataset,
    merge_preset,
    render_one,
    synthetic_manifest,
)
from skyline.synth.raycast import (
    HeightField,
    cast,
    horizon_tangents,
    skyline_rows,
    subpixel_skyline,
)

__all__ = [
    "generate_dataset",
    "synthetic_manifest",
    "merge_preset",
    "render_one",
    "DEFAULTS",
    "HeightField",
    "cast",
    "horizon_tangents",
    "skyline_rows",
    "subpixel_skyline",
]
