"""Tables and figures of the edge-based method (thesis 3.1-3.3, 4.2, 4.4): Tables 4.1-4.3,
Figures 3.1, 3.3, 3.6, 3.7, 4.1 and the failures of Lie et al. (Figures 4.3 / 4.5).

Each builder takes the measured results as DataFrames and returns a
:class:`skyline.experiments.report.Table` (the frame, its title, thesis section and notes) with the
thesis's values (:mod:`skyline.experiments.thesis`) in ``X_thesis`` columns beside ours.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from skyline.experiments import thesis
from skyline.experiments.report import Table

__all__ = [
    "table_4_1",
    "table_4_2",
    "table_4_3",
    "figure_4_1",
    "figure_3_1",
    "figure_3_3",
    "figure_3_6",
    "figure_3_7",
    "lie_failures",
    "figure_lie_failures",
    "NODAL_COST_LABELS",
    "FEATURE_LABELS",
]

#: Row labels of Table 4.3 (``{d}``: the descriptor of the edge classifier, "SIFT+HOG").
NODAL_COST_LABELS = {
    "lie": "Lie et al. [3]",
    "gr": "G_r",
    "cls_edges": "{d} Edges",
    "cls_scores": "{d} Scores",
    "cls_scores_gr": "{d} Scores + G_r",
}

#: Row labels of Table 4.2.
FEATURE_LABELS = {
    "sift": "SIFT",
    "lbp": "LBP",
    "hog": "HOG",
    "sift-lbp": "SIFT+LBP",
    "sift-hog": "SIFT+HOG",
    "lbp-hog": "LBP+HOG",
    "sift-lbp-hog": "SIFT+LBP+HOG",
}

# The Basalt Hills / Web columns of the thesis's tables (the synthetic sets play them).
_THESIS_COLUMN = {"basalt": 0, "web": 2}


def _col(dataset):
    return dataset.replace("-", "_")


def table_4_1(stats, seconds):
    """Table 4.1 (thesis 4.2.1): average % reduction in the number of edges of the MSEE
    image (eq. 3.1) against plain Canny, per data set.

    Parameters
    ----------
    stats : dict
        Data set -> DataFrame with one row per image and the edge counts ``n_canny``
        (MATLAB's default Canny), ``n_canny_first`` (the sweep's lowest thresholds) and
        ``n_msee``. An image with no Canny edge gets no reduction (NaN, left out of the
        mean).
    seconds : dict
        Data set -> per-image seconds of the MSEE sweep (array-like).

    Returns
    -------
    (Table, Table)
        Table 4.1 (``dataset``, ``n_images``, ``reduction_pct`` beside
        ``reduction_pct_thesis``, ``reduction_vs_sweep_first_pct``, mean edge counts) and
        the run-time table (``msee_ms_mean``, milliseconds per image).

    References
    ----------
    Thesis Table 4.1; values in :data:`skyline.experiments.thesis.TABLE_4_1`.
    """
    rows, speed = [], []
    for ds, st in stats.items():
        speed.append(
            {
                "dataset": ds,
                "n_images": int(len(st)),
                "msee_ms_mean": float(1e3 * np.mean(np.asarray(seconds[ds], dtype=float))),
            }
        )
        red = 100.0 * (st["n_canny"] - st["n_msee"]) / st["n_canny"].where(st["n_canny"] > 0)
        red1 = (
            100.0
            * (st["n_canny_first"] - st["n_msee"])
            / st["n_canny_first"].where(st["n_canny_first"] > 0)
        )
        rows.append(
            {
                "dataset": ds,
                "n_images": int(len(st)),
                "reduction_pct": float(red.mean()),
                "reduction_pct_thesis": thesis.TABLE_4_1.get(ds, np.nan),
                "reduction_vs_sweep_first_pct": float(red1.mean()),
                "canny_edges_mean": float(st["n_canny"].mean()),
                "msee_edges_mean": float(st["n_msee"].mean()),
            }
        )
    section = "Table 4.1 (4.2.1)"
    table = Table(
        pd.DataFrame(rows),
        "Importance of MSEE: average % reduction in edges",
        section,
        "reduction_pct: MSEE (sigma 2, 19 thresholds, k = 3) against MATLAB's default "
        "edge(I, 'canny') (sigma sqrt 2, automatic thresholds); reduction_vs_sweep_first_pct: "
        "against the sweep's own Canny map at T_h = 0.05.",
    )
    timing = Table(
        pd.DataFrame(speed),
        "Run time of the MSEE sweep (Table 4.1)",
        section,
        "msee_ms_mean: milliseconds per image, 19 thresholds",
    )
    return table, timing


def table_4_2(results, kinds, dimensions, notes=""):
    """Table 4.2 (thesis 4.2.2): % false negatives and % false positives of the edge
    classifiers, mean and standard deviation (ddof 1) over the cross-validation folds.

    Parameters
    ----------
    results : DataFrame
        One row per fold and descriptor: ``feature`` (``"sift"``, ``"sift-hog"``, ...),
        ``fn_pct``, ``fp_pct``.
    kinds : sequence of str
        The descriptors, in the table's row order.
    dimensions : dict
        Descriptor -> feature length (the table's ``dimension`` column).
    notes : str
        How the folds were made (stored with the table).

    Returns
    -------
    Table
        ``feature``, ``dimension``, ``fn_mean``, ``fn_std``, ``fp_mean``, ``fp_std``, each
        followed by its ``_thesis`` value (NaN for a descriptor the thesis did not test).

    References
    ----------
    Thesis Table 4.2; values in :data:`skyline.experiments.thesis.TABLE_4_2`.
    """
    rows = []
    for kind in kinds:
        r = results[results["feature"] == kind]
        t = thesis.TABLE_4_2.get(kind, (np.nan,) * 4)
        rows.append(
            {
                "feature": FEATURE_LABELS.get(kind, kind),
                "dimension": dimensions[kind],
                "fn_mean": r["fn_pct"].mean(),
                "fn_mean_thesis": t[0],
                "fn_std": r["fn_pct"].std(ddof=1),
                "fn_std_thesis": t[1],
                "fp_mean": r["fp_pct"].mean(),
                "fp_mean_thesis": t[2],
                "fp_std": r["fp_pct"].std(ddof=1),
                "fp_std_thesis": t[3],
            }
        )
    return Table(
        pd.DataFrame(rows), "% FP and % FN errors for various features", "Table 4.2 (4.2.2)", notes
    )


def figure_4_1(table):
    """Figure 4.1 (thesis 4.2.2): mean % FP and % FN per descriptor, ours beside the
    thesis's, from the frame of :func:`table_4_2`. Returns the matplotlib figure.

    Parameters
    ----------
    table : pandas.DataFrame
        Table 4.2's frame (``fp_mean``, ``fp_std``, ``fn_mean``, ``fn_std`` and the thesis's).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4))
    x = np.arange(len(table))
    wdt = 0.2
    ax.bar(
        x - 1.5 * wdt,
        table["fp_mean"],
        wdt,
        yerr=table["fp_std"],
        label="%FP (ours)",
        color="tab:blue",
    )
    ax.bar(
        x - 0.5 * wdt,
        table["fp_mean_thesis"],
        wdt,
        label="%FP (thesis)",
        color="tab:blue",
        alpha=0.4,
    )
    ax.bar(
        x + 0.5 * wdt,
        table["fn_mean"],
        wdt,
        yerr=table["fn_std"],
        label="%FN (ours)",
        color="tab:red",
    )
    ax.bar(
        x + 1.5 * wdt,
        table["fn_mean_thesis"],
        wdt,
        label="%FN (thesis)",
        color="tab:red",
        alpha=0.4,
    )
    ax.set_xticks(x, table["feature"], rotation=20)
    ax.set_ylabel("% error (mean over folds)")
    ax.set_title("Figure 4.1: % false positive and false negative errors per feature")
    ax.legend(ncol=2, fontsize=8)
    fig.tight_layout()
    return fig


