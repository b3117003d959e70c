"""skyline: mountainous skyline detection and visual geo-localization.

A reference implementation of Ahmad, "Machine Learning based Mountainous Skyline
Detection and Visual Geo-Localization": edge-based and edge-less (DCSI) skyline
detection with dynamic programming, their fusion, path verification, sky
segmentation and camera orientation by PSO against a DEM.

``skyline.detect(image, method=..., params=skyline.DetectParams(...))`` is
:func:`skyline.detection.detect`; ``skyline.localize(photo, lat, lon, ...)`` is
:func:`skyline.geoloc.localize.localize` (chapter 7); ``skyline.locate(photo, focal_px=...,
near=(lat, lon), dem_dir=...)`` is :func:`skyline.geoloc.locate.locate` (the position).
"""

__version__ = "0.2.0"

# Imported on first use, so that `import skyline` loads neither the models nor numba.
_LAZY = {
    "detect": ("detection", "detect"),
    "DetectParams": ("detection", "DetectParams"),
    "Detection": ("detection", "Detection"),
    "localize": ("geoloc.localize", "localize"),
    "locate": ("geoloc.locate", "locate"),
}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(f".{module}", __name__), attr)
        globals()[name] = value  # later look-ups skip this hook
        return value
    raise AttributeError(f"module 'skyline' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
