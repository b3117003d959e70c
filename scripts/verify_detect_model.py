"""Rules `verify_detect_model` / `detect_verifiers`: the three-class verifiers of `skyline detect`.

Classes (2-D Gaussians on the path-cost mean and standard deviation, eqs. 4.4 / 4.5):
``good`` / ``faulty`` from the paths of the training data sets (eq. 4.1 error <=
``good_error_px``, 4.5.7) and ``no_horizon`` from the paths of the images without a
horizon (5.1), so that :func:`skyline.confidence.assess.assess` can tell a missing horizon from
a wrong path. One classifier per method of ``params.methods`` (rows of the inputs'
``method`` column), keyed by the method name, in one ``.npz``
(:func:`skyline.confidence.verify.save_classifiers`), and a card table with one row per method
(data sets, class counts and means, 5-fold cross-validated accuracy and recalls).

Inputs: ``paths`` / ``manifests`` (lists, or single files) of the good / faulty data
and ``nohorizon`` (list or file) of the no-horizon data.
"""

import numpy as np
import pandas as pd

from skyline.confidence import verify
from skyline.data.io import read_manifest, read_paths, write_table
from skyline.workflow import script_logging


def _files(x):
    return [x] if isinstance(x, str) else list(x)


def _cv5(X, y, classes, p):
    """5-fold cross-validated predictions (folds stratified by class)."""
    rng = np.random.default_rng(p.seed)
    fold = np.empty(len(y), dtype=int)
    for cls in classes:
        idx = rng.permutation(np.flatnonzero(y == cls))
        fold[idx] = np.arange(len(idx)) % 5
    pred = np.full(len(y), "", dtype=object)
    for f in range(5):
        tr = fold != f
        if all((y[tr] == c).any() for c in classes) and (fold == f).any():
            cv_clf = verify.fit_gaussian(X[tr], y[tr], classes=classes, priors=p.priors, covariance=p.covariance)
            pred[fold == f] = verify.predict(cv_clf, X[fold == f])
    return pred


with script_logging(snakemake) as log:
    p = snakemake.params
    inp = snakemake.input
    manifests = _files(inp.manifest if hasattr(inp, "manifest") else inp.manifests)
    labelled = [(read_paths(f), read_manifest(m)) for f, m in zip(_files(inp.paths), manifests)]
    nohorizon = pd.concat([read_paths(f) for f in _files(inp.nohorizon)], ignore_index=True)
    methods = list(getattr(p, "methods", None) or [p.method])
    classifiers, rows = {}, []
    for method in methods:
        X, y = [], []
        for paths, manifest in labelled:
            sel = paths[paths["method"] == method].reset_index(drop=True)
            good = verify.label_good(verify.path_errors(sel, manifest), p.good_error_px)
            X.append(verify.feature_matrix(sel))
            y.append(np.where(good, verify.GOOD, verify.FAULTY))
        nh = nohorizon[nohorizon["method"] == method]
        X = np.vstack(X + [verify.feature_matrix(nh)])
        y = np.concatenate(y + [np.full(len(nh), verify.NO_HORIZON)]).astype(object)
        ok = np.isfinite(X).all(axis=1)
        X, y = X[ok], y[ok]
        # the classes that have paths (a data set where every path is good has no "faulty")
        classes = tuple(c for c in (verify.FAULTY, verify.GOOD, verify.NO_HORIZON) if (y == c).any())
        if verify.GOOD not in classes or len(classes) < 2:
            raise ValueError(f"{method}: need good paths and another class, have {classes}")
        if len(classes) < 3:
            log.warning("detect verifier %s has only the classes %s", method, classes)
        clf = verify.fit_gaussian(X, y, classes=classes, priors=p.priors, covariance=p.covariance)
        classifiers[method] = clf
        pred = _cv5(X, y, classes, p)
        row = dict(method=method, train_dataset=str(p.dataset), nohorizon_dataset=str(p.nohorizon_dataset),
                   good_error_px=float(p.good_error_px), priors=str(p.priors), covariance=str(p.covariance),
                   classes=",".join(classes), cv5_accuracy=100.0 * float(np.mean(pred == y)))
        for c, cls in enumerate(classes):
            row[f"n_{cls}"] = int(clf.counts[c])
            row[f"{cls}_cost_mean"] = float(clf.means[c, 0])
            row[f"{cls}_cost_std"] = float(clf.means[c, 1])
            row[f"cv5_recall_{cls}"] = 100.0 * float(np.mean(pred[y == cls] == cls))
        log.info("detect verifier %s: %s", method, row)
        rows.append(row)
    meta = dict(methods=methods, train_dataset=str(p.dataset), nohorizon_dataset=str(p.nohorizon_dataset),
                good_error_px=float(p.good_error_px), priors=p.priors, covariance=p.covariance,
                features=list(verify.FEATURES))
    if len(methods) == 1:
        meta["method"] = methods[0]
    verify.save_classifiers(classifiers, snakemake.output.model, meta)
    write_table(pd.DataFrame(rows), snakemake.output.card,
                title="`skyline detect` verifiers (good / faulty / no_horizon)", thesis_section="4.5.7, 5.1")
