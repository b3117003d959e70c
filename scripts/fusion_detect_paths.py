"""Rule `detect_verifier_paths`: paths of the selected `skyline detect` model on one data set.

For every image of the data set's ``splits`` and every method of ``methods``, the skyline
exactly as :func:`skyline.detection.detect` finds it with the selected models and the
parameters of the selected model card (visible extent of 5.2, DP between its columns,
path statistics of eqs. 4.4 / 4.5 over it), unverified. Written in the paths contract
(``skyline.data.io.write_paths``) with the extra columns ``dataset`` and ``error`` (eq. 4.1
against the manifest's ``gt_rows``; NaN without a horizon). The rule
`detect_verifiers` trains the shipped verifiers on them.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import json

import pandas as pd

from skyline.experiments import selection
from skyline.edgeless import dcsi
from skyline.data.image import load_image
from skyline.data.io import read_manifest, write_paths

with script_logging(snakemake) as log:
    threads(snakemake)  # numpy's and OpenCV's threads (the CNN files run in OpenCV)
    p = snakemake.params
    card = json.loads(open(snakemake.input.card).read())
    par = card["parameters"]
    params = selection.card_params(par, p.partial)
    models = {k: dcsi.load_model(snakemake.input[k])[0] for k in ("svm", "cnn")}
    man = read_manifest(snakemake.input.manifest)
    man = man[man["split"].isin(list(p.splits))]
    rows = []
    for rec in man.itertuples(index=False):
        rows += selection.verifier_paths(
            load_image(rec.path),
            rec.gt_rows,
            p.methods,
            models,
            par,
            params,
            image_id=rec.image_id,
            labels={"dataset": p.dataset},
        )
    df = pd.DataFrame(rows).drop(
        columns=["confidence", "verdict", "seconds"]
    )  # timing: the benchmark file
    write_paths(df, snakemake.output.paths)
    log.info("%s: %d paths of %d images (%s)", p.dataset, len(df), len(man), ", ".join(p.methods))
