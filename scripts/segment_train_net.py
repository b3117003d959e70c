"""Rule `segment_train_net`: train the FCN-8s- or SegNet-style network from scratch (thesis 6.2.3/4).

Writes the model (torch state_dict, weights_only), a model card and the training curve.
"""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))

import json
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import torch  # noqa: E402

from skyline.data.sky_mask import read_mask  # noqa: E402
from skyline.data.image import load_image  # noqa: E402
from skyline.data.io import atomic_path, read_manifest  # noqa: E402
from skyline.segment.masks import truth_sky  # noqa: E402
from skyline.segment.training import (TrainParams, build_network, prepare_batch,  # noqa: E402
                                      save_network, train_network)
from skyline.workflow import script_logging, threads  # noqa: E402

TRAIN_KEYS = ("epochs", "batch_size", "learning_rate", "weight_decay", "val_fraction")


def _truth(rec, image):
    path = getattr(rec, "sky_mask_path", None)
    mask = read_mask(path, image.shape[:2]) if isinstance(path, str) and path else None
    return truth_sky(rec.gt_rows, image.shape[0], bool(rec.has_horizon), mask)


with script_logging(snakemake) as log:
    n_threads = threads(snakemake)
    torch.set_num_threads(n_threads)
    arch = snakemake.wildcards.segnet_arch
    cfg = dict(snakemake.params.net)
    seed = int(snakemake.params.seed)
    tp = TrainParams(**{k: cfg[k] for k in TRAIN_KEYS if k in cfg}, seed=seed)
    net_cfg = {k: v for k, v in cfg.items() if k not in TRAIN_KEYS + ("work_width",)}
    manifest = read_manifest(snakemake.input.manifest)
    train = manifest[manifest["split"] == "train"]
    if train.empty:
        raise ValueError(f"{snakemake.input.manifest}: the training split is empty")
    if arch == "segnet":
        # SegNet works at one fixed input size (thesis 6.2.4)
        input_size = tuple(int(v) for v in cfg["input_size"])
        work_width = None
    else:
        # FCN takes any size: train at `work_width`, aspect kept (median of the split)
        work_width = int(cfg["work_width"])
        aspect = float(np.median(train["height"] / train["width"]))
        input_size = (max(32, int(round(aspect * work_width))), work_width)
    torch.manual_seed(seed)
    model = build_network(arch, net_cfg)
    images, skies = [], []
    for rec in train.itertuples(index=False):
        image = load_image(rec.path)
        images.append(image)
        skies.append(_truth(rec, image))
    x, y = prepare_batch(images, skies, input_size)
    t0 = time.perf_counter()
    hist = train_network(model, x, y, tp, log=lambda r: log.info(
        "epoch %(epoch)d train loss %(train_loss).4f val loss %(val_loss).4f "
        "val acc %(val_accuracy).4f (%(seconds).0f s)", r))
    seconds = time.perf_counter() - t0
    # the wall-clock seconds of each epoch stay in the log: the model file must not vary
    hist = [{k: v for k, v in r.items() if k != "seconds"} for r in hist]
    save_network(model, snakemake.output.model, arch, hist,
                 extra={"work_width": work_width, "train_dataset": snakemake.params.train_dataset})
    h = pd.DataFrame(hist)
    card = pd.DataFrame([{
        "model": f"segment_{arch}", "method": arch, "train_dataset": snakemake.params.train_dataset,
        "n_train_images": int(len(train)), "input_height": int(input_size[0]),
        "input_width": int(input_size[1]),
        "n_parameters": int(sum(p.numel() for p in model.parameters())),
        "epochs": int(tp.epochs), "final_train_loss": float(h["train_loss"].iloc[-1]),
        "final_val_loss": float(h["val_loss"].iloc[-1]),
        "final_val_accuracy": float(h["val_accuracy"].iloc[-1]),
        "pretrained": False,
        "params": json.dumps(cfg, sort_keys=True)}])
    with atomic_path(snakemake.output.card) as tmp:
        card.to_parquet(tmp, index=False)

    fig, ax = plt.subplots(figsize=(6, 3.6))
    handles = ax.plot(h["epoch"], h["train_loss"], label="training loss")
    top = ax
    if np.isfinite(h["val_loss"]).any():
        handles += ax.plot(h["epoch"], h["val_loss"], label="validation loss")
        ax2 = ax.twinx()
        handles += ax2.plot(h["epoch"], h["val_accuracy"], color="tab:green", ls="--",
                            label="validation pixel accuracy")
        ax2.set_ylabel("validation pixel accuracy")
        top = ax2
    ax.set_xlabel("epoch")
    ax.set_ylabel("cross-entropy loss")
    ax.set_yscale("log")
    ax.set_title(f"{arch} trained from scratch on {snakemake.params.train_dataset} "
                 f"({len(train)} images, {int(tp.epochs)} epochs)")
    top.legend(handles=handles, loc="center right", fontsize=8)
    fig.tight_layout()
    with atomic_path(snakemake.output.curve) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    log.info("%s: %d epochs in %.1f s, final train loss %.4f", arch, tp.epochs, seconds,
             h["train_loss"].iloc[-1])
