"""Rule `verify_table_4_7`: Table 4.7 and the (mu, sigma) figure of the verification.

The classifiers trained on the training set (rule `verify_train`) verify the paths of
the test set (4.5.7: Web-trained, Switzerland-tested); a path is good when its eq. 4.1
error is at most ``good_error_px``. Writes the table (TP / TN / FP / FN in per cent
beside the thesis's values), the per-path verdicts (paths contract plus ``error``,
``good`` and one ``accept_{classifier}`` column per classifier, and ``confidence``, the
2-D posterior of "good"), and a figure of both classes in the (cost_mean, cost_std)
plane with the three decision boundaries.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from skyline import verify
from skyline.io import atomic_path, read_manifest, read_paths, write_paths, write_table
from skyline.workflow import script_logging

with script_logging(snakemake) as log:
    p = snakemake.params
    clfs, meta = verify.load_classifiers(snakemake.input.model)
    train = read_paths(snakemake.input.train_paths)
    train_good = verify.label_good(verify.path_errors(train, read_manifest(snakemake.input.train_manifest)),
                                   p.good_error_px)
    test = read_paths(snakemake.input.paths)
    errors = verify.path_errors(test, read_manifest(snakemake.input.manifest))
    good = verify.label_good(errors, p.good_error_px)

    unfit = meta.get("unfit_reason", "")
    table = verify.table_4_7(clfs, test, good)
    table.insert(2, "method", p.method)
    table.insert(3, "train_dataset", p.train_dataset)
    table.insert(4, "test_dataset", p.test_dataset)
    for rec in table.itertuples():
        log.info("%s: TP %.2f TN %.2f FP %.2f FN %.2f (thesis TP %.2f TN %.2f)", rec.name, rec.TP,
                 rec.TN, rec.FP, rec.FN, rec.TP_thesis, rec.TN_thesis)
    write_table(table, snakemake.output.table,
                title="Table 4.7: verification of found skylines by 1-D / 2-D Gaussian classifiers (per cent)",
                thesis_section="4.5.7",
                notes=(f"Trained on the {p.train_dataset} paths of {p.method} ({int(train_good.sum())} good, "
                       f"{int((~train_good).sum())} faulty), tested on {p.test_dataset} ({int(good.sum())} good, "
                       f"{int((~good).sum())} faulty); good = eq. 4.1 error <= {p.good_error_px} px. "
                       "TP / FN: per cent of the good paths accepted / rejected; TN / FP: per cent of the "
                       f"faulty paths rejected / accepted. Priors: {p.priors}; covariance: {p.covariance}."
                       + (f" NOT TRAINED: {unfit}." if unfit else "")))

    verdicts = test.copy()
    verdicts["error"] = errors
    verdicts["good"] = good
    for name, clf in clfs.items():
        verdicts[f"accept_{name}"] = verify.predict(clf, test) == verify.GOOD
    verdicts["confidence"] = (verify.probability_of(clfs["2d_mean_std"], test) if "2d_mean_std" in clfs
                              else np.nan)
    write_paths(verdicts, snakemake.output.verdicts)

    # figure: both classes in the (mu, sigma) plane, with the decision boundaries
    Xtr, Xte = verify.feature_matrix(train), verify.feature_matrix(test)
    allx = np.vstack([Xtr, Xte])
    allx = allx[np.isfinite(allx).all(axis=1)]
    if len(allx) == 0:
        allx = np.zeros((1, 2))
    lo, hi = allx.min(axis=0), allx.max(axis=0)
    pad = 0.08 * np.maximum(hi - lo, 1e-6)
    lo, hi = lo - pad, hi + pad
    gm, gs = np.linspace(lo[0], hi[0], 300), np.linspace(lo[1], hi[1], 300)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharex=True, sharey=True)
    for ax, X, lab, title in ((axes[0], Xtr, train_good, f"training: {p.train_dataset}"),
                              (axes[1], Xte, good, f"test: {p.test_dataset}")):
        ax.scatter(X[lab, 0], X[lab, 1], s=12, c="tab:green", marker="o", label=f"good (<= {p.good_error_px:g} px)")
        ax.scatter(X[~lab, 0], X[~lab, 1], s=14, c="tab:red", marker="x", label="faulty")
        if "2d_mean_std" in clfs:
            grid = verify.decision_grid(clfs["2d_mean_std"], gm, gs)
            if grid.min() < 0 < grid.max():
                ax.contour(gm, gs, grid, levels=[0.0], colors="k", linewidths=1.2)
        for t in (verify.thresholds_1d(clfs["1d_mean"]) if "1d_mean" in clfs else []):
            ax.axvline(t, color="tab:blue", ls="--", lw=1)
        for t in (verify.thresholds_1d(clfs["1d_std"]) if "1d_std" in clfs else []):
            ax.axhline(t, color="tab:purple", ls=":", lw=1.2)
        ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1])
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("path cost mean mu_d (eq. 4.4)")
    axes[0].set_ylabel("path cost std sigma_d (eq. 4.5)")
    from matplotlib.lines import Line2D

    handles, labels = axes[0].get_legend_handles_labels()
    handles += [Line2D([], [], color="k", lw=1.2), Line2D([], [], color="tab:blue", ls="--"),
                Line2D([], [], color="tab:purple", ls=":")]
    labels += ["2-D boundary", "1-D mu boundary", "1-D sigma boundary"]
    axes[1].legend(handles, labels, fontsize=7, loc="best")
    fig.suptitle(f"Verification of {p.method} paths (thesis 4.5.7, Table 4.7)"
                 + (" - no classifier: " + unfit if unfit else ""), fontsize=10)
    fig.tight_layout()
    with atomic_path(snakemake.output.figure) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
