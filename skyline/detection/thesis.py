"""The thesis pipeline of :func:`skyline.detection.detect`: the DCSI or mDCSI of a patch
classifier, alone or fused with edges (3.5, 4.5.5), the DP between the visible extent's
columns (5.2) and the verdict of the shipped path verifier (4.5.7, 5.1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from skyline.confidence import assess as _confidence
from skyline.confidence import partial as _partial
from skyline.confidence import verify as _verify
from skyline.detection.methods import parse_method
from skyline.detection.models import default_model, shipped_parameters, shipped_verifiers
from skyline.detection.params import DetectParams
from skyline.detection.result import Detection
from skyline.edgeless import dcsi as _dcsi
from skyline.edgeless import fusion as _fusion

__all__ = ["thesis_cost", "score_and_cost", "thesis_dcsi", "detect_thesis"]


def thesis_cost(
    gray, method, model=None, p=None, params=None, *, score=None, edges=None, gr=None, region=None
):
    """Score map and DP nodal cost of a thesis method on a grey image.

    Parameters
    ----------
    gray : ndarray of float64 (H, W)
        Grey levels in [0, 1] (:func:`skyline.data.image.to_gray`).
    method : str
        A thesis method (``"cnn-dcsi+msee"``, :func:`skyline.detection.parse_method`).
    model : SVMModel or PatchCNN, optional
        Default: the shipped model of the method's classifier.
    p : dict, optional
        The shipped parameters (:func:`skyline.detection.shipped_parameters`, read when None).
    params : DetectParams, optional
        Overrides of ``p`` (``score_norm``, ``m``, ``c``, ``boost``, ``w2``).
    score, edges, gr : ndarray (H, W), optional
        Precomputed DCSI, edge map, G_r cost (used when given).
    region : ndarray of bool (H, W), optional
        The DCSI and the edges only there (:func:`skyline.context.evidence_region`).

    Returns
    -------
    score : ndarray of float64 (H, W)
        The DCSI (3.5.1), or the mDCSI (eq. 3.13) for ``*-mdcsi``.
    cost : ndarray of float64 (H, W)
        ``1 - S`` (eqs. 3.12 / 3.14) or the fusion with edges / G_r (eqs. 4.2 / 4.3 /
        3.11).
    """
    p = shipped_parameters() if p is None else p
    params = DetectParams() if params is None else params
    parse_method(method)  # a thesis method: a ctx+ name is refused here
    resolved = params.resolve(method, p, verified=False)
    return score_and_cost(gray, resolved, model, score=score, edges=edges, gr=gr, region=region)


def score_and_cost(gray, params, model=None, *, score=None, edges=None, gr=None, region=None):
    """The score map (3.5.1, eq. 3.13) and the nodal cost (eqs. 3.12 / 3.14, the fusions of
    4.5.5: eqs. 4.2 / 4.3 / 3.11) of :func:`thesis_cost`, from resolved parameters; for a
    ``ctx+`` method, those of its base method.

    Parameters
    ----------
    gray : ndarray of float64 (H, W)
    params : ResolvedParams
        Of a thesis method or of ``ctx+`` and a thesis method
        (:meth:`skyline.detection.DetectParams.resolve`).
    model : SVMModel or PatchCNN, optional
        Default: the shipped model of the method's classifier.
    score, edges, gr, region : ndarray (H, W), optional
        As :func:`thesis_cost`'s.

    Returns
    -------
    score, cost : ndarray of float64 (H, W)
        As :func:`thesis_cost`'s.

    Raises
    ------
    ValueError
        A ``model`` of the other classifier kind.
    """
    clf = params.classifier
    if model is not None and (clf == "cnn") != _dcsi.is_cnn(model):
        raise ValueError(f"method {params.base!r} needs a {clf} model")
    if score is None:
        score = thesis_dcsi(gray, params, model, region)
    score = np.asarray(score, np.float64)
    if params.score_map == "mdcsi":
        score = _dcsi.mdcsi(score, m=params.m, c=params.c)
    if params.fusion is None:
        cost = _dcsi.score_to_cost(score)
    elif params.fusion == "gr":
        cost = _fusion.gradient_fused_cost(
            score, _fusion.gr_map(gray, params.edge_params) if gr is None else gr, params.w2
        )
    else:
        e = (
            _fusion.edge_map(gray, params.fusion, params.edge_params, region=region)
            if edges is None
            else edges
        )
        cost = _fusion.boosted_cost(score, e, params.boost)
    return score, cost


def thesis_dcsi(gray, params, model=None, region=None):
    """The DCSI of a method's patch classifier (3.5.1), before the mDCSI and the fusion.

    Parameters
    ----------
    gray : ndarray of float64 (H, W)
    params : ResolvedParams
        Its ``classifier`` and ``score_norm``.
    model : SVMModel or PatchCNN, optional
        Default: the shipped model of that classifier (:func:`skyline.detection.default_model`).
    region : ndarray of bool (H, W), optional
        The DCSI only there.

    Returns
    -------
    ndarray of float64 (H, W)
    """
    model = default_model(params.classifier) if model is None else model
    return _dcsi.dcsi(gray, model, params.score_norm, region=region)


def _verifier_for(verifier, method, shipped_cost):
    """The classifier that judges a result of ``method`` (None: unverified);
    ``shipped_cost``: the nodal costs are those of the shipped model and parameters."""
    if verifier is None:
        return None
    if isinstance(verifier, str) and verifier == "shipped":
        if not shipped_cost:
            return None
        return shipped_verifiers()[0].get(method)
    if isinstance(verifier, (str, Path)):
        verifier, _ = _verify.load_classifiers(verifier)
    if isinstance(verifier, dict) and method in verifier:
        return verifier[method]
    return _confidence.select_verifier(verifier)


def detect_thesis(gray, params, model=None, *, score=None, edges=None, gr=None, verifier="shipped"):
    """:func:`skyline.detection.detect` for a thesis method (its docstring): the visible
    extent from the mDCSI's column means (5.2), the DP between its columns (3.5.3) and
    the verdict (4.5.7).

    Parameters
    ----------
    gray : ndarray of float64 (H, W)
        The photo's grey at the working size.
    params : ResolvedParams
        Of a thesis method.
    model : SVMModel or PatchCNN, optional
    score, edges, gr : ndarray (H, W), optional
    verifier : "shipped" or GaussianClassifier or dict or path or None
        As :func:`skyline.detection.detect`'s.

    Returns
    -------
    Detection
        ``seconds`` left 0.
    """
    from skyline.dp import shortest_path

    shipped_cost = (
        model is None
        and score is None
        and edges is None
        and gr is None
        and not params.overrides_cost
    )
    score, cost = score_and_cost(gray, params, model, score=score, edges=edges, gr=gr)

    # visible extent from the mDCSI's column means (5.2); the DP runs between its columns
    ms = score if params.score_map == "mdcsi" else _dcsi.mdcsi(score, m=params.m, c=params.c)
    start, end = 0, score.shape[1] - 1
    if params.partial:
        vs, ve = _partial.visible_extent(ms)
        if vs >= 0:
            start, end = vs, ve
    res = shortest_path(
        cost, delta=params.delta, link_weight=params.link_weight, start_col=start, end_col=end
    )
    clf = _verifier_for(verifier, params.method, shipped_cost)
    if not np.ptp(score) > 1e-12:  # featureless: every patch scored alike, no horizon evidence
        a = _confidence.Assessment(0.0 if clf is not None else float("nan"), "no_horizon", -1, -1)
    elif clf is not None:
        a = _confidence.assess(ms, res, clf, threshold=params.threshold, extent=False)
    else:  # unverified: the no-path check alone
        found = res.start_col >= 0 and np.isfinite(res.cost_mean)
        a = _confidence.Assessment(
            float("nan"),
            "horizon" if found else "no_horizon",
            res.start_col if found else -1,
            res.end_col if found else -1,
        )
    if a.verdict != "no_horizon" and _confidence.follows_border(res.rows, score.shape[0]):
        # a path along the top or bottom border is not a horizon (ours)
        a = _confidence.Assessment(0.0 if clf is not None else float("nan"), "no_horizon", -1, -1)
    rows = _confidence.apply_extent(res.rows, a)
    return Detection(
        rows=rows,
        method=params.method,
        cost_mean=res.cost_mean,
        cost_std=res.cost_std,
        total_cost=res.total_cost,
        start_col=a.start_col,
        end_col=a.end_col,
        seconds=0.0,
        confidence=a.confidence,
        verdict=a.verdict,
    )
