"""Rule `geoloc_ablation`: is the thesis's single swarm enough, or are restarts or a
coarse yaw/pitch sweep needed (7.1.2)? Every search variant of ``geoloc.ablation``
(overrides of ``geoloc.pso``) runs on every photo, on the DCSI and on the oracle band,
from the same panorama; one row per (score, variant): share of images with every angle
within each threshold, share where the swarm reached the fitness of the true
orientation and fitness evaluations per image
(:func:`skyline.experiments.report.geoloc.ablation_table`); the seconds per image go to ``speed``.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np
import pandas as pd

from skyline.experiments.geoloc import experiment_record, gaussian_band_score
from skyline.geoloc.panorama import photo_panorama, prepared_dem
from skyline.geoloc.dem import read_dem
from skyline.experiments.report.geoloc import ablation_table
from skyline.data.io import read_manifest, read_rasters, split_timings, write_table, write_timings

with script_logging(snakemake) as log:
    p = snakemake.params
    man = read_manifest(snakemake.input.manifest)
    dcsi = read_rasters(snakemake.input.rasters)
    dems = {}

    def dem_of(spec):
        """Read, stitch (tiles separated by ';') and void-fill each DEM once."""
        if spec not in dems:
            dems[spec] = prepared_dem(read_dem(s) for s in str(spec).split(";") if s)
        return dems[spec]

    variants = {name: {**p.pso, **(over or {})} for name, over in p.ablation.items()}
    recs = []
    for k, row in enumerate(man.itertuples(index=False)):
        pano = photo_panorama(
            row,
            dem_of(row.dem_path),
            refraction=p.refraction,
            radius_m=p.radius_m,
            max_distance_m=p.max_distance_m,
            n_azimuths=p.n_azimuths,
            interpolation=p.interpolation,
            resample=p.resample,
        )
        scores = {
            f"{p.model}-dcsi": dcsi[row.image_id].astype(np.float64),
            "oracle": gaussian_band_score(
                np.asarray(row.gt_rows) - 0.5, row.height, p.oracle_sigma_px
            ),
        }
        truth = (row.yaw_deg, row.pitch_deg, row.roll_deg)
        prior = (row.prior_yaw_deg, row.prior_pitch_deg, row.prior_roll_deg)
        for method, score in scores.items():
            for name, search in variants.items():
                rec = experiment_record(
                    score,
                    pano,
                    row.fov_deg,
                    prior,
                    truth,
                    row.gt_rows,
                    seed=int(p.seed) * 100_003 + k,
                    window_deg=tuple(p.window_deg),
                    **search,
                )
                recs.append(
                    dict(
                        method=method,
                        variant=name,
                        max_err=rec["max_err"],
                        reached=rec["fitness"] >= rec["fitness_truth"] - 1e-9,
                        n_evaluations=rec["n_evaluations"],
                        seconds=rec["seconds"],
                    )
                )
    table = ablation_table(pd.DataFrame(recs), p.thresholds)
    log.info("search variants:\n%s", table.to_string())
    table, speed = split_timings(table, ("method", "variant"))
    write_timings(speed, snakemake.output.speed, title="PSO search variants, seconds per image")
    write_table(
        table,
        snakemake.output.table,
        title="PSO search variants: single swarm (thesis), restarts, coarse yaw/pitch sweep",
        thesis_section="7.1.2",
        notes="Each variant overrides geoloc.pso; all start from the same panorama "
        "and prior. search_reached_truth: the swarm's fitness is at least that "
        "of the true orientation.",
    )
