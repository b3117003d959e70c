"""Tables and figures of visual geo-localization (thesis chapter 7).

Tables 7.1 / 7.2 and the summary of the synthetic experiment (:func:`table_7_1`,
:func:`table_7_2`, :func:`summary_table`, per data set :func:`experiment_tables`), from the
records of :func:`skyline.experiments.geoloc.localize_photo`; the same tables on real photos
(:func:`real_tables`) from the records of :func:`skyline.experiments.geoloc.real_photo_record`;
Figure 7.2 (the skyline rendered at the PSO solution, alone and over the DCSI), the
failures of 7.5, the PSO convergence plot and the real photos' skylines
(:func:`figure_real_skylines`).
"""

from __future__ import annotations

import numpy as np

from skyline.experiments import thesis
from skyline.geoloc.camera import ANGLES, angle_errors

__all__ = [
    "table_7_1",
    "method_is_thesis",
    "table_7_2",
    "summary_table",
    "experiment_tables",
    "ablation_table",
    "REAL_SEARCHES",
    "real_tables",
    "thesis_solutions",
    "spread",
    "figure_7_2",
    "figure_7_5",
    "figure_pso_convergence",
    "real_examples",
    "figure_real_skylines",
]


# --------------------------------------------------------------------------- synthetic experiment
def method_is_thesis(method):
    """Whether a method's rows carry the thesis's values (Tables 7.1 / 7.2).

    Parameters
    ----------
    method : str
        A method name of the experiment (:func:`skyline.experiments.geoloc.experiment_setup`).

    Returns
    -------
    bool
        True for eq. 7.1 on the DCSI (``<model>-dcsi``); False for our contrast and
        reaches variants and the oracle band.
    """
    return str(method).endswith("-dcsi")


def table_7_1(solutions):
    """Table 7.1 (thesis 7.2.2): the pixel distance (eq. 7.3) between the PSO and the true
    skylines, per method.

    Parameters
    ----------
    solutions : pandas.DataFrame
        One row per image and method: ``method``, ``pixel_error`` and ``render_floor_px``
        (pixels) of :func:`skyline.experiments.geoloc.experiment_record`.

    Returns
    -------
    pandas.DataFrame
        One row per method, in order of appearance: ``method``, ``n_images``, ``mean``,
        ``std`` (population), ``median`` of ``pixel_error``, ``mean_thesis`` /
        ``std_thesis`` (:data:`skyline.experiments.thesis.TABLE_7_1` on the thesis's rows, NaN on
        ours) and the mean ``render_floor_px``.
    """
    import pandas as pd

    out = []
    for method, g in solutions.groupby("method", sort=False):
        e = g["pixel_error"].astype(float)
        ours = not method_is_thesis(method)
        out.append(
            {
                "method": method,
                "n_images": int(len(g)),
                "mean": float(e.mean()),
                "mean_thesis": np.nan if ours else thesis.TABLE_7_1["mean"],
                "std": float(e.std(ddof=0)),
                "std_thesis": np.nan if ours else thesis.TABLE_7_1["std"],
                "median": float(e.median()),
                "render_floor_px": float(g["render_floor_px"].mean()),
            }
        )
    return pd.DataFrame(out)


