"""Rule `dcsi_figures`: Figure 3.9 (test images, DCSIs, mDCSIs, detected skylines) and
Figure 4.2 (test images, SVM-DCSIs, CNN-DCSIs), on a few test images of each data set."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from skyline import dcsi
from skyline.image import load_image, to_rgb8
from skyline.io import read_manifest, read_paths, read_rasters, write_figure
from skyline.workflow import script_logging

with script_logging(snakemake) as log:
    p = snakemake.params
    picks = []  # (dataset, image_id, path, svm DCSI, cnn DCSI, svm-mdcsi rows)
    for i, ds in enumerate(p.datasets):
        man = read_manifest(snakemake.input.manifests[i])
        test = man[man["split"] == "test"]
        if test.empty:
            continue
        idx = np.unique(np.linspace(0, len(test) - 1, min(p.n_images, len(test))).round().astype(int))
        ids = test["image_id"].iloc[idx].tolist()
        svm = read_rasters(snakemake.input.svm[i], ids)
        cnn = read_rasters(snakemake.input.cnn[i], ids)
        paths = read_paths(snakemake.input.svm_paths[i]).set_index("image_id")
        path_of = dict(zip(test["image_id"], test["path"]))
        for image_id in ids:
            picks.append((ds, image_id, path_of[image_id], svm[image_id], cnn[image_id],
                          paths.loc[image_id, "rows"]))
    if not picks:
        raise ValueError("no test images to draw")

    n = len(picks)
    fig, axes = plt.subplots(4, n, figsize=(3.2 * n, 6.4), squeeze=False)
    for j, (ds, image_id, path, s, _, rows) in enumerate(picks):
        img = to_rgb8(load_image(path))
        m = dcsi.mdcsi(s, m=p.dcsi["m"], c=p.dcsi["c"])
        axes[0, j].imshow(img)
        axes[0, j].set_title(f"{ds}/{image_id}", fontsize=7)
        axes[1, j].imshow(s, cmap="gray", vmin=0, vmax=1)
        axes[2, j].imshow(m, cmap="gray", vmin=0, vmax=1)
        axes[3, j].imshow(img)
        axes[3, j].plot(np.arange(len(rows)), rows, color="red", lw=0.8)
    for ax, label in zip(axes[:, 0], ["image", "SVM-DCSI", f"mDCSI (m={p.dcsi['m']})", "detected"]):
        ax.set_ylabel(label, fontsize=8)
    for ax in axes.ravel():
        ax.set_xticks([]), ax.set_yticks([])
    fig.suptitle("Figure 3.9: edge-less skyline detection", fontsize=9)
    fig.tight_layout()
    write_figure(fig, snakemake.output.fig_3_9)

    fig, axes = plt.subplots(n, 3, figsize=(9.6, 1.6 * n + 0.4), squeeze=False)
    for i, (ds, image_id, path, s, c, _) in enumerate(picks):
        axes[i, 0].imshow(to_rgb8(load_image(path)))
        axes[i, 0].set_ylabel(f"{ds}/{image_id}", fontsize=6)
        axes[i, 1].imshow(s, cmap="gray", vmin=0, vmax=1)
        axes[i, 2].imshow(c, cmap="gray", vmin=0, vmax=1)
    for ax, t in zip(axes[0], ["test image", "SVM-DCSI", "CNN-DCSI"]):
        ax.set_title(t, fontsize=8)
    for ax in axes.ravel():
        ax.set_xticks([]), ax.set_yticks([])
    fig.suptitle("Figure 4.2: comparison of the classifiers", fontsize=9)
    fig.tight_layout()
    write_figure(fig, snakemake.output.fig_4_2)
    log.info("drew %d images", n)
