"""Rule `locate_real`: the photos of a data set with GPS and focal length (CH1) located from
their skyline alone in one search area (:func:`skyline.experiments.locate.locate_photos`
over the horizon index of ``locate.dem_dir``).

The skyline is the sky mask's (``truth``: ``gt_rows``) or the detected one (``detected``:
the out-of-fold rows of ``results/context/crossval.parquet`` for ``context.method``, so no
photo is located with a detector trained on it). The area is a prior of ``radius_km``
whose centre lies up to ``offset_km`` from the GPS position (seeded by the photo's name),
or (``radius_km`` null) the whole indexed region.

Writes ``results/locate/{dataset}/{area}_{skyline}.parquet``, one row per photo: the
columns of :data:`skyline.experiments.locate.RESULT_COLUMNS` plus ``dataset``, ``area``,
``skyline``; the seconds per photo go to ``timings`` (``results/benchmarks/locate/``), so
the results are byte-identical from run to run.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

from pathlib import Path

import numpy as np
import pandas as pd

from skyline.data.io import atomic_path, read_manifest, split_timings, write_timings
from skyline.experiments.locate import locate_photos
from skyline.geoloc.index import load_index

with script_logging(snakemake) as log:
    threads(snakemake, 1)
    p = snakemake.params
    wc = snakemake.wildcards
    man = read_manifest(snakemake.input.manifest)
    man = man[np.isfinite(man["lat"]) & np.isfinite(man["lon"])].reset_index(drop=True)
    if wc.skyline == "truth":
        rows_of = dict(zip(man["image_id"], man["gt_rows"]))
    else:
        cv = pd.read_parquet(snakemake.input.crossval)
        cv = cv[(cv["dataset"] == wc.dataset) & (cv["method"] == p.method)]
        rows_of = dict(zip(cv["image_id"], cv["rows"]))
        man = man[man["image_id"].isin(rows_of)].reset_index(drop=True)
    index = load_index(Path(snakemake.input.index).parent)
    log.info("%d photos, %d indexed positions", len(man), len(index))
    df = locate_photos(
        man,
        p.dem_dir,
        rows_of,
        radius_km=p.area["radius_km"],
        max_offset_km=p.area["offset_km"],
        seed=int(p.seed),
        shortlist=int(p.shortlist),
        focal_range=p.focal_range,
        index=index,
        progress=log.info,
    )
    df.insert(1, "dataset", wc.dataset)
    df.insert(2, "area", wc.area)
    df.insert(3, "skyline", wc.skyline)
    res, timings = split_timings(df, ("image_id", "dataset", "area", "skyline"))
    with atomic_path(snakemake.output.results) as tmp:
        res.to_parquet(tmp, index=False)
    write_timings(
        timings,
        snakemake.output.timings,
        title=f"skyline locate on {wc.dataset} ({wc.area}, {wc.skyline}): seconds per photo",
    )
