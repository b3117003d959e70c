"""Rule `edges_figures`: Figures 3.1 (effect of MSEE), 3.3 (training key points), 3.6
(effect of the classifier), 3.7 (nodal costs) and the Lie et al. failure examples of
4.4.1 (Figure 4.3: edge gaps; Figure 4.5: the bias to the top), each beside the
edge-less (SVM-DCSI) skyline of the same image."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pandas as pd

from skyline.edges.costs import gradient_cost
from skyline.edges.msee import canny
from skyline.data.image import load_image, to_rgb8
from skyline.data.io import read_manifest, read_paths, read_rasters, write_figure
from skyline.experiments.report import edges as report_edges

with script_logging(snakemake) as log:
    p = snakemake.params
    inp, out = snakemake.input, snakemake.output
    man = read_manifest(inp.manifest).set_index("image_id")
    train_ids = man.index[man["split"] == "train"].tolist()
    test_ids = man.index[man["split"] == "test"].tolist() or man.index.tolist()
    first_train = (train_ids or test_ids)[0]
    first_test = test_ids[0]
    msee = read_rasters(inp.msee, [first_train, first_test])

    img = load_image(man.loc[first_train, "path"])
    plain = canny(
        img,
        sigma=p.edges["baseline_sigma"],
        percent_not_edges=p.edges["baseline_percent_not_edges"],
    )
    fig = report_edges.figure_3_1(to_rgb8(img), plain, msee[first_train], first_train, p.edges["k"])
    write_figure(fig, out.fig_3_1, dpi=90, tight=True)

    kp = pd.read_parquet(inp.keypoints)
    kid = kp["image_id"].iloc[0]
    train_man = read_manifest(inp.train_manifest).set_index("image_id")
    fig = report_edges.figure_3_3(
        to_rgb8(load_image(train_man.loc[kid, "path"])), kp[kp["image_id"] == kid], kid
    )
    write_figure(fig, out.fig_3_3, dpi=90, tight=True)

    eplus = read_rasters(inp.eplus, [first_test])[first_test]
    scores = read_rasters(inp.scores, [first_test])[first_test]
    img = load_image(man.loc[first_test, "path"])
    fig = report_edges.figure_3_6(to_rgb8(img), msee[first_test], eplus, first_test, p.descriptor)
    write_figure(fig, out.fig_3_6, dpi=90, tight=True)

    gr = gradient_cost(img, w1=p.costs["w1"], sigma=p.costs["gradient_sigma"])
    write_figure(
        report_edges.figure_3_7(gr, scores, eplus, p.costs["w2"]), out.fig_3_7, dpi=90, tight=True
    )

    # Figures 4.3 / 4.5: Lie et al. failures beside the edge-less skyline
    cands = []
    for ds, man_path, lie_path, dcsi_path in zip(
        p.failure_datasets, inp.failure_manifests, inp.lie_paths, inp.dcsi_paths
    ):
        fm = read_manifest(man_path).set_index("image_id")
        lie = read_paths(lie_path).set_index("image_id")
        dc = read_paths(dcsi_path).set_index("image_id")
        for image_id in fm.index[fm["split"] == "test"]:
            if image_id not in lie.index:
                continue
            gt = np.asarray(fm.loc[image_id, "gt_rows"], dtype=float)
            rows = np.asarray(lie.loc[image_id, "rows"], dtype=float)
            above = np.nanmean(
                np.clip(gt - rows, 0, None)
            )  # Lie path above the truth (clouds, eq. 2.4)
            cands.append(
                dict(
                    ds=ds,
                    image_id=image_id,
                    path=fm.loc[image_id, "path"],
                    gt=gt,
                    lie=rows,
                    dcsi=np.asarray(dc.loc[image_id, "rows"], dtype=float)
                    if image_id in dc.index
                    else None,
                    err=float(lie.loc[image_id, "error"]),
                    above=float(above),
                )
            )
    for key, fig_out, title in (
        ("err", out.fig_4_3, "largest errors (edge gaps)"),
        ("above", out.fig_4_5, "solutions above the true horizon (bias to the top)"),
    ):
        picks = report_edges.lie_failures(cands, key, p.n_fail)
        fig = report_edges.figure_lie_failures(
            picks, [to_rgb8(load_image(c["path"])) for c in picks], title
        )
        write_figure(fig, fig_out, dpi=90, tight=True)
