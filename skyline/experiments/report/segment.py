"""Tables 6.1-6.3 of the sky segmentation comparison (thesis chapter 6), beside the
thesis's rows (:data:`skyline.experiments.thesis.TABLE_6`)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skyline.experiments import thesis
from skyline.experiments.report import Table

__all__ = ["segmentation_tables", "SEGMENT_TABLES", "figure_training_curve"]

#: Post-processing -> (output key, title, thesis section) of Tables 6.1-6.3.
SEGMENT_TABLES = {
    "pp1": ("t62", "Table 6.2: segmentation after Post-processing I", "6.3.5"),
    "pp2": ("t63", "Table 6.3: segmentation after Post-processing II", "6.3.6"),
    "raw": (
        "t61",
        "Table 6.1: performance of the segmentation methods (no post-processing)",
        "6.3.3",
    ),
}


def segmentation_tables(summary, methods, train_dataset, datasets):
    """Tables 6.1 (raw), 6.2 (post-processing I) and 6.3 (II): per data set and method
    the pixel accuracy and the pixel distance (mean, std) beside the thesis's row that
    the method reproduces (:data:`skyline.experiments.thesis.SEGMENT_THESIS_ROW`), followed by the
    thesis's rows we do not reproduce (pretrained networks) with no value of ours.

    Parameters
    ----------
    summary : DataFrame
        :func:`skyline.segment.evaluate.summarize` of the scores: ``dataset``, ``method``,
        ``postprocessing``, ``n_images``, ``accuracy``, ``pd_mean``, ``pd_std``.
    methods : sequence of str
        Our methods (keys of ``SEGMENT_THESIS_ROW``).
    train_dataset : str
        The training set (notes).
    datasets : sequence of str
        The test sets (notes).

    Returns
    -------
    dict
        Post-processing (``raw``, ``pp1``, ``pp2``) -> :class:`skyline.experiments.report.Table`, in
        the order of :data:`SEGMENT_TABLES`.
    """
    rows_of = thesis.SEGMENT_THESIS_ROW
    notes = (
        "Ours: trained on the training split of the synthetic '{train}' set (CH1 role) and "
        "tested on the test splits of {ds}; the thesis's values (`_thesis`) are for its "
        "2895 Flickr Alps photos. FCN-8s and SegNet are scaled-down networks TRAINED FROM "
        "SCRATCH on the CPU: no pretrained VGG/FCN/SegNet weights can be downloaded here, so "
        "they are compared with the thesis's CH1-fine-tuned rows (FCN8s-Pascal-CH1, "
        "SegNet-CH1; FCN-16s/32s with the only thesis rows, Pascal-pretrained); "
        "the thesis's pretrained-only rows are listed with no value of ours. "
        "ALE-style = colour/texture/random-rectangle pixel classifier + per-column DP "
        "(after Saurer et al.), not the ALE library. Pixel distance: eq. 4.1 on the first "
        "non-sky pixel per column; mean and std over images."
    ).format(train=train_dataset, ds=", ".join(datasets))
    tables = {}
    for kind, (_, title, section) in SEGMENT_TABLES.items():
        part = summary[summary["postprocessing"] == kind]
        out = []
        for rec in part.itertuples(index=False):
            approach = rows_of[rec.method]
            ta, tm, ts = thesis.TABLE_6[kind][approach]
            out.append(
                dict(
                    dataset=rec.dataset,
                    method=rec.method,
                    thesis_approach=approach,
                    n_images=int(rec.n_images),
                    accuracy=rec.accuracy,
                    accuracy_thesis=ta,
                    pd_mean=rec.pd_mean,
                    pd_mean_thesis=tm,
                    pd_std=rec.pd_std,
                    pd_std_thesis=ts,
                )
            )
        for approach, (ta, tm, ts) in thesis.TABLE_6[kind].items():
            if approach in {rows_of[m] for m in methods}:
                continue
            out.append(
                dict(
                    dataset="(thesis only)",
                    method="-",
                    thesis_approach=approach,
                    n_images=0,
                    accuracy=np.nan,
                    accuracy_thesis=ta,
                    pd_mean=np.nan,
                    pd_mean_thesis=tm,
                    pd_std=np.nan,
                    pd_std_thesis=ts,
                )
            )
        tables[kind] = Table(pd.DataFrame(out), title, section, notes)
    return tables


def figure_training_curve(history, arch, train_dataset, n_images, epochs):
    """The training curve of a segmentation network trained from scratch (thesis 6.2.3 /
    6.2.4; the thesis fine-tuned published weights and shows none): the training and
    validation cross-entropy loss per epoch (log scale) and the validation pixel accuracy.

    Parameters
    ----------
    history : DataFrame
        A row per epoch: ``epoch``, ``train_loss``, ``val_loss``, ``val_accuracy`` (NaN
        without a validation share, then only the training loss is drawn).
    arch, train_dataset : str
    n_images, epochs : int
        The training images and epochs (title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    h = history
    fig, ax = plt.subplots(figsize=(6, 3.6))
    handles = ax.plot(h["epoch"], h["train_loss"], label="training loss")
    top = ax
    if np.isfinite(h["val_loss"]).any():
        handles += ax.plot(h["epoch"], h["val_loss"], label="validation loss")
        ax2 = ax.twinx()
        handles += ax2.plot(
            h["epoch"],
            h["val_accuracy"],
            color="tab:green",
            ls="--",
            label="validation pixel accuracy",
        )
        ax2.set_ylabel("validation pixel accuracy")
        top = ax2
    ax.set_xlabel("epoch")
    ax.set_ylabel("cross-entropy loss")
    ax.set_yscale("log")
    ax.set_title(
        f"{arch} trained from scratch on {train_dataset} ({n_images} images, {int(epochs)} epochs)"
    )
    top.legend(handles=handles, loc="center right", fontsize=8)
    fig.tight_layout()
    return fig
