"""Rule `export_context`: train the shipped sky context network on all the real photos and
write its card; the context method becomes the default of `skyline detect` only if it
beats the shipped thesis method on the grouped cross-validated figures (table_context_cv)."""

import json

import pandas as pd
import torch

from skyline import context
from skyline.datasets.real import photo_set
from skyline.crossval import choose_default
from skyline.io import atomic_path, read_manifest
from skyline.workflow import script_logging, threads

with script_logging(snakemake) as log:
    p = snakemake.params
    torch.set_num_threads(threads(snakemake, 2))
    manifests = {ds: read_manifest(f) for ds, f in zip(p.datasets, snakemake.input.manifests)}
    photos = photo_set(manifests)
    train = {k: tuple(v) if isinstance(v, list) else v for k, v in p.train.items()}
    params = context.ContextTrainParams(**train, seed=p.seed)
    net, history = context.train_context_net([ph.image for ph in photos], [ph.sky for ph in photos],
                                             [ph.valid for ph in photos], params,
                                             log=lambda r: log.info("step %(step)d loss %(loss).4f", r))
    table = pd.read_parquet(snakemake.input.table)
    default, why = choose_default(table, p.method)
    card = {
        "file": snakemake.output.net.split("/")[-1],
        "description": "Sky context network of the ctx+ methods of `skyline detect` (skyline.context): "
                       "trained from scratch on every real photo of train_datasets (photos of the "
                       "held-out CH1 places excluded); the figures are from grouped cross-validation "
                       "(one network per fold, never tested on a place it trained on).",
        "method": p.method,
        "default": bool(default),
        "default_reason": why,
        "train_datasets": list(p.datasets),
        "train_images": {ds: sorted(ph.image_id for ph in photos if ph.dataset == ds) for ds in p.datasets},
        "training": {**{k: list(v) if isinstance(v, tuple) else v for k, v in train.items()},
                     "seed": p.seed, "final_loss": history[-1]["loss"] if history else None},
        "parameters": {**p.detect, "work_width": params.work_width},
        "crossval": table.to_dict(orient="records"),
    }
    context.save(net, snakemake.output.net, meta={"train_datasets": list(p.datasets)})
    with atomic_path(snakemake.output.card) as tmp:
        tmp.write_text(json.dumps(card, indent=1, default=float))
    log.info("context network exported; default: %s (%s)", default, why)
