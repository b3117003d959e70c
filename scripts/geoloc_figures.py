"""Rule `geoloc_figures`: Figure 7.2 (the skyline rendered at the PSO solution, alone and
over the DCSI), the failure examples of 7.5 (the worst solutions over their photos) and
the PSO convergence plot (best fitness and angle error after each iteration)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
import pandas as pd

from skyline.data.image import load_image, to_rgb8
from skyline.data.io import read_manifest, read_rasters, write_figure
from skyline.experiments.report import geoloc as report_geoloc

with script_logging(snakemake) as log:
    p = snakemake.params
    sol = pd.concat([pd.read_parquet(f) for f in snakemake.input.solutions], ignore_index=True)
    mans = {
        ds: read_manifest(m).set_index("image_id")
        for ds, m in zip(p.datasets, snakemake.input.manifests)
    }
    main = report_geoloc.thesis_solutions(sol, p.model)

    def dcsi_of(ds, image_id):
        return read_rasters(snakemake.input.rasters[p.datasets.index(ds)], [image_id])[image_id]

    picks = [main.iloc[i] for i in report_geoloc.spread(len(main), p.n_examples)]
    truths = [mans[rec["dataset"]].loc[rec["image_id"]] for rec in picks]
    fig = report_geoloc.figure_7_2(
        picks, truths, [dcsi_of(rec["dataset"], rec["image_id"]) for rec in picks]
    )
    write_figure(fig, snakemake.output.figure_7_2)

    worst = [rec for _, rec in main.iloc[::-1].head(int(p.n_failures)).iterrows()]
    truths = [mans[rec["dataset"]].loc[rec["image_id"]] for rec in worst]
    fig = report_geoloc.figure_7_5(worst, truths, [to_rgb8(load_image(m["path"])) for m in truths])
    write_figure(fig, snakemake.output.failures)

    write_figure(report_geoloc.figure_pso_convergence(sol), snakemake.output.convergence)
    log.info("figures written for %d solutions", len(sol))
