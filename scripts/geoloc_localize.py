"""Rule `geoloc_localize`: camera orientation of every photo of a data set by PSO (thesis 7.1).

For each manifest row (camera ``lat``/``lon``/``alt_m``/``fov_deg``, true
``yaw_deg``/``pitch_deg``/``roll_deg``, sensor priors ``prior_*_deg`` and ``dem_path``):
the panoramic horizon is rendered once from the DEM (7.1.3), then the swarm searches the
window around the prior for the orientation whose rendered skyline has the highest mean
score (eq. 7.1) on either the image's DCSI (``score = dcsi``, the thesis), the DCSI
contrast across the skyline (``dcsi_contrast``, ours:
:func:`skyline.geoloc.fitness.orientation_fitness`) a Gaussian band around the true skyline (``score
= oracle``: isolates the search from the classifier), or (``dcsi_reaches``, ours:
:func:`skyline.geoloc.search.pso_orientation_reaches`) the capped distance to the DCSI's skyline
against horizons marched to ``max_distance_m`` and to each shorter ``reaches.max_distance_m`` (haze
hides far ridges), the best polished on eq. 7.1; its panorama seconds cover every reach,
``reach_index`` (0 = the full reach) says which won.

Writes ``results/geoloc/{dataset}/{score}.parquet``, one row per image:
    image_id str, method str, dataset str; yaw_deg, pitch_deg, roll_deg (estimate),
    true_*_deg, prior_*_deg, yaw_err, pitch_err, roll_err (absolute, degrees), max_err,
    prior_max_err float64; pixel_error (eq. 7.3 against the manifest's gt_rows),
    render_floor_px (eq. 7.3 of the skyline rendered at the true pose), fitness,
    fitness_truth (eq. 7.1 at the estimate / at the true pose) float64; n_evaluations
    int64; reach_index int64; rows list<float32> (the PSO skyline); history_fitness, history_yaw,
    history_pitch, history_roll list<float64> (best so far after each iteration).
and ``timings`` (image_id, method, seconds (search), seconds_panorama float64;
:func:`skyline.data.io.write_timings`).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np
import pandas as pd

from skyline.experiments.geoloc import experiment_setup, localize_photo, oracle_score
from skyline.geoloc.panorama import prepared_dem
from skyline.geoloc.dem import read_dem
from skyline.errors import BadInputError
from skyline.data.io import atomic_path, read_manifest, read_rasters, split_timings, write_timings

REQUIRED = [
    "lat",
    "lon",
    "alt_m",
    "fov_deg",
    "yaw_deg",
    "pitch_deg",
    "roll_deg",
    "prior_yaw_deg",
    "prior_pitch_deg",
    "prior_roll_deg",
    "dem_path",
]

with script_logging(snakemake) as log:
    p = snakemake.params
    manifest_file = snakemake.input.manifest
    man = read_manifest(manifest_file)
    missing = [c for c in REQUIRED if c not in man.columns]
    if missing:
        raise BadInputError(manifest_file, f"geo-localization needs manifest column(s) {missing}")
    scores = read_rasters(snakemake.input.rasters) if p.score.startswith("dcsi") else None
    method, search, reach_m = experiment_setup(
        p.score, p.model, p.window_deg, p.pso, p.contrast_px, p.max_distance_m, p.reaches
    )
    dataset = snakemake.wildcards.dataset
    dems = {}

    def dem_of(spec):
        """Read, stitch (tiles separated by ';') and void-fill each DEM once."""
        if spec not in dems:
            dems[spec] = prepared_dem(read_dem(s) for s in str(spec).split(";") if s)
        return dems[spec]

    recs = []
    for k, row in enumerate(man.itertuples(index=False)):
        if scores is not None:
            if row.image_id not in scores:
                raise BadInputError(snakemake.input.rasters, f"no DCSI for image {row.image_id}")
            score = scores[row.image_id].astype(np.float64)
        else:
            score = oracle_score(row.gt_rows, row.height, p.oracle_sigma_px)
        if score.shape != (row.height, row.width):
            raise BadInputError(
                snakemake.input.get("rasters", manifest_file),
                f"score map of {row.image_id} is {score.shape}, the image "
                f"{(row.height, row.width)}",
            )
        rec = localize_photo(
            row,
            score,
            dem_of(row.dem_path),
            reach_m,
            search,
            seed=int(p.seed) * 100_003 + k,
            several=p.score == "dcsi_reaches",
            refraction=p.refraction,
            radius_m=p.radius_m,
            n_azimuths=p.n_azimuths,
            interpolation=p.interpolation,
            resample=p.resample,
        )
        recs.append(dict(image_id=row.image_id, method=method, dataset=dataset, **rec))
        log.info(
            "%s %s: errors yaw %.3f pitch %.3f roll %.3f deg, %.2f px, %.2f s (+%.2f s panorama)",
            method,
            row.image_id,
            rec["yaw_err"],
            rec["pitch_err"],
            rec["roll_err"],
            rec["pixel_error"],
            rec["seconds"],
            rec["seconds_panorama"],
        )
    if not recs:
        raise BadInputError(manifest_file, "the manifest has no images to localize")
    df = pd.DataFrame(recs)
    first = ["image_id", "method", "dataset"]
    df = df[first + [c for c in df.columns if c not in first]]
    log.info(
        "%s on %s: %d images, every angle within 1 deg: %.2f, mean pixel error %.2f",
        method,
        dataset,
        len(df),
        float(np.mean(df["max_err"] <= 1.0)),
        float(df["pixel_error"].mean()),
    )
    df, timings = split_timings(df, ("image_id", "method"))
    with atomic_path(snakemake.output.solutions) as tmp:
        df.to_parquet(tmp, index=False)
    write_timings(
        timings, snakemake.output.timings, title=f"seconds per image of the {method} search"
    )
