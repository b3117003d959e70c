# Photo collections (a webcam archive, a survey, GeoPose3K): every photo of a folder,
# recursively, detected with the shipped default of `skyline detect`, in shards of
# about `collection_shard` photos, one job per shard (DESIGN: a job is a shard, never a
# photo). Not part of `all`:
#   snakemake --cores N detect_collection --config collection=DIR collection_shard=K
# Shards are content-defined (skyline.collection): adding photos reruns only the shards
# they join, then the merge and the figure. Bad photos are listed, never fatal.

import functools
import os

from skyline.collection import shard_photos
from skyline.datasets.collection import find_photos, truth_file
from skyline.errors import BadInputError

COLLECTION_ENV = "../envs/skyline.yaml"


wildcard_constraints:
    shard="s[0-9a-f]{12}",


@functools.cache
def collection_shards():
    """Shard name -> photo paths (relative to the folder), listed once per run."""
    root = config.get("collection") or ""
    if not root:
        raise WorkflowError("config key 'collection' is not set: run "
                            "`snakemake detect_collection --config collection=DIR`")
    try:
        photos = find_photos(root)
    except BadInputError as exc:
        raise WorkflowError(f"config key 'collection': {exc}") from None
    if not photos:
        raise WorkflowError(f"config key 'collection': no photos in {root}")
    return shard_photos(photos, config["collection_shard"])


# Set: list the folder now, so that an absent or empty one is one clear line (the
# input functions below reuse the listing).
if config.get("collection"):
    collection_shards()


def collection_shard_inputs(wildcards):
    """The photos of a shard and their truth masks (a changed file reruns its shard)."""
    root = config["collection"]
    files = []
    for photo in collection_shards()[wildcards.shard]:
        files.append(os.path.join(root, photo))
        truth = truth_file(root, photo)
        if truth is not None:
            files.append(os.path.join(root, truth))
    return files


def collection_shard_outputs(kind):
    suffix = ".bad.parquet" if kind == "bad" else ".parquet"
    return lambda wildcards: [f"results/collection/shards/{s}{suffix}" for s in collection_shards()]


rule collection_shard:
    input:
        collection_shard_inputs,
    output:
        detections="results/collection/shards/{shard}.parquet",
        bad="results/collection/shards/{shard}.bad.parquet",
    params:
        # the member list: a photo joining or leaving the shard reruns it
        root=lambda wildcards: config["collection"],
        photos=lambda wildcards: collection_shards()[wildcards.shard],
        method=config["collection_method"],
    log:
        "results/logs/collection_shard/{shard}.log",
    benchmark:
        "results/benchmarks/collection_shard/{shard}.tsv"
    conda:
        COLLECTION_ENV
    threads: 2
    resources:
        # measured: about 0.5 GB at 519x1388 photos; photos of 10+ MP take several GB
        mem_mb=4000,
        runtime=lambda wildcards: 10 + len(collection_shards()[wildcards.shard]) // 20,
    message:
        "Detecting the skyline in the photos of collection shard {wildcards.shard}"
    script:
        "../scripts/collection_shard.py"


rule collection_merge:
    input:
        detections=collection_shard_outputs("detections"),
        bad=collection_shard_outputs("bad"),
    output:
        detections="results/collection/detections.parquet",
        bad="results/collection/bad_inputs.parquet",
    params:
        root=lambda wildcards: config["collection"],
    log:
        "results/logs/collection_merge/all.log",
    benchmark:
        "results/benchmarks/collection_merge/all.tsv"
    conda:
        COLLECTION_ENV
    resources:
        mem_mb=2000,
        runtime=10,
    message:
        "Merging the collection shards into results/collection/detections.parquet"
    script:
        "../scripts/collection_merge.py"


rule collection_figure:
    input:
        detections="results/collection/detections.parquet",
        bad="results/collection/bad_inputs.parquet",
    output:
        figure=report("results/collection/summary.png", category="Collection",
                      caption="../report/collection_summary.rst"),
    params:
        root=lambda wildcards: config["collection"],
        examples=config["collection_examples"],
    log:
        "results/logs/collection_figure/all.log",
    benchmark:
        "results/benchmarks/collection_figure/all.tsv"
    conda:
        COLLECTION_ENV
    resources:
        mem_mb=2000,
        runtime=10,
    message:
        "Drawing the collection summary (confidence, error, least confident photos)"
    script:
        "../scripts/collection_figure.py"


localrules:
    detect_collection,


rule detect_collection:
    input:
        "results/collection/detections.parquet",
        "results/collection/bad_inputs.parquet",
        "results/collection/summary.png",
