"""Rule `fusion_figure_4_12`: distribution of the per-image average absolute error of the
fusion (SVM-DCSI + Canny edges) on the CH1-role data set (thesis Figure 4.12, 4.5.6), and
its shares beside the thesis's in ``results/tables/figure_4_12.parquet``
(:func:`skyline.experiments.report.accuracy.figure_4_12`)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from skyline.data.io import atomic_path, read_manifest, read_paths
from skyline.data.metrics import mean_abs_error
from skyline.experiments.report.accuracy import figure_4_12

with script_logging(snakemake) as log:
    p = snakemake.params
    man = read_manifest(snakemake.input.manifest)
    test = man[man["split"] == "test"]
    gt = dict(zip(test["image_id"], test["gt_rows"]))
    paths = read_paths(snakemake.input.paths)
    paths = paths[paths["image_id"].isin(gt)]
    err = np.array([mean_abs_error(r, gt[i]) for i, r in zip(paths["image_id"], paths["rows"])])
    fig, table = figure_4_12(err, p.dataset, p.method)
    with atomic_path(snakemake.output.figure) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    table.write(snakemake.output.table)
    log.info("sub-pixel %.1f%%, < 5 px %.1f%% of %d images", *table.df["value"])
