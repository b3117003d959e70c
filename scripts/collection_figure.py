"""Rule `collection_figure`: confidence and error histograms of a collection and a contact
sheet of its least confident photos (skyline.collection.summary_figure)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

from pathlib import Path

from skyline.collection import least_confident, summary_figure
from skyline.data.image import load_image
from skyline.data.io import read_collection, read_table, write_figure

with script_logging(snakemake) as log:
    detections = read_collection(snakemake.input.detections)
    bad = read_table(snakemake.input.bad)
    sheet = least_confident(detections, snakemake.params.examples)
    images = {s: load_image(Path(snakemake.params.root) / s) for s in sheet["source_path"]}
    write_figure(summary_figure(detections, images, n_bad=len(bad)), snakemake.output.figure)
    log.info("summary of %d photos, %d least confident shown", len(detections), len(images))
