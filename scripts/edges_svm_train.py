"""Rule `edges_svm_train`: the edge classifier of the edge-based method (thesis 3.1.3)
trained on the key points of the training images; saved as plain arrays (.npz) with a
Parquet model card (training data, parameters, training accuracy)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np
import pandas as pd

from skyline.edges.classifier import LinearEdgeSVM, train_svm
from skyline.edges.features import descriptor
from skyline.data.image import load_image
from skyline.data.io import atomic_path, read_manifest

with script_logging(snakemake) as log:
    p = snakemake.params
    kind = p.edge_svm["descriptor"]
    man = read_manifest(snakemake.input.manifest).set_index("image_id")
    kp = pd.read_parquet(snakemake.input.keypoints)
    feats, labels = [], []
    for image_id, grp in kp.groupby("image_id", sort=True):
        image = load_image(man.loc[image_id, "path"])
        feats.append(descriptor(image, grp[["row", "col"]].to_numpy(), kind))
        labels.append(grp["label"].to_numpy(bool))
    x, y = np.concatenate(feats), np.concatenate(labels)
    model = train_svm(x, y, C=p.edge_svm["C"], max_iter=p.edge_svm["max_iter"], seed=p.seed)
    lin = LinearEdgeSVM.from_pipeline(model, kind)
    acc = float((lin.predict(x) == y).mean())
    log.info("%s SVM on %d samples: training accuracy %.4f", kind, len(y), acc)
    with atomic_path(snakemake.output.model) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **lin.to_arrays())
    card = pd.DataFrame(
        [
            dict(
                model="edge_svm",
                descriptor=kind,
                dimension=int(x.shape[1]),
                train_dataset=p.train_dataset,
                n_images=int(kp["image_id"].nunique()),
                n_samples=int(len(y)),
                n_positive=int(y.sum()),
                C=float(p.edge_svm["C"]),
                standardized=True,
                train_accuracy=acc,
                seed=int(p.seed),
            )
        ]
    )
    with atomic_path(snakemake.output.card) as tmp:
        card.to_parquet(tmp, index=False)
