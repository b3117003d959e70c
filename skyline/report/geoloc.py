"""Figures of visual geo-localization (thesis chapter 7): Figure 7.2 (the skyline rendered
at the PSO solution, alone and over the DCSI), the failures of 7.5 and the PSO
convergence plot, from the solution tables of :func:`skyline.geoloc.search.localize_image`."""

from __future__ import annotations

import numpy as np

from skyline.geoloc import search as geoloc

__all__ = ["thesis_solutions", "spread", "figure_7_2", "figure_7_5", "figure_pso_convergence"]


def thesis_solutions(solutions, model):
    """The solutions of the thesis's fitness (eq. 7.1 on the ``model`` DCSI, method
    ``<model>-dcsi``; else the first method present), best pixel error first."""
    main = solutions[solutions["method"] == f"{model}-dcsi"]
    if main.empty:
        main = solutions[solutions["method"] == solutions["method"].iloc[0]]
    return main.sort_values("pixel_error", kind="stable").reset_index(drop=True)


def spread(n_rows, n):
    """Indices of ``n`` rows of ``n_rows`` spread between (not at) the best and the worst;
    all rows when there are two or fewer."""
    n = min(int(n), n_rows)
    return (np.unique(np.linspace(0, n_rows - 1, n + 2)[1:-1].round().astype(int)) if n_rows > 2
            else np.arange(n_rows))


def figure_7_2(picks, truths, scores):
    """Figure 7.2 (thesis 7.1): per solution (rows of ``picks``: ``image_id``, ``rows``,
    ``yaw_deg``, ``pitch_deg``, ``roll_deg``, ``pixel_error``, ``max_err``), the skyline
    rendered at it (left) and over the photo's DCSI with the truth (right).

    ``truths`` holds the photos' manifest rows (``height``, ``width``, ``gt_rows``) and
    ``scores`` their DCSIs, both in the order of ``picks``. Returns the figure.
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
        axes[r, 0].set_title(f"rendered at yaw {rec['yaw_deg']:.2f}, pitch {rec['pitch_deg']:.2f}, "
                             f"roll {rec['roll_deg']:.2f}", fontsize=7)
        axes[r, 1].imshow(score, cmap="gray", vmin=0, vmax=1)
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
    return fig


def figure_7_5(worst, truths, images):
    """Figure 7.5 (thesis 7.5): the worst solutions (rows of ``worst``) over their photos
    (``images``, RGB, with the manifest rows ``truths``), with their angle errors and the
    fitness found against the fitness at the truth. Returns the figure."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(worst), 2, figsize=(8.5, 2.6 * max(len(worst), 1)), squeeze=False)
    for r, (rec, m, img) in enumerate(zip(worst, truths, images)):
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
    return fig


def figure_pso_convergence(solutions):
    """The PSO convergence (thesis 7.1.2) per fitness method: the best fitness (eq. 7.1)
    after each iteration of every photo (thin) and its median (thick), and the largest
    angle error of the best particle (median and interquartile range, log scale), from
    the ``history_*`` columns of the solutions. Returns the figure."""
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
    return fig
