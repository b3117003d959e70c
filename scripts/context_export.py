"""Rule `export_context`: copy the sky context network into skyline/models/ and write its
card; the context method becomes the default of `skyline detect` only if it beats the
shipped thesis method on the grouped cross-validated figures (table_context_cv,
skyline.experiments.crossval.choose_default)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import json
import shutil

from skyline import context
from skyline.experiments.crossval import choose_default
from skyline.data.io import atomic_path, read_table
from skyline.edgeless import dcsi

with script_logging(snakemake) as log:
    p = snakemake.params
    _, meta = context.load(snakemake.input.net)
    _, patch_meta = dcsi.load_model(snakemake.input.cnn)
    history = read_table(snakemake.input.history)
    table = read_table(snakemake.input.table)
    default, why = choose_default(table, p.method)
    card = {
        "file": snakemake.output.net.split("/")[-1],
        "patch_file": snakemake.output.cnn.split("/")[-1],
        "description": "Sky context network of the ctx+ methods of `skyline detect` "
        "(skyline.context) "
        "and the patch CNN of their DCSI (patch_file): both trained from scratch on every "
        "real photo of train_datasets (photos of the held-out CH1 places excluded); the figures "
        "are from grouped cross-validation "
        "(one network and one patch CNN per fold, never tested on a place it trained on).",
        "method": p.method,
        "default": bool(default),
        "default_reason": why,
        "train_datasets": list(p.datasets),
        "train_images": meta.get("train_images", {}),
        "training": {
            **p.train,
            "seed": p.seed,
            "final_loss": float(history["loss"].iloc[-1]) if len(history) else None,
        },
        "parameters": {**p.detect, "work_width": p.train["work_width"]},
        "patches": {k: v for k, v in patch_meta.items() if k != "train_images"},
        "crossval": table.to_dict(orient="records"),
    }
    shutil.copyfile(snakemake.input.net, snakemake.output.net)
    shutil.copyfile(snakemake.input.cnn, snakemake.output.cnn)
    with atomic_path(snakemake.output.card) as tmp:
        tmp.write_text(json.dumps(card, indent=1, default=float))
    log.info("context network exported; default: %s (%s)", default, why)
