"""Honest accuracy on real photos: cross-validation grouped by camera place.

The context network (:mod:`skyline.context`) is trained on real photos, so its accuracy
on real photos may only be measured on photos of places it never saw. :func:`context_crossval`
splits the photos into folds of whole place groups
(:func:`skyline.data.split.location_groups`: photos within ~2 km share a group;
:func:`skyline.data.split.group_folds`), trains one network per fold on the other
folds, and detects the skylines of the held-out fold with it. Per photo it records the
path with the confidence layer (verdict, extent) and the full-width path without it, so
that the harm of the confidence layer (photos made worse by it) is measured, and the
verdicts on a sky-only and a ground-only crop of the photo (which must be
``no_horizon``).

:func:`summary_table` reduces the records to the figures of the model card and the
report, per data set.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from skyline import context as _context
from skyline.data.metrics import mean_abs_error

__all__ = [
    "crop_sky_ground",
    "context_crossval",
    "fold_network",
    "fold_detector",
    "fold_patch_cnn",
    "path_statistics",
    "fit_real_verifier",
    "verifier_crossval",
    "weight_crossval",
    "weight_table",
    "weight_figure",
    "summary_table",
    "failure_gallery",
    "error_figure",
    "choose_default",
    "HARM_TOLERANCE_PX",
]

#: A photo is harmed by the confidence layer when its error with verdict and extent is
#: worse than the full-width path's by more than this (or a true horizon is rejected).
HARM_TOLERANCE_PX = 0.5


def crop_sky_ground(image, gt_rows, margin=3, min_rows=32):
    """A sky-only and a ground-only crop of a photo with a horizon.

    The sky crop is the band above the highest truth row (less ``margin``), the ground
    crop the band below the lowest; a crop shorter than ``min_rows`` is None.

    Parameters
    ----------
    image : ndarray (H, W[, C])
    gt_rows : array_like (W,)
        The true skyline (NaN = none).
    margin : int
        Rows kept clear of the skyline.
    min_rows : int
        Shortest crop kept.

    Returns
    -------
    sky, ground : ndarray or None
    """
    gt = np.asarray(gt_rows, dtype=np.float64)
    if not np.isfinite(gt).any():
        return None, None
    h = image.shape[0]
    top = int(np.floor(np.nanmin(gt))) - margin
    bottom = int(np.ceil(np.nanmax(gt))) + margin + 1
    sky = image[:top] if top >= min_rows else None
    ground = image[bottom:] if h - bottom >= min_rows else None
    return sky, ground


def _record(p, fold, method, res, full, crops):
    err = mean_abs_error(res.rows, p.gt_rows) if np.isfinite(res.rows).any() else float("nan")
    return dict(
        dataset=p.dataset,
        image_id=p.image_id,
        group=int(p.group),
        fold=int(fold),
        height=int(p.image.shape[0]),
        width=int(p.image.shape[1]),
        method=method,
        rows=res.rows,
        start_col=int(res.start_col),
        end_col=int(res.end_col),
        cost_mean=float(res.cost_mean),
        cost_std=float(res.cost_std),
        confidence=float(res.confidence),
        verdict=res.verdict,
        error=float(err),
        rows_full=full.rows,
        error_full=float(mean_abs_error(full.rows, p.gt_rows)),
        seconds=float(res.seconds),
        crop_sky=crops[0],
        crop_ground=crops[1],
    )


def _evaluate(p, fold, method, detect_one):
    """Records of one photo: the path with verdict and extent, the full-width path without
    them, and the verdicts on its sky-only and ground-only crops."""
    res = detect_one(p.image, verified=True)
    full = detect_one(p.image, verified=False)
    crops = tuple(
        detect_one(c, verified=True).verdict if c is not None else ""
        for c in crop_sky_ground(p.image, p.gt_rows)
    )
    return _record(p, fold, method, res, full, crops)


def context_crossval(
    photos,
    folds,
    train_params,
    method="ctx+cnn-dcsi+msee",
    params=None,
    baseline=None,
    progress=None,
    nets=None,
    patch_models=None,
):
    """Grouped cross-validation of a context-aware detector (module docstring).

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
    folds : ndarray of int
        Fold of each photo (whole place groups per fold).
    train_params : skyline.context.ContextTrainParams
    method : str
        A ``ctx+`` method of :func:`skyline.detection.detect`.
    params : skyline.detection.DetectParams, optional
        Parameters of :func:`skyline.detection.detect` for ``method`` (default: the
        shipped ones).
    baseline : str, optional
        A thesis method with shipped models (trained on none of these photos) measured on
        the same photos, with its shipped verifier and extent (5.2).
    progress : callable, optional
        Called with a message string.
    nets : dict of int -> ContextNet or SkyContextNet, optional
        The network of each fold, already trained on the photos of the other folds with
        ``train_params`` (the workflow trains them in jobs of their own, rule
        `context_fold_net`); a fold missing from it is trained here.
    patch_models : dict of int -> PatchCNN, optional
        The DCSI's patch classifier of each fold, trained on the key points of the other
        folds' photos (:func:`fold_patch_cnn`, rule `context_fold_cnn`); without it (or for
        a fold missing from it) the thesis's shipped one, trained on rendered scenes (never
        the shipped real-photo CNN, which saw every fold).

    Returns
    -------
    records : DataFrame
        One row per photo and method: ``dataset``, ``image_id``, ``group``, ``fold``,
        ``height``, ``width``, ``method``, ``rows`` (with extent), ``start_col``,
        ``end_col``, ``cost_mean``, ``cost_std``, ``confidence``, ``verdict``, ``error``
        (eq. 4.1 over the extent; NaN for ``no_horizon``), ``rows_full`` and
        ``error_full`` (the full-width path without verification), ``seconds``,
        ``crop_sky`` / ``crop_ground`` (the verdict on that crop; empty when the photo
        has none).
    nets : dict of int -> ContextNet or SkyContextNet
        The network of each fold.
    """
    from skyline.detection import DetectParams, detect

    folds = np.asarray(folds)
    given = {} if nets is None else {int(k): v for k, v in nets.items()}
    recs, nets = [], {}
    for k in np.unique(folds):
        t0 = time.perf_counter()
        net = given.get(int(k))
        if net is None:
            net = fold_network(photos, folds, k, train_params, progress=progress)
        nets[int(k)] = net

        ctx_one = fold_detector(net, _fold_patches(patch_models, k, method), method, params)
        for p in (p for p, f in zip(photos, folds) if f == k):
            recs.append(_evaluate(p, k, method, ctx_one))
        if progress:
            progress(f"fold {k}: done in {time.perf_counter() - t0:.0f} s")
    if baseline:

        def base_one(image, verified):
            if verified:
                return detect(image, baseline)
            return detect(image, baseline, DetectParams(partial=False), verifier=None)

        for p, k in zip(photos, folds):
            recs.append(_evaluate(p, k, baseline, base_one))
    return pd.DataFrame.from_records(recs), nets


def fold_detector(net, patches, method, params=None):
    """``detect_one(image, verified)`` of one fold: ``method`` with the fold's sky network
    and patch classifier, with its verdict and extent (``verified``) or as the full-width
    path.

    Parameters
    ----------
    net : ContextNet or SkyContextNet
    patches : SVMModel or PatchNet or PatchCNN or None
    method : str
        A ``ctx+`` method.
    params : skyline.detection.DetectParams, optional

    Returns
    -------
    callable
    """
    from skyline.detection import detect

    def detect_one(image, verified):
        return detect(
            image,
            method,
            params,
            model=patches,
            context_model=net,
            verifier="shipped" if verified else None,
        )

    return detect_one


def _fold_patches(patch_models, fold, method):
    """The patch classifier of a fold: its own, else the thesis's shipped one (trained on
    rendered scenes only), never the shipped real-photo CNN, which saw every fold."""
    from skyline.detection import default_model, parse_context, parse_method

    given = (patch_models or {}).get(int(fold))
    if given is not None:
        return given
    base = parse_context(method)[1]
    return None if base.startswith("bnd+") else default_model(parse_method(base)[0])


def fold_network(photos, folds, fold, train_params, progress=None, log=None):
    """The sky network of one fold of :func:`context_crossval`: trained on the photos of every
    other fold (ours).

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
    folds : ndarray of int
        Fold of each photo.
    fold : int
        The held-out fold.
    train_params : skyline.context.ContextTrainParams
    progress : callable, optional
        Called with a message string.
    log : callable, optional
        :func:`skyline.context.train_context_net`'s, called with each record of the
        loss history.

    Returns
    -------
    skyline.context.SkyContextNet
    """
    folds = np.asarray(folds)
    if int(fold) not in set(folds.tolist()):
        raise ValueError(f"fold {fold} holds no photo (folds {sorted(set(folds.tolist()))})")
    train = [p for p, f in zip(photos, folds) if f != fold]
    if progress:
        progress(
            f"fold {fold}: training on {len(train)} photos, testing on {int((folds == fold).sum())}"
        )
    net, _ = _context.train_context_net(
        [p.image for p in train],
        [p.sky for p in train],
        [p.valid for p in train],
        train_params,
        log=log,
    )
    return net


def fold_patch_cnn(
    photos,
    folds,
    fold,
    sampling=None,
    cnn_params=None,
    msee_params=None,
    seed=0,
    threads=None,
    progress=None,
):
    """The DCSI's patch CNN of one fold of :func:`context_crossval`: trained on the key points of
    the photos of every other fold (ours; :func:`skyline.edgeless.cnn.train_on_photos`).

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
    folds : ndarray of int
        Fold of each photo.
    fold : int or None
        The held-out fold; None: train on every photo (the shipped model).
    sampling : dict, optional
        ``n_pos``, ``n_neg``, ``margin`` of the key points (config ``sampling``).
    cnn_params : dict, optional
        Keyword arguments of :func:`skyline.edgeless.cnn.train_on_photos` (``epochs``,
        ``batch_size``, ``lr``, ``weight_decay``, ``activation``, ``max_patches``).
    msee_params : dict, optional
        :func:`skyline.edges.msee.msee`'s keyword arguments (the negatives' edges;
        :func:`skyline.edges.msee.msee_kwargs` of the config).
    seed : int
    threads : int, optional
    progress : callable, optional

    Returns
    -------
    skyline.edgeless.cnn.TrainResult
    """
    from skyline.edgeless.cnn import train_on_photos

    folds = np.asarray(folds)
    if fold is not None and int(fold) not in set(folds.tolist()):
        raise ValueError(f"fold {fold} holds no photo (folds {sorted(set(folds.tolist()))})")
    train = [p for p, f in zip(photos, folds) if fold is None or f != fold]
    if progress:
        progress(f"patch CNN of fold {fold}: key points of {len(train)} photos")
    s = dict(sampling or {})
    return train_on_photos(
        [p.image for p in train],
        [p.gt_rows for p in train],
        n_pos=int(s.get("n_pos", 343)),
        n_neg=int(s.get("n_neg", 343)),
        margin=s.get("margin", 5),
        msee_params=msee_params,
        seed=seed,
        threads=threads,
        **(cnn_params or {}),
    )


def path_statistics(photos, method, good_error_px=5.0):
    """Path statistics of a thesis method on real photos and their horizon-less crops.

    Each photo and each of its sky-only and ground-only crops (:func:`crop_sky_ground`) is
    detected by ``method`` without verification (visible extent as shipped, 5.2); the
    path's ``cost_mean`` / ``cost_std`` are the features of the thesis's verifiers
    (4.5.7, 5.1).

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
    method : str
        A thesis method (:func:`skyline.detection.parse_method`).
    good_error_px : float
        Largest eq. 4.1 error of a good path (4.5.7).

    Returns
    -------
    DataFrame
        ``image_id``, ``group``, ``kind`` (``photo``, ``crop_sky``, ``crop_ground``),
        ``cost_mean``, ``cost_std``, ``error`` (eq. 4.1, photos only), ``label``
        (``good`` when the error is at most ``good_error_px``, else ``faulty``;
        ``no_horizon`` for a crop).
    """
    from skyline.confidence.verify import FAULTY, GOOD, NO_HORIZON
    from skyline.detection import detect

    recs = []
    for p in photos:
        res = detect(p.image, method, verifier=None)
        err = mean_abs_error(res.rows, p.gt_rows) if np.isfinite(res.rows).any() else float("inf")
        recs.append(
            dict(
                image_id=p.image_id,
                group=int(p.group),
                kind="photo",
                cost_mean=float(res.cost_mean),
                cost_std=float(res.cost_std),
                error=float(err),
                label=GOOD if err <= good_error_px else FAULTY,
            )
        )
        for kind, crop in zip(("crop_sky", "crop_ground"), crop_sky_ground(p.image, p.gt_rows)):
            if crop is not None:
                r = detect(crop, method, verifier=None)
                recs.append(
                    dict(
                        image_id=p.image_id,
                        group=int(p.group),
                        kind=kind,
                        cost_mean=float(r.cost_mean),
                        cost_std=float(r.cost_std),
                        error=float("nan"),
                        label=NO_HORIZON,
                    )
                )
    return pd.DataFrame.from_records(recs)


def fit_real_verifier(stats, priors="equal", covariance="full"):
    """A 2-D Gaussian verifier (4.5.7) with the classes ``good``, ``faulty`` and
    ``no_horizon`` (5.1) fitted to :func:`path_statistics` of real photos; a class with
    fewer than 3 paths is left out.

    Parameters
    ----------
    stats : pandas.DataFrame
        Rows of :func:`path_statistics`.
    priors, covariance
        :func:`skyline.confidence.verify.fit_gaussian`'s.

    Returns
    -------
    skyline.confidence.verify.GaussianClassifier

    Raises
    ------
    ValueError
        With fewer than 3 good paths.
    """
    from skyline.confidence.verify import FAULTY, FEATURES, GOOD, NO_HORIZON, fit_gaussian

    ok = np.isfinite(stats[list(FEATURES)].to_numpy(dtype=np.float64)).all(axis=1)
    s = stats[ok]
    classes = tuple(c for c in (FAULTY, GOOD, NO_HORIZON) if (s["label"] == c).sum() >= 3)
    if GOOD not in classes:
        raise ValueError("too few good paths to fit a verifier")
    s = s[s["label"].isin(classes)]
    return fit_gaussian(
        s[list(FEATURES)].to_numpy(dtype=np.float64),
        s["label"].to_numpy(),
        features=FEATURES,
        classes=classes,
        priors=priors,
        covariance=covariance,
    )


def verifier_crossval(
    photos,
    folds,
    method,
    good_error_px=5.0,
    priors="equal",
    covariance="full",
    stats=None,
    progress=None,
):
    """Grouped cross-validation of verifiers trained on real paths (ours; 4.5.7 on real data).

    For each fold a verifier (:func:`fit_real_verifier`) is fitted to the path statistics
    of the photos of the other folds and judges the photos of its own fold and their
    crops with :func:`skyline.detection.detect` (verdict and extent as shipped); a fold whose
    training paths hold fewer than 3 good ones is left unverified.

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
    folds : ndarray of int
        Fold of each photo.
    method : str
        A thesis method.
    good_error_px : float
        Largest eq. 4.1 error of a good path.
    priors, covariance
        :func:`fit_real_verifier`'s.
    stats : pandas.DataFrame, optional
        Precomputed :func:`path_statistics` of ``photos``.
    progress : callable, optional
        Called with a message string.

    Returns
    -------
    records : DataFrame
        As :func:`context_crossval`'s, with ``method`` = ``"<method> (real verifier)"``.
    stats : DataFrame
        The :func:`path_statistics` used.
    """
    from skyline.detection import DetectParams, detect

    if stats is None:
        stats = path_statistics(photos, method, good_error_px)
    group_fold = {int(p.group): int(f) for p, f in zip(photos, folds)}
    fold_of = stats["group"].map(group_fold).to_numpy()
    name = f"{method} (real verifier)"
    recs = []
    for k in np.unique(np.asarray(folds)):
        try:
            clf = fit_real_verifier(stats[fold_of != k], priors=priors, covariance=covariance)
        except ValueError as exc:  # e.g. a tiny training set: this fold goes unverified
            clf = None
            if progress:
                progress(f"fold {k}: no verifier ({exc}); unverified paths")
        else:
            if progress:
                progress(
                    f"fold {k}: verifier classes {clf.classes} from {int((fold_of != k).sum())} "
                    "paths"
                )

        def one(image, verified, clf=clf):
            if verified and clf is not None:
                return detect(image, method, verifier={method: clf})
            return detect(image, method, DetectParams(partial=False), verifier=None)

        for p, f in zip(photos, folds):
            if f == k:
                recs.append(_evaluate(p, k, name, one))
    return pd.DataFrame.from_records(recs), stats


def weight_crossval(
    photos,
    folds,
    nets,
    weights,
    method="ctx+cnn-dcsi+msee",
    params=None,
    progress=None,
    patch_models=None,
):
    """Out-of-fold full-width error of a context method for every band weight (ours).

    The weight of the band cost against the thesis cost (``context.weight``) decides how
    far the DCSI and the edges may pull the path from the network's split: too high and
    a confidently wrong network (haze taken for sky, cloud banks taken for ground) wins
    over a clear ridge, too low and bright cloud edges win over the network. Each photo is
    detected with the network of its own fold (trained on the other folds) at every
    weight, so :func:`weight_table` can choose the weight by nested grouped
    cross-validation.

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
    folds : ndarray of int
        Fold of each photo (:func:`context_crossval`).
    nets : dict of int -> ContextNet or SkyContextNet
        The network of each fold (trained without that fold's photos).
    weights : sequence of float
        Band weights tried.
    method : str
        A ``ctx+`` method of :func:`skyline.detection.detect`.
    params : skyline.detection.DetectParams, optional
        The other detection parameters (``ctx_weight`` is replaced).
    progress : callable, optional
        Called with a message string.
    patch_models : dict of int -> PatchCNN, optional
        The DCSI's patch classifier of each fold (:func:`context_crossval`).

    Returns
    -------
    DataFrame
        One row per photo and weight: ``dataset``, ``image_id``, ``group``, ``fold``,
        ``weight``, ``error_full`` (eq. 4.1 of the full-width path, no verification).
    """
    from skyline.detection import DetectParams, detect_band_weights

    base = DetectParams() if params is None else params
    weights = [float(w) for w in weights]
    if not weights or min(weights) < 0:
        raise ValueError(f"weights must be a non-empty list of numbers >= 0, got {weights}")
    folds = np.asarray(folds)
    missing = sorted(set(int(k) for k in np.unique(folds)) - set(int(k) for k in nets))
    if missing:
        raise ValueError(f"no network for fold(s) {missing}")
    recs = []
    for p, k in zip(photos, folds):
        # the costs once per photo, the DP per weight (equal to detect at each weight)
        dets = detect_band_weights(
            p.image,
            weights,
            method,
            base,
            model=_fold_patches(patch_models, k, method),
            context_model=nets[int(k)],
        )
        for w, res in zip(weights, dets):
            recs.append(
                dict(
                    dataset=p.dataset,
                    image_id=p.image_id,
                    group=int(p.group),
                    fold=int(k),
                    weight=w,
                    error_full=float(mean_abs_error(res.rows, p.gt_rows)),
                )
            )
    if progress:
        progress(f"band weights {weights}: {len(photos)} photos each")
    return pd.DataFrame.from_records(recs)


def weight_table(records):
    """The band weight by nested grouped cross-validation, from :func:`weight_crossval`.

    For each fold, the weight with the lowest mean error over the photos of the *other*
    folds (every photo weighted alike) is chosen and applied to the fold's photos: the
    rows ``selection == "nested"`` give these out-of-fold figures, honest for the whole
    selection. The rows ``selection == "grid"`` give every weight's figures over all
    photos, and ``folds_choosing`` how many folds chose it.

    Parameters
    ----------
    records : DataFrame
        :func:`weight_crossval` rows.

    Returns
    -------
    DataFrame
        ``selection``, ``weight`` (NaN for the nested rows), ``dataset`` (``"all"``: every
        photo), ``n_images``, ``mean_px``, ``median_px``, ``share_1_5px``, ``share_5px``,
        ``folds_choosing``.
    """
    r = records
    chosen = {}
    for k in sorted(r["fold"].unique()):
        other = r[r["fold"] != k].groupby("weight")["error_full"].mean()
        if other.empty:
            raise ValueError(f"fold {k} is the only fold: no other fold to choose its weight on")
        chosen[int(k)] = float(other.idxmin())  # idxmin: the smallest weight on a tie (sorted)
    nested = r[r["weight"] == r["fold"].map(chosen)]

    def figures(g):
        e = g["error_full"].to_numpy(dtype=np.float64)
        return dict(
            n_images=int(len(e)),
            mean_px=float(np.mean(e)),
            median_px=float(np.median(e)),
            share_1_5px=float(np.mean(e < 1.5)),
            share_5px=float(np.mean(e < 5.0)),
        )

    rows = []
    votes = pd.Series(list(chosen.values())).value_counts()
    for w, g in r.groupby("weight", sort=True):
        for ds, h in [("all", g)] + list(g.groupby("dataset", sort=True)):
            rows.append(
                dict(
                    selection="grid",
                    weight=float(w),
                    dataset=ds,
                    **figures(h),
                    folds_choosing=int(votes.get(float(w), 0)),
                )
            )
    for ds, h in [("all", nested)] + list(nested.groupby("dataset", sort=True)):
        rows.append(
            dict(
                selection="nested",
                weight=float("nan"),
                dataset=ds,
                **figures(h),
                folds_choosing=len(chosen),
            )
        )
    return pd.DataFrame.from_records(rows)


def weight_figure(table):
    """Figure: the out-of-fold mean error and share within 5 px of each band weight, one
    line per data set, the nested selection's figures as dashed levels (:func:`weight_table`).

    Parameters
    ----------
    table : DataFrame
        :func:`weight_table`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    grid = table[table["selection"] == "grid"]
    nested = table[table["selection"] == "nested"].set_index("dataset")
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.2))
    for ds, g in grid.groupby("dataset", sort=True):
        g = g.sort_values("weight")
        for ax, col in zip(axes, ("mean_px", "share_5px")):
            (line,) = ax.plot(
                g["weight"], g[col], marker="o", ms=3, label=f"{ds} ({int(g['n_images'].iloc[0])})"
            )
            if ds in nested.index:
                ax.axhline(nested.loc[ds, col], color=line.get_color(), ls="--", lw=0.7)
    axes[0].set_ylabel("mean error (px, eq. 4.1)")
    axes[0].set_yscale("log")
    axes[1].set_ylabel("share of photos within 5 px")
    axes[1].set_ylim(0, 1.02)
    for ax in axes:
        ax.set_xlabel("band weight (context.weight)")
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7, loc="lower right")
    fig.suptitle(
        "Band weight by grouped CV (full-width paths; dashed: each fold at the weight best on the "
        "other folds)",
        fontsize=8,
    )
    fig.tight_layout()
    return fig


