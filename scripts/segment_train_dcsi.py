"""Rule `segment_train_dcsi`: the chapter-6 DCSI SVM on the training split (thesis 6.2.1).

Positives along the true skyline, as many negatives at random edge (Canny) locations
away from it, 16x16 normalized intensity patches, a linear SVM.
"""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))

# then, before the library: a job's imports run without the garbage collector
# (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import json
import time

import numpy as np
import pandas as pd

from skyline.edgeless.dcsi import save_model, train_svm
from skyline.edges.msee import canny
from skyline.data.image import load_image, to_gray
from skyline.data.io import atomic_path, read_manifest
from skyline.edgeless.patches import extract_patches
from skyline.edges.sampling import sample_keypoints

with script_logging(snakemake) as log:
    threads(snakemake)
    p = dict(snakemake.params.dcsi)
    seed = int(snakemake.params.seed)
    manifest = read_manifest(snakemake.input.manifest)
    train = manifest[(manifest["split"] == "train") & manifest["has_horizon"]]
    if train.empty:
        raise ValueError(f"{snakemake.input.manifest}: no training images with a horizon")
    t0 = time.perf_counter()
    xs, ys = [], []
    for k, rec in enumerate(train.itertuples(index=False)):
        gray = to_gray(load_image(rec.path))
        points, labels = sample_keypoints(
            rec.gt_rows, canny(gray), n_pos=p["n_pos"], n_neg=p["n_neg"], seed=seed + k
        )
        xs.append(extract_patches(gray, points, p["normalization"]))
        ys.append(labels)
    x, y = np.concatenate(xs), np.concatenate(ys)
    model = train_svm(x, y, C=p["C"], normalization=p["normalization"], seed=seed)
    seconds = time.perf_counter() - t0
    meta = {
        "train_dataset": snakemake.params.train_dataset,
        "n_images": int(len(train)),
        "params": p,
    }
    save_model(model, snakemake.output.model, meta)
    card = pd.DataFrame(
        [
            {
                "model": "segment_dcsi",
                "method": "dcsi",
                "train_dataset": snakemake.params.train_dataset,
                "n_train_images": int(len(train)),
                "n_samples": int(len(y)),
                "n_positive": int(y.sum()),
                "train_accuracy": float(model.meta["train_accuracy"]),
                "params": json.dumps(p, sort_keys=True),
            }
        ]
    )  # seconds: in the log and benchmark file
    with atomic_path(snakemake.output.card) as tmp:
        card.to_parquet(tmp, index=False)
    log.info(
        "DCSI SVM: %d images, %d patches, train accuracy %.3f, %.1f s",
        len(train),
        len(y),
        model.meta["train_accuracy"],
        seconds,
    )
