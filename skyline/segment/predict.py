"""One image segmented into sky and ground by any method of the chapter 6 comparison
(rule ``segment_predict``): the edge-less DCSI + DP (6.2.1), the ALE-style pixel
classifier (6.2.2) or a network (FCN, 6.2.3; SegNet, 6.2.4)."""

from __future__ import annotations

import numpy as np

from skyline.data.masks import rows_from_sky

__all__ = ["NETWORKS", "SEGMENT_METHODS", "segment_sky"]

#: The networks of :mod:`skyline.segment.training`.
NETWORKS = ("fcn8s", "fcn16s", "fcn32s", "segnet")
#: Every method :func:`segment_sky` runs.
SEGMENT_METHODS = ("dcsi", "ale") + NETWORKS


def segment_sky(image, method, model, settings=None, seed=0, work_width=None):
    """Sky mask and skyline of one image by one segmentation method (thesis 6.2).

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
        The photo.
    method : str
        One of :data:`SEGMENT_METHODS`.
    model : object
        The method's model: the patch classifier of the DCSI (``dcsi``), the trained
        ExtraTreesClassifier (``ale``) or the network
        (:func:`skyline.segment.training.load_network`).
    settings : dict, optional
        ``dcsi``: ``delta``, ``link_weight``, ``score_norm``
        (:func:`skyline.segment.dcsi_dp.segment_dcsi`); ``ale``: the fields of
        :class:`skyline.segment.ale.ALEParams` but ``seed``; unused by the networks.
    seed : int
        The ALE parameters' seed.
    work_width : int, optional
        The width an FCN works at (None: the image's).

    Returns
    -------
    sky : ndarray of bool (H, W)
        True = sky.
    rows : ndarray of float32 (W,)
        The skyline: the DP path (``dcsi``, ``ale``) or the first non-sky row of the mask
        (the networks); NaN in a column without one (a row at or below the image's bottom).

    Raises
    ------
    ValueError
        For an unknown method, or a mask whose shape is not the image's.
    """
    settings = dict(settings or {})
    # each method imports only what it needs (torch and scikit-learn are slow to import)
    if method == "dcsi":
        from skyline.segment.dcsi_dp import segment_dcsi

        sky, rows = segment_dcsi(
            image,
            model,
            delta=settings["delta"],
            link_weight=settings["link_weight"],
            score_norm=settings["score_norm"],
        )
    elif method == "ale":
        from skyline.segment import ale

        sky, rows = ale.segment_ale(model, image, ale.ALEParams(**settings, seed=seed))
    elif method in NETWORKS:
        from skyline.segment.training import predict_sky

        sky = predict_sky(model, image, work_width=work_width)
        rows = rows_from_sky(sky)
    else:
        raise ValueError(
            f"unknown segmentation method {method!r}; choose one of {list(SEGMENT_METHODS)}"
        )
    if sky.shape != image.shape[:2]:
        raise ValueError(f"{method} returned a {sky.shape} mask for a {image.shape[:2]} image")
    rows = np.where(np.asarray(rows) >= sky.shape[0], np.nan, rows).astype(np.float32)
    return sky, rows