def table_4_3(errors, fallbacks, datasets, methods, descriptor):
    """Table 4.3 (thesis 4.2.3): mean and standard deviation (ddof 1) of the eq. 4.1
    error of Lie et al. and the nodal costs of 3.3, per data set.

    Parameters
    ----------
    errors : dict
        ``(dataset, method)`` -> per-image errors of the test images (array-like; NaN
        where a path has no overlap with the truth, left out of mean and std).
    fallbacks : dict
        Data set -> number of test images where Lie et al. found no finite path (crossed
        at the fallback cost); listed in the notes.
    datasets, methods : sequence of str
        Column groups and rows, in order (methods: keys of :data:`NODAL_COST_LABELS`).
    descriptor : str
        The edge classifier's descriptor (``"sift-hog"``), shown in the row labels.

    Returns
    -------
    Table
        ``nodal_cost`` and per data set ``{ds}_mean``, ``{ds}_std`` (``-`` -> ``_``), with
        ``_thesis`` columns for the Basalt Hills and Web roles.

    References
    ----------
    Thesis Table 4.3; values in :data:`skyline.experiments.thesis.TABLE_4_3`.
    """
    d = descriptor.upper().replace("-", "+")
    rows = {m: {"nodal_cost": NODAL_COST_LABELS[m].format(d=d)} for m in methods}
    n_images, n_nan = {}, {}
    for ds in datasets:
        for m in methods:
            err = pd.Series(np.asarray(errors[ds, m], dtype=float))
            n_images[ds], n_nan[ds] = len(err), int(err.isna().sum())
            rows[m][f"{_col(ds)}_mean"] = float(err.mean())
            rows[m][f"{_col(ds)}_std"] = float(err.std(ddof=1))
            if ds in _THESIS_COLUMN:
                t, k = thesis.TABLE_4_3[m], _THESIS_COLUMN[ds]
                rows[m][f"{_col(ds)}_mean_thesis"] = t[k]
                rows[m][f"{_col(ds)}_std_thesis"] = t[k + 1]
    table = pd.DataFrame(list(rows.values()))
    order = ["nodal_cost"] + [
        c
        for ds in datasets
        for c in (
            f"{_col(ds)}_mean",
            f"{_col(ds)}_mean_thesis",
            f"{_col(ds)}_std",
            f"{_col(ds)}_std_thesis",
        )
        if c in table.columns
    ]
    counts = (
        f"{ds} {n_images[ds]}" + (f" ({n_nan[ds]} without overlap)" if n_nan[ds] else "")
        for ds in datasets
    )
    notes = (
        "Test images: "
        + ", ".join(counts)
        + f". Classified edges: {d} SVM trained on the basalt training split. "
        + "Lie et al. without a finite path (gaps wider than tog; crossed at the fallback cost): "
        + ", ".join(f"{ds} {n}" for ds, n in fallbacks.items())
        + "."
    )
    return Table(
        table[order],
        "Edge-based approach: average absolute errors (eq. 4.1, pixels)",
        "Table 4.3 (4.2.3)",
        notes,
    )


