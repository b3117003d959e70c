"""Rule `verify_partial`: partial horizon line detection (thesis 5.2).

For every image of the partial set: the mDCSI (eq. 3.13) of its DCSI, the column means,
1x3 smoothing and local maxima for the start and end columns, and the DP between them
(:func:`skyline.confidence.partial.partial_path`). Writes the paths (paths contract plus ``error``,
``split``, and the evaluation of :func:`skyline.confidence.partial.evaluate_partial`: ``found``,
``overlap``, ``start_error``, ``end_error``), ``table_5_2`` (share found beside the
thesis's; end-point errors in columns; the full-width DP of the same mDCSI beside it), and
Figures 5.3 (the steps on one image) and 5.4 (examples), built by
:mod:`skyline.experiments.report.partial`.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import time

import matplotlib

matplotlib.use("Agg")
import pandas as pd

from skyline.edgeless import dcsi

from skyline.confidence import partial
from skyline.data.image import load_image, to_rgb8
from skyline.data.io import (
    iter_rasters,
    read_manifest,
    read_paths,
    read_rasters,
    split_timings,
    write_figure,
    write_paths,
    write_timings,
)
from skyline.experiments.report import partial as report_partial

with script_logging(snakemake) as log:
    p = snakemake.params
    man = read_manifest(snakemake.input.manifest).set_index("image_id")
    ext_kw = dict(window=p.window, rel_level=p.rel_level, min_contrast=p.min_contrast, snap=p.snap)
    ev_kw = dict(good_error_px=p.good_error_px, min_overlap=p.found_min_overlap)
    recs = []
    for image_id, score in iter_rasters(snakemake.input.rasters):
        if image_id not in man.index:
            raise ValueError(f"{snakemake.input.rasters}: image {image_id} is not in the manifest")
        t0 = time.perf_counter()
        s = dcsi.mdcsi(score, m=p.dcsi["m"], c=p.dcsi["c"])
        res = partial.partial_path(
            s, delta=p.dcsi["delta"], link_weight=p.dcsi["link_weight"], **ext_kw
        )
        seconds = time.perf_counter() - t0
        ev = partial.evaluate_partial(res.rows, man.loc[image_id, "gt_rows"], **ev_kw)
        recs.append(
            dict(
                image_id=image_id,
                method=f"{p.model}-mdcsi-partial",
                rows=res.rows,
                start_col=res.start_col,
                end_col=res.end_col,
                cost_mean=res.cost_mean,
                cost_std=res.cost_std,
                seconds=seconds,
                error=ev["error"],
                split=man.loc[image_id, "split"],
                found=ev["found"],
                overlap=ev["overlap"],
                start_error=ev["start_error"],
                end_error=ev["end_error"],
                gt_start_col=ev["gt_start_col"],
                gt_end_col=ev["gt_end_col"],
            )
        )
    df, timings = split_timings(pd.DataFrame(recs), ("image_id", "method"))
    write_paths(df, snakemake.output.paths)
    write_timings(
        timings, snakemake.output.timings, title="seconds per image of the partial-horizon path"
    )

    full = read_paths(snakemake.input.full_paths)
    full_ev = pd.DataFrame(
        [
            partial.evaluate_partial(r, man.loc[i, "gt_rows"], **ev_kw)
            for i, r in zip(full["image_id"], full["rows"])
        ]
    )
    table = report_partial.table_5_2(
        df,
        full_ev,
        p.found_min_overlap,
        p.good_error_px,
        p.dcsi["m"],
        p.window,
        p.rel_level,
        p.snap,
    )
    log.info(
        "partial horizons found: %d of %d; end error %.1f columns",
        table.df.loc[0, "found"],
        table.df.loc[0, "n_images"],
        table.df.loc[0, "end_error_cols_mean"],
    )
    table.write(snakemake.output.table)

    picks = report_partial.figure_picks(df, p.n_images)
    maps = read_rasters(snakemake.input.rasters, picks)
    by_id = df.set_index("image_id")
    first = picks[0] if picks else None
    write_figure(
        report_partial.figure_5_3(
            maps.get(first),
            by_id.loc[first] if picks else None,
            first,
            p.dcsi["m"],
            p.dcsi["c"],
            **ext_kw,
        ),
        snakemake.output.fig_5_3,
    )
    images = {i: to_rgb8(load_image(man.loc[i, "path"])) for i in picks}
    write_figure(
        report_partial.figure_5_4(images, maps, by_id, p.dataset, p.dcsi["m"], p.dcsi["c"]),
        snakemake.output.fig_5_4,
    )