def table_7_2(solutions, thresholds=(0.5, 1.0)):
    """Table 7.2 (thesis 7.2.2): the absolute yaw, pitch and roll errors (degrees) per
    method, with the share of images within each threshold.

    Parameters
    ----------
    solutions : pandas.DataFrame
        One row per image and method: ``method``, ``{angle}_err``, ``prior_{angle}_deg``
        and ``true_{angle}_deg`` for each angle of :data:`skyline.geoloc.camera.ANGLES`
        (degrees, :func:`skyline.experiments.geoloc.experiment_record`).
    thresholds : sequence of float
        Angle errors (degrees) whose shares are reported.

    Returns
    -------
    pandas.DataFrame
        One row per method and angle: ``method``, ``angle``, ``thesis_angle`` (the
        thesis's label, X- / Y- / Z-angle), ``mean`` / ``std`` (population) / ``median`` of
        the error beside ``mean_thesis`` / ``std_thesis``
        (:data:`skyline.experiments.thesis.TABLE_7_2`, NaN on our methods), ``prior_mean`` (the
        prior's mean error) and ``within_<t>`` (share of images with an error of at most ``t``;
        ``0.5`` is written ``0_5``).
    """
    import pandas as pd

    out = []
    for method, g in solutions.groupby("method", sort=False):
        ours = not method_is_thesis(method)
        for name in ANGLES:
            e = g[f"{name}_err"].astype(float)
            label, m, s = thesis.TABLE_7_2[name]
            rec = {
                "method": method,
                "angle": name,
                "thesis_angle": label,
                "mean": float(e.mean()),
                "mean_thesis": np.nan if ours else m,
                "std": float(e.std(ddof=0)),
                "std_thesis": np.nan if ours else s,
                "median": float(e.median()),
                "prior_mean": float(
                    angle_errors(g[f"prior_{name}_deg"], g[f"true_{name}_deg"]).mean()
                ),
            }
            for t in thresholds:
                rec[f"within_{t:g}".replace(".", "_")] = float(np.mean(e <= t))
            out.append(rec)
    return pd.DataFrame(out)


def summary_table(solutions, thresholds=(0.5, 1.0)):
    """The summary of the geo-localization experiment (ours, beside thesis 7.2.2), per
    method.

    Parameters
    ----------
    solutions : pandas.DataFrame
        One row per image and method: ``method``, ``max_err`` / ``prior_max_err``
        (largest angle error of the estimate / of the prior, degrees), ``seconds`` (the
        search), optional ``seconds_panorama``, ``n_evaluations``, ``fitness`` and
        ``fitness_truth`` (:func:`skyline.experiments.geoloc.experiment_record`).
    thresholds : sequence of float
        Angle errors (degrees) whose shares are reported.

    Returns
    -------
    pandas.DataFrame
        One row per method: ``method``, ``n_images``, ``all_within_<t>`` (share of images
        with *every* angle within ``t``), ``prior_all_within_1``, ``seconds_search``,
        ``seconds_panorama`` (NaN without it), ``seconds_per_image``, the mean
        ``n_evaluations``, ``search_reached_truth`` (share of images where the search found
        a fitness at least that of the true orientation: failures beyond that are the
        score map's, 7.2.3) and the mean ``fitness`` / ``fitness_truth``.
    """
    import pandas as pd

    out = []
    for method, g in solutions.groupby("method", sort=False):
        rec = {"method": method, "n_images": int(len(g))}
        for t in thresholds:
            rec[f"all_within_{t:g}".replace(".", "_")] = float(np.mean(g["max_err"] <= t))
        rec.update(
            prior_all_within_1=float(np.mean(g["prior_max_err"] <= 1.0)),
            seconds_search=float(g["seconds"].mean()),
            seconds_panorama=float(g["seconds_panorama"].mean())
            if "seconds_panorama" in g
            else np.nan,
            seconds_per_image=float((g["seconds"] + g.get("seconds_panorama", 0.0)).mean()),
            n_evaluations=float(g["n_evaluations"].mean()),
            search_reached_truth=float(np.mean(g["fitness"] >= g["fitness_truth"] - 1e-9)),
            fitness=float(g["fitness"].mean()),
            fitness_truth=float(g["fitness_truth"].mean()),
        )
        out.append(rec)
    return pd.DataFrame(out)


def experiment_tables(solutions, thresholds=(0.5, 1.0)):
    """Tables 7.1, 7.2 and the summary of every data set of the experiment, stacked.

    Parameters
    ----------
    solutions : pandas.DataFrame
        The records of several data sets (column ``dataset``), as :func:`table_7_1`,
        :func:`table_7_2` and :func:`summary_table` take them.
    thresholds : sequence of float
        The angle thresholds (degrees) of Table 7.2 and the summary.

    Returns
    -------
    table_7_1, table_7_2, summary : pandas.DataFrame
        Each builder's table per data set, a first column ``dataset`` added, in order of
        appearance of the data sets.
    """
    import pandas as pd

    thresholds = tuple(thresholds)
    builders = (
        table_7_1,
        lambda g: table_7_2(g, thresholds),
        lambda g: summary_table(g, thresholds),
    )
    parts = ([], [], [])
    for ds, g in solutions.groupby("dataset", sort=False):
        for out, build in zip(parts, builders):
            t = build(g)
            t.insert(0, "dataset", ds)
            out.append(t)
    return tuple(pd.concat(t, ignore_index=True) for t in parts)


