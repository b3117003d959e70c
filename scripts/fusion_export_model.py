"""Rule `select_model`: the model shipped with `skyline detect` (results/models/detect/,
copied into skyline/models/ with its verifiers by rule `export_model`).

Every candidate (training set x classifier, and for each the candidate detection
methods) is scored by the mean absolute error (eq. 4.1) over the images of each
selection data set (real photos first); the candidate with the lowest average of the
per-data-set mean errors wins. Its training set's SVM (``.npz``) and CNN (``state_dict``)
are copied next to the card and ``model_card.json`` records what they were trained on,
their parameters, the chosen method, every candidate's measured errors and the raw
scores of each model on a fixed probe image (so a test can check that the shipped files
reproduce them). The candidates' errors also go to
``results/tables/detect_selection.parquet``, their seconds per image to ``speed``
(``results/benchmarks/tables/detect_selection.parquet``).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import json
import shutil

import pandas as pd

from skyline import __version__
from skyline.experiments import selection
from skyline.edgeless import dcsi
from skyline.data.image import load_image, to_gray
from skyline.data.io import atomic_path, read_manifest, split_timings, write_table, write_timings

with script_logging(snakemake) as log:
    threads(snakemake)  # numpy's and OpenCV's threads (the CNN files run in OpenCV)
    p = snakemake.params
    models, trained = {}, {}
    for (trainset, kind), path, card_path in zip(
        p.candidates, snakemake.input.models, snakemake.input.cards
    ):
        model, _ = dcsi.load_model(path)
        card = pd.read_parquet(card_path).iloc[0].to_dict()
        card = {k: (v.item() if hasattr(v, "item") else v) for k, v in card.items()}
        for key in ("train_images", "parameters"):  # stored as JSON text in the Parquet card
            if isinstance(card.get(key), str):
                card[key] = json.loads(card[key])
        models[trainset, kind] = model
        trained[trainset, kind] = (path, card)
    rows = []
    for ds, man_path in zip(p.select_on, snakemake.input.manifests):
        man = read_manifest(man_path)
        for rec in man[man["split"] == "test"].itertuples(index=False):
            gray = to_gray(load_image(rec.path))
            for r in selection.candidate_errors(
                gray, rec.gt_rows, models, p.methods, p.dcsi, p.fusion
            ):
                rows.append(
                    dict(
                        train_set=r["train_set"],
                        method=r["method"],
                        dataset=ds,
                        image_id=rec.image_id,
                        error=r["error"],
                        seconds=r["seconds"],
                    )
                )
    table = selection.selection_table(pd.DataFrame(rows))
    table, speed = split_timings(table, ("train_set", "method"))
    write_timings(speed, snakemake.output.speed, title="seconds per image of the detect candidates")
    best = table.iloc[0]
    write_table(
        table,
        snakemake.output.table,
        title="Choice of the shipped `skyline detect` model",
        thesis_section="4.5.5",
        notes=f"score = average over {', '.join(p.select_on)} of the mean error (eq. 4.1) per "
        f"data set; winner: {best['method']} trained on {best['train_set']}",
    )
    entries = {}
    for kind in ("svm", "cnn"):
        path, card = trained[best["train_set"], kind]
        shutil.copyfile(path, snakemake.output[kind])
        entries[kind] = selection.model_entry(
            models[best["train_set"], kind], snakemake.output[kind].split("/")[-1], card
        )
    out = selection.shipped_card(table, entries, p.dcsi, p.fusion, p.select_on, __version__)
    with atomic_path(snakemake.output.card) as tmp:
        tmp.write_text(json.dumps(out, indent=1, default=str))
    log.info("\n%s", table.to_string())
    log.info(
        "shipped: %s trained on %s (score %.3f px)",
        best["method"],
        best["train_set"],
        best["score"],
    )
