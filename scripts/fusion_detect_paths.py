"""Rule `detect_verifier_paths`: paths of the selected `skyline detect` model on one data set.

For every image of the data set's ``splits`` and every method of ``methods``, the skyline
exactly as :func:`skyline.detection.detect` finds it with the selected models and the
parameters of the selected model card (visible extent of 5.2, DP between its columns,
path statistics of eqs. 4.4 / 4.5 over it), unverified. Written in the paths contract
(``skyline.data.io.write_paths``) with the extra columns ``dataset`` and ``error`` (eq. 4.1
against the manifest's ``gt_rows``; NaN without a horizon). The rule
`detect_verifiers` trains the shipped verifiers on them.
"""

import json

import numpy as np
import pandas as pd

from skyline.edgeless import dcsi, fusion
from skyline.detection import DetectParams, detect, parse_method
from skyline.data.image import load_image, to_gray
from skyline.data.io import read_manifest, write_paths
from skyline.data.metrics import mean_abs_error
from skyline.workflow import script_logging, threads

with script_logging(snakemake) as log:
    import torch

    torch.set_num_threads(threads(snakemake))
    p = snakemake.params
    card = json.loads(open(snakemake.input.card).read())
    par = card["parameters"]
    params = DetectParams(score_norm=par["score_norm"], m=par["m"], c=par["c"], boost=par["boost"], w2=par["w2"],
                          delta=par["delta"], link_weight=par["link_weight"], partial=p.partial,
                          max_work_pixels=None)  # score / edges are given at the photo's size
    models = {k: dcsi.load_model(snakemake.input[k])[0] for k in ("svm", "cnn")}
    man = read_manifest(snakemake.input.manifest)
    man = man[man["split"].isin(list(p.splits))]
    rows = []
    for rec in man.itertuples(index=False):
        image = load_image(rec.path)
        gray = to_gray(image)
        scores, edges = {}, {}
        for method in p.methods:
            clf, _, fu = parse_method(method)
            if clf not in scores:
                scores[clf] = dcsi.dcsi(gray, models[clf], par["score_norm"])
            if fu in ("canny", "msee") and fu not in edges:
                edges[fu] = fusion.edge_map(gray, fu, par)
            det = detect(image, method, params, model=models[clf], score=scores[clf], edges=edges.get(fu),
                         verifier=None)
            gt = np.asarray(rec.gt_rows, dtype=np.float64) if rec.gt_rows is not None else None
            has_gt = gt is not None and gt.size and np.isfinite(gt).any()
            rows.append(dict(det.as_record(rec.image_id), dataset=p.dataset,
                             error=mean_abs_error(det.rows, gt) if has_gt else float("nan")))
    df = pd.DataFrame(rows).drop(columns=["confidence", "verdict", "seconds"])  # timing: the benchmark file
    write_paths(df, snakemake.output.paths)
    log.info("%s: %d paths of %d images (%s)", p.dataset, len(df), len(man), ", ".join(p.methods))
