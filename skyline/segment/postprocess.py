"""Post-processing of binary sky segmentations (thesis 6.3.4 - 6.3.6).

All functions take a boolean sky mask (True = sky, see :mod:`skyline.data.masks`)
and return a new one; the input is never modified.

* :func:`fill_holes` - "sky areas that are fully surrounded by non-sky areas are
  replaced by non-sky area" (6.3.5, first operation).
* :func:`remove_small_objects` - "all small non-sky objects that have area below 50%
  of the largest non-sky object are removed, i.e. they are replaced by sky label"
  (6.3.5, second operation; also the first operation of 6.3.6).
* :func:`column_horizon` - "finds first non-sky pixel label in a column from the top
  and sets all pixels below as non-sky" (6.3.6, second operation).
* :func:`postprocess_1` = fill holes, then remove small objects (Post-processing I).
* :func:`postprocess_2` = remove small objects, then column horizon (Post-processing II).

Connectivity follows MATLAB's defaults, the thesis's environment: a hole is a sky
region that cannot be reached from the image border through 4-connected sky pixels
(``imfill(..., 'holes')``), and non-sky objects are 8-connected components
(``bwconncomp``). Both are parameters.
"""

import numpy as np
from scipy import ndimage

from skyline.data.masks import as_mask, rows_from_sky, sky_from_rows

__all__ = [
    "fill_holes",
    "remove_small_objects",
    "column_horizon",
    "postprocess_1",
    "postprocess_2",
    "postprocess",
    "POSTPROCESSING",
]

POSTPROCESSING = ("raw", "pp1", "pp2")


def _structure(connectivity):
    if connectivity == 4:
        return ndimage.generate_binary_structure(2, 1)
    if connectivity == 8:
        return ndimage.generate_binary_structure(2, 2)
    raise ValueError(f"connectivity must be 4 or 8, got {connectivity!r}")


def fill_holes(sky, connectivity=4):
    """Replace sky regions fully surrounded by non-sky with non-sky (thesis 6.3.5).

    A hole is a connected sky region (``connectivity`` 4 or 8) that does not touch the
    image border.

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.
    connectivity : {4, 8}

    Returns
    -------
    ndarray of bool (H, W)
    """
    sky = as_mask(sky)
    ground = ndimage.binary_fill_holes(~sky, structure=_structure(connectivity))
    return ~ground


def remove_small_objects(sky, min_ratio=0.5, connectivity=8):
    """Relabel as sky every non-sky object smaller than ``min_ratio`` x the largest (6.3.5).

    Objects are connected non-sky components (``connectivity`` 4 or 8); an object with
    area strictly below ``min_ratio * max_area`` becomes sky. A mask without non-sky
    pixels is returned unchanged.

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.
    min_ratio : float
    connectivity : {4, 8}

    Returns
    -------
    ndarray of bool (H, W)
    """
    sky = as_mask(sky)
    labels, n = ndimage.label(~sky, structure=_structure(connectivity))
    if n <= 1:
        return sky.copy()
    areas = np.bincount(labels.ravel())
    areas[0] = 0
    small = areas < min_ratio * areas.max()
    small[0] = False
    return sky | small[labels]


def column_horizon(sky):
    """Everything below the first non-sky pixel of each column becomes non-sky (6.3.6).

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.

    Returns
    -------
    ndarray of bool (H, W)
    """
    sky = as_mask(sky)
    return sky_from_rows(rows_from_sky(sky), sky.shape[0], nan_as="sky")


def postprocess_1(sky, min_ratio=0.5, hole_connectivity=4, object_connectivity=8):
    """Post-processing I (thesis 6.3.5): fill holes, then remove small non-sky objects.

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.
    min_ratio : float
        :func:`remove_small_objects`'s.
    hole_connectivity, object_connectivity : {4, 8}
        Of :func:`fill_holes` and :func:`remove_small_objects`.

    Returns
    -------
    ndarray of bool (H, W)
    """
    filled = fill_holes(sky, connectivity=hole_connectivity)
    return remove_small_objects(filled, min_ratio=min_ratio, connectivity=object_connectivity)


def postprocess_2(sky, min_ratio=0.5, object_connectivity=8):
    """Post-processing II (thesis 6.3.6): remove small non-sky objects, then the column
    horizon.

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.
    min_ratio : float
    object_connectivity : {4, 8}

    Returns
    -------
    ndarray of bool (H, W)
    """
    cleaned = remove_small_objects(sky, min_ratio=min_ratio, connectivity=object_connectivity)
    return column_horizon(cleaned)


def postprocess(sky, kind, min_ratio=0.5, hole_connectivity=4, object_connectivity=8):
    """A post-processing of chapter 6 by name: ``"raw"`` (a copy), ``"pp1"`` or ``"pp2"``.

    Parameters
    ----------
    sky : array_like of bool (H, W)
        True = sky.
    kind : {"raw", "pp1", "pp2"}
    min_ratio, hole_connectivity, object_connectivity
        :func:`postprocess_1`'s and :func:`postprocess_2`'s.

    Returns
    -------
    ndarray of bool (H, W)

    Raises
    ------
    ValueError
        An unknown kind.
    """
    if kind == "raw":
        return as_mask(sky).copy()
    if kind == "pp1":
        return postprocess_1(sky, min_ratio, hole_connectivity, object_connectivity)
    if kind == "pp2":
        return postprocess_2(sky, min_ratio, object_connectivity)
    raise ValueError(f"post-processing must be one of {POSTPROCESSING}, got {kind!r}")
