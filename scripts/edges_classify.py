"""Rule `edges_classify`: every MSEE pixel classified by the edge SVM (thesis 3.2.1).

Outputs: ``eplus.parquet`` (bool rasters E_+, eq. 3.3) and ``scores.parquet`` (float32
rasters of the reversed normalized scores S of eq. 3.10 on the MSEE pixels, in [0, 1],
0 = most horizon-like; NaN elsewhere).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np

from skyline.edges.costs import normalize_scores
from skyline.edges.classifier import LinearEdgeSVM, classify_edges
from skyline.data.image import load_image
from skyline.data.io import read_manifest, read_rasters, write_rasters

with script_logging(snakemake) as log:
    with np.load(snakemake.input.model) as z:
        model = LinearEdgeSVM.from_arrays(dict(z))
    man = read_manifest(snakemake.input.manifest)
    msee = read_rasters(snakemake.input.msee)
    eplus, scores = {}, {}
    for rec in man.itertuples(index=False):
        image = load_image(rec.path)
        edges = msee[rec.image_id]
        ep, dec = classify_edges(image, edges, model, model.kind)
        eplus[rec.image_id] = ep
        scores[rec.image_id] = normalize_scores(dec, edges).astype(np.float32)
        log.info("%s: %d MSEE pixels, %d classified horizon", rec.image_id, edges.sum(), ep.sum())
    write_rasters(eplus, snakemake.output.eplus, descriptor=model.kind)
    write_rasters(scores, snakemake.output.scores, descriptor=model.kind)
