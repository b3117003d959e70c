"""Sky segmentation by the edge-less method: DCSI + DP, sky above the path (thesis 6.2.1).

The DCSI of the image (:func:`skyline.edgeless.dcsi.dcsi`, a classifier trained on 16x16
normalized intensity patches of the training split) is taken as a dense graph and the
shortest path from the left-most to the right-most column (thesis 3.5.3,
:func:`skyline.edgeless.dcsi.detect_path`) is the skyline; every pixel above the path is sky,
the path and everything below it non-sky (the path row is the first non-sky row, as in
:mod:`skyline.data.masks`).
"""

import numpy as np

from skyline.data.masks import sky_from_rows

__all__ = ["segment_dcsi"]


def segment_dcsi(image, model, delta=1, link_weight=0.0, score_norm="minmax"):
    """Sky mask and skyline of one image by DCSI + DP.

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        Any image (converted to grey by the DCSI).
    model : classifier
        A DCSI classifier (:func:`skyline.edgeless.dcsi.load_model`).
    delta : int
        The DP neighbourhood (thesis 3.5.3: 1).
    link_weight : float
        Link cost per row of displacement: 0 (the default) is 3.5.3's "zero costs",
        1 is eq. 3.15's ``|i - k|`` (see :func:`skyline.edgeless.dcsi.detect_path`).
    score_norm : str
        DCSI score normalization (thesis 3.5.1: "minmax").

    Returns
    -------
    sky : ndarray of bool (H, W)
        True above the path.
    rows : ndarray of float32 (W,)
        The path row per column.
    """
    from skyline.edgeless.dcsi import dcsi, detect_path

    score = dcsi(image, model, score_norm=score_norm)
    res = detect_path(score, delta=delta, link_weight=link_weight)
    rows = np.asarray(res.rows, dtype=np.float32)
    return sky_from_rows(rows, score.shape[0], nan_as="sky"), rows
