"""Tables and figures of the verification of found skylines (thesis 4.5.7, Table 4.7) and
of the detection of a missing horizon (5.1: Table 5.1, Figures 5.1 / 5.2), from the
Gaussian verifiers of :mod:`skyline.confidence.verify` and the paths they judge."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skyline.confidence import verify
from skyline.edgeless import dcsi
from skyline.experiments import thesis
from skyline.experiments.report import Table

__all__ = [
    "verification_rates",
    "rejection_rates",
    "table_4_7",
    "verdicts",
    "figure_verification",
    "table_5_1",
    "evenly",
    "figure_5_1",
    "figure_5_2",
]

_TWO_D = "2d_mean_std"


def verification_rates(classifiers, paths, good):
    """The rates of Table 4.7 (thesis 4.5.7): TP / TN / FP / FN (per cent,
    :func:`skyline.confidence.verify.confusion_rates`) of every verifier on ``paths``,
    each beside the thesis's value (``<rate>_thesis``,
    :data:`skyline.experiments.thesis.TABLE_4_7`).

    Parameters
    ----------
    classifiers : dict
        Name -> :class:`skyline.confidence.verify.GaussianClassifier`. A verifier of
        ``verify.CLASSIFIERS`` missing here (not trainable) gets NaN rates.
    paths : DataFrame
        The paths judged (``cost_mean``, ``cost_std``, eqs. 4.4 / 4.5); a path without a
        solution (NaN statistics) is rejected.
    good : array of bool
        Which paths are good (eq. 4.1 error <= 5 px).

    Returns
    -------
    DataFrame
        A row per verifier: ``classifier`` (the thesis's row label), ``name``, ``TP``,
        ``TP_thesis``, ``TN``, ``TN_thesis``, ``FP``, ``FP_thesis``, ``FN``, ``FN_thesis``,
        ``n_good``, ``n_faulty``, ``accuracy``.
    """
    good = np.asarray(good, dtype=bool)
    rows = []
    names = list(verify.CLASSIFIERS) + [n for n in classifiers if n not in verify.CLASSIFIERS]
    for name in names:
        clf = classifiers.get(name)
        if clf is None:  # not trained (e.g. a class without training paths): NaN rates
            r = verify.confusion_rates(np.zeros(len(good), bool), good)
            r.update(TP=np.nan, TN=np.nan, FP=np.nan, FN=np.nan, accuracy=np.nan)
        else:
            r = verify.confusion_rates(verify.predict(clf, paths) == verify.GOOD, good)
        row = {"classifier": verify.LABELS.get(name, name), "name": name}
        for key in ("TP", "TN", "FP", "FN"):
            row[key] = r[key]
            row[f"{key}_thesis"] = thesis.TABLE_4_7.get(name, {}).get(key, float("nan"))
        row.update(n_good=r["n_good"], n_faulty=r["n_faulty"], accuracy=r["accuracy"])
        rows.append(row)
    return pd.DataFrame(rows)


def rejection_rates(classifiers, nohorizon, reference, reference_good):
    """The shares of Table 5.1 (thesis 5.1): per verifier, the paths of images without a
    horizon rejected as faulty (beside the thesis's,
    :data:`skyline.experiments.thesis.NO_HORIZON_5_1`) and the true-horizon paths of ``reference``
    wrongly rejected.

    Parameters
    ----------
    classifiers : dict
        Name -> :class:`skyline.confidence.verify.GaussianClassifier`. A verifier of
        ``verify.CLASSIFIERS`` missing here gets NaN shares.
    nohorizon, reference : DataFrame
        The paths (``cost_mean``, ``cost_std``) of the images without a horizon and of
        reference images with one.
    reference_good : array of bool
        Which reference paths are good.

    Returns
    -------
    DataFrame
        A row per verifier: ``classifier``, ``name``, ``no_horizon_rejected_pct`` (per
        cent), ``no_horizon_rejected_pct_thesis``, ``n_no_horizon``,
        ``horizon_rejected_pct`` (of all reference paths), ``good_horizon_rejected_pct``
        (of the good ones), ``n_horizon``, ``n_horizon_good``.
    """
    reference_good = np.asarray(reference_good, dtype=bool)
    rows = []
    names = list(verify.CLASSIFIERS) + [n for n in classifiers if n not in verify.CLASSIFIERS]
    for name in names:
        clf = classifiers.get(name)
        if clf is None:  # not trained: NaN shares
            rej_nh = np.full(len(nohorizon), np.nan)
            rej_ref = np.full(len(reference), np.nan)
        else:
            rej_nh = (verify.predict(clf, nohorizon) != verify.GOOD).astype(float)
            rej_ref = (verify.predict(clf, reference) != verify.GOOD).astype(float)
        rows.append(
            {
                "classifier": verify.LABELS.get(name, name),
                "name": name,
                "no_horizon_rejected_pct": 100.0 * rej_nh.mean() if len(rej_nh) else float("nan"),
                "no_horizon_rejected_pct_thesis": thesis.NO_HORIZON_5_1["rejected_pct"],
                "n_no_horizon": int(len(rej_nh)),
                "horizon_rejected_pct": 100.0 * rej_ref.mean() if len(rej_ref) else float("nan"),
                "good_horizon_rejected_pct": (
                    100.0 * rej_ref[reference_good].mean() if reference_good.any() else float("nan")
                ),
                "n_horizon": int(len(rej_ref)),
                "n_horizon_good": int(reference_good.sum()),
            }
        )
    return pd.DataFrame(rows)


def table_4_7(
    classifiers,
    paths,
    good,
    method,
    train_dataset,
    test_dataset,
    n_train_good,
    n_train_faulty,
    good_error_px,
    priors,
    covariance,
    unfit_reason="",
):
    """Table 4.7 (thesis 4.5.7): TP / TN / FP / FN (per cent) of each verifier on the
    test paths, beside the thesis's (:func:`verification_rates`), with the method
    and the data sets as columns and the class counts in the notes.

    Parameters
    ----------
    classifiers : dict
        Name -> :class:`skyline.verify.GaussianClassifier` (``verify.CLASSIFIERS`` names).
    paths : DataFrame
        The test paths (``cost_mean``, ``cost_std``).
    good : array of bool
        Which test paths are good (eq. 4.1 error <= ``good_error_px``).
    method, train_dataset, test_dataset : str
    n_train_good, n_train_faulty : int
        The training classes' sizes (notes).
    good_error_px : float
    priors, covariance : str
        The verifiers' settings (notes).
    unfit_reason : str
        Why no classifier could be trained, if so (notes).

    Returns
    -------
    Table
    """
    good = np.asarray(good, dtype=bool)
    table = verification_rates(classifiers, paths, good)
    table.insert(2, "method", method)
    table.insert(3, "train_dataset", train_dataset)
    table.insert(4, "test_dataset", test_dataset)
    notes = (
        f"Trained on the {train_dataset} paths of {method} ({int(n_train_good)} good, "
        f"{int(n_train_faulty)} faulty), tested on {test_dataset} ({int(good.sum())} good, "
        f"{int((~good).sum())} faulty); good = eq. 4.1 error <= {good_error_px} px. "
        "TP / FN: per cent of the good paths accepted / rejected; TN / FP: per cent of the "
        f"faulty paths rejected / accepted. Priors: {priors}; covariance: {covariance}."
        + (f" NOT TRAINED: {unfit_reason}." if unfit_reason else "")
    )
    return Table(
        table,
        "Table 4.7: verification of found skylines by 1-D / 2-D Gaussian classifiers (per cent)",
        "4.5.7",
        notes,
    )


def verdicts(classifiers, paths, errors, good):
    """The verdicts on ``paths`` (a copy): ``error``, ``good``, one ``accept_<name>`` per
    classifier and ``confidence``, the 2-D verifier's posterior of "good" (NaN without it).

    Parameters
    ----------
    classifiers : dict of str to skyline.confidence.verify.GaussianClassifier
        The verifiers of Table 4.7 by name.
    paths : pandas.DataFrame
        A Paths table (``cost_mean``, ``cost_std``).
    errors : array_like (n,)
        Eq. 4.1 errors of the paths.
    good : array_like of bool (n,)
        :func:`skyline.confidence.verify.label_good`.

    Returns
    -------
    pandas.DataFrame
    """
    out = paths.copy()
    out["error"] = errors
    out["good"] = good
    for name, clf in classifiers.items():
        out[f"accept_{name}"] = verify.predict(clf, paths) == verify.GOOD
    out["confidence"] = (
        verify.probability_of(classifiers[_TWO_D], paths) if _TWO_D in classifiers else np.nan
    )
    return out


def figure_verification(
    classifiers,
    train,
    train_good,
    test,
    good,
    method,
    train_dataset,
    test_dataset,
    good_error_px,
    unfit_reason="",
):
    """Good and faulty paths of the training and the test set in the (cost mean, cost
    std) plane (eqs. 4.4 / 4.5), with the decision boundaries of the 2-D verifier (black)
    and of the 1-D ones (dashed: mean, dotted: std). Returns the figure.

    Parameters
    ----------
    classifiers : dict of str to skyline.confidence.verify.GaussianClassifier
        The verifiers of Table 4.7 by name.
    train, test : pandas.DataFrame
        The training and test paths (``cost_mean``, ``cost_std``).
    train_good, good : array_like of bool
        Their labels.
    method : str
    train_dataset, test_dataset : str
    good_error_px : float
        The label's error threshold (for the legend).
    unfit_reason : str
        Why no verifier was fitted (shown instead of boundaries).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    train_good, good = np.asarray(train_good, dtype=bool), np.asarray(good, dtype=bool)
    Xtr, Xte = verify.feature_matrix(train), verify.feature_matrix(test)
    allx = np.vstack([Xtr, Xte])
    allx = allx[np.isfinite(allx).all(axis=1)]
    if len(allx) == 0:
        allx = np.zeros((1, 2))
    lo, hi = allx.min(axis=0), allx.max(axis=0)
    pad = 0.08 * np.maximum(hi - lo, 1e-6)
    lo, hi = lo - pad, hi + pad
    gm, gs = np.linspace(lo[0], hi[0], 300), np.linspace(lo[1], hi[1], 300)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharex=True, sharey=True)
    for ax, X, lab, title in (
        (axes[0], Xtr, train_good, f"training: {train_dataset}"),
        (axes[1], Xte, good, f"test: {test_dataset}"),
    ):
        ax.scatter(
            X[lab, 0],
            X[lab, 1],
            s=12,
            c="tab:green",
            marker="o",
            label=f"good (<= {good_error_px:g} px)",
        )
        ax.scatter(X[~lab, 0], X[~lab, 1], s=14, c="tab:red", marker="x", label="faulty")
        if _TWO_D in classifiers:
            grid = verify.decision_grid(classifiers[_TWO_D], gm, gs)
            if grid.min() < 0 < grid.max():
                ax.contour(gm, gs, grid, levels=[0.0], colors="k", linewidths=1.2)
        for t in verify.thresholds_1d(classifiers["1d_mean"]) if "1d_mean" in classifiers else []:
            ax.axvline(t, color="tab:blue", ls="--", lw=1)
        for t in verify.thresholds_1d(classifiers["1d_std"]) if "1d_std" in classifiers else []:
            ax.axhline(t, color="tab:purple", ls=":", lw=1.2)
        ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1])
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("path cost mean mu_d (eq. 4.4)")
    axes[0].set_ylabel("path cost std sigma_d (eq. 4.5)")
    handles, labels = axes[0].get_legend_handles_labels()
    handles += [
        Line2D([], [], color="k", lw=1.2),
        Line2D([], [], color="tab:blue", ls="--"),
        Line2D([], [], color="tab:purple", ls=":"),
    ]
    labels += ["2-D boundary", "1-D mu boundary", "1-D sigma boundary"]
    axes[1].legend(handles, labels, fontsize=7, loc="best")
    fig.suptitle(
        f"Verification of {method} paths (thesis 4.5.7, Table 4.7)"
        + (" - no classifier: " + unfit_reason if unfit_reason else ""),
        fontsize=10,
    )
    fig.tight_layout()
    return fig


