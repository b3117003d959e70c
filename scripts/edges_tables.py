"""Rules `edges_table_4_1` and `edges_table_4_3`.

Table 4.1: average % reduction in the number of edges of the MSEE image against plain
Canny (MATLAB ``edge(I, 'canny')`` defaults), per data set; also against the Canny map of
the sweep's lowest thresholds. Table 4.3: mean and standard deviation of the eq. 4.1
error of Lie et al. and the nodal costs of 3.3 (basalt: its test split).
"""

import numpy as np
import pandas as pd

from skyline.io import read_manifest, read_paths, read_table, write_table
from skyline.workflow import script_logging

THESIS_4_1 = {"basalt": 66.37, "web": 43.45}
THESIS_4_3 = {  # method: (basalt mean, std, web mean, std)
    "lie": (5.5548, 9.4599, 9.1500, 17.9195), "gr": (3.9908, 6.3530, 11.8641, 26.8084),
    "cls_edges": (0.5783, 1.0227, 0.8698, 1.0366), "cls_scores": (0.4124, 0.8120, 0.9704, 1.5698),
    "cls_scores_gr": (0.4358, 0.8124, 1.3016, 3.9814)}
LABELS = {"lie": "Lie et al. [3]", "gr": "G_r", "cls_edges": "{d} Edges", "cls_scores": "{d} Scores",
          "cls_scores_gr": "{d} Scores + G_r"}


def col(ds):
    return ds.replace("-", "_")


with script_logging(snakemake) as log:
    p = snakemake.params
    if p.table == "table_4_1":
        rows, speed = [], []
        for ds, path, tpath in zip(p.datasets, snakemake.input.stats, snakemake.input.timings):
            st = pd.read_parquet(path)
            speed.append({"dataset": ds, "n_images": int(len(st)),
                          "msee_ms_mean": float(1e3 * read_table(tpath)["seconds"].mean())})
            red = 100.0 * (st["n_canny"] - st["n_msee"]) / st["n_canny"].where(st["n_canny"] > 0)
            red1 = 100.0 * (st["n_canny_first"] - st["n_msee"]) / st["n_canny_first"].where(st["n_canny_first"] > 0)
            rows.append({"dataset": ds, "n_images": int(len(st)),
                         "reduction_pct": float(red.mean()),
                         "reduction_pct_thesis": THESIS_4_1.get(ds, np.nan),
                         "reduction_vs_sweep_first_pct": float(red1.mean()),
                         "canny_edges_mean": float(st["n_canny"].mean()),
                         "msee_edges_mean": float(st["n_msee"].mean())})
        write_table(pd.DataFrame(speed), snakemake.output.speed, title="Run time of the MSEE sweep (Table 4.1)",
                    thesis_section="Table 4.1 (4.2.1)", notes="msee_ms_mean: milliseconds per image, 19 thresholds")
        write_table(pd.DataFrame(rows), snakemake.output.table, title="Importance of MSEE: average % reduction in edges",
                    thesis_section="Table 4.1 (4.2.1)",
                    notes="reduction_pct: MSEE (sigma 2, 19 thresholds, k = 3) against MATLAB's default "
                          "edge(I, 'canny') (sigma sqrt 2, automatic thresholds); reduction_vs_sweep_first_pct: "
                          "against the sweep's own Canny map at T_h = 0.05.")
    else:
        d = p.descriptor.upper().replace("-", "+")
        rows = {m: {"nodal_cost": LABELS[m].format(d=d)} for m in p.methods}
        n_images, n_nan, n_fb = {}, {}, {}
        path_of = {tuple(k): v for k, v in zip(p.cells, snakemake.input.paths)}
        for ds, man_path in zip(p.datasets, snakemake.input.manifests):
            man = read_manifest(man_path)
            ids = set(man.loc[man["split"] == "test", "image_id"])
            for m in p.methods:
                df = read_paths(path_of[(ds, m)])
                sel = df["image_id"].isin(ids)
                err = df.loc[sel, "error"].astype(float)
                if m == "lie" and "fallback" in df.columns:
                    n_fb[ds] = int(df.loc[sel, "fallback"].sum())
                n_images[ds], n_nan[ds] = len(err), int(err.isna().sum())
                rows[m][f"{col(ds)}_mean"] = float(err.mean())
                rows[m][f"{col(ds)}_std"] = float(err.std(ddof=1))
                if ds in ("basalt", "web"):
                    t = THESIS_4_3[m]
                    k = 0 if ds == "basalt" else 2
                    rows[m][f"{col(ds)}_mean_thesis"] = t[k]
                    rows[m][f"{col(ds)}_std_thesis"] = t[k + 1]
        table = pd.DataFrame(list(rows.values()))
        order = ["nodal_cost"] + [c for ds in p.datasets for c in
                                  (f"{col(ds)}_mean", f"{col(ds)}_mean_thesis", f"{col(ds)}_std", f"{col(ds)}_std_thesis")
                                  if c in table.columns]
        table = table[order]
        write_table(table, snakemake.output[0], title="Edge-based approach: average absolute errors (eq. 4.1, pixels)",
                    thesis_section="Table 4.3 (4.2.3)",
                    notes="Test images: " + ", ".join(f"{ds} {n_images[ds]}" + (f" ({n_nan[ds]} without overlap)" if n_nan[ds] else "")
                                                       for ds in p.datasets)
                          + f". Classified edges: {d} SVM trained on the basalt training split. "
                          + "Lie et al. without a finite path (gaps wider than tog; crossed at the fallback cost): "
                          + ", ".join(f"{ds} {n}" for ds, n in n_fb.items()) + ".")
        log.info("\n%s", table.to_string())
