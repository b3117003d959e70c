"""Rule `export_model`: copy the selected `skyline detect` model and its verifiers into
skyline/models/.

The SVM, the CNN and the verifiers (``verifiers.npz``: one 2-D Gaussian classifier per
method, classes good / faulty / no_horizon, 4.5.7 / 5.1; plain arrays, no pickle) are
copied; ``model_card.json`` is the selection's card (rule `select_model`) plus a
``verifiers`` entry recording what they were trained on: the data sets, splits and image
ids, the labelling rule (eq. 4.1 error <= good_error_px), the class counts and means,
the 5-fold cross-validated accuracy per method, and the verdict threshold.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import json
import shutil

import pandas as pd

from skyline.confidence import verify
from skyline.data.io import atomic_path, read_paths

with script_logging(snakemake) as log:
    p = snakemake.params
    inp, out = snakemake.input, snakemake.output
    card = json.loads(open(inp.card).read())
    classifiers, meta = verify.load_classifiers(inp.verifiers)
    table = pd.read_parquet(inp.verifier_card)
    images = {}
    for f in inp.verifier_paths:
        df = read_paths(f)
        for ds, ids in df.groupby("dataset")["image_id"]:
            images[str(ds)] = sorted(set(map(str, ids)))
    per_method = {}
    for rec in table.to_dict(orient="records"):
        per_method[rec["method"]] = {
            k: (v.item() if hasattr(v, "item") else v)
            for k, v in rec.items()
            if k != "method" and not (isinstance(v, float) and v != v)
        }
    card["verifiers"] = {
        "file": out.verifiers.split("/")[-1],
        "description": "Path verifiers of `skyline detect` (skyline.confidence.assess.assess): per "
        "method a "
        "2-D Gaussian classifier on the mean and standard deviation of the nodal costs "
        "along the path over the visible extent (eqs. 4.4 / 4.5, 4.5.7), classes good / "
        "faulty (eq. 4.1 error <= good_error_px) from the selected model's paths on "
        "the train data sets and no_horizon from its paths on images without a "
        "horizon (5.1).",
        "methods": sorted(classifiers),
        "train_datasets": list(p.verifier_datasets),
        "train_splits": list(p.verifier_splits),
        "nohorizon_datasets": list(p.nohorizon_dataset),
        "images": images,
        "good_error_px": meta.get("good_error_px"),
        "priors": meta.get("priors"),
        "covariance": meta.get("covariance"),
        "partial": bool(p.partial),
        "threshold": float(p.threshold),
        "per_method": per_method,
    }
    for kind in ("svm", "cnn", "verifiers"):
        shutil.copyfile(inp[kind], out[kind])
    with atomic_path(out.card) as tmp:
        tmp.write_text(json.dumps(card, indent=1, default=str))
    log.info(
        "shipped %s with verifiers for %s",
        card["parameters"]["method"],
        ", ".join(sorted(classifiers)),
    )