def summary_table(records):
    """Per data set and method: the accuracy and verdict figures of grouped cross-validation.

    Columns: ``dataset``, ``method``, ``n_images``, ``mean_px`` / ``median_px`` / ``share_1_5px`` /
    ``share_5px`` (eq. 4.1 of the returned skyline, a rejected true horizon counted as
    failed: error = half the image height), the same of the full-width path (``*_full``),
    ``horizon_share`` (verdict ``horizon`` on these photos, all with a horizon),
    ``harmed`` (photos made worse by verdict and extent, :data:`HARM_TOLERANCE_PX`),
    ``nohorizon_crops`` (share of sky-only and ground-only crops answered ``no_horizon``)
    and ``n_crops``.

    Parameters
    ----------
    records : pandas.DataFrame
        Rows of :func:`context_crossval` (``dataset``, ``method``, ``error``, ``error_full``,
        ``verdict``, ``kind`` ...).

    Returns
    -------
    pandas.DataFrame
        One row per data set and method, sorted by them.
    """
    rows = []
    for (ds, method), g in records.groupby(["dataset", "method"], sort=True):
        e = g["error"].to_numpy(dtype=np.float64)
        # a true horizon answered no_horizon has failed: scored as an error of half the height
        e_eff = np.where(np.isfinite(e), e, 0.5 * g["height"].to_numpy(dtype=np.float64))
        ef = g["error_full"].to_numpy(dtype=np.float64)
        harmed = (~np.isfinite(e)) | (e > ef + HARM_TOLERANCE_PX)
        crops = pd.concat([g["crop_sky"], g["crop_ground"]])
        crops = crops[crops != ""]
        rows.append(
            dict(
                dataset=ds,
                method=method,
                n_images=int(len(g)),
                mean_px=float(np.mean(e_eff)),
                median_px=float(np.median(e_eff)),
                share_1_5px=float(np.mean(e_eff < 1.5)),
                share_5px=float(np.mean(e_eff < 5.0)),
                mean_px_full=float(np.mean(ef)),
                median_px_full=float(np.median(ef)),
                share_1_5px_full=float(np.mean(ef < 1.5)),
                share_5px_full=float(np.mean(ef < 5.0)),
                horizon_share=float(np.mean(g["verdict"] == "horizon")),
                harmed=int(harmed.sum()),
                nohorizon_crops=float(np.mean(crops == "no_horizon"))
                if len(crops)
                else float("nan"),
                n_crops=int(len(crops)),
            )
        )
    return pd.DataFrame.from_records(rows)


