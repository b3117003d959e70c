"""Rules `dcsi_table` (Tables 4.4 / 4.5) and `fusion_table_4_6`: average absolute errors
(eq. 4.1) per approach and data set over the test images, beside the thesis's values
(:func:`skyline.experiments.report.accuracy.error_table`)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np

from skyline.data.io import read_manifest, read_paths
from skyline.data.metrics import mean_abs_error
from skyline.experiments.report.accuracy import error_table

with script_logging(snakemake) as log:
    p = snakemake.params
    truth = {}
    for ds, path in zip(p.datasets, snakemake.input.manifests):
        man = read_manifest(path)
        test = man[man["split"] == "test"]
        truth[ds] = dict(zip(test["image_id"], test["gt_rows"]))
    errors = {}
    for (ds, method), path in zip(p.cells, snakemake.input.paths):
        gt = truth[ds]
        paths = read_paths(path)
        paths = paths[paths["image_id"].isin(gt)]
        errors[ds, method] = np.array(
            [mean_abs_error(r, gt[i]) for i, r in zip(paths["image_id"], paths["rows"])]
        )
    table = error_table(p.table, errors, p.rows, p.datasets)
    table.write(snakemake.output[0])
    log.info("\n%s", table.df.to_string())