def ablation_table(records, thresholds=(0.5, 1.0)):
    """The PSO search variants against each other (thesis 7.1.2 gives one swarm; ours:
    restarts, a coarse yaw / pitch sweep), per score map and variant.

    Parameters
    ----------
    records : pandas.DataFrame
        One row per photo, score map and variant: ``method`` (the score map),
        ``variant``, ``max_err`` (largest angle error, degrees), ``reached`` (bool: the
        swarm's fitness is at least that of the true orientation), ``n_evaluations`` and
        ``seconds`` (the search).
    thresholds : sequence of float
        Angle errors (degrees) whose shares are reported.

    Returns
    -------
    pandas.DataFrame
        One row per method and variant, in order of appearance: ``method``, ``variant``,
        ``n_images``, ``all_within_<t>`` (share of photos with every angle within ``t``;
        and within 0.1 degree), ``search_reached_truth``, the mean ``n_evaluations`` and
        ``seconds_search``.
    """
    import pandas as pd

    out = []
    for (method, name), g in records.groupby(["method", "variant"], sort=False):
        r = {"method": method, "variant": name, "n_images": int(len(g))}
        for t in thresholds:
            r[f"all_within_{t:g}".replace(".", "_")] = float(np.mean(g["max_err"] <= t))
        r.update(
            all_within_0_1=float(np.mean(g["max_err"] <= 0.1)),
            search_reached_truth=float(g["reached"].mean()),
            n_evaluations=float(g["n_evaluations"].mean()),
            seconds_search=float(g["seconds"].mean()),
        )
        out.append(r)
    return pd.DataFrame(out)


# --------------------------------------------------------------------------- real photos
#: The searches of :func:`skyline.experiments.geoloc.real_photo_record`: the fitness and
#: the prior of each (the rows of the real Tables 7.1 / 7.2, one per fitness and prior).
REAL_SEARCHES = {
    "full": {"fitness": "detected skyline (eq. 7.3)", "prior": "none (full circle)"},
    "window": {"fitness": "detected skyline (eq. 7.3)", "prior": "thesis window"},
    "dcsi": {"fitness": "DCSI (eq. 7.1, PSO)", "prior": "thesis window"},
}