def table_5_1(
    classifiers,
    nohorizon,
    reference,
    reference_good,
    method,
    dataset,
    reference_dataset,
    train_dataset,
    good_error_px,
    unfit_reason="",
):
    """Table 5.1 (thesis 5.1): per verifier, the share of the paths of images without a
    horizon rejected (beside the thesis's 100 %, :data:`skyline.experiments.thesis.NO_HORIZON_5_1`)
    and the share of the true-horizon images of ``reference`` wrongly rejected
    (:func:`rejection_rates`).

    Parameters
    ----------
    classifiers : dict
        Name -> :class:`skyline.verify.GaussianClassifier`.
    nohorizon, reference : DataFrame
        The paths of the images without a horizon and of the reference images with one.
    reference_good : array of bool
        Which reference paths are good.
    method, dataset, reference_dataset, train_dataset : str
    good_error_px : float
    unfit_reason : str
        Why no classifier could be trained, if so (notes).

    Returns
    -------
    Table
    """
    table = rejection_rates(classifiers, nohorizon, reference, reference_good)
    table.insert(2, "method", method)
    table.insert(3, "no_horizon_dataset", dataset)
    table.insert(4, "horizon_dataset", reference_dataset)
    n_thesis = thesis.NO_HORIZON_5_1["images"]
    notes = (
        f"Verifiers trained on {train_dataset} paths of {method} "
        "(4.5.7). no_horizon_rejected_pct: paths of images without a horizon classified "
        f"faulty (the thesis: all {n_thesis}). horizon_rejected_pct: true-horizon images of "
        f"{reference_dataset} classified faulty; good_horizon_rejected_pct: the same among "
        f"those whose path is good (error <= {good_error_px} px)."
        + (f" NOT TRAINED: {unfit_reason}." if unfit_reason else "")
    )
    return Table(
        table,
        "Thesis 5.1: rejection of images without a horizon by the path verifiers",
        "5.1",
        notes,
    )


