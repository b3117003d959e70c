"""Rule `geoloc_tables`: Table 7.1 (eq. 7.3 pixel distance between the PSO and the true
skylines), Table 7.2 (absolute yaw / pitch / roll errors, degrees) and a summary (share of
images with every angle within each threshold), each with the thesis's values in
``_thesis`` columns where the thesis gives them (rows of the DCSI score; the oracle rows
are ours; :func:`skyline.experiments.report.geoloc.experiment_tables`). The summary's seconds per
image (from the timings of rule geoloc_localize) go to ``speed``."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import pandas as pd

from skyline.experiments.report.geoloc import experiment_tables
from skyline.data.io import read_table, split_timings, write_table, write_timings

with script_logging(snakemake) as log:
    p = snakemake.params
    sol = pd.concat([pd.read_parquet(f) for f in snakemake.input.solutions], ignore_index=True)
    timings = pd.concat([read_table(f) for f in snakemake.input.timings], ignore_index=True)
    sol = sol.merge(timings, on=["image_id", "method"], how="left", validate="one_to_one")
    t1, t2, ts = experiment_tables(sol, tuple(float(t) for t in p.thresholds))
    ts, speed = split_timings(ts, ("dataset", "method"))
    write_timings(
        speed,
        snakemake.output.speed,
        title="Geo-localization run time, seconds per image "
        "(seconds_search: projection + scoring + swarm; seconds_panorama: the horizon "
        "profile rendered once per camera position)",
    )
    notes = (
        "The thesis's values sit beside eq. 7.1 on the DCSI (<model>-dcsi). "
        "<model>-dcsi-contrast (ours) scores the DCSI on the skyline minus the DCSI "
        "contrast_px rows below it. <model>-dcsi-reaches (ours) minimizes the capped distance "
        "to the DCSI's shortest-path skyline against horizons of several reaches (haze hides "
        "far ridges, 7.2.3), the best polished on eq. 7.1 (geoloc.reaches). Oracle rows score a "
        "Gaussian band around the true "
        "skyline instead of the DCSI: they measure the search alone. render_floor_px is eq. 7.3 "
        "for the skyline "
        "rendered at the true pose (renderer and ground-truth rasterization alone)."
    )
    write_table(
        t1,
        snakemake.output.table_7_1,
        title="Absolute vertical distance between "
        "ground truth and projected solution skylines (pixels, eq. 7.3)",
        thesis_section="7.2.2",
        notes=notes,
    )
    write_table(
        t2,
        snakemake.output.table_7_2,
        title="Alignment error for orientation angles in degrees",
        thesis_section="7.2.2",
        notes="The thesis's X-, Y-, Z-angles are read as its orientation vector "
        "X = [yaw, pitch, roll] (7.1.3). within_* = share of images whose "
        "error of that angle is at most the threshold. " + notes,
    )
    write_table(
        ts,
        snakemake.output.summary,
        title="Geo-localization summary: images with every angle within a threshold",
        thesis_section="7.2.2",
        notes="Run times: results/benchmarks/tables/table_7_summary.parquet. "
        "search_reached_truth: share of images where the swarm's fitness is "
        "at least that of the true orientation (misses beyond that are the "
        "score map's, 7.2.3).",
    )
    log.info("summary:\n%s", ts.to_string())
