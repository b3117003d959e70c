"""Rule `verify_nohorizon`: detecting the absence of a horizon (thesis 5.1).

The Gaussian verifiers trained on the training set's edge-less paths (rule
`verify_train`; 5.1: "the DCSIs generated are based on the original edge-less
approach") classify the shortest paths of the images without a horizon; each one
classified faulty is a correctly rejected image. The same classifiers applied to the
true-horizon images of the reference set give the share wrongly rejected. Writes
``table_5_1`` and Figures 5.1 (images with / without a horizon, their DCSIs and mDCSIs)
and 5.2 (no-horizon images, DCSI, mDCSI and the path DP found, with its verdict), built by
:mod:`skyline.experiments.report.confidence`.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")

from skyline.confidence import verify
from skyline.data.image import load_image, to_rgb8
from skyline.data.io import read_manifest, read_paths, read_rasters, write_figure
from skyline.experiments.report import confidence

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
        log.warning(
            "%d images of %s have a horizon; they are left out of the rejection share",
            int(nh_man["has_horizon"].sum()),
            p.dataset,
        )
        nh = nh[
            nh["image_id"].isin(set(nh_man.loc[~nh_man["has_horizon"], "image_id"]))
        ].reset_index(drop=True)

    table = confidence.table_5_1(
        clfs,
        nh,
        ref,
        ref_good,
        p.method,
        p.dataset,
        p.reference,
        meta.get("train_dataset", "?"),
        p.good_error_px,
        meta.get("unfit_reason", ""),
    )
    for rec in table.df.itertuples():
        log.info(
            "%s: %.1f %% of %d no-horizon images rejected; %.1f %% of %d horizon images rejected",
            rec.name,
            rec.no_horizon_rejected_pct,
            rec.n_no_horizon,
            rec.horizon_rejected_pct,
            rec.n_horizon,
        )
    table.write(snakemake.output.table)

    n = int(p.n_images)
    nh_ids = confidence.evenly(nh["image_id"], n)
    ref_ids = confidence.evenly(
        ref.loc[ref_good, "image_id"] if ref_good.any() else ref["image_id"], n
    )
    nh_maps = read_rasters(snakemake.input.rasters, nh_ids)
    ref_maps = read_rasters(snakemake.input.ref_rasters, ref_ids)
    path_nh = dict(zip(nh_man["image_id"], nh_man["path"]))
    path_ref = dict(zip(ref_man["image_id"], ref_man["path"]))
    nh_examples = {i: (to_rgb8(load_image(path_nh[i])), nh_maps[i]) for i in nh_ids}
    ref_examples = {i: (to_rgb8(load_image(path_ref[i])), ref_maps[i]) for i in ref_ids}
    m, c = p.dcsi["m"], p.dcsi["c"]
    write_figure(
        confidence.figure_5_1(
            clfs, ref, ref_good, nh, ref_examples, nh_examples, p.dataset, p.reference, m, c
        ),
        snakemake.output.fig_5_1,
    )
    write_figure(
        confidence.figure_5_2(clfs, nh, nh_examples, p.dataset, p.method, m, c),
        snakemake.output.fig_5_2,
    )