def real_tables(solutions, thresholds=(0.5, 1.0, 2.0), good_px=(4.0, 6.0)):
    """Tables 7.1 / 7.2 on real photos (thesis 7.2.2) and a summary.

    Table 7.1: eq. 7.3 between the rendered skyline at the found orientation and the
    photo's truth skyline, over every photo (the search needs no reference) and over
    the reference photos. Table 7.2: angle errors against the reference orientation
    (reference photos only). Summary: photos, references kept and the rejection
    reasons, the accuracy targets (median of the per-photo truth distance, the share
    within 6 px), seconds per photo.

    Parameters
    ----------
    solutions : pandas.DataFrame
        Rows of :func:`skyline.experiments.geoloc.real_photo_record` with ``dataset``,
        ``reference``, ``reason``, ``detected``, ``seconds_panorama`` and, per search of
        :data:`REAL_SEARCHES` present, ``{s}_truth_px`` (pixels), ``{s}_{angle}_err`` /
        ``{s}_max_err`` (degrees) and ``{s}_seconds``.
    thresholds : sequence of float
        Angle errors (degrees) whose shares Table 7.2 and the summary report.
    good_px : sequence of float
        Truth distances (pixels) whose shares Table 7.1 reports (``within_<t>px``).

    Returns
    -------
    table_7_1, table_7_2, summary : pandas.DataFrame
        Per data set and search (with its ``fitness`` and ``prior``): Table 7.1 for
        ``photos`` "all photos" and "reference photos" (``mean`` / ``std`` / ``median``
        beside ``mean_thesis`` / ``std_thesis`` of :data:`skyline.experiments.thesis.TABLE_7_1`);
        Table 7.2 per angle beside :data:`skyline.experiments.thesis.TABLE_7_2`; the summary with
        ``n_images``, ``n_reference``, ``median_truth_px``, ``within_6px`` and their
        targets, ``all_angles_within_<t>``, the seconds and ``rejected: <reason>``
        counts.
    """
    import pandas as pd

    t1, t2, ts = [], [], []
    searches = [s for s in REAL_SEARCHES if f"{s}_truth_px" in solutions.columns]
    for ds, g in solutions.groupby("dataset", sort=False):
        ref = g[g["reference"]]
        for search in searches:
            what = REAL_SEARCHES[search]
            for subset, h in (("all photos", g), ("reference photos", ref)):
                e = h[f"{search}_truth_px"].astype(float)
                t1.append(
                    {
                        "dataset": ds,
                        "search": search,
                        **what,
                        "photos": subset,
                        "n_images": int(e.notna().sum()),
                        "mean": float(e.mean()),
                        "mean_thesis": thesis.TABLE_7_1["mean"],
                        "std": float(e.std(ddof=0)),
                        "std_thesis": thesis.TABLE_7_1["std"],
                        "median": float(e.median()),
                        **{f"within_{t:g}px": float((e <= t).mean()) for t in good_px},
                    }
                )
            for k in ("yaw", "pitch", "roll"):
                e = ref[f"{search}_{k}_err"].astype(float)
                rec = {
                    "dataset": ds,
                    "search": search,
                    **what,
                    "angle": k,
                    "n_images": int(e.notna().sum()),
                    "thesis_angle": thesis.TABLE_7_2[k][0],
                    "mean": float(e.mean()),
                    "mean_thesis": thesis.TABLE_7_2[k][1],
                    "std": float(e.std(ddof=0)),
                    "std_thesis": thesis.TABLE_7_2[k][2],
                    "median": float(e.median()),
                }
                for t in thresholds:
                    rec[f"within_{t:g}".replace(".", "_")] = (
                        float((e <= t).mean()) if len(e) else np.nan
                    )
                t2.append(rec)
            m = ref[f"{search}_max_err"].astype(float)
            e = g[f"{search}_truth_px"].astype(float)
            rec = {
                "dataset": ds,
                "search": search,
                **what,
                "n_images": int(len(g)),
                "n_reference": int(len(ref)),
                "median_truth_px": float(e.median()),
                "median_truth_px_target": 4.0,
                "within_6px": float((e <= 6.0).mean()),
                "within_6px_target": 0.7,
            }
            for t in thresholds:
                rec[f"all_angles_within_{t:g}".replace(".", "_")] = (
                    float((m <= t).mean()) if len(m) else np.nan
                )
            rec["seconds_search"] = float(g[f"{search}_seconds"].mean())
            rec["seconds_panorama"] = float(g["seconds_panorama"].mean())
            rec["seconds_per_image"] = rec["seconds_search"] + rec["seconds_panorama"]
            rec["detected"] = int(g["detected"].sum())
            for reason, n in g.loc[~g["reference"], "reason"].value_counts().items():
                rec[f"rejected: {reason}"] = int(n)
            ts.append(rec)
    ts = pd.DataFrame(ts)
    ts = ts.fillna({c: 0 for c in ts.columns if c.startswith("rejected")})
    return pd.DataFrame(t1), pd.DataFrame(t2), ts


# --------------------------------------------------------------------------- figures
def thesis_solutions(solutions, model):
    """The solutions of the thesis's fitness, best pixel error first (the rows Figures 7.2
    and 7.5 show).

    Parameters
    ----------
    solutions : pandas.DataFrame
        Records of :func:`skyline.experiments.geoloc.experiment_record` with ``method`` and
        ``pixel_error``.
    model : str
        The DCSI's classifier (``"svm"`` / ``"cnn"``): method ``<model>-dcsi`` (eq. 7.1).

    Returns
    -------
    pandas.DataFrame
        That method's rows (else the first method present), sorted by ``pixel_error``,
        index reset.
    """
    main = solutions[solutions["method"] == f"{model}-dcsi"]
    if main.empty:
        main = solutions[solutions["method"] == solutions["method"].iloc[0]]
    return main.sort_values("pixel_error", kind="stable").reset_index(drop=True)


