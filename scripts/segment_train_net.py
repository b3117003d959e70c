"""Rule `segment_train_net`: train the FCN-8s- or SegNet-style network from scratch (thesis
6.2.3/4).

Writes the model (torch state_dict, weights_only), a model card and the training curve.
"""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))

# then, before the library: a job's imports run without the garbage collector
# (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import torch  # noqa: E402

from skyline.data.sky_mask import read_truth_sky  # noqa: E402
from skyline.data.image import load_image  # noqa: E402
from skyline.data.io import atomic_path, read_manifest  # noqa: E402
from skyline.experiments.report.segment import figure_training_curve  # noqa: E402
from skyline.segment.training import (
    build_network,
    prepare_batch,
    save_network,
    split_config,  # noqa: E402
    train_network,
    training_card,
    training_input_size,
)

with script_logging(snakemake) as log:
    n_threads = threads(snakemake)
    torch.set_num_threads(n_threads)
    arch = snakemake.wildcards.segnet_arch
    cfg = dict(snakemake.params.net)
    seed = int(snakemake.params.seed)
    tp, net_cfg = split_config(cfg, seed)
    manifest = read_manifest(snakemake.input.manifest)
    train = manifest[manifest["split"] == "train"]
    if train.empty:
        raise ValueError(f"{snakemake.input.manifest}: the training split is empty")
    input_size, work_width = training_input_size(arch, cfg, train["height"], train["width"])
    torch.manual_seed(seed)
    model = build_network(arch, net_cfg)
    images, skies = [], []
    for rec in train.itertuples(index=False):
        image = load_image(rec.path)
        images.append(image)
        skies.append(
            read_truth_sky(
                rec.gt_rows, rec.has_horizon, getattr(rec, "sky_mask_path", None), image.shape
            )
        )
    x, y = prepare_batch(images, skies, input_size)
    t0 = time.perf_counter()
    hist = train_network(
        model,
        x,
        y,
        tp,
        log=lambda r: log.info(
            "epoch %(epoch)d train loss %(train_loss).4f val loss %(val_loss).4f "
            "val acc %(val_accuracy).4f (%(seconds).0f s)",
            r,
        ),
    )
    seconds = time.perf_counter() - t0
    # the wall-clock seconds of each epoch stay in the log: the model file must not vary
    hist = [{k: v for k, v in r.items() if k != "seconds"} for r in hist]
    save_network(
        model,
        snakemake.output.model,
        arch,
        hist,
        extra={"work_width": work_width, "train_dataset": snakemake.params.train_dataset},
    )
    card = pd.DataFrame(
        [
            training_card(
                model, arch, cfg, tp, hist, snakemake.params.train_dataset, len(train), input_size
            )
        ]
    )
    with atomic_path(snakemake.output.card) as tmp:
        card.to_parquet(tmp, index=False)
    fig = figure_training_curve(
        pd.DataFrame(hist), arch, snakemake.params.train_dataset, len(train), tp.epochs
    )
    with atomic_path(snakemake.output.curve) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    log.info(
        "%s: %d epochs in %.1f s, final train loss %.4f",
        arch,
        tp.epochs,
        seconds,
        hist[-1]["train_loss"],
    )
