"""Rule `verify_train`: the Gaussian path verifiers of thesis 4.5.7 (Table 4.7).

Labels every path of the training set good (eq. 4.1 error <= ``good_error_px``) or
faulty, fits the 1-D (mu), 1-D (sigma) and 2-D (mu, sigma) classifiers
(:func:`skyline.confidence.verify.fit_verifiers`) and writes them as plain arrays
(``results/models/verify/{method}.npz``) with a Parquet model card: per classifier the
training data, class counts, means and standard deviations, the training-set rates and
5-fold cross-validated rates.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np
import pandas as pd

from skyline.confidence import verify
from skyline.data.io import read_manifest, read_paths, write_table

with script_logging(snakemake) as log:
    p = snakemake.params
    paths = read_paths(snakemake.input.paths)
    manifest = read_manifest(snakemake.input.manifest)
    errors = verify.path_errors(paths, manifest)
    good = verify.label_good(errors, p.good_error_px)
    log.info(
        "%s on %s: %d good, %d faulty paths (error <= %.1f px)",
        p.method,
        p.dataset,
        good.sum(),
        (~good).sum(),
        p.good_error_px,
    )
    ok = np.isfinite(verify.feature_matrix(paths)).all(axis=1)
    meta = dict(
        method=p.method,
        train_dataset=p.dataset,
        good_error_px=p.good_error_px,
        priors=p.priors,
        covariance=p.covariance,
        n_paths=int(len(paths)),
        n_good=int(good[ok].sum()),
        n_faulty=int((~good[ok]).sum()),
    )
    if verify.trainable(good[ok]):
        clfs = verify.fit_verifiers(paths, good, priors=p.priors, covariance=p.covariance)
    else:
        # every path good (or every one faulty): no two-class classifier exists; the
        # downstream tables report NaN with this reason instead of failing the run
        meta["unfit_reason"] = (
            f"{p.dataset} has {meta['n_good']} good and {meta['n_faulty']} faulty "
            f"{p.method} paths; both classes are needed"
        )
        log.warning("no verifier trained: %s", meta["unfit_reason"])
        clfs = {}
    verify.save_classifiers(clfs, snakemake.output.model, meta)
    try:
        cv = (
            verify.cross_val_rates(
                paths, good, n_folds=5, seed=p.seed, priors=p.priors, covariance=p.covariance
            )
            if clfs
            else {}
        )
    except ValueError as exc:  # too few paths of a class for 5 folds
        log.warning("no cross-validation: %s", exc)
        cv = {}
    rows = []
    if not clfs:
        rows.append(
            dict(
                classifier="(none)",
                name="",
                features="",
                method=p.method,
                train_dataset=p.dataset,
                good_error_px=float(p.good_error_px),
                priors=p.priors,
                n_good=meta["n_good"],
                n_faulty=meta["n_faulty"],
                unfit_reason=meta["unfit_reason"],
            )
        )
    for name, clf in clfs.items():
        train = verify.confusion_rates(verify.predict(clf, paths) == verify.GOOD, good)
        row = dict(
            classifier=verify.LABELS[name],
            name=name,
            features=",".join(clf.features),
            method=p.method,
            train_dataset=p.dataset,
            good_error_px=float(p.good_error_px),
            priors=p.priors,
            covariance=p.covariance,
        )
        for c, cls in enumerate(clf.classes):
            row[f"n_{cls}"] = int(clf.counts[c])
            for f, feat in enumerate(clf.features):
                row[f"{cls}_{feat}_mean"] = float(clf.means[c, f])
                row[f"{cls}_{feat}_sd"] = float(np.sqrt(clf.covariances[c, f, f]))
        for k in ("TP", "TN", "FP", "FN", "accuracy"):
            row[f"train_{k}"] = train[k]
            row[f"cv5_{k}"] = cv.get(name, {}).get(k, float("nan"))
        rows.append(row)
        log.info(
            "%s: training accuracy %.1f %%, 5-fold CV %.1f %%",
            name,
            train["accuracy"],
            row["cv5_accuracy"],
        )
    write_table(
        pd.DataFrame(rows),
        snakemake.output.card,
        title=f"Path verifier model card ({p.method})",
        thesis_section="4.5.7",
    )
