"""Rule `edges_cv`: 5-fold cross validation of the edge classifiers (thesis 4.2.2).

Every fold trains one SVM per descriptor on the key points of its 9 training images and
classifies the labelled MSEE pixels of the other 36 images. Outputs: Table 4.2 (%FN and
%FP, mean and standard deviation over the folds, beside the thesis's values), Figure 4.1,
``cv_folds.parquet`` (fold int, image_id str, role str train/test) and
``cv_results.parquet`` (fold int, feature str, fn_pct, fp_pct, n_pos, n_neg).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from skyline.edges.classifier import crossval_descriptors
from skyline.edges.features import DIMENSIONS
from skyline.data.image import load_image
from skyline.data.io import atomic_path, read_manifest, read_rasters
from skyline.experiments.report import edges as report_edges

with script_logging(snakemake) as log:
    p = snakemake.params
    s, es = p.sampling, p.edge_svm
    man = read_manifest(snakemake.input.manifest)
    msee = read_rasters(snakemake.input.msee)
    kinds = list(p.descriptors)
    samples = (
        (rec.image_id, load_image(rec.path), rec.gt_rows, msee[rec.image_id])
        for rec in man.itertuples(index=False)
    )
    folds, results = crossval_descriptors(
        samples,
        kinds,
        n_folds=es["n_folds"],
        n_pos=s["n_pos"],
        n_neg=s["n_neg"],
        margin=s["margin"],
        tolerance=es["eval_tolerance"],
        max_neg=es["eval_max_neg"],
        C=es["C"],
        max_iter=es["max_iter"],
        seed=p.seed,
    )
    for r in results:
        log.info(
            "fold %d %-13s %%FN %6.2f %%FP %6.2f", r["fold"], r["feature"], r["fn_pct"], r["fp_pct"]
        )
    fold_rows = [
        dict(fold=f, image_id=i, role=role)
        for f, (tr, te) in enumerate(folds)
        for role, ids in (("train", tr), ("test", te))
        for i in ids
    ]
    res = pd.DataFrame(results)
    n_tr, n_te = len(folds[0][0]), len(folds[0][1])
    table = report_edges.table_4_2(
        res,
        kinds,
        DIMENSIONS,
        notes=(
            f"{es['n_folds']}-fold cross validation on {p.dataset} ({n_tr} train / {n_te} test "
            f"images per fold); linear SVMs on standardized features; MSEE pixels within "
            f"{es['eval_tolerance']} rows of the truth are horizon edges, farther than "
            f"{s['margin']} rows non-horizon (at most {es['eval_max_neg']} per image)."
        ),
    )
    table.write(snakemake.output.table)
    with atomic_path(snakemake.output.folds) as tmp:
        pd.DataFrame(fold_rows).to_parquet(tmp, index=False)
    with atomic_path(snakemake.output.results) as tmp:
        res.to_parquet(tmp, index=False)

    fig = report_edges.figure_4_1(table.df)
    with atomic_path(snakemake.output.figure) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
