"""Rules `context_cnn` and `context_fold_cnn`: train the DCSI's patch CNN (thesis 3.4.1) of
the context method on the key points of every real photo (photos of the held-out CH1
places excluded, skyline.data.real), or, for one fold of the grouped cross-validation
(params.fold), on those of the other folds' photos (skyline.experiments.crossval.fold_patch_cnn).
The
negatives lie on the MSEE edges of the config's `edges` section."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import numpy as np

from skyline.experiments import crossval
from skyline.data.real import photo_set
from skyline.data.split import group_folds
from skyline.data.io import read_manifest
from skyline.edgeless import dcsi
from skyline.edges.msee import msee_kwargs
from skyline.errors import ConfigError

with script_logging(snakemake) as log:
    p = snakemake.params
    manifests = {ds: read_manifest(f) for ds, f in zip(p.datasets, snakemake.input.manifests)}
    fold = getattr(p, "fold", None)
    if fold is None:  # every photo: no place groups needed
        photos = photo_set(manifests)
        folds = np.zeros(len(photos), dtype=int)
    else:  # the folds of rule context_crossval: the same photos, groups and seed
        photos = photo_set(manifests, radius_m=p.radius_m)
        folds = group_folds([ph.group for ph in photos], p.n_folds, seed=p.seed)
        if int(fold) >= len(set(folds.tolist())):
            raise ConfigError(
                f"context.n_folds: fold {fold} is empty: the photos of {', '.join(p.datasets)} "
                f"form only {len(set(folds.tolist()))} place groups; lower context.n_folds"
            )
    cnn_params = {k: p.cnn[k] for k in ("batch_size", "lr", "weight_decay", "activation")}
    cnn_params.update(
        epochs=int(p.patches["epochs"]), max_patches=int(p.patches.get("max_patches", 0) or 0)
    )
    # the patches of the equalized grey the context method's DCSI sees (null: the photo's own)
    cnn_params.update(clahe_clip=p.patches.get("clahe_clip"))
    res = crossval.fold_patch_cnn(
        photos,
        folds,
        None if fold is None else int(fold),
        sampling=p.sampling,
        cnn_params=cnn_params,
        msee_params=msee_kwargs(p.edges),
        seed=p.seed,
        threads=threads(snakemake, 2),
        progress=log.info,
    )
    kept = [ph for ph, f in zip(photos, folds) if fold is None or f != int(fold)]
    meta = {
        "model": "cnn",
        "kind": "cnn",
        "thesis_section": "3.4.1 (trained on real photos: ours)",
        "train_datasets": list(p.datasets),
        **({} if fold is None else {"fold": int(fold)}),
        "train_images": {
            ds: sorted(ph.image_id for ph in kept if ph.dataset == ds) for ds in p.datasets
        },
        "train_accuracy": float(res.train_accuracy),
        "seed": int(p.seed),
        "parameters": {**cnn_params, "normalization": "global", **dict(p.sampling)},
    }
    dcsi.save_model(res.model, snakemake.output.model, meta=meta)
    log.info(
        "patch CNN of fold %s: training accuracy %.4f, %.0f s",
        fold,
        res.train_accuracy,
        res.seconds,
    )
