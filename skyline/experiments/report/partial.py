"""Table and figures of partial horizon line detection (thesis 5.2): Table 5.2, Figures
5.3 and 5.4, from the paths of :func:`skyline.confidence.partial.partial_path` and their evaluation
(:func:`skyline.confidence.partial.evaluate_partial`)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skyline.confidence import partial
from skyline.edgeless import dcsi
from skyline.experiments import thesis
from skyline.experiments.report import Table

__all__ = ["table_5_2", "figure_picks", "figure_5_3", "figure_5_4"]


def _summary(label, ev, with_thesis):
    n = len(ev)
    found = np.asarray(ev["found"], dtype=bool) if n else np.zeros(0, bool)
    ref = thesis.PARTIAL_5_2
    return {
        "approach": label,
        "n_images": n,
        "found": int(found.sum()),
        "found_thesis": ref["found"] if with_thesis else np.nan,
        "found_pct": 100.0 * found.mean() if n else np.nan,
        "found_pct_thesis": 100.0 * ref["found"] / ref["images"] if with_thesis else np.nan,
        "error_px_mean": float(np.nanmean(ev["error"])) if n else np.nan,
        "start_error_cols_mean": float(np.nanmean(ev["start_error"])) if n else np.nan,
        "end_error_cols_mean": float(np.nanmean(ev["end_error"])) if n else np.nan,
        "start_error_cols_median": float(np.nanmedian(ev["start_error"])) if n else np.nan,
        "end_error_cols_median": float(np.nanmedian(ev["end_error"])) if n else np.nan,
        "overlap_mean": float(np.mean(ev["overlap"])) if n else np.nan,
    }


def table_5_2(partial_ev, full_ev, found_min_overlap, good_error_px, m, window, rel_level, snap):
    """Table 5.2 (thesis 5.2): the share of partial horizons found, their eq. 4.1 error
    and end-point errors, for the start / end columns of 5.2 and, beside it, for the
    full-width DP of the same mDCSI.

    Parameters
    ----------
    partial_ev, full_ev : DataFrame
        One row per image with the columns of :func:`skyline.confidence.partial.evaluate_partial`
        (``found``, ``overlap``, ``error``, ``start_error``, ``end_error``): the partial
        paths and the full-width ones.
    found_min_overlap, good_error_px : float
        The rule for "found" (stated in the notes; the thesis gives none).
    m, window, rel_level, snap
        The mDCSI exponent and the end-point parameters (stated in the notes).

    Returns
    -------
    Table
        Two rows; ``found`` / ``found_pct`` beside the thesis's 35 of 40
        (:data:`skyline.experiments.thesis.PARTIAL_5_2`) on the first.
    """
    df = pd.DataFrame(
        [
            _summary("partial: start / end from the mDCSI column means (5.2)", partial_ev, True),
            _summary("full width (source / sink at the borders)", full_ev, False),
        ]
    )
    return Table(
        df,
        "Thesis 5.2: partial horizon line detection",
        "5.2",
        f"Found: detected and true column extents overlap by IoU >= {found_min_overlap} "
        f"and the eq. 4.1 error on the common columns is <= {good_error_px} px (the thesis "
        "gives no rule). End-point errors in columns. mDCSI m = "
        f"{m}; smoothing 1x{window}; level {rel_level}; snap {snap}.",
    )


def figure_picks(paths, n):
    """The ``image_id`` of ``n`` images spread from the narrowest to the widest true
    extent (``gt_end_col - gt_start_col``; ties by ``image_id``) of ``paths``.

    Parameters
    ----------
    paths : pandas.DataFrame
        Partial paths with ``image_id``, ``gt_start_col``, ``gt_end_col``.
    n : int

    Returns
    -------
    list of str
    """
    ranked = paths.assign(width=paths["gt_end_col"] - paths["gt_start_col"]).sort_values(
        ["width", "image_id"]
    )
    ids = ranked["image_id"].tolist()
    n = min(int(n), len(ids))
    return (
        [ids[i] for i in np.unique(np.linspace(0, len(ids) - 1, n).round().astype(int))]
        if n
        else []
    )


def _show(ax, im, title=""):
    ax.imshow(im, cmap="gray", vmin=0, vmax=1) if im.ndim == 2 else ax.imshow(im)
    ax.set_xticks([]), ax.set_yticks([])
    ax.set_title(title, fontsize=7)


def figure_5_3(score, path, image_id, m, c, window, rel_level, min_contrast, snap):
    """Figure 5.3 (thesis 5.2): the steps towards the start / end points of a partial
    horizon on one image: DCSI, mDCSI (eq. 3.13), column means, smoothed means, local
    maxima and level, and the found end points against the true ones (green dashed).

    ``score`` is the image's DCSI, ``path`` its row of the partial paths (``gt_start_col``,
    ``gt_end_col``); ``score=None`` gives an empty figure (no image). Returns the figure.

    Parameters
    ----------
    score : ndarray (H, W) or None
    path : mapping
    image_id : str
    m, c : float
        The mDCSI's parameters (eq. 3.13).
    window, rel_level, min_contrast, snap
        :func:`skyline.confidence.partial.visible_extent`'s.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    if score is None:
        return plt.figure()
    ms = dcsi.mdcsi(score, m=m, c=c)
    prof = partial.column_profile(ms)
    sm = partial.smooth_profile(prof, window)
    peaks = partial.local_maxima(sm)
    st, en = partial.visible_extent(
        ms, window=window, rel_level=rel_level, min_contrast=min_contrast, snap=snap
    )
    hi, lo = np.percentile(sm, 95), np.percentile(sm, 5)
    level = lo + rel_level * (hi - lo)
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.2))
    _show(axes[0, 0], score, f"(a) DCSI ({image_id})")
    _show(axes[0, 1], ms, f"(b) mDCSI (m = {m})")
    axes[0, 2].plot(prof, color="k", lw=0.8)
    axes[0, 2].set_title("(c) average score per column", fontsize=7)
    axes[1, 0].plot(sm, color="k", lw=0.8)
    axes[1, 0].set_title(f"(d) smoothed (1x{window})", fontsize=7)
    axes[1, 1].plot(sm, color="k", lw=0.8)
    axes[1, 1].plot(peaks, sm[peaks], ".", color="0.6", ms=3, label="local maxima")
    axes[1, 1].axhline(level, color="tab:blue", ls="--", lw=0.8, label="level")
    if st >= 0:
        axes[1, 1].plot([st, en], sm[[st, en]], "o", color="red", ms=5, label="start / end")
    axes[1, 1].legend(fontsize=6)
    axes[1, 1].set_title("(e) local maxima: start / end points", fontsize=7)
    _show(axes[1, 2], ms, "(f) found end points")
    for col in (st, en):
        if col >= 0:
            axes[1, 2].axvline(col, color="red", lw=2)
    for col in (path["gt_start_col"], path["gt_end_col"]):
        if col >= 0:
            axes[1, 2].axvline(col, color="tab:green", lw=1, ls="--")
    fig.suptitle(
        "Figure 5.3: start / end points of a partial horizon (green dashed: truth)", fontsize=9
    )
    fig.tight_layout()
    return fig


