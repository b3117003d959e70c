"""Rule `geoloc_real`: chapter 7 on the real photos of a data set with GPS and focal
length (CH1) against the SRTM tiles of ``geoloc.real.dem_dir`` (7.2).

For each photo (:func:`skyline.experiments.geoloc.localize_real_photos`, one
:func:`skyline.experiments.geoloc.real_photo_record` per photo): the reference orientation
(truth skyline of the sky mask aligned with the DEM skyline over the whole circle, kept
when its residual is small), then the orientation from the photo alone -- its detected
skyline, the out-of-fold result of the grouped cross-validation (``rows`` of
``results/context/crossval.parquet`` for the configured method, so no photo is
localized with a detector trained on it) -- with no prior, and in the thesis's window
around the reference plus seeded sensor noise; with ``geoloc.real.dcsi`` also the thesis's
fitness, the PSO on eq. 7.1 over the photo's DCSI (``geoloc.model``, trained on the
synthetic training set, so never on these photos) in the same window.

Writes ``results/geoloc_real/{dataset}/solutions.parquet``, one row per photo: image_id,
dataset, group (camera place), lat, lon, fov_deg, alt_m, the columns of
:func:`skyline.experiments.geoloc.real_photo_record` (``ref_*``, ``reference``, ``reason``,
``full_*``, ``window_*``, ``prior_*``; ``*_rows`` list<float32>), ``truth_rows`` and
``detected_rows`` list<float32>. The wall-clock seconds (``seconds_panorama``, the
``*_seconds`` of each search) go to ``timings`` (``results/benchmarks/geoloc_real/
{dataset}.timings.parquet``, keyed by image_id, :func:`skyline.experiments.geoloc.real_timings`),
so the solutions are byte-identical from run to run.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import pandas as pd

from skyline.edgeless import dcsi
from skyline.experiments.geoloc import localize_real_photos, real_timings
from skyline.data.image import load_image, to_gray
from skyline.data.io import atomic_path, read_manifest, write_timings

with script_logging(snakemake) as log:
    p = snakemake.params
    dataset = snakemake.wildcards.dataset
    model = dcsi.load_model(snakemake.input.model)[0] if p.dcsi else None

    def score_of(row):
        """The photo's DCSI (the thesis's fitness, 7.1)."""
        return dcsi.dcsi(to_gray(load_image(row.path)), model, p.score_norm)

    df = localize_real_photos(
        read_manifest(snakemake.input.manifest),
        pd.read_parquet(snakemake.input.crossval),
        p.method,
        p.dem_dir,
        dataset=dataset,
        source=snakemake.input.manifest,
        radius_m=p.radius_m,
        missing_tiles=p.missing_tiles,
        eye_height_m=p.eye_height_m,
        refraction=p.refraction,
        min_distance_m=p.min_distance_m,
        prior_sigma_deg=p.prior_sigma_deg,
        seed=int(p.seed),
        window_deg=tuple(p.window_deg),
        reference_max_px=p.reference_max_px,
        trim=p.trim,
        distortion=bool(p.distortion),
        cap_px=p.cap_px,
        focal_range=p.focal_range or None,
        score_of=score_of if model is not None else None,
        pso=dict(p.pso),
    )
    df, timings = real_timings(df)
    write_timings(
        timings,
        snakemake.output.timings,
        title=f"Chapter 7 on the real {dataset} photos: seconds per photo (panorama, "
        "reference alignment, searches)",
    )
    with atomic_path(snakemake.output.solutions) as tmp:
        df.to_parquet(tmp, index=False)
