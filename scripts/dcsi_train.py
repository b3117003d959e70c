"""Rule `dcsi_train`: train the patch SVM or CNN (thesis 3.4.1) on the training key points.

Writes the model (``results/models/{model}.npz`` for the SVM, ``.pt`` state_dict for the
CNN) and its model card ``results/models/{model}_card.parquet``: one row with the
training data set, images, key points, parameters and training accuracy (the training
time is in the rule's benchmark file and log: it would make the files differ run to run).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import json
import time

import numpy as np
import pandas as pd

from skyline.edgeless import dcsi
from skyline.data.image import load_image
from skyline.data.io import atomic_path, read_manifest
from skyline.edgeless.patches import extract_patches

with script_logging(snakemake) as log:
    n_threads = threads(snakemake)
    p = snakemake.params
    manifests = snakemake.input.manifest
    keypoints = snakemake.input.keypoints
    manifests = [manifests] if isinstance(manifests, str) else list(manifests)
    keypoints = [keypoints] if isinstance(keypoints, str) else list(keypoints)
    xs, ys, used = [], [], []
    for man_path, kp_path in zip(manifests, keypoints):
        manifest = read_manifest(man_path)
        train_ids = set(manifest.loc[manifest["split"] == "train", "image_id"])
        kp = pd.read_parquet(kp_path)
        kp = kp[kp["image_id"].isin(train_ids)]
        if kp.empty:
            raise ValueError(f"{kp_path}: no key points of training images")
        paths = dict(zip(manifest["image_id"], manifest["path"]))
        for image_id, group in kp.groupby("image_id", sort=True):
            image = load_image(paths[image_id])
            xs.append(extract_patches(image, group[["row", "col"]].to_numpy(), p.normalization))
            ys.append(group["label"].to_numpy(bool))
            used.append(image_id)
    x, y = np.concatenate(xs), np.concatenate(ys)
    log.info("%d patches (%d horizon) from %d images", len(y), int(y.sum()), len(xs))
    t0 = time.perf_counter()
    if p.kind == "svm":
        model = dcsi.train_svm(x, y, C=p.svm["C"], normalization=p.normalization, seed=p.seed)
        acc = model.meta["train_accuracy"]
        params = {"C": p.svm["C"], "normalization": p.normalization}
    else:
        # torch only for the CNN: it takes about 2 CPU seconds to import
        import torch

        from skyline.edgeless import cnn

        torch.set_num_threads(n_threads)
        cap = int(p.cnn.get("max_patches", 0) or 0)
        if cap and len(y) > cap:  # CPU budget: a seeded random subset of the key points
            keep = np.sort(np.random.default_rng(p.seed).choice(len(y), size=cap, replace=False))
            x, y = x[keep], y[keep]
            log.info("CNN trains on a random %d of the patches (cnn.max_patches)", cap)
        if p.normalization != "global":
            raise ValueError(
                "the CNN runs fully convolutionally only with patches.normalization: global"
            )
        res = cnn.train(
            x,
            y,
            epochs=p.cnn["epochs"],
            batch_size=p.cnn["batch_size"],
            lr=p.cnn["lr"],
            weight_decay=p.cnn["weight_decay"],
            activation=p.cnn["activation"],
            seed=p.seed,
            threads=n_threads,
        )
        model, acc = res.model, res.train_accuracy
        params = {**p.cnn, "normalization": "global", "n_used": int(len(y))}
    seconds = time.perf_counter() - t0
    card = {
        "model": p.model,
        "kind": p.kind,
        "train_dataset": p.train_dataset,
        "train_images": sorted(used),
        "n_keypoints": int(len(y)),
        "n_positive": int(y.sum()),
        "train_accuracy": float(acc),
        "seed": int(p.seed),
        "parameters": params,
        "thesis_section": "3.4.1",
    }
    dcsi.save_model(model, snakemake.output.model, meta=card)
    row = {k: (json.dumps(v) if isinstance(v, (list, dict)) else v) for k, v in card.items()}
    with atomic_path(snakemake.output.card) as tmp:
        pd.DataFrame([row]).to_parquet(tmp, index=False)
    log.info("%s trained in %.1f s, training accuracy %.4f", p.model, seconds, acc)
