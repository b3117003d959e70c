"""Choice of the model shipped with ``skyline detect`` (rule ``select_model``).

The thesis compares its detectors by the mean absolute error of eq. 4.1 (4.5.5, Tables
4.4-4.6) but ships none. Ours is chosen the same way: every candidate, a training set x
classifier (linear SVM or the CNN of 3.4.1) and for each a detection method of
:data:`skyline.detection.THESIS_METHODS` (DCSI or mDCSI, 3.5.1 / eq. 3.13, alone or fused
with Canny / MSEE edges or G_r, eqs. 4.2 / 4.3 / 3.11), is run on the test images of the
selection data sets (real photos first); the candidate with the lowest average over the
data sets of the per-data-set mean error wins. :func:`shipped_card` is the model card
written beside the chosen files.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from skyline.data.image import to_gray
from skyline.data.metrics import mean_abs_error
from skyline.detection import PROBE_POINTS, DetectParams, detect, parse_method, probe_image
from skyline.dp import shortest_path
from skyline.edgeless import dcsi, fusion

__all__ = [
    "candidate_errors",
    "selection_table",
    "model_entry",
    "shipped_card",
    "card_params",
    "verifier_paths",
]


def candidate_errors(gray, gt_rows, models, methods, dcsi_params, fusion_params):
    """Eq. 4.1 error of every candidate (model x method) on one image.

    Parameters
    ----------
    gray : ndarray of float64 (H, W)
        Grey levels in [0, 1] (:func:`skyline.data.image.to_gray`).
    gt_rows : array (W,)
        The true skyline row per column (NaN where none).
    models : dict
        ``(train_set, kind) -> model``, ``kind`` ``"svm"`` or ``"cnn"``
        (:func:`skyline.edgeless.dcsi.load_model`).
    methods : sequence of str
        Candidate methods (:func:`skyline.detection.parse_method`); each is run with the
        models of its classifier.
    dcsi_params : dict
        ``score_norm``, ``m``, ``c`` (eq. 3.13), ``delta`` and ``link_weight`` (the DP of
        2.1.1).
    fusion_params : dict
        ``canny``, ``msee``, ``gr`` (edge detectors' settings), ``boost`` (eqs. 4.2 /
        4.3) and ``w2`` (eq. 3.11).

    Returns
    -------
    list of dict
        One per candidate run: ``train_set``, ``method``, ``error`` (px, eq. 4.1) and
        ``seconds`` (wall clock of its score map and its path; not a result).
    """
    edge = {k: fusion.edge_map(gray, k, fusion_params) for k in ("canny", "msee")}
    out = []
    for (train_set, kind), model in models.items():
        t0 = time.perf_counter()
        score = dcsi.dcsi(gray, model, dcsi_params["score_norm"])
        t_map = time.perf_counter() - t0
        for method in methods:
            clf, mp, fu = parse_method(method)
            if clf != kind:
                continue
            t1 = time.perf_counter()
            s = dcsi.mdcsi(score, dcsi_params["m"], dcsi_params["c"]) if mp == "mdcsi" else score
            if fu is None:
                cost = dcsi.score_to_cost(s)
            elif fu == "gr":
                cost = fusion.gradient_fused_cost(
                    s, fusion.gr_map(gray, fusion_params), fusion_params["w2"]
                )
            else:
                cost = fusion.boosted_cost(s, edge[fu], fusion_params["boost"])
            res = shortest_path(
                cost, delta=dcsi_params["delta"], link_weight=dcsi_params["link_weight"]
            )
            out.append(
                dict(
                    train_set=train_set,
                    method=method,
                    error=mean_abs_error(res.rows, gt_rows),
                    seconds=t_map + time.perf_counter() - t1,
                )
            )
    return out


def selection_table(per_image):
    """The candidates ranked by their score, best first.

    Parameters
    ----------
    per_image : DataFrame
        A row per candidate and image: ``train_set``, ``method``, ``dataset``, ``error``
        (eq. 4.1, px), ``seconds`` (:func:`candidate_errors` plus the data set).

    Returns
    -------
    DataFrame
        A row per candidate (``train_set``, ``method``): ``<dataset>_mean_error`` per
        data set, ``score`` (the unweighted average of those, so that each data set
        counts once whatever its size) and ``seconds`` (mean per image), sorted by
        ``score`` then ``train_set`` and ``method`` (a stable order on ties).

    Raises
    ------
    ValueError
        When ``per_image`` is empty (no selection image).
    """
    if per_image.empty:
        raise ValueError(
            "no selection images: none of detect.select_on / fallback_select is available"
        )
    per_ds = (
        per_image.groupby(["train_set", "method", "dataset"])
        .agg(mean_error=("error", "mean"))
        .reset_index()
    )
    wide = per_ds.pivot(index=["train_set", "method"], columns="dataset", values="mean_error")
    wide.columns = [f"{c}_mean_error" for c in wide.columns]
    table = wide.reset_index()
    table["score"] = wide.mean(axis=1).to_numpy()
    table["seconds"] = (
        per_image.groupby(["train_set", "method"])["seconds"]
        .mean()
        .reindex(pd.MultiIndex.from_frame(table[["train_set", "method"]]))
        .to_numpy()
    )
    return table.sort_values(["score", "train_set", "method"]).reset_index(drop=True)


def model_entry(model, file, training):
    """The card entry of one shipped patch classifier.

    Parameters
    ----------
    model : SVMModel or PatchCNN
        The classifier (3.4.1).
    file : str
        Its file name beside the card.
    training : dict
        What it was trained on (its training card).

    Returns
    -------
    dict
        ``file``, ``training`` and ``probe_raw_scores``: the raw decision values at
        :data:`skyline.detection.PROBE_POINTS` of :func:`skyline.detection.probe_image`,
        so that a test can check that the shipped file reproduces them.
    """
    raw = dcsi.decision_values(probe_image(), model)
    return {
        "file": file,
        "training": training,
        "probe_raw_scores": [float(raw[r, c]) for r, c in PROBE_POINTS],
    }


def shipped_card(table, entries, dcsi_params, fusion_params, select_on, version):
    """The model card of the shipped ``skyline detect`` model.

    Parameters
    ----------
    table : DataFrame
        :func:`selection_table` without its timings; its first row is the winner.
    entries : dict
        ``"svm"`` / ``"cnn"`` -> :func:`model_entry` of the winner's training set.
    dcsi_params, fusion_params : dict
        As in :func:`candidate_errors`.
    select_on : sequence of str
        The selection data sets.
    version : str
        The skyline version.

    Returns
    -------
    dict
        ``skyline_version``, ``description``, ``train_set``, ``models``, ``parameters``
        (the chosen method and every parameter :func:`skyline.detection.detect` reads),
        ``selection_datasets`` and ``selection`` (the table's records).
    """
    best = table.iloc[0]
    return {
        "skyline_version": version,
        "description": "Default models of `skyline detect`: a linear SVM and the CNN of thesis "
        "3.4.1 on "
        "16x16 intensity patches normalized to [-1, 1], trained on the key points (343 + 343 "
        "per image, 3.4.1) of the training splits of the default synthetic data sets named in "
        "train_set; the training set and the method were chosen by measured accuracy on real "
        "photos (selection).",
        "train_set": str(best["train_set"]),
        "models": dict(entries),
        "parameters": {
            "method": str(best["method"]),
            "score_norm": dcsi_params["score_norm"],
            "m": dcsi_params["m"],
            "c": dcsi_params["c"],
            "delta": dcsi_params["delta"],
            "link_weight": dcsi_params["link_weight"],
            "boost": fusion_params["boost"],
            "w2": fusion_params["w2"],
            "canny": fusion_params["canny"],
            "msee": fusion_params["msee"],
            "gr": fusion_params["gr"],
        },
        "selection_datasets": list(select_on),
        "selection": table.to_dict(orient="records"),
    }


def card_params(parameters, partial):
    """The :class:`skyline.detection.DetectParams` of a model card's parameters.

    Parameters
    ----------
    parameters : dict
        The card's ``parameters`` (:func:`shipped_card`).
    partial : dict or None
        The visible-extent settings (thesis 5.2).

    Returns
    -------
    DetectParams
        ``score_norm``, ``m``, ``c``, ``boost``, ``w2``, ``delta``, ``link_weight`` of the
        card, ``partial``, and no working-size bound (the score maps and edges are given
        at the photo's size).
    """
    par = parameters
    return DetectParams(
        score_norm=par["score_norm"],
        m=par["m"],
        c=par["c"],
        boost=par["boost"],
        w2=par["w2"],
        delta=par["delta"],
        link_weight=par["link_weight"],
        partial=partial,
        max_work_pixels=None,
    )


def verifier_paths(image, gt_rows, methods, models, parameters, params, image_id="", labels=None):
    """The paths of the selected model on one image, exactly as :func:`skyline.detection.detect`
    finds them (the visible extent of 5.2, the DP between its columns, the path
    statistics of eqs. 4.4 / 4.5), unverified: the training material of the verifiers
    (4.5.7, 5.1).

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
    gt_rows : array (W,) or None
        The true skyline (None or all NaN: no horizon).
    methods : sequence of str
        Thesis methods (:func:`skyline.detection.parse_method`).
    models : dict
        ``"svm"`` / ``"cnn"`` -> the patch classifier.
    parameters : dict
        The card's parameters (the DCSI's ``score_norm``, the edge maps' settings).
    params : DetectParams
        :func:`card_params`.
    image_id : str
    labels : dict, optional
        Further columns of every record (the data set), put before ``error``.

    Returns
    -------
    list of dict
        Per method, :meth:`skyline.detection.Detection.as_record`, ``labels`` and ``error`` (eq.
        4.1, NaN without a horizon). The DCSI of a classifier and an edge map are computed once for
        every method that uses them.
    """
    gray = to_gray(image)
    gt = np.asarray(gt_rows, dtype=np.float64) if gt_rows is not None else None
    has_gt = gt is not None and gt.size and np.isfinite(gt).any()
    scores, edges, out = {}, {}, []
    for method in methods:
        clf, _, fu = parse_method(method)
        if clf not in scores:
            scores[clf] = dcsi.dcsi(gray, models[clf], parameters["score_norm"])
        if fu in ("canny", "msee") and fu not in edges:
            edges[fu] = fusion.edge_map(gray, fu, parameters)
        det = detect(
            image,
            method,
            params,
            model=models[clf],
            score=scores[clf],
            edges=edges.get(fu),
            verifier=None,
        )
        out.append(
            dict(
                det.as_record(image_id),
                **(labels or {}),
                error=mean_abs_error(det.rows, gt) if has_gt else float("nan"),
            )
        )
    return out