def spread(n_rows, n):
    """Indices of rows spread between (not at) the best and the worst of a sorted table.

    Parameters
    ----------
    n_rows : int
        Rows of the table.
    n : int
        How many to pick.

    Returns
    -------
    ndarray of int
        At most ``n`` distinct indices, ascending; all rows when there are two or fewer.
    """
    n = min(int(n), n_rows)
    return (
        np.unique(np.linspace(0, n_rows - 1, n + 2)[1:-1].round().astype(int))
        if n_rows > 2
        else np.arange(n_rows)
    )


def figure_7_2(picks, truths, scores):
    """Figure 7.2 (thesis 7.1): per solution, the skyline rendered at it (left) and over the
    photo's DCSI with the truth (right).

    Parameters
    ----------
    picks : sequence of mapping
        Solutions (``image_id``, ``rows``, ``yaw_deg``, ``pitch_deg``, ``roll_deg``,
        ``pixel_error``, ``max_err``).
    truths : sequence of mapping
        The photos' manifest rows (``height``, ``width``, ``gt_rows``), in the order of
        ``picks``.
    scores : sequence of ndarray (H, W)
        Their DCSIs, in the same order.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(picks), 2, figsize=(8.5, 2.6 * len(picks)), squeeze=False)
    for r, (rec, m, score) in enumerate(zip(picks, truths, scores)):
        h, w = int(m["height"]), int(m["width"])
        rows = np.asarray(rec["rows"], dtype=np.float64)
        rendered = np.ones((h, w))
        rr = np.arange(h)[:, None]
        rendered[np.isfinite(rows)[None, :] & (rr >= rows[None, :])] = 0.35
        axes[r, 0].imshow(rendered, cmap="gray", vmin=0, vmax=1)
        axes[r, 0].plot(np.arange(w), rows, color="black", lw=0.8)
        axes[r, 0].set_title(
            f"rendered at yaw {rec['yaw_deg']:.2f}, pitch {rec['pitch_deg']:.2f}, "
            f"roll {rec['roll_deg']:.2f}",
            fontsize=7,
        )
        axes[r, 1].imshow(score, cmap="gray", vmin=0, vmax=1)
        axes[r, 1].plot(np.arange(w), rows, color="red", lw=0.9, label="PSO solution")
        axes[r, 1].plot(np.arange(w), m["gt_rows"], color="lime", lw=0.6, ls="--", label="truth")
        axes[r, 1].set_title(
            f"{rec['image_id']}: {rec['pixel_error']:.2f} px, max angle error "
            f"{rec['max_err']:.2f} deg",
            fontsize=7,
        )
        for ax in axes[r]:
            ax.set_xticks([])
            ax.set_yticks([])
    axes[0, 1].legend(fontsize=6, loc="lower right")
    fig.suptitle("Figure 7.2: rendered skyline (left) over the DCSI (right)", fontsize=9)
    fig.tight_layout()
    return fig


def figure_7_5(worst, truths, images):
    """Figure 7.5 (thesis 7.5): the worst solutions over their photos, with their angle
    errors and the fitness found against the fitness at the truth.

    Parameters
    ----------
    worst : sequence of mapping
        Solutions (``image_id``, ``rows``, ``pixel_error``, ``yaw_err`` / ``pitch_err`` /
        ``roll_err``, ``fitness``, ``fitness_truth``).
    truths : sequence of mapping
        The photos' manifest rows (``gt_rows``), in the order of ``worst``.
    images : sequence of ndarray (H, W, 3)
        The photos, RGB.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(worst), 2, figsize=(8.5, 2.6 * max(len(worst), 1)), squeeze=False)
    for r, (rec, m, img) in enumerate(zip(worst, truths, images)):
        w = img.shape[1]
        axes[r, 0].imshow(img)
        axes[r, 0].set_title(f"{rec['image_id']} (query)", fontsize=7)
        axes[r, 1].imshow(img)
        axes[r, 1].plot(np.arange(w), rec["rows"], color="red", lw=0.9, label="PSO solution")
        axes[r, 1].plot(np.arange(w), m["gt_rows"], color="lime", lw=0.6, ls="--", label="truth")
        axes[r, 1].set_title(
            f"{rec['pixel_error']:.1f} px; errors yaw {rec['yaw_err']:.2f}, pitch "
            f"{rec['pitch_err']:.2f}, roll {rec['roll_err']:.2f} deg; fitness "
            f"{rec['fitness']:.3f} vs {rec['fitness_truth']:.3f} at truth",
            fontsize=6,
        )
        for ax in axes[r]:
            ax.set_xticks([])
            ax.set_yticks([])
    if len(worst):
        axes[0, 1].legend(fontsize=6, loc="lower right")
    fig.suptitle("Failures (7.5): worst PSO solutions over their photos", fontsize=9)
    fig.tight_layout()
    return fig