def evenly(ids, n):
    """Items of a list spread evenly from the first to the last.

    Parameters
    ----------
    ids : iterable
    n : int

    Returns
    -------
    list
        At most ``n`` items, in their order.
    """
    ids = list(ids)
    idx = (
        np.unique(np.linspace(0, len(ids) - 1, min(n, len(ids))).round().astype(int)) if ids else []
    )
    return [ids[i] for i in idx]


def _show(ax, im, title=""):
    ax.imshow(im, cmap="gray", vmin=0, vmax=1) if im.ndim == 2 else ax.imshow(im)
    ax.set_xticks([]), ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=7)


def figure_5_1(
    classifiers,
    reference,
    reference_good,
    nohorizon,
    ref_examples,
    nh_examples,
    dataset,
    reference_dataset,
    m,
    c,
):
    """Figure 5.1 (thesis 5.1): photos with a horizon (columns 1-3) and without (4-6), each
    with its DCSI and mDCSI (eq. 3.13); below, the path cost statistics (eqs. 4.4 / 4.5)
    of both sets with the 2-D verifier's boundary.

    ``ref_examples`` / ``nh_examples`` map ``image_id`` -> ``(rgb photo, DCSI)``;
    ``reference`` / ``nohorizon`` are the two sets' paths. Returns the figure.

    Parameters
    ----------
    classifiers : dict of str to skyline.confidence.verify.GaussianClassifier
        The verifiers of Table 4.7 by name.
    reference, nohorizon : pandas.DataFrame
        Paths of the set with and the set without a horizon.
    reference_good : array_like of bool
        Labels of ``reference``.
    ref_examples, nh_examples : dict
    dataset, reference_dataset : str
    m, c : float
        The mDCSI's parameters (eq. 3.13).
    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    reference_good = np.asarray(reference_good, dtype=bool)
    rows_n = max(len(nh_examples), len(ref_examples), 1)
    fig = plt.figure(figsize=(13, 1.9 * rows_n + 3.6))
    grid = fig.add_gridspec(rows_n + 1, 6, height_ratios=[1.0] * rows_n + [1.6])
    axes = np.array([[fig.add_subplot(grid[i, k]) for k in range(6)] for i in range(rows_n)])
    for ax in axes.ravel():
        ax.axis("off")
    sax = fig.add_subplot(grid[rows_n, 1:5])
    Xr, Xn = verify.feature_matrix(reference), verify.feature_matrix(nohorizon)
    sax.scatter(
        Xr[reference_good, 0],
        Xr[reference_good, 1],
        s=10,
        c="tab:green",
        label=f"{reference_dataset}: good path",
    )
    sax.scatter(
        Xr[~reference_good, 0],
        Xr[~reference_good, 1],
        s=12,
        c="tab:orange",
        marker="x",
        label=f"{reference_dataset}: faulty path",
    )
    sax.scatter(Xn[:, 0], Xn[:, 1], s=12, c="tab:red", marker="^", label=f"{dataset}: no horizon")
    allx = np.vstack([Xr, Xn])
    allx = allx[np.isfinite(allx).all(axis=1)]
    if _TWO_D in classifiers and len(allx):
        lo, hi = allx.min(axis=0), allx.max(axis=0)
        pad = 0.08 * np.maximum(hi - lo, 1e-6)
        gm, gs = (
            np.linspace(lo[0] - pad[0], hi[0] + pad[0], 200),
            np.linspace(lo[1] - pad[1], hi[1] + pad[1], 200),
        )
        lo_odds = verify.decision_grid(classifiers[_TWO_D], gm, gs)
        if lo_odds.min() < 0 < lo_odds.max():
            sax.contour(gm, gs, lo_odds, levels=[0.0], colors="k", linewidths=1)
    sax.set_xlabel("path cost mean (eq. 4.4)", fontsize=8)
    sax.set_ylabel("path cost std (eq. 4.5)", fontsize=8)
    sax.legend(fontsize=7)
    sax.tick_params(labelsize=7)
    for first, name, examples in ((0, reference_dataset, ref_examples), (3, dataset, nh_examples)):
        for i, (image_id, (img, s)) in enumerate(examples.items()):
            for k, im in enumerate((img, s, dcsi.mdcsi(s, m=m, c=c))):
                axes[i, first + k].axis("on")
                _show(axes[i, first + k], im, (f"{name}/{image_id}", "DCSI", "mDCSI")[k])
    fig.suptitle(
        "Figure 5.1: with a horizon (columns 1-3) and without (columns 4-6): image, DCSI, mDCSI; "
        "below: their path cost statistics and the 2-D verifier's boundary (black)",
        fontsize=9,
    )
    fig.tight_layout()
    return fig


def figure_5_2(classifiers, nohorizon, examples, dataset, method, m, c):
    """Figure 5.2 (thesis 5.1): photos without a horizon, their DCSI and mDCSI, and the
    path the DP found anyway with the 2-D verifier's verdict and P(good).

    ``examples`` maps ``image_id`` -> ``(rgb photo, DCSI)``; ``nohorizon`` holds the
    paths (``image_id``, ``rows``, ``cost_mean``, ``cost_std``). Returns the figure.

    Parameters
    ----------
    classifiers : dict of str to skyline.confidence.verify.GaussianClassifier
        The verifiers of Table 4.7 by name.
    nohorizon : pandas.DataFrame
    examples : dict
    dataset, method : str
    m, c : float
        The mDCSI's parameters (eq. 3.13).
    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    clf2 = classifiers.get(_TWO_D)
    by_id = nohorizon.set_index("image_id")
    n = max(len(examples), 1)
    fig, axes = plt.subplots(n, 4, figsize=(10, 1.9 * n + 0.5), squeeze=False)
    for i, (image_id, (img, s)) in enumerate(examples.items()):
        rec = by_id.loc[image_id]
        x = np.array([[rec["cost_mean"], rec["cost_std"]]])
        if clf2 is None:
            conf, verdict = float("nan"), "no verifier"
        else:
            conf = float(verify.probability_of(clf2, x)[0])
            verdict = (
                "accepted" if verify.predict(clf2, x)[0] == verify.GOOD else "rejected (faulty)"
            )
        _show(axes[i, 0], img, f"{dataset}/{image_id}")
        _show(axes[i, 1], s, "DCSI")
        _show(axes[i, 2], dcsi.mdcsi(s, m=m, c=c), "mDCSI")
        _show(axes[i, 3], img, f"DP path: {verdict}, P(good) = {conf:.2f}")
        axes[i, 3].plot(np.arange(len(rec["rows"])), rec["rows"], color="red", lw=0.8)
    fig.suptitle(
        f"Figure 5.2: images without a horizon and the paths DP found ({method}), "
        "verified by the 2-D Gaussian",
        fontsize=9,
    )
    fig.tight_layout()
    return fig
