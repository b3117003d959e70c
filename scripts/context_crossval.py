"""Rule `context_crossval`: grouped cross-validation of the context-aware detector on the
real photos (skyline.experiments.crossval) with the fold networks of rule `context_fold_net`, beside
the shipped thesis method on the same photos. The
seconds of each detection go to ``timings`` (dataset, image_id, method, fold, seconds)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import pandas as pd

from skyline import context
from skyline.experiments import crossval
from skyline.data.real import photo_set
from skyline.data.split import group_folds
from skyline.detection import DetectParams, model_card
from skyline.edgeless import dcsi
from skyline.data.io import (
    read_manifest,
    split_timings,
    write_figure,
    write_paths,
    write_table,
    write_timings,
)

with script_logging(snakemake) as log:
    p = snakemake.params
    threads(snakemake, 2)  # numpy's and OpenCV's threads: the fold networks run in OpenCV
    manifests = {ds: read_manifest(f) for ds, f in zip(p.datasets, snakemake.input.manifests)}
    photos = photo_set(manifests, radius_m=p.radius_m)
    folds = group_folds([ph.group for ph in photos], p.n_folds, seed=p.seed)
    train = {k: tuple(v) if isinstance(v, list) else v for k, v in p.train.items()}
    params = context.ContextTrainParams(**train, seed=p.seed)
    baseline = model_card()["parameters"]["method"] if p.baseline == "default" else p.baseline
    log.info(
        "%d photos in %d place groups, %d folds; %s against %s",
        len(photos),
        len({ph.group for ph in photos}),
        len(set(folds)),
        p.method,
        baseline,
    )
    # the fold networks of rule context_fold_net (same photos, groups, seed and training)
    nets = {}
    for f in snakemake.input.nets:
        net, meta = context.load_arrays(f)  # as the shipped one runs: no torch
        nets[int(meta["fold"])] = net
    if sorted(nets) != sorted(set(folds.tolist())):
        raise ValueError(
            f"fold networks {sorted(nets)} do not match the folds {sorted(set(folds.tolist()))}"
        )
    # the DCSI's patch CNN of each fold (rule context_fold_cnn: the other folds' key points)
    patch_models = {}
    for f in snakemake.input.cnns:
        model, meta = dcsi.load_model(f)
        patch_models[int(meta["fold"])] = model
    if sorted(patch_models) != sorted(nets):
        raise ValueError(
            f"fold patch CNNs {sorted(patch_models)} do not match the folds {sorted(nets)}"
        )
    detect_params = DetectParams.from_context(dict(p.detect, work_width=params.work_width))
    records, _ = crossval.context_crossval(
        photos,
        folds,
        params,
        method=p.method,
        params=detect_params,
        baseline=baseline,
        progress=log.info,
        nets=nets,
        patch_models=patch_models,
    )
    # the band weight by nested grouped CV: each fold's choice made on the other folds
    weights = crossval.weight_table(
        crossval.weight_crossval(
            photos,
            folds,
            nets,
            p.weight_grid,
            method=p.method,
            params=detect_params,
            progress=log.info,
            patch_models=patch_models,
        )
    )
    write_table(
        weights,
        snakemake.output.weights,
        title="Real photos: the band weight by nested grouped CV",
        thesis_section="ours (context-aware detection)",
        notes=f"{p.method} without verification (full-width paths), each photo with its fold's "
        f"network. 'grid': every weight over all photos, and how many folds choose it; "
        f"'nested': each fold detected at the weight with the lowest mean error (eq. 4.1) "
        f"on the other folds' photos. The config uses weight {p.detect['weight']}.",
    )
    write_figure(crossval.weight_figure(weights), snakemake.output.weight_figure)
    for rec in weights[weights["dataset"] == "all"].itertuples(index=False):
        log.info(
            "weight %s (%s): mean %.2f px, < 5 px %.0f%%, chosen by %d folds",
            rec.weight,
            rec.selection,
            rec.mean_px,
            100 * rec.share_5px,
            rec.folds_choosing,
        )
    # the baseline again, judged by verifiers fitted to real paths of the other folds
    real_verified, _ = crossval.verifier_crossval(photos, folds, baseline, progress=log.info)
    records = pd.concat([records, real_verified], ignore_index=True)
    records, timings = split_timings(records, ("dataset", "image_id", "method", "fold"))
    write_paths(records, snakemake.output.records)
    write_timings(
        timings, snakemake.output.timings, title="seconds per photo of the grouped cross-validation"
    )
    table = crossval.summary_table(records)
    write_table(
        table,
        snakemake.output.table,
        title="Real photos: grouped cross-validation",
        thesis_section="4.5.6, 4.5.7 (ours: context-aware detection)",
        notes=f"{p.method}: one sky network and one patch CNN per fold, trained on the other folds "
        f"(places within {p.radius_m:g} m share a fold); {baseline}: the shipped thesis models "
        "(trained on "
        "synthetic scenes only); '(real verifier)': the same paths judged by a 2-D Gaussian "
        "verifier (good / faulty / no_horizon) fitted to the real paths of the other folds. Errors "
        "by eq. 4.1; a rejected true horizon counts as "
        "half the image height.",
    )
    images = {ph.image_id: (ph.image, ph.gt_rows) for ph in photos}
    write_figure(
        crossval.failure_gallery(records, images, p.method, p.failure_examples),
        snakemake.output.figure,
    )
    write_figure(crossval.error_figure(records), snakemake.output.errors)
    for rec in table.itertuples(index=False):
        log.info(
            "%s %s: mean %.2f px, median %.2f, < 1.5 px %.0f%%, < 5 px %.0f%%, horizon %.0f%%, "
            "harmed %d",
            rec.dataset,
            rec.method,
            rec.mean_px,
            rec.median_px,
            100 * rec.share_1_5px,
            100 * rec.share_5px,
            100 * rec.horizon_share,
            rec.harmed,
        )
