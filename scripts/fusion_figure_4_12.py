"""Rule `fusion_figure_4_12`: distribution of the per-image average absolute error of the
fusion (SVM-DCSI + Canny edges) on the CH1-role data set (thesis Figure 4.12, 4.5.6:
45 % of the images with sub-pixel error, 67 % under 5 px). Also writes the shares as
``results/tables/figure_4_12.parquet`` beside the thesis values."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from skyline.io import atomic_path, read_manifest, read_paths, write_table
from skyline.metrics import mean_abs_error, share_below
from skyline.workflow import script_logging

BINS = [0, 1, 2, 3, 4, 5, 10, 20, 50, np.inf]

with script_logging(snakemake) as log:
    p = snakemake.params
    man = read_manifest(snakemake.input.manifest)
    test = man[man["split"] == "test"]
    gt = dict(zip(test["image_id"], test["gt_rows"]))
    paths = read_paths(snakemake.input.paths)
    paths = paths[paths["image_id"].isin(gt)]
    err = np.array([mean_abs_error(r, gt[i]) for i, r in zip(paths["image_id"], paths["rows"])])
    all_err, err = err, err[np.isfinite(err)]  # a NaN error (no path) counts as a failure
    counts, _ = np.histogram(err, bins=BINS)
    pct = 100.0 * counts / max(len(err), 1)
    labels = [f"{a:g}-{b:g}" if np.isfinite(b) else f">{a:g}" for a, b in zip(BINS[:-1], BINS[1:])]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(labels, pct, color="tab:blue")
    ax.set_xlabel("average absolute error (px)")
    ax.set_ylabel("% of images")
    sub1, sub5 = 100 * share_below(all_err, 1.0), 100 * share_below(all_err, 5.0)
    ax.set_title(f"Figure 4.12 ({p.dataset}, {p.method}, {len(all_err)} images): "
                 f"{sub1:.0f}% sub-pixel, {sub5:.0f}% < 5 px (thesis 45% / 67%)", fontsize=8)
    fig.tight_layout()
    with atomic_path(snakemake.output.figure) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    table = pd.DataFrame({"measure": ["share_subpixel_pct", "share_below_5px_pct", "images"],
                          "value": [sub1, sub5, float(len(all_err))],
                          "value_thesis": [45.0, 67.0, 203.0]})
    write_table(table, snakemake.output.table, title=f"Figure 4.12: error distribution on {p.dataset}",
                thesis_section="4.5.6", notes=f"method {p.method}; test images of {p.dataset}")
    log.info("sub-pixel %.1f%%, < 5 px %.1f%% of %d images", sub1, sub5, len(all_err))
