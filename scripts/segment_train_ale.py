"""Rule `segment_train_ale`: the ALE-style pixel classifier on the training split (thesis 6.2.2)."""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))

# then, before the library: a job's imports run without the garbage collector
# (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import json
import time

import pandas as pd

from skyline.data.sky_mask import read_truth_sky
from skyline.data.image import load_image
from skyline.data.io import atomic_path, read_manifest, skops_bytes
from skyline.segment import ale


with script_logging(snakemake) as log:
    threads(snakemake)
    cfg = dict(snakemake.params.ale)
    params = ale.ALEParams(**cfg, seed=int(snakemake.params.seed))
    manifest = read_manifest(snakemake.input.manifest)
    train = manifest[manifest["split"] == "train"]
    if train.empty:
        raise ValueError(f"{snakemake.input.manifest}: the training split is empty")
    t0 = time.perf_counter()
    images, skies = [], []
    for rec in train.itertuples(index=False):
        image = load_image(rec.path)
        images.append(image)
        skies.append(
            read_truth_sky(
                rec.gt_rows, rec.has_horizon, getattr(rec, "sky_mask_path", None), image.shape
            )
        )
    clf, info = ale.train_classifier(images, skies, params)
    seconds = time.perf_counter() - t0
    with atomic_path(snakemake.output.model) as tmp:
        tmp.write_bytes(skops_bytes(clf))  # skops's own dump differs run to run
    card = pd.DataFrame(
        [
            {
                "model": "segment_ale",
                "method": "ale",
                "train_dataset": snakemake.params.train_dataset,
                "n_train_images": int(len(train)),
                **info,  # seconds: in the log and benchmark file
                "params": json.dumps(cfg, sort_keys=True),
            }
        ]
    )
    with atomic_path(snakemake.output.card) as tmp:
        card.to_parquet(tmp, index=False)
    log.info(
        "ALE classifier: %d images, %d pixels, train accuracy %.3f, %.1f s",
        len(train),
        info["n_samples"],
        info["train_accuracy"],
        seconds,
    )
