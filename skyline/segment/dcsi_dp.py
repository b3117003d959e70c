"""Sky segmentation by the edge-less method: DCSI + DP, sky above the path (thesis 6.2.1).

The DCSI of the image (:func:`skyline.dcsi.dcsi`, a classifier trained on 16x16
normalized intensity patches of the training split) is taken as a dense graph and the
shortest path from the left-most to the right-most column (thesis 3.5.3,
:func:`skyline.dcsi.detect_path`) is the skyline; every pixel above the path is sky,
the path and everything below it non-sky (the path row is the first non-sky row, as in
:mod:`skyline.segment.masks`).
"""

import numpy as np

from .masks import sky_from_rows

__all__ = ["segment_dcsi"]


def segment_dcsi(image, model, delta=1, link_weight=1.0, score_norm="minmax"):
    """Sky mask and skyline of one image by DCSI + DP.

    Parameters
    ----------
    image : any image (converted to grey by the DCSI).
    model : a DCSI classifier (:func:`skyline.dcsi.load_model`).
    delta, link_weight : the DP neighbourhood and link cost (thesis 3.5.3: 1 and eq. 3.15).
    score_norm : DCSI score normalization (thesis 3.5.1: "minmax").

    Returns
    -------
    sky : bool (H, W); rows : float32 (W,) (the path row per column).
    """
    from ..dcsi import dcsi, detect_path

    score = dcsi(image, model, score_norm=score_norm)
    res = detect_path(score, delta=delta, link_weight=link_weight)
    rows = np.asarray(res.rows, dtype=np.float32)
    return sky_from_rows(rows, score.shape[0], nan_as="sky"), rows
