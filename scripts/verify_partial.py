"""Rule `verify_partial`: partial horizon line detection (thesis 5.2).

For every image of the partial set: the mDCSI (eq. 3.13) of its DCSI, the column means,
1x3 smoothing and local maxima for the start and end columns, and the DP between them
(:func:`skyline.partial.partial_path`). Writes the paths (paths contract plus ``error``,
``split``, and the evaluation of :func:`skyline.partial.evaluate_partial`: ``found``,
``overlap``, ``start_error``, ``end_error``), ``table_5_2`` (share found, thesis 35 of
40; end-point errors in columns; the full-width DP of the same mDCSI beside it), and
Figures 5.3 (the steps on one image) and 5.4 (examples).
"""

import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from skyline import dcsi, partial
from skyline.image import load_image, to_rgb8
from skyline.io import (iter_rasters, read_manifest, read_paths, split_timings, write_figure, write_paths,
                        write_table, write_timings)
from skyline.workflow import script_logging

THESIS_FOUND, THESIS_N = 35, 40  # 5.2.1: "successfully find the partial horizon in 35 of them"

with script_logging(snakemake) as log:
    p = snakemake.params
    man = read_manifest(snakemake.input.manifest).set_index("image_id")
    ext_kw = dict(window=p.window, rel_level=p.rel_level, min_contrast=p.min_contrast, snap=p.snap)
    ev_kw = dict(good_error_px=p.good_error_px, min_overlap=p.found_min_overlap)
    recs = []
    for image_id, score in iter_rasters(snakemake.input.rasters):
        if image_id not in man.index:
            raise ValueError(f"{snakemake.input.rasters}: image {image_id} is not in the manifest")
        t0 = time.perf_counter()
        s = dcsi.mdcsi(score, m=p.dcsi["m"], c=p.dcsi["c"])
        res = partial.partial_path(s, delta=p.dcsi["delta"], link_weight=p.dcsi["link_weight"], **ext_kw)
        seconds = time.perf_counter() - t0
        ev = partial.evaluate_partial(res.rows, man.loc[image_id, "gt_rows"], **ev_kw)
        recs.append(dict(image_id=image_id, method=f"{p.model}-mdcsi-partial", rows=res.rows,
                         start_col=res.start_col, end_col=res.end_col, cost_mean=res.cost_mean,
                         cost_std=res.cost_std, seconds=seconds, error=ev["error"],
                         split=man.loc[image_id, "split"], found=ev["found"], overlap=ev["overlap"],
                         start_error=ev["start_error"], end_error=ev["end_error"],
                         gt_start_col=ev["gt_start_col"], gt_end_col=ev["gt_end_col"]))
    df, timings = split_timings(pd.DataFrame(recs), ("image_id", "method"))
    write_paths(df, snakemake.output.paths)
    write_timings(timings, snakemake.output.timings, title="seconds per image of the partial-horizon path")

    full = read_paths(snakemake.input.full_paths)
    full_ev = pd.DataFrame([partial.evaluate_partial(r, man.loc[i, "gt_rows"], **ev_kw)
                            for i, r in zip(full["image_id"], full["rows"])])

    def summary(label, ev, found, thesis):
        n = len(ev)
        return {
            "approach": label,
            "n_images": n,
            "found": int(found.sum()),
            "found_thesis": THESIS_FOUND if thesis else np.nan,
            "found_pct": 100.0 * found.mean() if n else np.nan,
            "found_pct_thesis": 100.0 * THESIS_FOUND / THESIS_N if thesis else np.nan,
            "error_px_mean": float(np.nanmean(ev["error"])) if n else np.nan,
            "start_error_cols_mean": float(np.nanmean(ev["start_error"])) if n else np.nan,
            "end_error_cols_mean": float(np.nanmean(ev["end_error"])) if n else np.nan,
            "start_error_cols_median": float(np.nanmedian(ev["start_error"])) if n else np.nan,
            "end_error_cols_median": float(np.nanmedian(ev["end_error"])) if n else np.nan,
            "overlap_mean": float(np.mean(ev["overlap"])) if n else np.nan,
        }

    table = pd.DataFrame([
        summary("partial: start / end from the mDCSI column means (5.2)", df, df["found"].to_numpy(), True),
        summary("full width (source / sink at the borders)", full_ev, full_ev["found"].to_numpy(), False),
    ])
    log.info("partial horizons found: %d of %d (thesis %d of %d); end error %.1f columns",
             table.loc[0, "found"], table.loc[0, "n_images"], THESIS_FOUND, THESIS_N,
             table.loc[0, "end_error_cols_mean"])
    write_table(table, snakemake.output.table,
                title="Thesis 5.2: partial horizon line detection", thesis_section="5.2",
                notes=(f"Found: detected and true column extents overlap by IoU >= {p.found_min_overlap} "
                       f"and the eq. 4.1 error on the common columns is <= {p.good_error_px} px (the thesis "
                       "gives no rule). End-point errors in columns. mDCSI m = "
                       f"{p.dcsi['m']}; smoothing 1x{p.window}; level {p.rel_level}; snap {p.snap}."))

    # ---------------------------------------------------------------- figures
    def show(ax, im, title=""):
        ax.imshow(im, cmap="gray", vmin=0, vmax=1) if im.ndim == 2 else ax.imshow(im)
        ax.set_xticks([]), ax.set_yticks([])
        ax.set_title(title, fontsize=7)

    ranked = df.assign(width=df["gt_end_col"] - df["gt_start_col"]).sort_values(["width", "image_id"])
    ids = ranked["image_id"].tolist()
    n = min(int(p.n_images), len(ids))
    picks = [ids[i] for i in np.unique(np.linspace(0, len(ids) - 1, n).round().astype(int))] if n else []
    from skyline.io import read_rasters

    maps = read_rasters(snakemake.input.rasters, picks)
    by_id = df.set_index("image_id")

    if picks:
        image_id = picks[0]
        s = maps[image_id]
        ms = dcsi.mdcsi(s, m=p.dcsi["m"], c=p.dcsi["c"])
        prof = partial.column_profile(ms)
        sm = partial.smooth_profile(prof, p.window)
        peaks = partial.local_maxima(sm)
        st, en = partial.visible_extent(ms, **ext_kw)
        hi, lo = np.percentile(sm, 95), np.percentile(sm, 5)
        level = lo + p.rel_level * (hi - lo)
        fig, axes = plt.subplots(2, 3, figsize=(11, 5.2))
        show(axes[0, 0], s, f"(a) DCSI ({image_id})")
        show(axes[0, 1], ms, f"(b) mDCSI (m = {p.dcsi['m']})")
        axes[0, 2].plot(prof, color="k", lw=0.8)
        axes[0, 2].set_title("(c) average score per column", fontsize=7)
        axes[1, 0].plot(sm, color="k", lw=0.8)
        axes[1, 0].set_title(f"(d) smoothed (1x{p.window})", fontsize=7)
        axes[1, 1].plot(sm, color="k", lw=0.8)
        axes[1, 1].plot(peaks, sm[peaks], ".", color="0.6", ms=3, label="local maxima")
        axes[1, 1].axhline(level, color="tab:blue", ls="--", lw=0.8, label="level")
        if st >= 0:
            axes[1, 1].plot([st, en], sm[[st, en]], "o", color="red", ms=5, label="start / end")
        axes[1, 1].legend(fontsize=6)
        axes[1, 1].set_title("(e) local maxima: start / end points", fontsize=7)
        show(axes[1, 2], ms, "(f) found end points")
        for col in (st, en):
            if col >= 0:
                axes[1, 2].axvline(col, color="red", lw=2)
        gs, ge = by_id.loc[image_id, "gt_start_col"], by_id.loc[image_id, "gt_end_col"]
        for col in (gs, ge):
            if col >= 0:
                axes[1, 2].axvline(col, color="tab:green", lw=1, ls="--")
        fig.suptitle("Figure 5.3: start / end points of a partial horizon (green dashed: truth)", fontsize=9)
        fig.tight_layout()
        write_figure(fig, snakemake.output.fig_5_3)
    else:
        fig = plt.figure()
        write_figure(fig, snakemake.output.fig_5_3)

    fig, axes = plt.subplots(max(n, 1), 4, figsize=(11, 1.9 * max(n, 1) + 0.5), squeeze=False)
    for i, image_id in enumerate(picks):
        s = maps[image_id]
        ms = dcsi.mdcsi(s, m=p.dcsi["m"], c=p.dcsi["c"])
        img = to_rgb8(load_image(man.loc[image_id, "path"]))
        rec = by_id.loc[image_id]
        show(axes[i, 0], img, f"{p.dataset}/{image_id}")
        show(axes[i, 1], s, "DCSI")
        show(axes[i, 2], ms, f"mDCSI, start / end {rec['start_col']} / {rec['end_col']} "
                             f"(truth {rec['gt_start_col']} / {rec['gt_end_col']})")
        for col in (rec["start_col"], rec["end_col"]):
            if col >= 0:
                axes[i, 2].axvline(col, color="red", lw=2)
        show(axes[i, 3], img, f"partial horizon: {'found' if rec['found'] else 'missed'}, "
                              f"error {rec['error']:.2f} px")
        axes[i, 3].plot(np.arange(len(rec["rows"])), rec["rows"], color="red", lw=0.9)
    fig.suptitle("Figure 5.4: partial horizon line detection (red bars: start / end points)", fontsize=9)
    fig.tight_layout()
    write_figure(fig, snakemake.output.fig_5_4)
