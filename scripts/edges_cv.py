"""Rule `edges_cv`: 5-fold cross validation of the edge classifiers (thesis 4.2.2).

Every fold trains one SVM per descriptor on the key points of its 9 training images and
classifies the labelled MSEE pixels of the other 36 images. Outputs: Table 4.2 (%FN and
%FP, mean and standard deviation over the folds, beside the thesis's values), Figure 4.1,
``cv_folds.parquet`` (fold int, image_id str, role str train/test) and
``cv_results.parquet`` (fold int, feature str, fn_pct, fp_pct, n_pos, n_neg).
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from skyline.edge_classifier import cv_folds, fn_fp, label_edges, train_svm
from skyline.features import DIMENSIONS, descriptor, parse_kind
from skyline.image import load_image
from skyline.io import atomic_path, read_manifest, read_rasters
from skyline.report import edges as report_edges
from skyline.sampling import sample_keypoints
from skyline.workflow import script_logging

with script_logging(snakemake) as log:
    p = snakemake.params
    s, es = p.sampling, p.edge_svm
    man = read_manifest(snakemake.input.manifest)
    msee = read_rasters(snakemake.input.msee)
    kinds = list(p.descriptors)
    base = sorted({d for k in kinds for d in parse_kind(k)}, key=["sift", "lbp", "hog"].index)
    train_f, train_y, test_f, test_y = {}, {}, {}, {}
    for i, rec in enumerate(man.itertuples(index=False)):
        image = load_image(rec.path)
        edges = msee[rec.image_id]
        kp, kl = sample_keypoints(rec.gt_rows, edges, s["n_pos"], s["n_neg"], s["margin"],
                                  seed=p.seed * 1000003 + i)
        ev, el = label_edges(rec.gt_rows, edges, es["eval_tolerance"], s["margin"],
                             es["eval_max_neg"], seed=p.seed * 1000003 + i)
        train_f[rec.image_id] = {d: descriptor(image, kp, d) for d in base}
        test_f[rec.image_id] = {d: descriptor(image, ev, d) for d in base}
        train_y[rec.image_id], test_y[rec.image_id] = kl, el

    def stack(store, ids, kind):
        return np.concatenate([np.hstack([store[i][d] for d in parse_kind(kind)]) for i in ids])

    folds = cv_folds(man["image_id"], es["n_folds"], seed=p.seed)
    fold_rows, results = [], []
    for f, (tr, te) in enumerate(folds):
        fold_rows += [dict(fold=f, image_id=i, role="train") for i in tr]
        fold_rows += [dict(fold=f, image_id=i, role="test") for i in te]
        ytr = np.concatenate([train_y[i] for i in tr])
        yte = np.concatenate([test_y[i] for i in te])
        for kind in kinds:
            model = train_svm(stack(train_f, tr, kind), ytr, C=es["C"], max_iter=es["max_iter"], seed=p.seed)
            fn, fp = fn_fp(yte, model.predict(stack(test_f, te, kind)))
            results.append(dict(fold=f, feature=kind, fn_pct=fn, fp_pct=fp,
                                n_pos=int(yte.sum()), n_neg=int((~yte).sum())))
            log.info("fold %d %-13s %%FN %6.2f %%FP %6.2f", f, kind, fn, fp)
    res = pd.DataFrame(results)
    n_tr, n_te = len(folds[0][0]), len(folds[0][1])
    table = report_edges.table_4_2(
        res, kinds, DIMENSIONS,
        notes=(f"{es['n_folds']}-fold cross validation on {p.dataset} ({n_tr} train / {n_te} test "
               f"images per fold); linear SVMs on standardized features; MSEE pixels within "
               f"{es['eval_tolerance']} rows of the truth are horizon edges, farther than "
               f"{s['margin']} rows non-horizon (at most {es['eval_max_neg']} per image)."))
    table.write(snakemake.output.table)
    with atomic_path(snakemake.output.folds) as tmp:
        pd.DataFrame(fold_rows).to_parquet(tmp, index=False)
    with atomic_path(snakemake.output.results) as tmp:
        res.to_parquet(tmp, index=False)

    fig = report_edges.figure_4_1(table.df)
    with atomic_path(snakemake.output.figure) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
