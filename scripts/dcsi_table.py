"""Rules `dcsi_table_4_4`, `dcsi_table_4_5`, `fusion_table_4_6`: average absolute errors
(eq. 4.1) per approach and data set, beside the thesis's values.

One row per approach; per data set ``{ds}_mu`` and ``{ds}_sigma`` (mean and standard
deviation of the per-image error over the data set's test images) and ``{ds}_n``
(images scored); ``basalt_*_thesis`` / ``web_*_thesis`` hold the thesis's figures
(the synthetic ``basalt`` / ``web`` sets play the Basalt Hills / Web roles).
"""

import numpy as np
import pandas as pd

from skyline.io import read_manifest, read_paths, write_table
from skyline.metrics import mean_abs_error
from skyline.workflow import script_logging

# Thesis Tables 4.4-4.6: approach -> (Basalt mu, sigma, Web mu, sigma).
THESIS = {
    "table_4_4": {
        "Lie et al. [3]": (5.55, 9.46, 9.15, 17.92), "G_r": (3.99, 6.35, 11.86, 26.81),
        "SVM-mDCSI": (1.01, 0.29, 1.28, 1.20), "CNN-mDCSI": (0.75, 0.23, 1.41, 1.49),
    },
    "table_4_5": {
        "SIFT+HOG Edges": (0.57, 1.02, 0.87, 1.03), "SIFT+HOG Scores": (0.41, 0.81, 0.97, 1.57),
        "SIFT+HOG Scores + G_r": (0.43, 0.81, 1.30, 3.98),
        "SVM-mDCSI": (1.01, 0.29, 1.28, 1.20), "CNN-mDCSI": (0.75, 0.23, 1.41, 1.49),
    },
    "table_4_6": {
        "SIFT+HOG Edges": (0.57, 1.02, 0.87, 1.03), "SVM-mDCSI": (1.01, 0.29, 1.28, 1.20),
        "SVM-DCSI+G_r": (0.60, 0.29, 4.86, 15.98), "SVM-DCSI+MSEE Edges": (0.73, 0.32, 0.85, 0.89),
        "SVM-DCSI+Canny Edges": (0.77, 0.35, 0.78, 0.76),
    },
}
TITLES = {
    "table_4_4": ("Edge-less approach: average absolute errors (px)", "4.3.1"),
    "table_4_5": ("Edge-based (with classification) and edge-less approaches: average absolute errors (px)", "4.5.1"),
    "table_4_6": ("Fusion of edge-based (no classification) and edge-less information: average absolute errors (px)", "4.5.5"),
}
THESIS_COLUMNS = {"basalt": (0, 1), "web": (2, 3)}

with script_logging(snakemake) as log:
    p = snakemake.params
    truth = {}
    for path in snakemake.input.manifests:
        m = read_manifest(path)
        truth[path.split("/")[-2]] = m
    errors = {}
    for (ds, method), path in zip(p.cells, snakemake.input.paths):
        man = truth[ds]
        test = man[man["split"] == "test"]
        gt = dict(zip(test["image_id"], test["gt_rows"]))
        paths = read_paths(path)
        paths = paths[paths["image_id"].isin(gt)]
        errors[ds, method] = np.array([mean_abs_error(r, gt[i])
                                       for i, r in zip(paths["image_id"], paths["rows"])])
    thesis = THESIS.get(p.table, {})
    records = []
    for label, method in p.rows.items():
        row = {"approach": label, "method": method}
        for ds in p.datasets:
            e = errors[ds, method]
            e = e[np.isfinite(e)]
            row[f"{ds}_mu"] = float(e.mean()) if e.size else np.nan
            if ds in THESIS_COLUMNS:
                row[f"{ds}_mu_thesis"] = thesis[label][THESIS_COLUMNS[ds][0]] if label in thesis else np.nan
            row[f"{ds}_sigma"] = float(e.std()) if e.size else np.nan
            if ds in THESIS_COLUMNS:
                row[f"{ds}_sigma_thesis"] = thesis[label][THESIS_COLUMNS[ds][1]] if label in thesis else np.nan
            row[f"{ds}_n"] = int(e.size)
        records.append(row)
    df = pd.DataFrame(records)
    title, section = TITLES[p.table]
    write_table(df, snakemake.output[0], title=title, thesis_section=section,
                notes="Errors over each data set's test images (eq. 4.1); sigma is the standard "
                      "deviation across images. basalt / web are the synthetic sets in the roles "
                      "of Basalt Hills / Web; web-dev10 and alps5 are real photos (no thesis values).")
    log.info("\n%s", df.to_string())
