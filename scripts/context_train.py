"""Rules `context_net` and `context_fold_net`: train the sky context network on every real
photo of the data sets (photos of the held-out CH1 places excluded, skyline.data.real), or,
for one fold of the grouped cross-validation (params.fold), on the photos of the other
folds (skyline.experiments.crossval.fold_network)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import pandas as pd
import torch

from skyline import context
from skyline.experiments import crossval
from skyline.data.real import photo_set
from skyline.data.split import group_folds
from skyline.data.io import read_manifest, write_table
from skyline.errors import ConfigError

with script_logging(snakemake) as log:
    p = snakemake.params
    torch.set_num_threads(threads(snakemake, 1))
    manifests = {ds: read_manifest(f) for ds, f in zip(p.datasets, snakemake.input.manifests)}
    fold = getattr(p, "fold", None)
    photos = photo_set(manifests) if fold is None else photo_set(manifests, radius_m=p.radius_m)
    train = {k: tuple(v) if isinstance(v, list) else v for k, v in p.train.items()}
    params = context.ContextTrainParams(**train, seed=p.seed)
    history = []

    def record(r):
        history.append(r)
        log.info("step %(step)d loss %(loss).4f", r)

    if fold is None:
        log.info("training on %d photos of %s", len(photos), ", ".join(p.datasets))
        net, history = context.train_context_net(
            [ph.image for ph in photos],
            [ph.sky for ph in photos],
            [ph.valid for ph in photos],
            params,
            log=record,
        )
        kept = photos
    else:
        # the folds of rule context_crossval: the same photos, groups and seed
        folds = group_folds([ph.group for ph in photos], p.n_folds, seed=p.seed)
        if int(fold) >= len(set(folds.tolist())):
            raise ConfigError(
                f"context.n_folds: fold {fold} is empty: the photos of {', '.join(p.datasets)} "
                f"form only {len(set(folds.tolist()))} place groups; lower context.n_folds"
            )
        net = crossval.fold_network(photos, folds, int(fold), params, progress=log.info, log=record)
        kept = [ph for ph, f in zip(photos, folds) if f != int(fold)]
    context.save(
        net,
        snakemake.output.net,
        meta={
            "train_datasets": list(p.datasets),
            **({} if fold is None else {"fold": int(fold)}),
            "train_images": {
                ds: sorted(ph.image_id for ph in kept if ph.dataset == ds) for ds in p.datasets
            },
        },
    )
    # the loss curve without its timings, so the same seed gives the same bytes
    write_table(
        pd.DataFrame(history, columns=["step", "loss", "seconds"]).drop(columns=["seconds"]),
        snakemake.output.history,
        title="Sky context network: training loss per 100 steps",
    )
