"""``skyline.detect(image)``: :func:`detect` and :func:`detect_band_weights`, the entry
points of :mod:`skyline.detection` (its docstring describes the methods and the result).

Each call checks the photo, resolves its :class:`skyline.detection.DetectParams` once
against the shipped cards (:meth:`skyline.detection.DetectParams.resolve`), bounds the
working size (:func:`skyline.detection.working_shape`) and runs the thesis pipeline
(:mod:`skyline.detection.thesis`) or the context pipeline
(:mod:`skyline.detection.contextual`).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from skyline.data.image import MAX_PIXELS, check_image, load_image, to_gray
from skyline.detection.contextual import context_costs, context_path, detect_context
from skyline.detection.methods import resolve_method
from skyline.detection.models import shipped_parameters
from skyline.detection.params import DetectParams
from skyline.detection.resize import to_photo_size, to_work_size, working_shape
from skyline.detection.thesis import detect_thesis
from skyline.edgeless import dcsi as _dcsi

__all__ = ["detect", "detect_band_weights", "model_problem"]


def detect(
    image,
    method="default",
    params=None,
    *,
    model=None,
    context_model=None,
    verifier="shipped",
    score=None,
    edges=None,
    gr=None,
):
    """Detect the skyline of ``image`` (array of any layout / dtype, or a file path).

    Parameters
    ----------
    image : ndarray or str or Path
        The photo; checked first (:func:`skyline.data.image.check_image`): an empty,
        2-channel, non-image dtype, smaller than 32x32 or larger than 100-megapixel
        input raises :class:`skyline.errors.BadInputError` naming it.
    method : str
        ``"default"`` (the shipped card's) or one of :data:`skyline.detection.METHODS`
        (the :mod:`skyline.detection` docstring).
    params : DetectParams, optional
        Parameters; the shipped ones when None (or for every field left None).
    model : SVMModel or PatchCNN, optional
        The patch classifier (3.4.1); default: the shipped one of the method's classifier,
        for a ``ctx+cnn-*`` method the CNN trained on real photos
        (:func:`skyline.detection.default_context_patches`) when the context card ships one.
    context_model : SkyContextNet, optional
        The sky network of a ``ctx+`` method (default: the shipped one). It is run at
        ``params.ctx_work_width``, else at the width it was trained at (its
        ``work_width``, stored in its file by :func:`skyline.context.train_context_net`),
        else at the shipped network's width (384 px).
    verifier : "shipped" or GaussianClassifier or dict or path or None
        ``"shipped"``: the shipped verifier of the method, used only with the shipped
        model, cost parameters and no precomputed maps; a classifier / dict / ``.npz``
        path (:func:`skyline.confidence.verify.save_classifiers`); None: no verification (confidence
        NaN).
    score, edges, gr : ndarray (H, W), optional
        Precomputed DCSI of ``image`` with the method's model and ``score_norm``
        (3.5.1), edge map and G_r cost of the fusions (:mod:`skyline.edges.msee`,
        :mod:`skyline.edges.costs`); computed when not given. Only at the working size (a photo
        within ``params.max_work_pixels``).

    Returns
    -------
    Detection
        ``rows`` at the photo's width (also for a photo detected at a bounded working
        size; ``cost_mean`` / ``cost_std`` / ``total_cost`` are then those of the
        working-size path).

    Examples
    --------
    A bright sky over dark ground, its skyline on row 24 (the first ground row), found by
    the DCSI of the shipped SVM fused with Canny edges (Table 4.6) and judged by the
    shipped verifier:

    >>> import numpy as np
    >>> from skyline.detection import detect
    >>> photo = np.full((64, 160), 40, dtype=np.uint8)
    >>> photo[:24] = 210
    >>> found = detect(photo, "svm-dcsi+canny")
    >>> found.verdict, (found.start_col, found.end_col), found.rows.shape
    ('horizon', (0, 159), (160,))
    >>> bool(np.all(np.abs(found.rows - 24) <= 2))
    True
    """
    params = DetectParams() if params is None else params
    if not isinstance(params, DetectParams):
        raise TypeError(f"params must be a DetectParams, got {type(params).__name__}")
    image, source = _checked_photo(image)
    t0 = time.perf_counter()
    card = shipped_parameters()
    # "default" with a model of one's own: the shipped thesis method with its classifier
    kind = (
        ("cnn" if _dcsi.is_cnn(model) else "svm")
        if model is not None and method == "default"
        else None
    )
    method = resolve_method(method, card, kind)
    resolved = params.resolve(
        method, card, net_width=_own_width(context_model), verified=verifier is not None
    )
    shape = image.shape[:2]
    small = working_shape(shape, resolved.max_work_pixels)
    if small != shape:
        if score is not None or edges is not None or gr is not None:
            raise ValueError(
                f"{source}: score / edges / gr are given at {shape[0]}x{shape[1]}, but the photo "
                "is "
                f"detected at {small[0]}x{small[1]} (max_work_pixels={params.max_work_pixels}); "
                "pass params=DetectParams(max_work_pixels=None)"
            )
        image = to_work_size(image, small)
    gray = to_gray(image)  # the one grey conversion of the call: every stage takes it
    if resolved.context:
        det = detect_context(
            image,
            gray,
            resolved,
            model,
            edges=edges,
            score=score,
            context_model=context_model,
            verifier=verifier,
        )
    else:
        det = detect_thesis(
            gray, resolved, model, score=score, edges=edges, gr=gr, verifier=verifier
        )
    if small != shape:
        det = to_photo_size(det, small, shape)
    return replace(det, seconds=time.perf_counter() - t0)


def detect_band_weights(
    image, weights, method="default", params=None, *, model=None, context_model=None
):
    """Full-width detections of a ``ctx+`` method at several band weights (ours).

    The same as ``detect(image, method, replace(params, ctx_weight=w),
    model=model, context_model=context_model, verifier=None)`` for each ``w`` in ``weights``, bit
    for bit, but the sky network, the DCSI and the edges (everything but the DP and the
    verdict) are computed once: the band weight's grouped cross-validation
    (:func:`skyline.experiments.crossval.weight_crossval`) runs each photo at every weight of
    ``context.weight_grid``.

    Parameters
    ----------
    image : ndarray or str or Path
        The photo (:func:`detect`).
    weights : sequence of float
        Band weights (``DetectParams.ctx_weight``), each >= 0.
    method : str
        ``"default"`` (the shipped card's, a ``ctx+`` method) or a ``ctx+`` method.
    params : DetectParams, optional
        The other parameters (``ctx_weight`` is ignored).
    model : PatchCNN or SVMModel, optional
        The patch classifier of the DCSI (default: the shipped one of the ``ctx+`` methods).
    context_model : SkyContextNet, optional
        The sky network (default: the shipped one).

    Returns
    -------
    list of Detection
        One per weight, in order (no verification: ``confidence`` NaN).
    """
    params = DetectParams() if params is None else params
    weights = [float(w) for w in weights]
    if any(not w >= 0 for w in weights):
        raise ValueError(f"band weights must be >= 0, got {weights}")
    image, _ = _checked_photo(image)
    card = shipped_parameters()
    resolved = params.resolve(method, card, net_width=_own_width(context_model), verified=False)
    if not resolved.context:
        raise ValueError(f"band weights need a ctx+ method, got {resolved.method!r}")
    shape = image.shape[:2]
    small = working_shape(shape, resolved.max_work_pixels)
    image = to_work_size(image, small)
    gray = to_gray(image)
    cost, band, p_sky = context_costs(image, gray, resolved, model, context_model=context_model)
    out = []
    for w in weights:
        det = context_path(cost + w * band, p_sky, resolved, verifier=None)
        out.append(to_photo_size(det, small, shape) if small != shape else det)
    return out


def model_problem(model, method="default"):
    """Why a patch ``model`` of one's own cannot serve ``method``, or None when it can: an
    SVM for a CNN method (``"cnn-dcsi"``, ``"ctx+cnn-dcsi+msee"``) or the other way round.
    Checked once for a batch, before any photo (``skyline detect --model``), instead of
    failing on each.

    Parameters
    ----------
    model : SVMModel or PatchCNN
        As :func:`detect` takes it (:func:`skyline.edgeless.dcsi.load_model`).
    method : str
        As :func:`detect` takes it; ``"default"`` with a model: the shipped thesis method
        with the model's classifier (its ``ctx+`` default keeps its own).

    Returns
    -------
    str or None
        One line, e.g. ``"an SVM model, but method 'cnn-dcsi' needs a CNN model"``.
    """
    kind = "cnn" if _dcsi.is_cnn(model) else "svm"
    card = shipped_parameters()
    resolved = DetectParams().resolve(resolve_method(method, card, kind), card, verified=False)
    if resolved.classifier is None or resolved.classifier == kind:
        return None  # a bnd+ method has no patch classifier: the model is not used
    name = {"svm": "an SVM", "cnn": "a CNN"}
    needs = name[resolved.classifier]
    return f"{name[kind]} model, but method {resolved.method!r} needs {needs} model"


def _own_width(context_model):
    """The width a sky network of one's own was trained at (None: the shipped network's,
    whose width is the card's)."""
    return getattr(context_model, "work_width", None) if context_model is not None else None


def _checked_photo(image):
    """``(image, source)``: the photo read if a path, refused if it is no photo before any
    work (:func:`skyline.data.image.check_image`: shape, dtype, size)."""
    source = str(image) if isinstance(image, (str, Path)) else "image"
    if isinstance(image, (str, Path)):
        image = load_image(image, max_pixels=MAX_PIXELS)
    return check_image(image, source), source
