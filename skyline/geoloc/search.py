"""Visual geo-localization: camera orientation from a DCSI and a DEM (thesis chapter 7).

Given a photo's dense classification score image (DCSI, :mod:`skyline.edgeless.dcsi`), its GPS
position and field of view, and a rough orientation from the device's sensors, find
the yaw, pitch and roll at which the skyline rendered from the DEM lies on the photo's
high-scoring pixels, without extracting the skyline explicitly (section 7.1):

1. the panoramic horizon profile is rendered once from the camera position
   (:func:`skyline.geoloc.panorama.camera_panorama`, :mod:`skyline.geoloc.panorama`);
2. every candidate orientation projects it into the image (eq. 7.2,
   :mod:`skyline.geoloc.projection`);
3. the candidate's fitness is the mean DCSI score along its rendered skyline (eq. 7.1,
   :func:`skyline.geoloc.fitness.skyline_fitness`);
4. a particle swarm searches a window around the prior orientation (section 7.1.2,
   :mod:`skyline.geoloc.pso`), optionally seeded by a coarse yaw/pitch sweep and restarted
   (:func:`pso_orientation`).

Ours, for the failures the thesis names (7.2.3): a capped fitness (minus the capped
distance to the DCSI's own DP skyline, a column without DEM terrain counting the cap,
as :func:`skyline.geoloc.fitness.trimmed_distance`) and :func:`pso_orientation_reaches`, which also
searches horizons marched only 20, 10 and 5 km far (haze hides far ridges, so the
photo's skyline is then a nearer one) and polishes the best on eq. 7.1.

Accuracy is measured by the mean absolute row distance between the rendered and the
true skyline (eq. 7.3, :func:`skyline.data.metrics.mean_abs_error`) and by the angle errors
(:func:`angle_errors`, Table 7.2).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from skyline.geoloc.fitness import CAP_PX, dcsi_skyline, orientation_fitness
from skyline.geoloc.orient import coarse_orientations
from skyline.geoloc.projection import skyline_rows
from skyline.geoloc.pso import PSOResult, pso_maximize, window_bounds

__all__ = ["coarse_sweep", "Localization", "pso_orientation", "pso_orientation_reaches"]


def coarse_sweep(fitness, lower, upper, step_deg, roll=None, keep=8):
    """Grid search over yaw and pitch (roll fixed) to seed the swarm (ours, beside 7.1.2).

    Parameters
    ----------
    fitness : callable
        ``fitness(orientations (P, 3)) -> (P,)`` (:func:`orientation_fitness`).
    lower, upper : array_like (3,)
        The search window (degrees).
    step_deg : float
        Grid step in yaw and pitch (degrees, > 0).
    roll : float, optional
        The roll of the grid (default the window's centre).
    keep : int
        How many grid points to return.

    Returns
    -------
    points : ndarray of float64 (keep, 3)
        The best grid points, best first.
    n_evaluations : int
        Grid points evaluated.
    """
    lower = np.asarray(lower, dtype=np.float64)
    upper = np.asarray(upper, dtype=np.float64)
    step = float(step_deg)
    if step <= 0:
        raise ValueError(f"sweep step must be positive, got {step_deg}")
    yaws = np.arange(lower[0], upper[0] + 1e-9, step)
    pitches = np.arange(lower[1], upper[1] + 1e-9, step)
    roll = 0.5 * (lower[2] + upper[2]) if roll is None else float(roll)
    gy, gp = np.meshgrid(yaws, pitches, indexing="ij")
    grid = np.stack([gy.ravel(), gp.ravel(), np.full(gy.size, roll)], axis=1)
    f = np.concatenate([fitness(chunk) for chunk in np.array_split(grid, max(1, len(grid) // 256))])
    order = np.argsort(-f, kind="stable")[: int(keep)]
    return grid[order], len(grid)


@dataclass(frozen=True)
class Localization:
    """Result of :func:`pso_orientation` for one image.

    orientation : (3,) yaw, pitch, roll in degrees; fitness : eq. 7.1 at it;
    rows : float32 (W,) its rendered skyline; pso : the swarm's :class:`PSOResult`;
    n_evaluations : fitness evaluations including the sweep; seconds : wall time of the
    search (projection + scoring + swarm, not the panorama).
    """

    orientation: np.ndarray
    fitness: float
    rows: np.ndarray
    pso: PSOResult
    n_evaluations: int
    seconds: float


def pso_orientation(
    score,
    pano,
    fov_deg,
    prior,
    window_deg=(5.0, 5.0, 5.0),
    n_particles=30,
    n_iterations=100,
    inertia=0.7298,
    cognitive=1.49618,
    social=1.49618,
    max_velocity=0.2,
    restarts=1,
    sweep_step_deg=0.0,
    sweep_keep=8,
    patience=0,
    tol=0.0,
    seed=0,
    fitness="thesis",
    contrast_px=8.0,
    cap_px=CAP_PX,
):
    """Camera orientation maximizing the DCSI fitness (thesis 7.1: eqs. 7.1, 7.2, PSO).

    Parameters
    ----------
    score : (H, W) DCSI of the photo
    pano : :class:`skyline.geoloc.panorama.Panorama` from the camera position
    fov_deg : horizontal field of view
    prior : (3,) rough yaw, pitch, roll (degrees) from the device's sensors
    window_deg : half-widths of the search window around the prior (7.1.2)
    n_particles, n_iterations, inertia, cognitive, social, max_velocity, restarts, patience, tol
        The swarm's parameters (:func:`skyline.geoloc.pso.pso_maximize`).
    sweep_step_deg : > 0 seeds each swarm with the ``sweep_keep`` best points of a
        yaw/pitch grid of that step at the prior roll (:func:`coarse_sweep`); 0 = the
        thesis's purely random swarm
    seed : int
    fitness, contrast_px, cap_px : :func:`orientation_fitness` variant (``"thesis"`` =
        eq. 7.1). With ``"capped"`` (ours) the swarms are also seeded with the
        ``sweep_keep`` best yaw basins of the window under the same capped distance
        (:func:`skyline.geoloc.orient.coarse_orientations`, an offset + slope fit per yaw:
        a capped cost is flat beyond the cap, where a random swarm has no slope to follow)

    Returns
    -------
    Localization
    """
    t0 = time.perf_counter()
    prior = np.asarray(prior, dtype=np.float64).ravel()
    lower, upper = window_bounds(prior, window_deg)
    h, w = np.shape(score)
    detected = dcsi_skyline(score) if fitness == "capped" else None
    fit = orientation_fitness(score, pano, fov_deg, fitness, contrast_px, cap_px, detected)
    init, sweep_evals = None, 0
    if sweep_step_deg and sweep_step_deg > 0:
        init, sweep_evals = coarse_sweep(
            fit, lower, upper, sweep_step_deg, roll=prior[2], keep=sweep_keep
        )
    if fitness == "capped":
        basins, _ = coarse_orientations(
            pano,
            detected,
            h,
            w,
            fov_deg,
            yaw_range=(lower[0], upper[0]),
            pitch_range=(lower[1], upper[1]),
            keep=int(sweep_keep),
            cap_px=float(cap_px),
            max_roll_deg=max(abs(lower[2]), abs(upper[2]), 1e-3),
        )
        basins = np.clip(basins, lower, upper)
        init = basins if init is None else np.concatenate([basins, init])[: int(n_particles)]
    res = pso_maximize(
        fit,
        lower,
        upper,
        n_particles=n_particles,
        n_iterations=n_iterations,
        inertia=inertia,
        cognitive=cognitive,
        social=social,
        max_velocity=max_velocity,
        restarts=restarts,
        seed=seed,
        init=init,
        patience=patience,
        tol=tol,
    )
    rows = skyline_rows(pano, res.x, h, w, fov_deg)
    return Localization(
        orientation=res.x.copy(),
        fitness=res.fitness,
        rows=rows,
        pso=res,
        n_evaluations=res.n_evaluations + sweep_evals,
        seconds=time.perf_counter() - t0,
    )


def pso_orientation_reaches(
    score, panos, fov_deg, prior, fitness="capped", cap_px=CAP_PX, polish_deg=None, **search
):
    """Ours (thesis 7.2.3's failures): :func:`pso_orientation` against several horizons of one
    camera, the best kept; optionally polished on eq. 7.1.

    The photo's skyline is the horizon only as far as the air lets one see: in haze the
    far ridges fade and the skyline the DCSI finds is a nearer ridge, which a panorama
    of the full reach (the topmost silhouette) hides under the far one -- eq. 7.1 then
    fits the far horizon to the near ridge's columns at a wrong orientation. ``panos``
    are :class:`skyline.geoloc.panorama.Panorama` of the same camera marched to different
    farthest distances (:func:`skyline.geoloc.panorama.camera_panorama` ``max_distance_m``); each is
    searched with ``fitness`` (default the capped distance to the DCSI's skyline, which scores
    every candidate horizon on the same columns, one without terrain counting the cap)
    and the highest fitness wins. ``polish_deg`` (half-widths) > 0: a second swarm on
    eq. 7.1 in that small window around the winner (the DCSI is sub-pixel where the DP
    skyline is whole pixels). ``search``: :func:`pso_orientation` keywords.

    Returns ``(Localization, index of the winning panorama)``; ``seconds`` and
    ``n_evaluations`` add up every search.

    Parameters
    ----------
    score : ndarray (H, W)
        The photo's DCSI.
    panos : sequence of skyline.geoloc.panorama.Panorama
        The same camera's horizons of different reaches, the full one first.
    fov_deg : float
        Horizontal field of view.
    prior : array_like (3,)
        Yaw, pitch, roll (degrees) of the window's centre.
    fitness : str
        The :func:`orientation_fitness` variant of the search.
    cap_px : float
        Its cap (pixels).
    polish_deg : array_like (3,), optional
        Half-widths of the polish window (degrees); None: no polish.
    **search
        :func:`pso_orientation` keywords.

    Returns
    -------
    localization : Localization
    index : int
        The winning panorama.
    """
    panos = list(panos)
    if not panos:
        raise ValueError("pso_orientation_reaches needs at least one panorama")
    runs = [
        pso_orientation(score, pano, fov_deg, prior, fitness=fitness, cap_px=cap_px, **search)
        for pano in panos
    ]
    best = int(np.argmax([r.fitness for r in runs]))
    res = runs[best]
    seconds = sum(r.seconds for r in runs)
    evals = sum(r.n_evaluations for r in runs)
    if polish_deg is not None and np.any(np.asarray(polish_deg, np.float64) > 0):
        window = np.asarray(polish_deg, np.float64)
        # the polish stays inside the original search window
        lo, hi = window_bounds(
            np.asarray(prior, np.float64), search.get("window_deg", (5.0, 5.0, 5.0))
        )
        centre = np.clip(res.orientation, lo + window, hi - window)
        kw = {k: v for k, v in search.items() if k not in ("window_deg", "sweep_step_deg")}
        pol = pso_orientation(
            score, panos[best], fov_deg, centre, window_deg=tuple(window), fitness="thesis", **kw
        )
        seconds += pol.seconds
        evals += pol.n_evaluations
        res = pol
    return Localization(
        orientation=res.orientation,
        fitness=res.fitness,
        rows=res.rows,
        pso=res.pso,
        n_evaluations=int(evals),
        seconds=float(seconds),
    ), best
