"""Rule `dcsi_maps`: DCSIs of a data set and their shortest paths (thesis 3.5).

Writes ``results/dcsi/{dataset}/{model}.parquet`` (raster contract, one DCSI per image)
and the paths of the DCSI and of the mDCSI (eq. 3.13) through the delta = 1 graph
(3.5.3): ``results/paths/{dataset}/{model}-dcsi.parquet`` and ``...-mdcsi.parquet`` (paths
contract plus ``error``: mean absolute error against the manifest's truth, eq. 4.1, and
``split``); the seconds per image and path go to ``timings`` (image_id, method, seconds).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import time

import numpy as np
import pandas as pd
from tqdm import tqdm

from skyline.edgeless import dcsi
from skyline.dp import shortest_path
from skyline.data.image import load_image, to_gray
from skyline.data.io import read_manifest, split_timings, write_paths, write_rasters, write_timings
from skyline.data.metrics import mean_abs_error

with script_logging(snakemake) as log:
    threads(snakemake)  # numpy's and OpenCV's threads (a CNN file runs in OpenCV)
    p = snakemake.params
    model, _ = dcsi.load_model(snakemake.input.model)
    manifest = read_manifest(snakemake.input.manifest)
    recs = {"dcsi": [], "mdcsi": []}

    def maps():
        """Yield (image_id, DCSI) one at a time (rasters are encoded as they come, so
        memory stays constant), recording both paths on the way."""
        for rec in tqdm(
            manifest.itertuples(index=False), total=len(manifest), desc=f"DCSI {p.model}"
        ):
            gray = to_gray(load_image(rec.path))
            t0 = time.perf_counter()
            score = dcsi.dcsi(gray, model, p.dcsi["score_norm"])
            t_map = time.perf_counter() - t0
            for kind in ("dcsi", "mdcsi"):
                t1 = time.perf_counter()
                s = score if kind == "dcsi" else dcsi.mdcsi(score, m=p.dcsi["m"], c=p.dcsi["c"])
                res = shortest_path(
                    dcsi.score_to_cost(s), delta=p.dcsi["delta"], link_weight=p.dcsi["link_weight"]
                )
                recs[kind].append(
                    dict(
                        image_id=rec.image_id,
                        method=f"{p.model}-{kind}",
                        rows=res.rows,
                        start_col=res.start_col,
                        end_col=res.end_col,
                        cost_mean=res.cost_mean,
                        cost_std=res.cost_std,
                        seconds=t_map + time.perf_counter() - t1,
                        error=mean_abs_error(res.rows, rec.gt_rows),
                        split=rec.split,
                    )
                )
            yield rec.image_id, score.astype(np.float32)

    write_rasters(maps(), snakemake.output.rasters, model=p.model, score_norm=p.dcsi["score_norm"])
    timings = []
    for kind in ("dcsi", "mdcsi"):
        df, t = split_timings(pd.DataFrame(recs[kind]), ("image_id", "method"))
        write_paths(df, snakemake.output[kind])
        timings.append(t)
        test = df[df["split"] == "test"]["error"]
        log.info(
            "%s-%s on %s: mean error %.3f px over %d test images",
            p.model,
            kind,
            p.dataset,
            test.mean(),
            test.notna().sum(),
        )
    write_timings(
        pd.concat(timings, ignore_index=True),
        snakemake.output.timings,
        title=f"seconds per image of the {p.model} DCSI paths",
    )
