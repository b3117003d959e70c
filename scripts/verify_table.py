"""Rule `verify_table_4_7`: Table 4.7 and the (mu, sigma) figure of the verification.

The classifiers trained on the training set (rule `verify_train`) verify the paths of
the test set (4.5.7: Web-trained, Switzerland-tested); a path is good when its eq. 4.1
error is at most ``good_error_px``. Writes the table (TP / TN / FP / FN in per cent
beside the thesis's values), the per-path verdicts (paths contract plus ``error``,
``good`` and one ``accept_{classifier}`` column per classifier, and ``confidence``, the
2-D posterior of "good"), and a figure of both classes in the (cost_mean, cost_std)
plane with the three decision boundaries, built by :mod:`skyline.experiments.report.confidence`.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from skyline.confidence import verify
from skyline.data.io import atomic_path, read_manifest, read_paths, write_paths
from skyline.experiments.report import confidence

with script_logging(snakemake) as log:
    p = snakemake.params
    clfs, meta = verify.load_classifiers(snakemake.input.model)
    train = read_paths(snakemake.input.train_paths)
    train_good = verify.label_good(
        verify.path_errors(train, read_manifest(snakemake.input.train_manifest)), p.good_error_px
    )
    test = read_paths(snakemake.input.paths)
    errors = verify.path_errors(test, read_manifest(snakemake.input.manifest))
    good = verify.label_good(errors, p.good_error_px)
    unfit = meta.get("unfit_reason", "")

    table = confidence.table_4_7(
        clfs,
        test,
        good,
        p.method,
        p.train_dataset,
        p.test_dataset,
        int(train_good.sum()),
        int((~train_good).sum()),
        p.good_error_px,
        p.priors,
        p.covariance,
        unfit,
    )
    for rec in table.df.itertuples():
        log.info(
            "%s: TP %.2f TN %.2f FP %.2f FN %.2f (thesis TP %.2f TN %.2f)",
            rec.name,
            rec.TP,
            rec.TN,
            rec.FP,
            rec.FN,
            rec.TP_thesis,
            rec.TN_thesis,
        )
    table.write(snakemake.output.table)
    write_paths(confidence.verdicts(clfs, test, errors, good), snakemake.output.verdicts)

    fig = confidence.figure_verification(
        clfs,
        train,
        train_good,
        test,
        good,
        p.method,
        p.train_dataset,
        p.test_dataset,
        p.good_error_px,
        unfit,
    )
    with atomic_path(snakemake.output.figure) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
