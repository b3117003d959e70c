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

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import pandas as pd

from skyline.confidence import verify
from skyline.data.io import read_manifest, read_paths, write_table


def _files(x):
    return [x] if isinstance(x, str) else list(x)


with script_logging(snakemake) as log:
    p = snakemake.params
    inp = snakemake.input
    manifests = _files(inp.manifest if hasattr(inp, "manifest") else inp.manifests)
    labelled = [(read_paths(f), read_manifest(m)) for f, m in zip(_files(inp.paths), manifests)]
    nohorizon = pd.concat([read_paths(f) for f in _files(inp.nohorizon)], ignore_index=True)
    methods = list(getattr(p, "methods", None) or [p.method])
    classifiers, rows = {}, []
    for method in methods:
        X, y = verify.three_class_samples(labelled, nohorizon, method, p.good_error_px)
        try:
            clf, summary = verify.fit_three_class(X, y, p.seed, p.priors, p.covariance)
        except ValueError as e:
            raise ValueError(f"{method}: {e}") from None
        if len(clf.classes) < 3:
            log.warning("detect verifier %s has only the classes %s", method, clf.classes)
        classifiers[method] = clf
        row = dict(
            method=method,
            train_dataset=str(p.dataset),
            nohorizon_dataset=str(p.nohorizon_dataset),
            good_error_px=float(p.good_error_px),
            priors=str(p.priors),
            covariance=str(p.covariance),
            **summary,
        )
        log.info("detect verifier %s: %s", method, row)
        rows.append(row)
    meta = dict(
        methods=methods,
        train_dataset=str(p.dataset),
        nohorizon_dataset=str(p.nohorizon_dataset),
        good_error_px=float(p.good_error_px),
        priors=p.priors,
        covariance=p.covariance,
        features=list(verify.FEATURES),
    )
    if len(methods) == 1:
        meta["method"] = methods[0]
    verify.save_classifiers(classifiers, snakemake.output.model, meta)
    write_table(
        pd.DataFrame(rows),
        snakemake.output.card,
        title="`skyline detect` verifiers (good / faulty / no_horizon)",
        thesis_section="4.5.7, 5.1",
    )
