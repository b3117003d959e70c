"""Rule `edges_figures`: Figures 3.1 (effect of MSEE), 3.3 (training key points), 3.6
(effect of the classifier), 3.7 (nodal costs) and the Lie et al. failure examples of
4.4.1 (Figure 4.3: edge gaps; Figure 4.5: the bias to the top), each beside the
edge-less (SVM-DCSI) skyline of the same image."""

import matplotlib

matplotlib.use("Agg")
import cv2
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from skyline.costs import gradient_cost
from skyline.edges import canny
from skyline.image import load_image, to_rgb8
from skyline.io import read_manifest, read_paths, read_rasters, write_figure
from skyline.workflow import script_logging



def thick(mask):
    """An edge mask drawn 3 pixels thick (thin edges vanish when a figure is scaled)."""
    return cv2.dilate(np.asarray(mask, np.uint8), np.ones((3, 3), np.uint8)).astype(bool)


def thick_cost(cost):
    """A sparse cost map (NaN off the nodes) drawn 3 pixels thick, white background."""
    c = np.nan_to_num(cost, nan=np.inf)
    return np.minimum(cv2.erode(np.where(np.isfinite(c), c, 1.0).astype(np.float32), np.ones((3, 3), np.uint8)), 1.0)


def show(ax, img, title, cmap=None):
    ax.imshow(img, cmap=cmap, interpolation="nearest")
    ax.set_title(title, fontsize=9)
    ax.axis("off")


with script_logging(snakemake) as log:
    p = snakemake.params
    inp, out = snakemake.input, snakemake.output
    man = read_manifest(inp.manifest).set_index("image_id")
    train_ids = man.index[man["split"] == "train"].tolist()
    test_ids = man.index[man["split"] == "test"].tolist() or man.index.tolist()
    first_train = (train_ids or test_ids)[0]
    first_test = test_ids[0]
    msee = read_rasters(inp.msee, [first_train, first_test])

    # Figure 3.1: image, plain Canny, discarded edges, MSEE
    img = load_image(man.loc[first_train, "path"])
    plain = canny(img, sigma=p.edges["baseline_sigma"], percent_not_edges=p.edges["baseline_percent_not_edges"])
    m = msee[first_train]
    fig, axes = plt.subplots(4, 1, figsize=(8, 10))
    show(axes[0], to_rgb8(img), f"{first_train}: input image")
    show(axes[1], ~plain, f"Canny (MATLAB defaults): {plain.sum()} edge pixels", "gray")
    show(axes[2], ~(plain & ~m), f"discarded by MSEE: {(plain & ~m).sum()}", "gray")
    show(axes[3], ~m, f"MSEE (eq. 3.1, k = {p.edges['k']}): {m.sum()} "
                      f"({100 * (1 - m.sum() / max(plain.sum(), 1)):.1f} % fewer)", "gray")
    write_figure(fig, out.fig_3_1, dpi=90, tight=True)

    # Figure 3.3: positive (red) and negative (blue) key points of a training image
    kp = pd.read_parquet(inp.keypoints)
    kid = kp["image_id"].iloc[0]
    k = kp[kp["image_id"] == kid]
    train_man = read_manifest(inp.train_manifest).set_index("image_id")
    fig, ax = plt.subplots(figsize=(9, 3.6))
    show(ax, to_rgb8(load_image(train_man.loc[kid, "path"])), f"{kid}: {k['label'].sum()} positive (red), "
                                                          f"{(~k['label']).sum()} negative (blue) key points")
    ax.scatter(k.loc[k["label"], "col"], k.loc[k["label"], "row"], s=4, c="red")
    ax.scatter(k.loc[~k["label"], "col"], k.loc[~k["label"], "row"], s=4, c="blue")
    write_figure(fig, out.fig_3_3, dpi=90, tight=True)

    # Figure 3.6: image, MSEE, MSEE+ (classified)
    eplus = read_rasters(inp.eplus, [first_test])[first_test]
    scores = read_rasters(inp.scores, [first_test])[first_test]
    img = load_image(man.loc[first_test, "path"])
    m = msee[first_test]
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5))
    show(axes[0], to_rgb8(img), f"{first_test}: input image")
    show(axes[1], ~thick(m), f"MSEE: {m.sum()} edge pixels (drawn 3 px thick)", "gray")
    show(axes[2], ~thick(eplus), f"MSEE+ ({p.descriptor} classified horizon): {eplus.sum()}", "gray")
    write_figure(fig, out.fig_3_6, dpi=90, tight=True)

    # Figure 3.7: nodal costs G_r, classified scores S, S + G_r
    gr = gradient_cost(img, w1=p.costs["w1"], sigma=p.costs["gradient_sigma"])
    s_map = np.where(eplus, scores, np.nan)
    mix = np.where(eplus, p.costs["w2"] * scores + (1 - p.costs["w2"]) * gr, np.nan)
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5))
    show(axes[0], gr, "G_r (eq. 3.8), dark = low cost", "gray")
    show(axes[1], thick_cost(s_map), "classified edge scores S on MSEE+ (eq. 3.10), drawn 3 px thick", "gray")
    show(axes[2], thick_cost(mix), "S + G_r on MSEE+ (eq. 3.11)", "gray")
    write_figure(fig, out.fig_3_7, dpi=90, tight=True)

    # Figures 4.3 / 4.5: Lie et al. failures beside the edge-less skyline
    cands = []
    for ds, man_path, lie_path, dcsi_path in zip(p.failure_datasets, inp.failure_manifests,
                                                 inp.lie_paths, inp.dcsi_paths):
        fm = read_manifest(man_path).set_index("image_id")
        lie = read_paths(lie_path).set_index("image_id")
        dc = read_paths(dcsi_path).set_index("image_id")
        for image_id in fm.index[fm["split"] == "test"]:
            if image_id not in lie.index:
                continue
            gt = np.asarray(fm.loc[image_id, "gt_rows"], dtype=float)
            rows = np.asarray(lie.loc[image_id, "rows"], dtype=float)
            above = np.nanmean(np.clip(gt - rows, 0, None))   # Lie path above the truth (clouds, eq. 2.4)
            cands.append(dict(ds=ds, image_id=image_id, path=fm.loc[image_id, "path"], gt=gt, lie=rows,
                              dcsi=np.asarray(dc.loc[image_id, "rows"], dtype=float) if image_id in dc.index else None,
                              err=float(lie.loc[image_id, "error"]), above=float(above)))
    for key, fig_out, title in (("err", out.fig_4_3, "largest errors (edge gaps)"),
                                ("above", out.fig_4_5, "solutions above the true horizon (bias to the top)")):
        picks = sorted([c for c in cands if np.isfinite(c[key])], key=lambda c: -c[key])[:p.n_fail]
        n = max(len(picks), 1)
        fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 4), squeeze=False)
        for j, c in enumerate(picks):
            im = to_rgb8(load_image(c["path"]))
            x = np.arange(im.shape[1])
            for i, (rows, lab) in enumerate(((c["lie"], f"Lie et al.: {c['err']:.1f} px"),
                                             (c["dcsi"], "edge-less (SVM-DCSI)"))):
                ax = axes[i, j]
                show(ax, im, f"{c['ds']}/{c['image_id']}: {lab}")
                ax.plot(x, c["gt"], color="lime", lw=0.6)
                if rows is not None:
                    ax.plot(x, rows, color="red", lw=0.8)
        fig.suptitle(f"Lie et al. failures: {title}; green = truth, red = detected", fontsize=10)
        write_figure(fig, fig_out, dpi=90, tight=True)
    log.info("figures written")
