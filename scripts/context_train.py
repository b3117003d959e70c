"""Rule `context_net`: train the sky context network on every real photo of the data sets
(photos of the held-out CH1 places excluded, skyline.data.real)."""

import pandas as pd
import torch

from skyline import context
from skyline.data.real import photo_set
from skyline.data.io import read_manifest, write_table
from skyline.workflow import script_logging, threads

with script_logging(snakemake) as log:
    p = snakemake.params
    torch.set_num_threads(threads(snakemake, 2))
    manifests = {ds: read_manifest(f) for ds, f in zip(p.datasets, snakemake.input.manifests)}
    photos = photo_set(manifests)
    train = {k: tuple(v) if isinstance(v, list) else v for k, v in p.train.items()}
    params = context.ContextTrainParams(**train, seed=p.seed)
    log.info("training on %d photos of %s", len(photos), ", ".join(p.datasets))
    net, history = context.train_context_net([ph.image for ph in photos], [ph.sky for ph in photos],
                                             [ph.valid for ph in photos], params,
                                             log=lambda r: log.info("step %(step)d loss %(loss).4f", r))
    context.save(net, snakemake.output.net,
                 meta={"train_datasets": list(p.datasets),
                       "train_images": {ds: sorted(ph.image_id for ph in photos if ph.dataset == ds)
                                        for ds in p.datasets}})
    # the loss curve without its timings, so the same seed gives the same bytes
    write_table(pd.DataFrame(history).drop(columns=["seconds"]), snakemake.output.history,
                title="Sky context network: training loss per 100 steps")
