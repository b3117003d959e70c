"""Rule `segment_tables`: accuracy and pixel distance, raw and post-processed (Tables 6.1-6.3).

Per-image scores go to ``results/segment/scores.parquet`` (columns dataset, method,
image_id, postprocessing, accuracy, pixel_distance); each table has one row per (test data
set, method) with the thesis's value for the corresponding thesis row beside ours,
followed by the thesis rows we cannot reproduce (pretrained networks). The seconds per
image of each method (from the timings of rule segment_predict) go to ``speed``.
"""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))


import numpy as np
import pandas as pd

from skyline.datasets.sky_mask import read_mask
from skyline.io import atomic_path, read_manifest, read_rasters, read_table, write_table, write_timings
from skyline.segment.evaluate import score_segmentation, summarize
from skyline.segment.masks import truth_sky
from skyline.thesis import SEGMENT_THESIS_ROW, TABLE_6
from skyline.workflow import script_logging, threads

THESIS, THESIS_ROW = TABLE_6, SEGMENT_THESIS_ROW
TABLES = {"pp1": ("t62", "Table 6.2: segmentation after Post-processing I", "6.3.5"),
          "pp2": ("t63", "Table 6.3: segmentation after Post-processing II", "6.3.6"),
          "raw": ("t61", "Table 6.1: performance of the segmentation methods (no post-processing)", "6.3.3")}

with script_logging(snakemake) as log:
    threads(snakemake)
    pp = dict(snakemake.params.postprocessing)
    datasets, methods = list(snakemake.params.datasets), list(snakemake.params.methods)
    manifests = dict(zip(datasets, snakemake.input.manifests))
    rows = []
    for ds in datasets:
        man = read_manifest(manifests[ds])
        test = man[man["split"] == "test"].set_index("image_id", drop=False)
        preds = {m: read_rasters(f"results/segment/{ds}/{m}.parquet") for m in methods}
        for rec in test.itertuples(index=False):
            shape = (int(rec.height), int(rec.width))
            path = getattr(rec, "sky_mask_path", None)
            mask = read_mask(path, shape) if isinstance(path, str) and path else None
            gt = truth_sky(rec.gt_rows, rec.height, bool(rec.has_horizon), mask)
            for m in methods:
                if rec.image_id not in preds[m]:
                    raise KeyError(f"results/segment/{ds}/{m}.parquet lacks image {rec.image_id}")
                recs, _ = score_segmentation(preds[m][rec.image_id], gt, rec.gt_rows,
                                             min_ratio=pp["min_object_ratio"],
                                             hole_connectivity=pp["hole_connectivity"],
                                             object_connectivity=pp["object_connectivity"])
                for r in recs:
                    rows.append(dict(dataset=ds, method=m, image_id=rec.image_id, **r))
        log.info("%s: scored %d test images x %d methods", ds, len(test), len(methods))
    scores = pd.DataFrame(rows, columns=["dataset", "method", "image_id",
                                         "postprocessing", "accuracy", "pixel_distance"])
    with atomic_path(snakemake.output.scores) as tmp:
        scores.to_parquet(tmp, index=False)
    summary = summarize(scores)
    speed = []
    for ds in datasets:
        for m in methods:
            t = read_table(f"results/benchmarks/segment_predict/{ds}_{m}.timings.parquet")
            speed.append(dict(dataset=ds, method=m, n_images=int(len(t)),
                              seconds_per_image=float(t["seconds"].mean()) if len(t) else np.nan))
    write_timings(pd.DataFrame(speed), snakemake.output.speed,
                  title="Run time of the segmentation methods (Tables 6.1-6.3), seconds per image")

    notes = ("Ours: trained on the training split of the synthetic '{train}' set (CH1 role) and "
             "tested on the test splits of {ds}; the thesis's values (`_thesis`) are for its "
             "2895 Flickr Alps photos. FCN-8s and SegNet are scaled-down networks TRAINED FROM "
             "SCRATCH on the CPU: no pretrained VGG/FCN/SegNet weights can be downloaded here, so "
             "they are compared with the thesis's CH1-fine-tuned rows (FCN8s-Pascal-CH1, "
             "SegNet-CH1; FCN-16s/32s with the only thesis rows, Pascal-pretrained); the thesis's pretrained-only rows are listed with no value of ours. "
             "ALE-style = colour/texture/random-rectangle pixel classifier + per-column DP "
             "(after Saurer et al.), not the ALE library. Pixel distance: eq. 4.1 on the first "
             "non-sky pixel per column; mean and std over images.").format(
                 train=snakemake.params.train_dataset, ds=", ".join(datasets))
    for kind, (key, title, section) in TABLES.items():
        part = summary[summary["postprocessing"] == kind]
        out = []
        for rec in part.itertuples(index=False):
            approach = THESIS_ROW[rec.method]
            ta, tm, ts = THESIS[kind][approach]
            out.append(dict(dataset=rec.dataset, method=rec.method, thesis_approach=approach,
                            n_images=int(rec.n_images), accuracy=rec.accuracy, accuracy_thesis=ta,
                            pd_mean=rec.pd_mean, pd_mean_thesis=tm, pd_std=rec.pd_std,
                            pd_std_thesis=ts))
        for approach, (ta, tm, ts) in THESIS[kind].items():
            if approach in {THESIS_ROW[m] for m in methods}:
                continue
            out.append(dict(dataset="(thesis only)", method="-", thesis_approach=approach, n_images=0,
                            accuracy=np.nan, accuracy_thesis=ta, pd_mean=np.nan, pd_mean_thesis=tm,
                            pd_std=np.nan, pd_std_thesis=ts))
        table = pd.DataFrame(out)
        write_table(table, getattr(snakemake.output, key), title=title, thesis_section=section,
                    notes=notes)
        log.info("%s\n%s", title, table.to_string(index=False))