def figure_5_4(images, scores, paths, dataset, m, c):
    """Figure 5.4 (thesis 5.2): per image, the photo, its DCSI, the mDCSI with the found
    start / end columns (red bars) and the partial horizon found.

    Parameters
    ----------
    images : dict
        ``image_id`` -> RGB uint8 photo, in the figure's row order.
    scores : dict
        ``image_id`` -> DCSI.
    paths : DataFrame
        The partial paths indexed by ``image_id`` (``rows``, ``start_col``, ``end_col``,
        ``gt_start_col``, ``gt_end_col``, ``found``, ``error``).
    dataset : str
        Named in the panel titles.
    m, c : float
        mDCSI parameters (eq. 3.13).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    n = len(images)
    fig, axes = plt.subplots(max(n, 1), 4, figsize=(11, 1.9 * max(n, 1) + 0.5), squeeze=False)
    for i, (image_id, img) in enumerate(images.items()):
        s = scores[image_id]
        ms = dcsi.mdcsi(s, m=m, c=c)
        rec = paths.loc[image_id]
        _show(axes[i, 0], img, f"{dataset}/{image_id}")
        _show(axes[i, 1], s, "DCSI")
        _show(
            axes[i, 2],
            ms,
            f"mDCSI, start / end {rec['start_col']} / {rec['end_col']} "
            f"(truth {rec['gt_start_col']} / {rec['gt_end_col']})",
        )
        for col in (rec["start_col"], rec["end_col"]):
            if col >= 0:
                axes[i, 2].axvline(col, color="red", lw=2)
        _show(
            axes[i, 3],
            img,
            f"partial horizon: {'found' if rec['found'] else 'missed'}, "
            f"error {rec['error']:.2f} px",
        )
        axes[i, 3].plot(np.arange(len(rec["rows"])), rec["rows"], color="red", lw=0.9)
    fig.suptitle(
        "Figure 5.4: partial horizon line detection (red bars: start / end points)", fontsize=9
    )
    fig.tight_layout()
    return fig
