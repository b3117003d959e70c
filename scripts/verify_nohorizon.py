"""Rule `verify_nohorizon`: detecting the absence of a horizon (thesis 5.1).

The Gaussian verifiers trained on the training set's edge-less paths (rule
`verify_train`; 5.1: "the DCSIs generated are based on the original edge-less
approach") classify the shortest paths of the images without a horizon; each one
classified faulty is a correctly rejected image. The same classifiers applied to the
true-horizon images of the reference set give the share wrongly rejected. Writes
``table_5_1`` and Figures 5.1 (images with / without a horizon, their DCSIs and mDCSIs)
and 5.2 (no-horizon images, DCSI, mDCSI and the path DP found, with its verdict).
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from skyline import dcsi, verify
from skyline.image import load_image, to_rgb8
from skyline.io import read_manifest, read_paths, read_rasters, write_table, write_figure
from skyline.workflow import script_logging


def pick(ids, n):
    ids = list(ids)
    idx = np.unique(np.linspace(0, len(ids) - 1, min(n, len(ids))).round().astype(int)) if ids else []
    return [ids[i] for i in idx]


with script_logging(snakemake) as log:
    p = snakemake.params
    clfs, meta = verify.load_classifiers(snakemake.input.model)
    nh = read_paths(snakemake.input.paths)
    nh_man = read_manifest(snakemake.input.manifest)
    ref = read_paths(snakemake.input.ref_paths)
    ref_man = read_manifest(snakemake.input.ref_manifest)
    # the reference images that do have a horizon (all of them in the thesis's sets)
    with_horizon = set(ref_man.loc[ref_man["has_horizon"], "image_id"])
    ref = ref[ref["image_id"].isin(with_horizon)].reset_index(drop=True)
    ref_good = verify.label_good(verify.path_errors(ref, ref_man), p.good_error_px)
    if nh_man["has_horizon"].any():
        log.warning("%d images of %s have a horizon; they are left out of the rejection share",
                    int(nh_man["has_horizon"].sum()), p.dataset)
        nh = nh[nh["image_id"].isin(set(nh_man.loc[~nh_man["has_horizon"], "image_id"]))].reset_index(drop=True)

    table = verify.rejection_rates(clfs, nh, ref, ref_good)
    table.insert(2, "method", p.method)
    table.insert(3, "no_horizon_dataset", p.dataset)
    table.insert(4, "horizon_dataset", p.reference)
    for rec in table.itertuples():
        log.info("%s: %.1f %% of %d no-horizon images rejected; %.1f %% of %d horizon images rejected",
                 rec.name, rec.no_horizon_rejected_pct, rec.n_no_horizon, rec.horizon_rejected_pct,
                 rec.n_horizon)
    write_table(table, snakemake.output.table,
                title="Thesis 5.1: rejection of images without a horizon by the path verifiers",
                thesis_section="5.1",
                notes=(f"Verifiers trained on {meta.get('train_dataset', '?')} paths of {p.method} "
                       "(4.5.7). no_horizon_rejected_pct: paths of images without a horizon classified "
                       "faulty (the thesis: all 40). horizon_rejected_pct: true-horizon images of "
                       f"{p.reference} classified faulty; good_horizon_rejected_pct: the same among "
                       f"those whose path is good (error <= {p.good_error_px} px)."
                       + (f" NOT TRAINED: {meta['unfit_reason']}." if meta.get("unfit_reason") else "")))

    n = int(p.n_images)
    nh_ids = pick(nh["image_id"], n)
    ref_ids = pick(ref.loc[ref_good, "image_id"] if ref_good.any() else ref["image_id"], n)
    nh_maps = read_rasters(snakemake.input.rasters, nh_ids)
    ref_maps = read_rasters(snakemake.input.ref_rasters, ref_ids)
    path_nh = dict(zip(nh_man["image_id"], nh_man["path"]))
    path_ref = dict(zip(ref_man["image_id"], ref_man["path"]))
    m, c = p.dcsi["m"], p.dcsi["c"]

    def show(ax, im, title=""):
        ax.imshow(im, cmap="gray", vmin=0, vmax=1) if im.ndim == 2 else ax.imshow(im)
        ax.set_xticks([]), ax.set_yticks([])
        if title:
            ax.set_title(title, fontsize=7)

    rows_n = max(len(nh_ids), len(ref_ids), 1)
    fig = plt.figure(figsize=(13, 1.9 * rows_n + 3.6))
    grid = fig.add_gridspec(rows_n + 1, 6, height_ratios=[1.0] * rows_n + [1.6])
    axes = np.array([[fig.add_subplot(grid[i, k]) for k in range(6)] for i in range(rows_n)])
    for ax in axes.ravel():
        ax.axis("off")
    # bottom: the path statistics (eqs. 4.4 / 4.5) of both sets, with the 2-D boundary
    sax = fig.add_subplot(grid[rows_n, 1:5])
    Xr, Xn = verify.feature_matrix(ref), verify.feature_matrix(nh)
    sax.scatter(Xr[ref_good, 0], Xr[ref_good, 1], s=10, c="tab:green", label=f"{p.reference}: good path")
    sax.scatter(Xr[~ref_good, 0], Xr[~ref_good, 1], s=12, c="tab:orange", marker="x",
                label=f"{p.reference}: faulty path")
    sax.scatter(Xn[:, 0], Xn[:, 1], s=12, c="tab:red", marker="^", label=f"{p.dataset}: no horizon")
    allx = np.vstack([Xr, Xn])
    allx = allx[np.isfinite(allx).all(axis=1)]
    if "2d_mean_std" in clfs and len(allx):
        lo, hi = allx.min(axis=0), allx.max(axis=0)
        pad = 0.08 * np.maximum(hi - lo, 1e-6)
        gm, gs = np.linspace(lo[0] - pad[0], hi[0] + pad[0], 200), np.linspace(lo[1] - pad[1], hi[1] + pad[1], 200)
        lo_odds = verify.decision_grid(clfs["2d_mean_std"], gm, gs)
        if lo_odds.min() < 0 < lo_odds.max():
            sax.contour(gm, gs, lo_odds, levels=[0.0], colors="k", linewidths=1)
    sax.set_xlabel("path cost mean (eq. 4.4)", fontsize=8)
    sax.set_ylabel("path cost std (eq. 4.5)", fontsize=8)
    sax.legend(fontsize=7)
    sax.tick_params(labelsize=7)
    for i, image_id in enumerate(ref_ids):
        s = ref_maps[image_id]
        for k, im in enumerate((to_rgb8(load_image(path_ref[image_id])), s, dcsi.mdcsi(s, m=m, c=c))):
            axes[i, k].axis("on")
            show(axes[i, k], im, (f"{p.reference}/{image_id}", "DCSI", "mDCSI")[k])
    for i, image_id in enumerate(nh_ids):
        s = nh_maps[image_id]
        for k, im in enumerate((to_rgb8(load_image(path_nh[image_id])), s, dcsi.mdcsi(s, m=m, c=c))):
            axes[i, 3 + k].axis("on")
            show(axes[i, 3 + k], im, (f"{p.dataset}/{image_id}", "DCSI", "mDCSI")[k])
    fig.suptitle("Figure 5.1: with a horizon (columns 1-3) and without (columns 4-6): image, DCSI, mDCSI; "
                 "below: their path cost statistics and the 2-D verifier's boundary (black)", fontsize=9)
    fig.tight_layout()
    write_figure(fig, snakemake.output.fig_5_1)

    clf2 = clfs.get("2d_mean_std")
    nh_idx = nh.set_index("image_id")
    fig, axes = plt.subplots(max(len(nh_ids), 1), 4, figsize=(10, 1.9 * max(len(nh_ids), 1) + 0.5), squeeze=False)
    for i, image_id in enumerate(nh_ids):
        s = nh_maps[image_id]
        img = to_rgb8(load_image(path_nh[image_id]))
        rec = nh_idx.loc[image_id]
        x = np.array([[rec["cost_mean"], rec["cost_std"]]])
        if clf2 is None:
            conf, verdict = float("nan"), "no verifier"
        else:
            conf = float(verify.probability_of(clf2, x)[0])
            verdict = "accepted" if verify.predict(clf2, x)[0] == verify.GOOD else "rejected (faulty)"
        show(axes[i, 0], img, f"{p.dataset}/{image_id}")
        show(axes[i, 1], s, "DCSI")
        show(axes[i, 2], dcsi.mdcsi(s, m=m, c=c), "mDCSI")
        show(axes[i, 3], img, f"DP path: {verdict}, P(good) = {conf:.2f}")
        axes[i, 3].plot(np.arange(len(rec["rows"])), rec["rows"], color="red", lw=0.8)
    fig.suptitle(f"Figure 5.2: images without a horizon and the paths DP found ({p.method}), "
                 "verified by the 2-D Gaussian", fontsize=9)
    fig.tight_layout()
    write_figure(fig, snakemake.output.fig_5_2)