# --------------------------------------------------------------------------- figures
def _thick(mask):
    """An edge mask drawn 3 pixels thick (thin edges vanish when a figure is scaled)."""
    import cv2

    return cv2.dilate(np.asarray(mask, np.uint8), np.ones((3, 3), np.uint8)).astype(bool)


def _thick_cost(cost):
    """A sparse cost map (NaN off the nodes) drawn 3 pixels thick, white background."""
    import cv2

    c = np.nan_to_num(cost, nan=np.inf)
    return np.minimum(
        cv2.erode(np.where(np.isfinite(c), c, 1.0).astype(np.float32), np.ones((3, 3), np.uint8)),
        1.0,
    )


def _show(ax, img, title, cmap=None):
    ax.imshow(img, cmap=cmap, interpolation="nearest")
    ax.set_title(title, fontsize=9)
    ax.axis("off")


def figure_3_1(rgb, canny_edges, msee, image_id, k):
    """Figure 3.1 (thesis 3.1.1): a photo (RGB uint8), its plain Canny edges (bool), the
    edges MSEE discards and the MSEE edges (bool, eq. 3.1 with ``k``). Returns the figure.

    Parameters
    ----------
    rgb : ndarray of uint8 (H, W, 3)
    canny_edges, msee : array_like of bool (H, W)
    image_id : str
    k : int
        The stability threshold of eq. 3.1 (for the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    plain, m = np.asarray(canny_edges, bool), np.asarray(msee, bool)
    fig, axes = plt.subplots(4, 1, figsize=(8, 10))
    _show(axes[0], rgb, f"{image_id}: input image")
    _show(axes[1], ~plain, f"Canny (MATLAB defaults): {plain.sum()} edge pixels", "gray")
    _show(axes[2], ~(plain & ~m), f"discarded by MSEE: {(plain & ~m).sum()}", "gray")
    _show(
        axes[3],
        ~m,
        f"MSEE (eq. 3.1, k = {k}): {m.sum()} "
        f"({100 * (1 - m.sum() / max(plain.sum(), 1)):.1f} % fewer)",
        "gray",
    )
    return fig


def figure_3_3(rgb, keypoints, image_id):
    """Figure 3.3 (thesis 3.1.2): the horizon (red) and non-horizon (blue) training key
    points (``row``, ``col``, bool ``label``) of one photo. Returns the figure.

    Parameters
    ----------
    rgb : ndarray of uint8 (H, W, 3)
    keypoints : pandas.DataFrame
    image_id : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    k = keypoints
    fig, ax = plt.subplots(figsize=(9, 3.6))
    _show(
        ax,
        rgb,
        f"{image_id}: {k['label'].sum()} positive (red), {(~k['label']).sum()} negative (blue) key "
        "points",
    )
    ax.scatter(k.loc[k["label"], "col"], k.loc[k["label"], "row"], s=4, c="red")
    ax.scatter(k.loc[~k["label"], "col"], k.loc[~k["label"], "row"], s=4, c="blue")
    return fig


