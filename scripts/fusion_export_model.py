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

import json
import shutil
import time

import numpy as np
import pandas as pd

from skyline import __version__

from skyline.edgeless import dcsi, fusion
from skyline.detection import PROBE_POINTS, parse_method, probe_image
from skyline.dp import shortest_path
from skyline.data.image import load_image, to_gray
from skyline.data.io import atomic_path, read_manifest, split_timings, write_table, write_timings
from skyline.data.metrics import mean_abs_error
from skyline.workflow import script_logging, threads

with script_logging(snakemake) as log:
    n = threads(snakemake)
    import torch

    torch.set_num_threads(n)
    p = snakemake.params
    models = {}
    for (trainset, kind), path, card_path in zip(p.candidates, snakemake.input.models, snakemake.input.cards):
        model, _ = dcsi.load_model(path)
        card = pd.read_parquet(card_path).iloc[0].to_dict()
        card = {k: (v.item() if hasattr(v, "item") else v) for k, v in card.items()}
        for key in ("train_images", "parameters"):  # stored as JSON text in the Parquet card
            if isinstance(card.get(key), str):
                card[key] = json.loads(card[key])
        models[trainset, kind] = (model, path, card)
    rows = []
    for ds, man_path in zip(p.select_on, snakemake.input.manifests):
        man = read_manifest(man_path)
        test = man[man["split"] == "test"]
        for rec in test.itertuples(index=False):
            gray = to_gray(load_image(rec.path))
            edge = {k: fusion.edge_map(gray, k, p.fusion) for k in ("canny", "msee")}
            for (trainset, kind), (model, _, _) in models.items():
                t0 = time.perf_counter()
                score = dcsi.dcsi(gray, model, p.dcsi["score_norm"])
                t_map = time.perf_counter() - t0
                for method in p.methods:
                    clf, mp, fu = parse_method(method)
                    if clf != kind:
                        continue
                    t1 = time.perf_counter()
                    s = dcsi.mdcsi(score, p.dcsi["m"], p.dcsi["c"]) if mp == "mdcsi" else score
                    if fu is None:
                        cost = dcsi.score_to_cost(s)
                    elif fu == "gr":
                        cost = fusion.gradient_fused_cost(s, fusion.gr_map(gray, p.fusion), p.fusion["w2"])
                    else:
                        cost = fusion.boosted_cost(s, edge[fu], p.fusion["boost"])
                    res = shortest_path(cost, delta=p.dcsi["delta"], link_weight=p.dcsi["link_weight"])
                    rows.append(dict(train_set=trainset, method=method, dataset=ds, image_id=rec.image_id,
                                     error=mean_abs_error(res.rows, rec.gt_rows),
                                     seconds=t_map + time.perf_counter() - t1))
    per_image = pd.DataFrame(rows)
    if per_image.empty:
        raise ValueError("no selection images: none of detect.select_on / fallback_select is available")
    per_ds = per_image.groupby(["train_set", "method", "dataset"]).agg(
        mean_error=("error", "mean"), median_error=("error", "median"), images=("error", "size"),
        seconds=("seconds", "mean")).reset_index()
    wide = per_ds.pivot(index=["train_set", "method"], columns="dataset", values="mean_error")
    wide.columns = [f"{c}_mean_error" for c in wide.columns]
    table = wide.reset_index()
    table["score"] = wide.mean(axis=1).to_numpy()
    table["seconds"] = per_image.groupby(["train_set", "method"])["seconds"].mean().reindex(
        pd.MultiIndex.from_frame(table[["train_set", "method"]])).to_numpy()
    table = table.sort_values(["score", "train_set", "method"]).reset_index(drop=True)
    table, speed = split_timings(table, ("train_set", "method"))
    write_timings(speed, snakemake.output.speed, title="seconds per image of the detect candidates")
    best = table.iloc[0]
    write_table(table, snakemake.output.table, title="Choice of the shipped `skyline detect` model",
                thesis_section="4.5.5",
                notes=f"score = average over {', '.join(p.select_on)} of the mean error (eq. 4.1) per "
                      f"data set; winner: {best['method']} trained on {best['train_set']}")
    cards = {}
    for kind in ("svm", "cnn"):
        model, path, card = models[best["train_set"], kind]
        shutil.copyfile(path, snakemake.output[kind])
        raw = dcsi.decision_values(probe_image(), model)
        cards[kind] = {"file": snakemake.output[kind].split("/")[-1], "training": card,
                       "probe_raw_scores": [float(raw[r, c]) for r, c in PROBE_POINTS]}
    out = {
        "skyline_version": __version__,
        "description": "Default models of `skyline detect`: a linear SVM and the CNN of thesis 3.4.1 on "
                       "16x16 intensity patches normalized to [-1, 1], trained on the key points (343 + 343 "
                       "per image, 3.4.1) of the training splits of the default synthetic data sets named in "
                       "train_set; the training set and the method were chosen by measured accuracy on real "
                       "photos (selection).",
        "train_set": str(best["train_set"]),
        "models": cards,
        "parameters": {"method": str(best["method"]), "score_norm": p.dcsi["score_norm"], "m": p.dcsi["m"],
                       "c": p.dcsi["c"], "delta": p.dcsi["delta"], "link_weight": p.dcsi["link_weight"],
                       "boost": p.fusion["boost"], "w2": p.fusion["w2"], "canny": p.fusion["canny"],
                       "msee": p.fusion["msee"], "gr": p.fusion["gr"]},
        "selection_datasets": list(p.select_on),
        "selection": table.to_dict(orient="records"),
    }
    with atomic_path(snakemake.output.card) as tmp:
        tmp.write_text(json.dumps(out, indent=1, default=str))
    log.info("\n%s", table.to_string())
    log.info("shipped: %s trained on %s (score %.3f px)", best["method"], best["train_set"], best["score"])
