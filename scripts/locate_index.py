"""Rule `locate_index`: the manifest of the horizon index (one row per tile shard: ``tile``,
``file``, ``n_points``, the tile's bounds, the build parameters and the shard's ``sha256``;
:func:`skyline.geoloc.index.write_index_manifest`), which checks that every shard was
built with the same parameters."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

from pathlib import Path

from skyline.geoloc.index import write_index_manifest

with script_logging(snakemake) as log:
    out = Path(snakemake.output[0])
    man = write_index_manifest(out.parent, list(snakemake.input))
    log.info("%d tiles, %d positions", len(man), int(man.n_points.sum()))