def figure_3_6(rgb, msee, eplus, image_id, descriptor):
    """Figure 3.6 (thesis 3.2.1): a photo, its MSEE edges and the MSEE+ edges the edge
    classifier (``descriptor``) keeps. Returns the figure.

    Parameters
    ----------
    rgb : ndarray of uint8 (H, W, 3)
    msee, eplus : array_like of bool (H, W)
        The MSEE and the classified (eq. 3.3) edges.
    image_id : str
    descriptor : str
        The classifier's descriptor (for the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    m, eplus = np.asarray(msee, bool), np.asarray(eplus, bool)
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5))
    _show(axes[0], rgb, f"{image_id}: input image")
    _show(axes[1], ~_thick(m), f"MSEE: {m.sum()} edge pixels (drawn 3 px thick)", "gray")
    _show(
        axes[2], ~_thick(eplus), f"MSEE+ ({descriptor} classified horizon): {eplus.sum()}", "gray"
    )
    return fig


def figure_3_7(gr, scores, eplus, w2):
    """Figure 3.7 (thesis 3.3): the nodal costs G_r (eq. 3.8), the classifier scores S on
    the MSEE+ edges (eq. 3.10) and their mix ``w2 S + (1 - w2) G_r`` (eq. 3.11). Returns
    the figure.

    Parameters
    ----------
    gr : ndarray (H, W)
    scores : ndarray (H, W)
        Reversed classifier scores (:func:`skyline.edges.costs.normalize_scores`).
    eplus : array_like of bool (H, W)
    w2 : float

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    eplus = np.asarray(eplus, bool)
    s_map = np.where(eplus, scores, np.nan)
    mix = np.where(eplus, w2 * scores + (1 - w2) * gr, np.nan)
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5))
    _show(axes[0], gr, "G_r (eq. 3.8), dark = low cost", "gray")
    _show(
        axes[1],
        _thick_cost(s_map),
        "classified edge scores S on MSEE+ (eq. 3.10), drawn 3 px thick",
        "gray",
    )
    _show(axes[2], _thick_cost(mix), "S + G_r on MSEE+ (eq. 3.11)", "gray")
    return fig


def lie_failures(candidates, key, n):
    """The ``n`` candidates (dicts) with the largest finite ``key``: ``"err"`` (the eq.
    4.1 error of Lie et al.) or ``"above"`` (how far its path runs above the truth).

    Parameters
    ----------
    candidates : sequence of dict
    key : {"err", "above"}
    n : int

    Returns
    -------
    list of dict
        Largest ``key`` first.
    """
    return sorted([c for c in candidates if np.isfinite(c[key])], key=lambda c: -c[key])[:n]


def figure_lie_failures(picks, images, title):
    """Figures 4.3 / 4.5 (thesis 4.4): per failure of Lie et al. (a dict with ``ds``,
    ``image_id``, ``gt``, ``lie``, ``dcsi`` rows and ``err``), its path above and the
    edge-less SVM-DCSI path of the same photo below, over the photo (``images``: RGB per
    pick, in order). Returns the figure.

    Parameters
    ----------
    picks : sequence of dict
    images : sequence of ndarray (H, W, 3)
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    n = max(len(picks), 1)
    fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 4), squeeze=False)
    for j, (c, im) in enumerate(zip(picks, images)):
        x = np.arange(im.shape[1])
        for i, (rows, lab) in enumerate(
            ((c["lie"], f"Lie et al.: {c['err']:.1f} px"), (c["dcsi"], "edge-less (SVM-DCSI)"))
        ):
            ax = axes[i, j]
            _show(ax, im, f"{c['ds']}/{c['image_id']}: {lab}")
            ax.plot(x, c["gt"], color="lime", lw=0.6)
            if rows is not None:
                ax.plot(x, rows, color="red", lw=0.8)
    fig.suptitle(f"Lie et al. failures: {title}; green = truth, red = detected", fontsize=10)
    return fig
