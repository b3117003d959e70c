# Photo collections (a webcam archive, a survey, GeoPose3K): every photo of a folder,
# recursively, detected with the shipped default of `skyline detect`, in shards of
# about `collection_shard` photos, one job per shard (CONTRIBUTING.md, "Workflow conventions": a job is a shard, never a
# photo). Not part of `all`:
#   snakemake --cores N detect_collection --config collection=DIR collection_shard=K
# Shards are content-defined (skyline.collection): adding photos reruns only the shards
# they join, then the merge and the figure. Bad photos are listed, never fatal.

from skyline.collection import plan_collection, shard_files
from skyline.errors import SkylineError

COLLECTION_ENV = "../envs/skyline.yaml"
COLLECTION_ROOT = config.get("collection") or ""

# Listed once when the workflow is parsed (an absent or empty folder is one clear line);
# without the key, asking for detect_collection says which key to set.
COLLECTION_SHARDS = {}
if COLLECTION_ROOT:
    try:
        COLLECTION_SHARDS = plan_collection(COLLECTION_ROOT, config["collection_shard"])
    except SkylineError as _exc:
        raise WorkflowError(f"config key 'collection': {_exc}") from None


wildcard_constraints:
    shard="s[0-9a-f]{12}",


# The merge and the figure take seconds: on a cluster they run beside the scheduler
# instead of waiting in the queue.
localrules:
    collection_merge,
    collection_figure,
    detect_collection,


rule collection_shard:
    input:
        lambda wildcards: shard_files(COLLECTION_ROOT, COLLECTION_SHARDS[wildcards.shard]),
    output:
        detections="results/collection/shards/{shard}.parquet",
        bad="results/collection/shards/{shard}.bad.parquet",
        timings="results/benchmarks/collection_shard/{shard}.timings.parquet",
    params:
        # the member list: a photo joining or leaving the shard reruns it
        root=COLLECTION_ROOT,
        photos=lambda wildcards: COLLECTION_SHARDS[wildcards.shard],
        method=config["collection_method"],
    log:
        "results/logs/collection_shard/{shard}.log",
    benchmark:
        "results/benchmarks/collection_shard/{shard}.tsv"
    conda:
        COLLECTION_ENV
    threads: 2
    resources:
        # measured: 0.5 GB with small photos, about 2.1 GB with a 5000x5000 photo
        mem_mb=4000,
        runtime=lambda wildcards: 10 + len(COLLECTION_SHARDS[wildcards.shard]) // 20,
    message:
        "Detecting the skyline in the photos of collection shard {wildcards.shard}"
    script:
        "../scripts/collection_shard.py"


rule collection_merge:
    input:
        detections=lambda wildcards: [f"results/collection/shards/{s}.parquet"
                                      for s in COLLECTION_SHARDS or plan_collection(COLLECTION_ROOT, 1)],
        bad=lambda wildcards: [f"results/collection/shards/{s}.bad.parquet" for s in COLLECTION_SHARDS],
    output:
        detections="results/collection/detections.parquet",
        bad="results/collection/bad_inputs.parquet",
    params:
        root=COLLECTION_ROOT,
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
        root=COLLECTION_ROOT,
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


rule detect_collection:
    input:
        "results/collection/detections.parquet",
        "results/collection/bad_inputs.parquet",
        "results/collection/summary.png",