def figure_pso_convergence(solutions):
    """The PSO convergence (thesis 7.1.2) per fitness method: the best fitness (eq. 7.1)
    after each iteration of every photo (thin) and its median (thick), and the largest
    angle error of the best particle (median and interquartile range, log scale).

    Parameters
    ----------
    solutions : pandas.DataFrame
        Records of :func:`skyline.experiments.geoloc.experiment_record`: ``method``,
        ``history_fitness``, ``history_yaw`` / ``history_pitch`` / ``history_roll`` and the
        true angles.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    sol = solutions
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
            e = angle_errors(est, truth).max(axis=1)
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
    return fig


def real_examples(solutions, n):
    """The real photos the figure of chapter 7 on real photos shows: ``n`` photos spread
    from the best to the worst truth distance of the full-circle search.

    Parameters
    ----------
    solutions : pandas.DataFrame
        Rows of :func:`skyline.experiments.geoloc.real_photo_record` with ``full_truth_px``.
    n : int
        How many photos at most.

    Returns
    -------
    pandas.DataFrame
        The picked rows (photos whose search found nothing left out), best first.
    """
    ok = solutions[np.isfinite(solutions["full_truth_px"])].sort_values(
        "full_truth_px", kind="stable"
    )
    n = min(int(n), len(ok))
    picks = np.unique(np.linspace(0, len(ok) - 1, n).round().astype(int)) if n else []
    return ok.iloc[picks]


def figure_real_skylines(picks, images):
    """Chapter 7 on real photos (7.2): per photo, its truth and detected skylines and the
    DEM skyline rendered at the orientation found over the full circle.

    Parameters
    ----------
    picks : pandas.DataFrame
        Rows of :func:`real_examples` (``image_id``, ``truth_rows``, ``detected_rows``,
        ``full_rows``, ``full_truth_px``, ``full_yaw_deg``, ``reference``, ``reason``).
    images : sequence of ndarray
        The photos as RGB uint8 ``(H, W, 3)``, in the order of ``picks``.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per photo (an empty panel when ``picks`` is empty).
    """
    import matplotlib.pyplot as plt

    n = max(len(picks), 1)
    fig, axes = plt.subplots(n, 1, figsize=(6.0, 3.6 * n), squeeze=False)
    for r, ((_, rec), img) in enumerate(zip(picks.iterrows(), images)):
        h, w = img.shape[:2]
        ax = axes[r, 0]
        ax.imshow(img)
        cols = np.arange(w)
        ax.plot(cols, rec["truth_rows"], color="lime", lw=1.0, label="photo (truth)")
        ax.plot(cols, rec["detected_rows"], color="red", lw=0.8, ls="--", label="photo (detected)")
        ax.plot(cols, rec["full_rows"], color="cyan", lw=1.0, label="DEM at the found orientation")
        ax.set_xlim(0, w - 1)
        ax.set_ylim(h - 1, 0)
        ax.set_title(
            f"{rec['image_id']}: {rec['full_truth_px']:.1f} px to the truth, yaw "
            f"{rec['full_yaw_deg']:.1f} deg"
            + ("" if rec["reference"] else f" (no reference: {rec['reason']})"),
            fontsize=8,
        )
        ax.axis("off")
    if len(picks):
        axes[0, 0].legend(loc="lower left", fontsize=7)
    return fig
