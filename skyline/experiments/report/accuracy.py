"""Error tables of the edge-less method and the fusion (thesis 4.3, 4.5): Tables 4.4-4.6
and Figure 4.12, from per-image eq. 4.1 errors, beside the thesis's values
(:mod:`skyline.experiments.thesis`)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skyline.data.metrics import share_below
from skyline.experiments import thesis
from skyline.experiments.report import Table

__all__ = ["error_table", "figure_4_12", "ERROR_TABLE_TITLES", "FIGURE_4_12_BINS"]

#: Table name -> (title, thesis section) of :func:`error_table`.
ERROR_TABLE_TITLES = {
    "table_4_4": ("Edge-less approach: average absolute errors (px)", "4.3.1"),
    "table_4_5": (
        "Edge-based (with classification) and edge-less approaches: average absolute errors (px)",
        "4.5.1",
    ),
    "table_4_6": (
        "Fusion of edge-based (no classification) and edge-less information: "
        "average absolute errors (px)",
        "4.5.5",
    ),
}

# Where the thesis's (mu, sigma) of a data set role sit in its rows (Basalt Hills, Web).
_THESIS_COLUMNS = {"basalt": (0, 1), "web": (2, 3)}

#: Error bins (px) of Figure 4.12's histogram.
FIGURE_4_12_BINS = [0, 1, 2, 3, 4, 5, 10, 20, 50, np.inf]


def error_table(table, errors, rows, datasets):
    """Tables 4.4, 4.5 and 4.6: mean (``{ds}_mu``) and standard deviation (ddof 0,
    ``{ds}_sigma``) of the per-image eq. 4.1 error per approach and data set, and the
    number of images scored (``{ds}_n``).

    Parameters
    ----------
    table : str
        ``"table_4_4"``, ``"table_4_5"`` or ``"table_4_6"`` (title and thesis values).
    errors : dict
        ``(dataset, method)`` -> per-image errors of the test images; non-finite errors
        (no path) are left out.
    rows : dict
        Row label (the thesis's approach name, e.g. ``"SVM-mDCSI"``) -> our method.
    datasets : sequence of str
        The column groups, in order; ``basalt`` and ``web`` (the Basalt Hills and Web
        roles) get ``_thesis`` columns.

    Returns
    -------
    Table

    References
    ----------
    Thesis Tables 4.4 (4.3.1), 4.5 (4.5.1), 4.6 (4.5.5); values in
    :data:`skyline.experiments.thesis.TABLES_4_4_TO_4_6`.
    """
    values = thesis.TABLES_4_4_TO_4_6.get(table, {})
    records = []
    for label, method in rows.items():
        row = {"approach": label, "method": method}
        for ds in datasets:
            e = np.asarray(errors[ds, method], dtype=float)
            e = e[np.isfinite(e)]
            row[f"{ds}_mu"] = float(e.mean()) if e.size else np.nan
            if ds in _THESIS_COLUMNS:
                row[f"{ds}_mu_thesis"] = (
                    values[label][_THESIS_COLUMNS[ds][0]] if label in values else np.nan
                )
            row[f"{ds}_sigma"] = float(e.std()) if e.size else np.nan
            if ds in _THESIS_COLUMNS:
                row[f"{ds}_sigma_thesis"] = (
                    values[label][_THESIS_COLUMNS[ds][1]] if label in values else np.nan
                )
            row[f"{ds}_n"] = int(e.size)
        records.append(row)
    title, section = ERROR_TABLE_TITLES[table]
    return Table(
        pd.DataFrame(records),
        title,
        section,
        "Errors over each data set's test images (eq. 4.1); sigma is the standard "
        "deviation across images. basalt / web are the synthetic sets in the roles "
        "of Basalt Hills / Web; web-dev10 and alps5 are real photos (no thesis values).",
    )


def figure_4_12(errors, dataset, method):
    """Figure 4.12 (thesis 4.5.6): the distribution of the per-image error of the fusion,
    and the shares of images with a sub-pixel error and an error under 5 px.

    Parameters
    ----------
    errors : array-like
        Per-image eq. 4.1 errors of the test images; a NaN error (no path) counts as a
        failure in the shares and is left out of the histogram.
    dataset, method : str
        Named in the title and notes.

    Returns
    -------
    (matplotlib.figure.Figure, Table)
        The histogram over :data:`FIGURE_4_12_BINS` and the table ``measure``,
        ``value``, ``value_thesis`` (:data:`skyline.experiments.thesis.FIGURE_4_12`).
    """
    import matplotlib.pyplot as plt

    all_err = np.asarray(errors, dtype=float)
    err = all_err[np.isfinite(all_err)]
    counts, _ = np.histogram(err, bins=FIGURE_4_12_BINS)
    pct = 100.0 * counts / max(len(err), 1)
    bins = FIGURE_4_12_BINS
    labels = [f"{a:g}-{b:g}" if np.isfinite(b) else f">{a:g}" for a, b in zip(bins[:-1], bins[1:])]
    ref = thesis.FIGURE_4_12
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(labels, pct, color="tab:blue")
    ax.set_xlabel("average absolute error (px)")
    ax.set_ylabel("% of images")
    sub1, sub5 = 100 * share_below(all_err, 1.0), 100 * share_below(all_err, 5.0)
    ax.set_title(
        f"Figure 4.12 ({dataset}, {method}, {len(all_err)} images): "
        f"{sub1:.0f}% sub-pixel, {sub5:.0f}% < 5 px "
        f"(thesis {ref['share_subpixel_pct']:.0f}% / {ref['share_below_5px_pct']:.0f}%)",
        fontsize=8,
    )
    fig.tight_layout()
    measures = ["share_subpixel_pct", "share_below_5px_pct", "images"]
    table = pd.DataFrame(
        {
            "measure": measures,
            "value": [sub1, sub5, float(len(all_err))],
            "value_thesis": [ref[m] for m in measures],
        }
    )
    return fig, Table(
        table,
        f"Figure 4.12: error distribution on {dataset}",
        "4.5.6",
        f"method {method}; test images of {dataset}",
    )
