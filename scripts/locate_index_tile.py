"""Rule `locate_index_tile`: the horizon index shard of one 1x1 degree tile of
``locate.dem_dir`` (:func:`skyline.geoloc.index.build_tile_index`): one row per grid point,
``lat``, ``lon``, ``ground_m``, ``horizon_cdeg`` (the elevation angle per azimuth in
hundredths of a degree), the build parameters in the Parquet metadata. The same bytes
locally and on a cluster."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import numba

from skyline.geoloc.index import build_tile_index

with script_logging(snakemake) as log:
    # the march is parallel over the points: as many threads as the job was given
    numba.set_num_threads(min(threads(snakemake, 2), numba.config.NUMBA_NUM_THREADS))
    tile = snakemake.wildcards.tile
    idx = build_tile_index(
        snakemake.params.dem_dir, tile, path=snakemake.output[0], **snakemake.params.index
    )
    log.info("%s: %d positions every %g m", tile, len(idx), idx.parameters["spacing_m"])
