"""Rule `geoloc_real_report`: Tables 7.1 and 7.2 on real photos beside the thesis's values,
a summary (references kept and why the others were rejected, the share of photos within
4 / 6 px) and a figure of rendered against photographed skylines
(:func:`skyline.experiments.report.geoloc.real_tables`,
:func:`skyline.experiments.report.geoloc.figure_real_skylines`). The seconds per photo (read from
the timings of
rule geoloc_real) go to ``speed`` (``results/benchmarks/tables/``), not into a table."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
import pandas as pd

from skyline.experiments.report import geoloc as report_geoloc
from skyline.data.image import load_image, to_rgb8
from skyline.data.io import (
    read_manifest,
    read_table,
    split_timings,
    write_figure,
    write_table,
    write_timings,
)

with script_logging(snakemake) as log:
    p = snakemake.params
    sol = pd.concat([pd.read_parquet(f) for f in snakemake.input.solutions], ignore_index=True)
    timings = pd.concat([read_table(f) for f in snakemake.input.timings], ignore_index=True)
    sol = sol.merge(timings, on=["image_id", "dataset"], how="left", validate="one_to_one")
    t1, t2, ts = report_geoloc.real_tables(sol, thresholds=tuple(float(t) for t in p.thresholds))
    ts, speed = split_timings(ts, ("dataset", "search"))
    write_timings(
        speed,
        snakemake.output.speed,
        title="Chapter 7 on real photos: seconds per photo (seconds_search: the search "
        "from the detected skyline; seconds_panorama: the DEM horizon, once per "
        "camera place)",
    )
    notes = (
        "full: no prior on the orientation (yaw over the whole circle); window: the "
        "thesis's search window around the reference plus seeded sensor noise. The "
        "photo's skyline is the out-of-fold detection of the grouped cross-validation. "
        "Reference orientations: the truth skyline of the sky mask aligned with the "
        "DEM skyline (the thesis aligned by hand, 7.2.1). The thesis ran on its own "
        "CH1 photos with a DCSI fitness; these are other photos and another fitness."
    )
    write_table(
        t1,
        snakemake.output.table_7_1,
        title="Real photos: absolute vertical distance "
        "between the photo's truth skyline and the DEM skyline at the found "
        "orientation (pixels, eq. 7.3)",
        thesis_section="7.2.2",
        notes=notes,
    )
    write_table(
        t2,
        snakemake.output.table_7_2,
        title="Real photos: orientation errors against the reference orientation (degrees)",
        thesis_section="7.2.2",
        notes="within_* = share of reference photos whose error of that angle is at "
        "most the threshold. " + notes,
    )
    write_table(
        ts,
        snakemake.output.summary,
        title="Real photos: chapter 7 summary (references kept and rejected, targets)",
        thesis_section="7.2.2",
        notes="median_truth_px / within_6px: per-photo mean |rendered - truth| "
        "over the columns where both exist, over every photo (accuracy "
        "targets: median <= 4 px, >= 70 % within 6 px). rejected: reasons "
        "read from the evidence (tiles missing in view, DEM coverage, horizon "
        "distance), a heuristic. Seconds per photo: "
        "results/benchmarks/tables/table_7_real_summary.parquet. " + notes,
    )
    log.info("summary:\n%s", ts.to_string())
    # ------------------------------------------------------------ figure
    mans = {
        ds: read_manifest(m).set_index("image_id")
        for ds, m in zip(p.datasets, snakemake.input.manifests)
    }
    picks = report_geoloc.real_examples(sol, p.n_examples)
    images = [
        to_rgb8(load_image(mans[ds].loc[i, "path"]))
        for ds, i in zip(picks["dataset"], picks["image_id"])
    ]
    fig = report_geoloc.figure_real_skylines(picks, images)
    write_figure(fig, snakemake.output.figure, tight=True)
