"""Rule `geoloc_figures`: Figure 7.2 (the skyline rendered at the PSO solution, alone and
over the DCSI), the failure examples of 7.5 (the worst solutions over their photos) and
the PSO convergence plot (best fitness and angle error after each iteration)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from skyline import geoloc
from skyline.image import load_image, to_rgb8
from skyline.io import read_manifest, read_rasters, write_figure
from skyline.workflow import script_logging



with script_logging(snakemake) as log:
    p = snakemake.params
    sol = pd.concat([pd.read_parquet(f) for f in snakemake.input.solutions], ignore_index=True)
    mans = {ds: read_manifest(m).set_index("image_id")
            for ds, m in zip(p.datasets, snakemake.input.manifests)}
    thesis_method = f"{p.model}-dcsi"
    main = sol[sol["method"] == thesis_method]
    if main.empty:
        main = sol[sol["method"] == sol["method"].iloc[0]]
    main = main.sort_values("pixel_error", kind="stable").reset_index(drop=True)
    rasters = {}

    def dcsi_of(ds, image_id):
        if ds not in rasters:
            rasters[ds] = snakemake.input.rasters[p.datasets.index(ds)]
        return read_rasters(rasters[ds], [image_id])[image_id]

    # ---------------------------------------------------------------- Figure 7.2
    n = min(int(p.n_examples), len(main))
    picks = np.unique(np.linspace(0, len(main) - 1, n + 2)[1:-1].round().astype(int)) if len(main) > 2 \
        else np.arange(len(main))
    fig, axes = plt.subplots(len(picks), 2, figsize=(8.5, 2.6 * len(picks)), squeeze=False)
    for r, i in enumerate(picks):
        rec = main.iloc[i]
        m = mans[rec["dataset"]].loc[rec["image_id"]]
        h, w = int(m["height"]), int(m["width"])
        rows = np.asarray(rec["rows"], dtype=np.float64)
        rendered = np.ones((h, w))
        rr = np.arange(h)[:, None]
        rendered[np.isfinite(rows)[None, :] & (rr >= rows[None, :])] = 0.35
        axes[r, 0].imshow(rendered, cmap="gray", vmin=0, vmax=1)
        axes[r, 0].plot(np.arange(w), rows, color="black", lw=0.8)
        axes[r, 0].set_title(f"rendered at yaw {rec['yaw_deg']:.2f}, pitch {rec['pitch_deg']:.2f}, "
                             f"roll {rec['roll_deg']:.2f}", fontsize=7)
        axes[r, 1].imshow(dcsi_of(rec["dataset"], rec["image_id"]), cmap="gray", vmin=0, vmax=1)
        axes[r, 1].plot(np.arange(w), rows, color="red", lw=0.9, label="PSO solution")
        axes[r, 1].plot(np.arange(w), m["gt_rows"], color="lime", lw=0.6, ls="--", label="truth")
        axes[r, 1].set_title(f"{rec['image_id']}: {rec['pixel_error']:.2f} px, max angle error "
                             f"{rec['max_err']:.2f} deg", fontsize=7)
        for ax in axes[r]:
            ax.set_xticks([])
            ax.set_yticks([])
    axes[0, 1].legend(fontsize=6, loc="lower right")
    fig.suptitle("Figure 7.2: rendered skyline (left) over the DCSI (right)", fontsize=9)
    fig.tight_layout()
    write_figure(fig, snakemake.output.figure_7_2)

    # ---------------------------------------------------------------- failures (7.5)
    worst = main.iloc[::-1].head(int(p.n_failures))
    fig, axes = plt.subplots(len(worst), 2, figsize=(8.5, 2.6 * max(len(worst), 1)), squeeze=False)
    for r, (_, rec) in enumerate(worst.iterrows()):
        m = mans[rec["dataset"]].loc[rec["image_id"]]
        img = to_rgb8(load_image(m["path"]))
        w = img.shape[1]
        axes[r, 0].imshow(img)
        axes[r, 0].set_title(f"{rec['image_id']} (query)", fontsize=7)
        axes[r, 1].imshow(img)
        axes[r, 1].plot(np.arange(w), rec["rows"], color="red", lw=0.9, label="PSO solution")
        axes[r, 1].plot(np.arange(w), m["gt_rows"], color="lime", lw=0.6, ls="--", label="truth")
        axes[r, 1].set_title(f"{rec['pixel_error']:.1f} px; errors yaw {rec['yaw_err']:.2f}, pitch "
                             f"{rec['pitch_err']:.2f}, roll {rec['roll_err']:.2f} deg; fitness "
                             f"{rec['fitness']:.3f} vs {rec['fitness_truth']:.3f} at truth", fontsize=6)
        for ax in axes[r]:
            ax.set_xticks([])
            ax.set_yticks([])
    if len(worst):
        axes[0, 1].legend(fontsize=6, loc="lower right")
    fig.suptitle("Failures (7.5): worst PSO solutions over their photos", fontsize=9)
    fig.tight_layout()
    write_figure(fig, snakemake.output.failures)

    # ---------------------------------------------------------------- convergence
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for c, (method, g) in enumerate(sol.groupby("method", sort=False)):
        col = colors[c % len(colors)]
        fits = [np.asarray(f) for f in g["history_fitness"]]
        length = max(len(f) for f in fits)
        F = np.array([np.pad(f, (0, length - len(f)), mode="edge") for f in fits])
        errs = []
        for _, rec in g.iterrows():
            est = np.stack([rec["history_yaw"], rec["history_pitch"], rec["history_roll"]], axis=1)
            truth = np.array([rec["true_yaw_deg"], rec["true_pitch_deg"], rec["true_roll_deg"]])
            e = geoloc.angle_errors(est, truth).max(axis=1)
            errs.append(np.pad(e, (0, length - len(e)), mode="edge"))
        E = np.array(errs)
        it = np.arange(length)
        for f in F:
            a1.plot(it, f, color=col, lw=0.3, alpha=0.35)
        a1.plot(it, np.median(F, axis=0), color=col, lw=2, label=method)
        q1, q2, q3 = np.percentile(E, [25, 50, 75], axis=0)
        a2.fill_between(it, np.maximum(q1, 1e-3), np.maximum(q3, 1e-3), color=col, alpha=0.2)
        a2.plot(it, np.maximum(q2, 1e-3), color=col, lw=2, label=f"{method} (median, IQR)")
    a1.set_xlabel("iteration (restarted swarms one after another)")
    a1.set_ylabel("best fitness (eq. 7.1)")
    a1.legend(fontsize=7)
    a2.set_yscale("log")
    a2.axhline(0.5, color="gray", lw=0.6, ls=":")
    a2.axhline(1.0, color="gray", lw=0.6, ls="--")
    a2.set_xlabel("iteration (restarted swarms one after another)")
    a2.set_ylabel("largest angle error of the best particle (deg)")
    a2.legend(fontsize=7)
    fig.suptitle("PSO convergence on the geo-localization photos", fontsize=9)
    fig.tight_layout()
    write_figure(fig, snakemake.output.convergence)
    log.info("figures written for %d solutions", len(sol))
