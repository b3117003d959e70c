"""Figures of the edge-less method and its fusion (thesis 3.5, 4.3, 4.5.5): Figure 3.9
(photos, DCSIs, mDCSIs and the skylines found), Figure 4.2 (the DCSIs of the SVM and the
CNN) and Figure 4.11 (the steps of the fusion)."""

from __future__ import annotations

import numpy as np

from skyline.edgeless import dcsi

__all__ = ["evenly_spaced", "figure_3_9", "figure_4_2", "figure_4_11"]


def evenly_spaced(n_rows, n):
    """Indices of rows spread from the first to the last of a table.

    Parameters
    ----------
    n_rows : int
    n : int

    Returns
    -------
    ndarray of int
        At most ``min(n, n_rows)`` distinct indices, ascending.
    """
    return np.unique(np.linspace(0, n_rows - 1, min(n, n_rows)).round().astype(int))


def figure_3_9(examples, m, c):
    """Figure 3.9 (thesis 3.5): per example (a dict with ``dataset``, ``image_id``,
    ``rgb``, ``svm`` (its SVM-DCSI) and ``rows`` (the skyline found in its mDCSI)), the
    photo, the DCSI, the mDCSI (eq. 3.13 with ``m``, ``c``) and the skyline over the
    photo. Returns the figure.

    Parameters
    ----------
    examples : sequence of dict
    m, c : float
        The mDCSI's parameters (eq. 3.13).
    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    n = len(examples)
    fig, axes = plt.subplots(4, n, figsize=(3.2 * n, 6.4), squeeze=False)
    for j, ex in enumerate(examples):
        s, rows = ex["svm"], ex["rows"]
        axes[0, j].imshow(ex["rgb"])
        axes[0, j].set_title(f"{ex['dataset']}/{ex['image_id']}", fontsize=7)
        axes[1, j].imshow(s, cmap="gray", vmin=0, vmax=1)
        axes[2, j].imshow(dcsi.mdcsi(s, m=m, c=c), cmap="gray", vmin=0, vmax=1)
        axes[3, j].imshow(ex["rgb"])
        axes[3, j].plot(np.arange(len(rows)), rows, color="red", lw=0.8)
    for ax, label in zip(axes[:, 0], ["image", "SVM-DCSI", f"mDCSI (m={m})", "detected"]):
        ax.set_ylabel(label, fontsize=8)
    for ax in axes.ravel():
        ax.set_xticks([]), ax.set_yticks([])
    fig.suptitle("Figure 3.9: edge-less skyline detection", fontsize=9)
    fig.tight_layout()
    return fig


def figure_4_2(examples):
    """Figure 4.2 (thesis 4.3): per example (``dataset``, ``image_id``, ``rgb``, ``svm``,
    ``cnn``), the photo beside its SVM-DCSI and its CNN-DCSI. Returns the figure.

    Parameters
    ----------
    examples : sequence of dict

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    n = len(examples)
    fig, axes = plt.subplots(n, 3, figsize=(9.6, 1.6 * n + 0.4), squeeze=False)
    for i, ex in enumerate(examples):
        axes[i, 0].imshow(ex["rgb"])
        axes[i, 0].set_ylabel(f"{ex['dataset']}/{ex['image_id']}", fontsize=6)
        axes[i, 1].imshow(ex["svm"], cmap="gray", vmin=0, vmax=1)
        axes[i, 2].imshow(ex["cnn"], cmap="gray", vmin=0, vmax=1)
    for ax, t in zip(axes[0], ["test image", "SVM-DCSI", "CNN-DCSI"]):
        ax.set_title(t, fontsize=8)
    for ax in axes.ravel():
        ax.set_xticks([]), ax.set_yticks([])
    fig.suptitle("Figure 4.2: comparison of the classifiers", fontsize=9)
    fig.tight_layout()
    return fig


def figure_4_11(examples, boost, dataset):
    """Figure 4.11 (thesis 4.5.5): per example (a dict with ``image_id``, ``rgb``,
    ``score`` (DCSI), ``edges`` (MSEE), ``fused`` (the boosted score, eq. 4.3, in
    [0, 1 + ``boost``]) and ``rows`` (the skyline found)), the query photo, DCSI, edges,
    fused DCSI and the detected skyline. Returns the figure.

    Parameters
    ----------
    examples : sequence of dict
    boost : float
        The constant ``b`` of eq. 4.3.
    dataset : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        len(examples), 5, figsize=(16, 1.9 * len(examples) + 0.4), squeeze=False
    )
    for i, ex in enumerate(examples):
        axes[i, 0].imshow(ex["rgb"])
        axes[i, 1].imshow(ex["score"], cmap="gray", vmin=0, vmax=1)
        axes[i, 2].imshow(ex["edges"], cmap="gray")
        axes[i, 3].imshow(ex["fused"], cmap="gray", vmin=0, vmax=1 + boost)
        axes[i, 4].imshow(ex["rgb"])
        axes[i, 4].plot(np.arange(len(ex["rows"])), ex["rows"], color="red", lw=0.8)
        axes[i, 0].set_ylabel(ex["image_id"], fontsize=6)
    for ax, t in zip(
        axes[0],
        ["(a) query image", "(b) DCSI", "(c) MSEE edges", "(d) fused DCSI", "(e) detected skyline"],
    ):
        ax.set_title(t, fontsize=8)
    for ax in axes.ravel():
        ax.set_xticks([]), ax.set_yticks([])
    fig.suptitle(
        f"Figure 4.11: fusion based skyline detection ({dataset}, b = {boost})", fontsize=9
    )
    fig.tight_layout()
    return fig
