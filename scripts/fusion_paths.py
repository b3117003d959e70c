"""Rule `fusion_paths`: shortest paths through the fused nodal costs of thesis 4.5.5.

For every image of a data set: the DCSI of the classifier (exact, recomputed from the
model), Canny edges (eq. 4.2), MSEE edges (eq. 4.3) and the gradient cost G_r (eq. 3.11),
then the delta = 1 DP of 3.5.3. Writes one paths file per fusion,
``results/paths/{dataset}/{model}-dcsi+{canny,msee,gr}.parquet`` (paths contract plus
``error`` (eq. 4.1) and ``split``); the seconds per image and fusion go to ``timings``.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import time

import pandas as pd
from tqdm import tqdm

from skyline.edgeless import dcsi, fusion
from skyline.dp import shortest_path
from skyline.data.image import load_image, to_gray
from skyline.data.io import read_manifest, split_timings, write_paths, write_timings
from skyline.data.metrics import mean_abs_error

with script_logging(snakemake) as log:
    threads(snakemake)  # numpy's and OpenCV's threads (a CNN file runs in OpenCV)
    p = snakemake.params
    model, _ = dcsi.load_model(snakemake.input.model)
    manifest = read_manifest(snakemake.input.manifest)
    kinds = list(p.kinds)
    recs = {k: [] for k in kinds}
    for rec in tqdm(
        manifest.itertuples(index=False), total=len(manifest), desc=f"fusion {p.dataset}"
    ):
        gray = to_gray(load_image(rec.path))
        t0 = time.perf_counter()
        score = dcsi.dcsi(gray, model, p.dcsi["score_norm"])
        if p.fusion["map"] == "mdcsi":
            score = dcsi.mdcsi(score, m=p.dcsi["m"], c=p.dcsi["c"])
        t_map = time.perf_counter() - t0
        for kind in kinds:
            t1 = time.perf_counter()
            if kind == "gr":
                cost = fusion.gradient_fused_cost(
                    score, fusion.gr_map(gray, p.fusion), p.fusion["w2"]
                )
            else:
                cost = fusion.boosted_cost(
                    score, fusion.edge_map(gray, kind, p.fusion), p.fusion["boost"]
                )
            res = shortest_path(cost, delta=p.dcsi["delta"], link_weight=p.dcsi["link_weight"])
            recs[kind].append(
                dict(
                    image_id=rec.image_id,
                    method=f"{p.model}-dcsi+{kind}",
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
    timings = []
    for kind in kinds:
        df, t = split_timings(pd.DataFrame(recs[kind]), ("image_id", "method"))
        write_paths(df, snakemake.output[kind])
        timings.append(t)
        test = df[df["split"] == "test"]["error"]
        log.info(
            "%s-dcsi+%s on %s: mean error %.3f px over %d test images",
            p.model,
            kind,
            p.dataset,
            test.mean(),
            test.notna().sum(),
        )
    write_timings(
        pd.concat(timings, ignore_index=True),
        snakemake.output.timings,
        title=f"seconds per image of the {p.model} fusion paths",
    )
