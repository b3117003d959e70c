"""Sky segmentation: the comparison of thesis chapter 6.

Masks are boolean, ``True`` = sky (see :mod:`skyline.data.masks` for the conventions
and the conversions to CH1 label images, ``0`` = sky, and to per-column skylines).

Modules
-------
masks       sky mask <-> per-column skyline, CH1 labels, resizing
postprocess Post-processing I and II (6.3.5, 6.3.6)
ale         ALE-style pixel classifier + per-column DP after Saurer et al. (6.1.1, 6.2.2)
dcsi_dp     the edge-less method: DCSI + DP, sky above the path (6.2.1)
fcn         FCN-8s-style network, and its 16s / 32s variants (6.1.2)
segnet      SegNet-style encoder-decoder with pooling indices (6.1.3)
training    training / inference / saving of the networks (torch, CPU)
evaluate    accuracy (eq. 6.3) and pixel distance (eq. 4.1), Tables 6.1 - 6.3
"""

from skyline.data.masks import (
    labels_from_sky,
    resize_sky,
    rows_from_sky,
    sky_from_labels,
    sky_from_rows,
)
from skyline.segment.postprocess import (
    column_horizon,
    fill_holes,
    postprocess,
    postprocess_1,
    postprocess_2,
    remove_small_objects,
)

__all__ = [
    "labels_from_sky",
    "resize_sky",
    "rows_from_sky",
    "sky_from_labels",
    "sky_from_rows",
    "column_horizon",
    "fill_holes",
    "postprocess",
    "postprocess_1",
    "postprocess_2",
    "remove_small_objects",
]
