"""Chapter 6 on real photos: Table 6.1 by cross-validation grouped by camera place.

The thesis trains its chapter-6 segmenters on CH1 (6.2) and tests them on CH1 photos
(6.3.1). Here every method is trained, fold by fold, on the real photos of the other
folds (whole place groups per fold, :func:`skyline.data.split.group_folds`) and
scored on the photos of its own fold, so no figure comes from a photo (or a place) the
model was trained on:

* ``dcsi`` — the DCSI SVM (6.2.1): positives along the true skyline, as many negatives
  on Canny edges away from it, 16x16 patches, a linear SVM; DCSI + DP per photo
  (:func:`skyline.segment.dcsi_dp.segment_dcsi`);
* ``ale`` — the ALE-style pixel classifier + DP (6.2.2, :mod:`skyline.segment.ale`);
* ``fcn8s`` / ``fcn16s`` / ``fcn32s`` / ``segnet`` — the networks, from scratch (6.2.3,
  6.2.4, :mod:`skyline.segment.training`).

Each photo is scored raw and after post-processing I / II (6.3.5, 6.3.6;
:func:`skyline.segment.evaluate.score_segmentation`).
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from skyline.data.masks import rows_from_sky
from skyline.segment.dcsi_dp import segment_dcsi
from skyline.segment.evaluate import score_segmentation, summarize
from skyline.segment.training import (
    ARCHITECTURES,
    TrainParams,
    build_network,
    predict_sky,
    prepare_batch,
    train_network,
)

__all__ = ["train_segmenter", "segmentation_crossval", "crossval_table", "SCORE_COLUMNS"]

#: Columns of the per-photo score table :func:`segmentation_crossval` returns.
SCORE_COLUMNS = (
    "dataset",
    "image_id",
    "group",
    "fold",
    "method",
    "postprocessing",
    "accuracy",
    "pixel_distance",
)

_TRAIN_KEYS = ("epochs", "batch_size", "learning_rate", "weight_decay", "val_fraction")


def _train_dcsi(images, gt_rows, settings, seed):
    from skyline.data.image import to_gray
    from skyline.edgeless.dcsi import train_svm
    from skyline.edgeless.patches import extract_patches
    from skyline.edges.msee import canny
    from skyline.edges.sampling import sample_keypoints

    xs, ys = [], []
    for k, (image, rows) in enumerate(zip(images, gt_rows)):
        if not np.isfinite(rows).any():
            continue
        gray = to_gray(image)
        points, labels = sample_keypoints(
            rows, canny(gray), n_pos=settings["n_pos"], n_neg=settings["n_neg"], seed=seed + k
        )
        xs.append(extract_patches(gray, points, settings["normalization"]))
        ys.append(labels)
    if not xs:
        raise ValueError("no training photo with a skyline")
    model = train_svm(
        np.concatenate(xs),
        np.concatenate(ys),
        C=settings["C"],
        normalization=settings["normalization"],
        seed=seed,
    )
    return lambda image: segment_dcsi(
        image,
        model,
        delta=settings["delta"],
        link_weight=settings["link_weight"],
        score_norm=settings["score_norm"],
    )


def _train_ale(images, skies, settings, seed):
    # scikit-learn takes about a CPU second to import: only a run that compares ALE pays it
    from skyline.segment import ale

    params = ale.ALEParams(**settings, seed=seed)
    clf, _ = ale.train_classifier(images, skies, params)
    return lambda image: ale.segment_ale(clf, image, params)


def _train_net(arch, images, skies, settings, seed):
    import torch

    cfg = dict(settings)
    tp = TrainParams(**{k: cfg[k] for k in _TRAIN_KEYS if k in cfg}, seed=seed)
    net_cfg = {k: v for k, v in cfg.items() if k not in _TRAIN_KEYS + ("work_width",)}
    if arch == "segnet":  # one fixed input size (6.2.4)
        input_size, work_width = tuple(int(v) for v in cfg["input_size"]), None
    else:  # FCN: any size, trained at `work_width` with the median aspect
        work_width = int(cfg["work_width"])
        aspect = float(np.median([im.shape[0] / im.shape[1] for im in images]))
        input_size = (max(32, int(round(aspect * work_width))), work_width)
    torch.manual_seed(seed)
    model = build_network(arch, net_cfg)
    x, y = prepare_batch(images, skies, input_size)
    train_network(model, x, y, tp)

    def run(image):
        sky = predict_sky(model, image, work_width=work_width)
        return sky, rows_from_sky(sky)

    return run


def train_segmenter(method, images, skies, gt_rows, settings, seed=0):
    """Train chapter-6 method ``method`` on photos; returns ``segment(image) -> (sky, rows)``.

    Parameters
    ----------
    method : {"dcsi", "ale", "fcn8s", "fcn16s", "fcn32s", "segnet"}
    images : list of ndarray
    skies : list of bool ndarray (H, W)
        True sky masks of the images.
    gt_rows : list of float ndarray (W,)
        True skylines (NaN where a column has none); the DCSI samples along them.
    settings : dict
        The method's config section (``segment.dcsi`` / ``ale`` / ``fcn`` / ``segnet``).
    seed : int

    Returns
    -------
    callable
        ``segment(image) -> (sky (H, W) bool, rows (W,) float32)``.
    """
    if method == "dcsi":
        return _train_dcsi(images, gt_rows, settings, seed)
    if method == "ale":
        return _train_ale(images, skies, settings, seed)
    if method in ARCHITECTURES:
        return _train_net(method, images, skies, settings, seed)
    raise ValueError(f"unknown segmentation method {method!r}")


def segmentation_crossval(photos, folds, methods, settings, postprocessing, seed=0, progress=None):
    """Grouped cross-validation of the chapter-6 segmenters on real photos (module docstring).

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
    folds : ndarray of int
        Fold of each photo (whole place groups per fold).
    methods : list of str
    settings : dict
        ``{method: config section}``.
    postprocessing : dict
        ``min_object_ratio``, ``hole_connectivity``, ``object_connectivity`` (6.3.5).
    seed : int
    progress : callable, optional
        Called with a message string.

    Returns
    -------
    scores : DataFrame
        :data:`SCORE_COLUMNS`, one row per photo, method and post-processing.
    seconds : DataFrame
        ``method``, ``fold``, ``train_seconds``, ``predict_seconds`` (timings, kept out of
        the scores so that those are byte-identical for the same seed).
    """
    folds = np.asarray(folds)
    if len(folds) != len(photos):
        raise ValueError(f"{len(folds)} folds for {len(photos)} photos")
    recs, times = [], []
    for k in np.unique(folds):
        train = [p for p, f in zip(photos, folds) if f != k]
        test = [p for p, f in zip(photos, folds) if f == k]
        for method in methods:
            t0 = time.perf_counter()
            segment = train_segmenter(
                method,
                [p.image for p in train],
                [p.sky for p in train],
                [p.gt_rows for p in train],
                settings[method],
                seed=seed,
            )
            t1 = time.perf_counter()
            for p in test:
                sky, _ = segment(p.image)
                scores, _ = score_segmentation(
                    sky,
                    p.sky,
                    p.gt_rows,
                    min_ratio=postprocessing["min_object_ratio"],
                    hole_connectivity=postprocessing["hole_connectivity"],
                    object_connectivity=postprocessing["object_connectivity"],
                )
                for s in scores:
                    recs.append(
                        dict(
                            dataset=p.dataset,
                            image_id=p.image_id,
                            group=int(p.group),
                            fold=int(k),
                            method=method,
                            **s,
                        )
                    )
            t2 = time.perf_counter()
            times.append(
                dict(method=method, fold=int(k), train_seconds=t1 - t0, predict_seconds=t2 - t1)
            )
            if progress:
                progress(
                    f"fold {k}: {method} trained on {len(train)} photos in {t1 - t0:.0f} s, "
                    f"{len(test)} tested in {t2 - t1:.0f} s"
                )
    return pd.DataFrame.from_records(recs, columns=list(SCORE_COLUMNS)), pd.DataFrame(times)


def crossval_table(scores):
    """Tables 6.1 - 6.3 on real photos: one row per data set, method and post-processing.

    Parameters
    ----------
    scores : DataFrame
        :func:`segmentation_crossval`'s per-photo scores.

    Returns
    -------
    DataFrame
        ``dataset``, ``method``, ``postprocessing``, ``thesis_approach``, ``n_images``,
        ``accuracy`` (eq. 6.3), ``pd_mean`` / ``pd_std`` (eq. 4.1 on the first non-sky
        pixel per column), ``pd_missing``, and the thesis's values of the same approach and
        post-processing (``accuracy_thesis``, ``pd_mean_thesis``, ``pd_std_thesis``;
        :data:`skyline.experiments.thesis.TABLE_6`), plus a pooled ``all`` data set row when there
        are several sets.
    """
    from skyline.experiments.thesis import SEGMENT_THESIS_ROW, TABLE_6

    parts = [scores]
    if scores["dataset"].nunique() > 1:
        parts.append(scores.assign(dataset="all"))
    summary = summarize(pd.concat(parts, ignore_index=True))
    order = {"raw": 0, "pp1": 1, "pp2": 2}
    summary = summary.sort_values(
        ["dataset", "postprocessing", "method"],
        key=lambda c: c.map(order) if c.name == "postprocessing" else c,
    )
    out = []
    for rec in summary.itertuples(index=False):
        approach = SEGMENT_THESIS_ROW[rec.method]
        ta, tm, ts = TABLE_6[rec.postprocessing][approach]
        out.append(
            dict(
                dataset=rec.dataset,
                method=rec.method,
                postprocessing=rec.postprocessing,
                thesis_approach=approach,
                n_images=int(rec.n_images),
                accuracy=rec.accuracy,
                accuracy_thesis=ta,
                pd_mean=rec.pd_mean,
                pd_mean_thesis=tm,
                pd_std=rec.pd_std,
                pd_std_thesis=ts,
                pd_missing=int(rec.pd_missing),
            )
        )
    return pd.DataFrame(out)
