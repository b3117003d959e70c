"""Rule `collection_shard`: the skyline of every photo of one collection shard
(skyline.collection.detect_photos); bad photos listed, never fatal. The seconds
per photo go to ``timings`` (source_path, seconds), not into the detections."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

from skyline.collection import detect_photos
from skyline.data.io import split_timings, write_collection, write_table, write_timings

with script_logging(snakemake) as log:
    p = snakemake.params
    threads(snakemake, 2)  # the detection runs in numpy and OpenCV: no torch
    shard = snakemake.wildcards.shard
    detections, bad = detect_photos(
        p.root, p.photos, method=p.method, shard=shard, progress=log.info
    )
    for rec in bad.itertuples(index=False):
        log.warning("cannot process %s: %s", rec.path, rec.reason)
    detections, timings = split_timings(detections, ("source_path",))
    write_collection(detections, snakemake.output.detections)
    write_timings(
        timings, snakemake.output.timings, title=f"seconds per photo of collection shard {shard}"
    )
    write_table(bad, snakemake.output.bad, title=f"Collection shard {shard}: photos not processed")
    log.info(
        "shard %s: %d photos detected, %d listed as bad, %.3f s per photo",
        shard,
        len(detections),
        len(bad),
        timings["seconds"].mean() if len(timings) else float("nan"),
    )