def failure_gallery(records, images, method, n=6):
    """Figure: the ``n`` worst photos of ``method`` (by the error of the returned skyline;
    a rejected horizon counts as worst), the truth in red and the detection in yellow.

    Parameters
    ----------
    records : DataFrame
        :func:`context_crossval` records.
    images : dict of str -> (image, gt_rows)
        The photos by ``image_id``.
    method : str
    n : int

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    from skyline.data.image import to_rgb8

    g = records[records["method"] == method].copy()
    g["_rank"] = g["error"].fillna(np.inf)
    g = g.sort_values(["_rank", "image_id"], ascending=[False, True]).head(int(n))
    cols = 2
    nrows = max(1, int(np.ceil(len(g) / cols)))
    fig, axes = plt.subplots(nrows, cols, figsize=(11, 2.6 * nrows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, rec in zip(axes.ravel(), g.itertuples(index=False)):
        image, gt = images[rec.image_id]
        ax.imshow(to_rgb8(image))
        x = np.arange(len(gt))
        ax.plot(x, gt, color="red", lw=0.8)
        ax.plot(x, np.asarray(rec.rows, dtype=float), color="yellow", lw=0.8)
        err = "no_horizon" if not np.isfinite(rec.error) else f"{rec.error:.1f} px"
        ax.set_title(
            f"{rec.dataset} / {rec.image_id}: {err}, {rec.verdict} ({rec.confidence:.2f})",
            fontsize=7,
        )
    fig.suptitle(
        f"Worst real photos of {method} (grouped cross-validation): truth red, detection yellow",
        fontsize=9,
    )
    fig.tight_layout()
    return fig


def error_figure(records):
    """The cumulative distribution of the per-photo error (eq. 4.1) of every method, one
    panel per data set (a rejected horizon counts as an infinite error).

    Parameters
    ----------
    records : pandas.DataFrame
        Rows of :func:`context_crossval` (``dataset``, ``method``, ``error``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    sets = sorted(records["dataset"].unique())
    fig, axes = plt.subplots(1, len(sets), figsize=(4.2 * len(sets), 3.2), squeeze=False)
    for ax, ds in zip(axes[0], sets):
        for method, g in records[records["dataset"] == ds].groupby("method", sort=True):
            e = np.sort(g["error"].fillna(np.inf).to_numpy())
            y = np.arange(1, len(e) + 1) / len(e)
            ax.step(np.clip(e, 0.05, 1000), y, where="post", label=method)
        for t in (1.5, 5.0):
            ax.axvline(t, color="grey", lw=0.5, ls=":")
        ax.set_xscale("log")
        ax.set_xlim(0.05, 500)
        ax.set_ylim(0, 1)
        ax.set_xlabel("average absolute error (px, eq. 4.1)")
        ax.set_title(f"{ds} ({len(g)} photos)", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("share of photos")
    axes[0][-1].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return fig


def choose_default(table, method):
    """Whether a method wins the default of ``skyline detect`` against the other method of a
    :func:`summary_table`, over all the real photos measured: a lower mean error (eq. 4.1,
    rejected horizons counted, every photo weighted alike) and no fewer photos within
    5 px.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`summary_table` of two methods.
    method : str
        The candidate.

    Returns
    -------
    won : bool
    reason : str
        The figures per data set.
    """
    other = sorted(set(table["method"]) - {method})
    if not other:
        return False, "no baseline measured"
    base = other[0]
    a = table[table["method"] == method].set_index("dataset")
    b = table[table["method"] == base].set_index("dataset")
    sets = sorted(set(a.index) & set(b.index))
    if not sets:
        return False, "no data set measured with both methods"
    n = a.loc[sets, "n_images"].astype(float)

    def pooled(t, col):
        return float((t.loc[sets, col] * n).sum() / n.sum())

    mean_a, mean_b = pooled(a, "mean_px"), pooled(b, "mean_px")
    share_a, share_b = pooled(a, "share_5px"), pooled(b, "share_5px")
    won = mean_a < mean_b and share_a >= share_b
    why = (
        f"{method} against {base} over {int(n.sum())} photos of {', '.join(sets)}: mean error "
        f"{mean_a:.2f} vs {mean_b:.2f} px, share < 5 px {share_a:.3f} vs {share_b:.3f}; per set "
        + ", ".join(
            f"{ds} {a.loc[ds, 'mean_px']:.2f} vs {b.loc[ds, 'mean_px']:.2f} px" for ds in sets
        )
    )
    return won, why
