"""Rule `segment_crossval`: Tables 6.1 - 6.3 on real photos by grouped cross-validation
(skyline.experiments.segment_crossval): every chapter-6 method trained on the photos of the other
folds (whole camera places per fold) and scored on its own fold."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import torch

from skyline.data.real import photo_set
from skyline.data.split import group_folds
from skyline.data.io import read_manifest, write_table
from skyline.experiments import segment_crossval as crossval

with script_logging(snakemake) as log:
    p = snakemake.params
    torch.set_num_threads(threads(snakemake, 2))
    manifests = {ds: read_manifest(f) for ds, f in zip(p.datasets, snakemake.input.manifests)}
    photos = photo_set(manifests, radius_m=p.radius_m)
    folds = group_folds([ph.group for ph in photos], p.n_folds, seed=p.seed)
    log.info(
        "%d photos in %d place groups, %d folds; methods %s",
        len(photos),
        len({ph.group for ph in photos}),
        len(set(folds)),
        ", ".join(p.methods),
    )
    scores, seconds = crossval.segmentation_crossval(
        photos,
        folds,
        list(p.methods),
        dict(p.settings),
        dict(p.postprocessing),
        seed=p.seed,
        progress=log.info,
    )
    log.info("seconds per fold and method:\n%s", seconds.to_string(index=False))
    write_table(
        scores,
        snakemake.output.scores,
        title="Chapter 6 on real photos: per-photo scores",
        thesis_section="6.3",
    )
    table = crossval.crossval_table(scores)
    write_table(
        table,
        snakemake.output.table,
        title="Tables 6.1 - 6.3 on real photos (trained on them, grouped cross-validation)",
        thesis_section="6.3.3, 6.3.5, 6.3.6",
        notes=f"Each method trained from scratch on the real photos of {len(set(folds)) - 1} of "
        f"{len(set(folds))} folds and scored on the held-out fold (photos within "
        f"{p.radius_m:g} m of each other share a fold), as the thesis trains on CH1 (6.2). "
        "The thesis's values (`_thesis`) are its CH1-trained rows on its 2895 Flickr photos; "
        "its networks were fine-tuned from pretrained weights, ours are trained from "
        "scratch. Post-processing: raw, I (6.3.5), II (6.3.6).",
    )
    for rec in table[table["postprocessing"] == "raw"].itertuples(index=False):
        log.info(
            "%s %s: accuracy %.4f (thesis %.4f), pixel distance %.1f +- %.1f (thesis %.1f +- %.1f)",
            rec.dataset,
            rec.method,
            rec.accuracy,
            rec.accuracy_thesis,
            rec.pd_mean,
            rec.pd_std,
            rec.pd_mean_thesis,
            rec.pd_std_thesis,
        )
