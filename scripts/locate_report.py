"""Rule `locate_report`: ``table_7_position`` (the shares of photos located within 250 m,
1 km and 5 km, within 1 km among the best 10, the median error, the wrong-but-located and
unsure shares, per data set, search area and skyline source, beside Baatz et al. and
CrossLocate: :func:`skyline.experiments.report.locate.position_tables`), the error
distribution and the retrieval score landscape around one photo. The seconds per photo
go to ``speed`` (``results/benchmarks/tables/``), not into the table."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
from pathlib import Path

import numpy as np
import pandas as pd

from skyline.data.io import read_manifest, read_table, write_figure, write_table, write_timings
from skyline.experiments.report import locate as report_locate
from skyline.geoloc.camera import fov_from_focal
from skyline.geoloc.dem import degree_lengths
from skyline.geoloc.index import load_index

with script_logging(snakemake) as log:
    p = snakemake.params
    res = pd.concat([pd.read_parquet(f) for f in snakemake.input.results], ignore_index=True)
    tim = pd.concat([read_table(f) for f in snakemake.input.timings], ignore_index=True)
    res = res.merge(tim, on=["image_id", "dataset", "area", "skyline"], how="left")
    table, speed = report_locate.position_tables(res, p.areas)
    write_table(
        table,
        snakemake.output.table,
        title="Table 7.position (ours): where was it taken? CH1 photos located from the "
        "skyline alone over the SRTM3 horizon index",
        thesis_section="7 (position; beyond the thesis)",
        notes="Shares of photos whose answer lies within 250 m / 1 km / 5 km of the GPS "
        "position (top-1), within 1 km among the best 10 verified candidates, the median "
        "error (a photo without an answer counts as a miss), the share located (not "
        "unsure) but more than 1 km off, and the share unsure. Spacing, shortlist and the "
        "unsure rule were tuned on these photos: development figures. Anchors: their "
        "published share within 1 km.",
    )
    write_timings(
        speed,
        snakemake.output.speed,
        title="Table 7.position: seconds per photo (retrieval, verification, refinement)",
    )
    fig = report_locate.figure_errors(res)
    write_figure(fig, snakemake.output.errors, tight=True)

    # the landscape around one photo: the first (by name) located within 250 m from its
    # truth skyline in the first area, else the first photo
    first = res[(res.area == res.area.iloc[0]) & (res.skyline == res.skyline.iloc[0])]
    good = first[first.error_m <= 250.0].sort_values("image_id")
    pick = (good if len(good) else first.sort_values("image_id")).iloc[0]
    dataset = pick.dataset
    manifests = {Path(m).parent.name: m for m in snakemake.input.manifests}
    man = read_manifest(manifests[dataset])
    rec = man.set_index("image_id").loc[pick.image_id]
    index = load_index(Path(snakemake.input.index).parent, (rec.lat, rec.lon), 15_000.0)
    focal = float(rec.get("focal_px", np.nan))
    fov = fov_from_focal(focal, int(rec.width)) if np.isfinite(focal) else float(rec.fov_deg)
    e, n, s = report_locate.landscape(
        index, rec.gt_rows, int(rec.height), int(rec.width), fov, rec.lat, rec.lon
    )
    m_lat, m_lon = degree_lengths(rec.lat)
    answer = None
    if np.isfinite(pick.lat):
        answer = ((pick.lon - rec.lon) * m_lon, (pick.lat - rec.lat) * m_lat)
    fig = report_locate.figure_landscape(
        e,
        n,
        s,
        answer,
        title=f"{dataset} {pick.image_id} (truth skyline):\nthe retrieval residual of every "
        "indexed position within 15 km",
    )
    write_figure(fig, snakemake.output.landscape, tight=True)
    log.info("table_7_position: %d rows; landscape of %s", len(table), pick.image_id)
