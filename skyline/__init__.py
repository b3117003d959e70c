"""skyline: mountainous skyline detection and visual geo-localization.

A reference implementation of Ahmad, "Machine Learning based Mountainous Skyline
Detection and Visual Geo-Localization": edge-based and edge-less (DCSI) skyline
detection with dynamic programming, their fusion, path verification, sky
segmentation and camera orientation by PSO against a DEM.
"""

__version__ = "0.1.0"


def __getattr__(name):
    # `skyline.detect(image)` without importing torch and the models at `import skyline`.
    if name == "detect":
        import importlib

        return importlib.import_module(".detect", __name__)  # callable: see skyline.detect
    if name == "localize":  # `skyline.localize(photo, lat, lon, ...)`, chapter 7
        from .geolocate import localize

        return localize
    raise AttributeError(f"module 'skyline' has no attribute {name!r}")
