"""Rule `geoloc_real`: chapter 7 on the real photos of a data set with GPS and focal
length (CH1) against the SRTM tiles of ``geoloc.real.dem_dir`` (7.2).

For each photo (:func:`skyline.geoloc.localize.real_photo_record`): the reference orientation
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
:func:`skyline.geoloc.localize.real_photo_record` (``ref_*``, ``reference``, ``reason``,
``full_*``, ``window_*``, ``prior_*``; ``*_rows`` list<float32>), ``truth_rows`` and
``detected_rows`` list<float32>. The wall-clock seconds (``seconds_panorama``, the
``*_seconds`` of each search) go to ``timings`` (``results/benchmarks/geoloc_real/
{dataset}.timings.parquet``, keyed by image_id, :func:`skyline.geoloc.localize.real_timings`),
so the solutions are byte-identical from run to run.
"""

import time

import numpy as np
import pandas as pd

from skyline.edgeless import dcsi

from skyline.geoloc import search as geoloc, localize as geolocate
from skyline.geoloc.camera import fov_from_focal
from skyline.geoloc.dem import find_tiles, load_tiles
from skyline.errors import BadInputError
from skyline.data.image import load_image, to_gray
from skyline.data.io import atomic_path, read_manifest, write_timings
from skyline.workflow import script_logging

with script_logging(snakemake) as log:
    p = snakemake.params
    dataset = snakemake.wildcards.dataset
    man = read_manifest(snakemake.input.manifest)
    for col in ("lat", "lon"):
        if col not in man.columns or man[col].isna().all():
            raise BadInputError(snakemake.input.manifest, f"chapter 7 on real photos needs GPS column {col!r}")
    cv = pd.read_parquet(snakemake.input.crossval)
    cv = cv[(cv["dataset"] == dataset) & (cv["method"] == p.method)].set_index("image_id")
    sigma = np.asarray(p.prior_sigma_deg, np.float64)
    model = dcsi.load_model(snakemake.input.model)[0] if p.dcsi else None
    dems, panos, recs = {}, {}, []
    for k, row in enumerate(man.itertuples(index=False)):
        if not (np.isfinite(row.lat) and np.isfinite(row.lon)):
            log.warning("%s: no GPS position, skipped", row.image_id)
            continue
        focal = getattr(row, "focal_px", np.nan)
        fov = fov_from_focal(focal, row.width) if np.isfinite(focal) else float(row.fov_deg)
        f = 0.5 * row.width / np.tan(np.radians(fov) / 2.0)
        paths, missing = find_tiles(p.dem_dir, row.lat, row.lon, p.radius_m)
        t0 = time.perf_counter()
        key = tuple(sorted(str(x) for x in paths))
        if key not in dems:
            dems[key] = load_tiles(p.dem_dir, row.lat, row.lon, p.radius_m, missing=p.missing_tiles)
        dem = dems[key]
        n_az = geolocate.azimuth_samples(f)
        pkey = (round(float(row.lat), 7), round(float(row.lon), 7), n_az)
        if pkey not in panos:
            z = geoloc.camera_height(dem, row.lat, row.lon, p.eye_height_m)
            panos[pkey] = (z, geoloc.camera_panorama(dem, row.lat, row.lon, z, radius_m=p.radius_m,
                                                     n_azimuths=n_az, refraction=p.refraction,
                                                     min_distance_m=p.min_distance_m))
        z, pano = panos[pkey]
        t_pano = time.perf_counter() - t0
        truth = np.asarray(row.gt_rows, np.float64) - 0.5  # first ground row -> the boundary
        detected = (np.asarray(cv.loc[row.image_id, "rows"], np.float64) if row.image_id in cv.index
                    else np.full(row.width, np.nan))
        noise = np.random.default_rng([int(p.seed), k]).normal(0.0, sigma)
        score = None
        if model is not None:
            score = dcsi.dcsi(to_gray(load_image(row.path)), model, p.score_norm)
            if score.shape != (row.height, row.width):
                raise BadInputError(row.path, f"image is {score.shape}, the manifest says "
                                              f"{(row.height, row.width)}")
        rec = geolocate.real_photo_record(pano, truth, detected, row.height, row.width, fov, noise,
                                          window_deg=tuple(p.window_deg),
                                          reference_max_px=p.reference_max_px, trim=p.trim,
                                          missing_tiles=tuple(missing), lat=row.lat,
                                          lon=row.lon, radius_m=p.radius_m,
                                          distortion=bool(p.distortion), score=score,
                                          pso=dict(p.pso), seed=int(p.seed) * 100_003 + k,
                                          cap_px=p.cap_px)
        rec.update(image_id=row.image_id, dataset=dataset,
                   group=str(cv.loc[row.image_id, "group"]) if row.image_id in cv.index else "",
                   lat=float(row.lat), lon=float(row.lon), fov_deg=fov, alt_m=z,
                   seconds_panorama=t_pano, truth_rows=truth.astype(np.float32),
                   detected_rows=detected.astype(np.float32))
        recs.append(rec)
        log.info("%s: reference %.2f px (%s); full circle %.2f px to truth, errors %.2f deg; "
                 "window %.2f px, %.2f deg; DCSI window %.2f px, %.2f deg; panorama %.2f s, "
                 "searches %.2f / %.2f / %.2f s",
                 row.image_id, rec["ref_px"], rec["reason"] or "kept", rec["full_truth_px"],
                 rec["full_max_err"], rec["window_truth_px"], rec["window_max_err"],
                 rec.get("dcsi_truth_px", np.nan), rec.get("dcsi_max_err", np.nan), t_pano,
                 rec["full_seconds"], rec["window_seconds"], rec.get("dcsi_seconds", np.nan))
    if not recs:
        raise BadInputError(snakemake.input.manifest, "no photo with a GPS position to localize")
    df = pd.DataFrame(recs)
    for c in [c for c in df.columns if c.endswith("_rows")]:
        df[c] = [np.asarray(v, np.float32) for v in df[c]]
    first = ["image_id", "dataset", "group"]
    df = df[first + [c for c in df.columns if c not in first]]
    log.info("%s: %d photos, %d references; full circle: median %.2f px to truth, %.0f %% within 6 px",
             dataset, len(df), int(df["reference"].sum()), float(df["full_truth_px"].median()),
             100 * float((df["full_truth_px"] <= 6).mean()))
    df, timings = geolocate.real_timings(df)
    write_timings(timings, snakemake.output.timings,
                  title=f"Chapter 7 on the real {dataset} photos: seconds per photo (panorama, "
                        "reference alignment, searches)")
    with atomic_path(snakemake.output.solutions) as tmp:
        df.to_parquet(tmp, index=False)
