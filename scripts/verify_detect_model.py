"""Rule `verify_detect_model`: the three-class verifier of `skyline detect`.

Classes (2-D Gaussians on the path-cost mean and standard deviation, eqs. 4.4 / 4.5):
``good`` / ``faulty`` from the training set's paths (eq. 4.1 error <= ``good_error_px``,
4.5.7) and ``no_horizon`` from the paths of the images without a horizon (5.1), so that
:func:`skyline.confidence.assess` can tell a missing horizon from a wrong path. Writes
``results/models/verify/detect_{method}.npz`` (the classifier under ``2d_mean_std``) and
its model card (class counts, means, 5-fold cross-validated accuracy).
"""

import numpy as np
import pandas as pd

from skyline import verify
from skyline.io import read_manifest, read_paths, write_table
from skyline.workflow import script_logging

with script_logging(snakemake) as log:
    p = snakemake.params
    paths = read_paths(snakemake.input.paths)
    manifest = read_manifest(snakemake.input.manifest)
    nohorizon = read_paths(snakemake.input.nohorizon)
    good = verify.label_good(verify.path_errors(paths, manifest), p.good_error_px)
    X = np.vstack([verify.feature_matrix(paths), verify.feature_matrix(nohorizon)])
    y = np.r_[np.where(good, verify.GOOD, verify.FAULTY), np.full(len(nohorizon), verify.NO_HORIZON)]
    ok = np.isfinite(X).all(axis=1)
    X, y = X[ok], y[ok]
    # the classes that have paths (a data set where every path is good has no "faulty")
    classes = tuple(c for c in (verify.FAULTY, verify.GOOD, verify.NO_HORIZON) if (y == c).any())
    if verify.GOOD not in classes or len(classes) < 2:
        raise ValueError(f"{snakemake.input.paths}: need good paths and another class, have {classes}")
    if len(classes) < 3:
        log.warning("detect verifier %s has only the classes %s", p.method, classes)
    clf = verify.fit_gaussian(X, y, classes=classes, priors=p.priors, covariance=p.covariance)
    # 5-fold cross-validated accuracy (stratified by class)
    rng = np.random.default_rng(p.seed)
    fold = np.empty(len(y), dtype=int)
    for cls in classes:
        idx = rng.permutation(np.flatnonzero(y == cls))
        fold[idx] = np.arange(len(idx)) % 5
    pred = np.empty(len(y), dtype=object)
    for f in range(5):
        tr = fold != f
        if all((y[tr] == c).any() for c in classes) and (fold == f).any():
            cv_clf = verify.fit_gaussian(X[tr], y[tr], classes=classes, priors=p.priors, covariance=p.covariance)
            pred[fold == f] = verify.predict(cv_clf, X[fold == f])
    meta = dict(method=p.method, train_dataset=p.dataset, nohorizon_dataset=p.nohorizon_dataset,
                good_error_px=p.good_error_px, priors=p.priors, covariance=p.covariance)
    verify.save_classifiers(snakemake.output.model, {"2d_mean_std": clf}, meta)
    row = dict(method=p.method, train_dataset=p.dataset, nohorizon_dataset=p.nohorizon_dataset,
               good_error_px=float(p.good_error_px), priors=p.priors,
               cv5_accuracy=100.0 * float(np.mean(pred == y)))
    row["classes"] = ",".join(classes)
    for c, cls in enumerate(classes):
        row[f"n_{cls}"] = int(clf.counts[c])
        row[f"{cls}_cost_mean"] = float(clf.means[c, 0])
        row[f"{cls}_cost_std"] = float(clf.means[c, 1])
        row[f"cv5_recall_{cls}"] = 100.0 * float(np.mean(pred[y == cls] == cls))
    log.info("detect verifier %s: %s", p.method, row)
    write_table(pd.DataFrame([row]), snakemake.output.card,
                title=f"`skyline detect` verifier ({p.method})", thesis_section="4.5.7, 5.1")
