"""Particle swarm optimization (thesis section 7.1.2), our own numpy implementation.

The thesis searches the camera orientation with PSO: random candidate solutions within a
search window around the rough orientation from the device's sensors, which then move
toward the best solutions found so far under the fitness of eq. 7.1. It does not give
the swarm's constants; the defaults here are the standard constriction values of Clerc &
Kennedy (2002) -- inertia 0.7298, acceleration constants 1.49618 -- which the config
(``geoloc.pso``) exposes.

The swarm (global-best topology) for a fitness ``F`` to maximize over a box
``[lower, upper]``::

    v <- w v + c1 r1 (p_best - x) + c2 r2 (g_best - x)      (r1, r2 ~ U(0, 1) per dim)
    v <- clip(v, -v_max, v_max),  v_max = max_velocity * (upper - lower)
    x <- clip(x + v, lower, upper)   (the velocity component that hit a wall is zeroed)

The fitness is evaluated for the whole swarm at once: ``fitness((P, D) array) -> (P,)``.
Everything is seeded; the same seed gives the same run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["PSOResult", "pso_maximize", "window_bounds"]


@dataclass(frozen=True)
class PSOResult:
    """Outcome of :func:`pso_maximize`.

    x : (D,) best position found; fitness : its fitness;
    history_fitness : (n_iter + 1,) best fitness after initialization and each iteration
        (concatenated over restarts, each restart keeping the overall best so far);
    history_x : (n_iter + 1, D) the corresponding best positions;
    n_evaluations : fitness evaluations (particles x iterations, all restarts);
    restart_fitness : best fitness of each restart; seconds : wall time.
    """

    x: np.ndarray
    fitness: float
    history_fitness: np.ndarray
    history_x: np.ndarray
    n_evaluations: int
    restart_fitness: tuple = field(default=())
    seconds: float = 0.0


def window_bounds(center, half_width):
    """The search window ``center +- half_width`` (thesis 7.1.2).

    Parameters
    ----------
    center : array_like (3,)
        The prior yaw, pitch, roll (degrees).
    half_width : float or array_like (3,)
        Non-negative half-widths (degrees).

    Returns
    -------
    lower, upper : ndarray of float64 (3,)

    Raises
    ------
    ValueError
        When a half-width is negative.
    """
    c = np.asarray(center, dtype=np.float64)
    h = np.broadcast_to(np.asarray(half_width, dtype=np.float64), c.shape)
    if np.any(h < 0):
        raise ValueError(f"half_width must be non-negative, got {half_width}")
    return c - h, c + h


def _run(
    fitness,
    lower,
    upper,
    n_particles,
    n_iterations,
    inertia,
    cognitive,
    social,
    max_velocity,
    rng,
    init,
    patience,
    tol,
):
    span = upper - lower
    d = lower.size
    x = lower + rng.random((n_particles, d)) * span
    if init is not None:
        init = np.clip(np.atleast_2d(np.asarray(init, dtype=np.float64)), lower, upper)
        k = min(len(init), n_particles)
        x[:k] = init[:k]
    vmax = max_velocity * span
    v = (rng.random((n_particles, d)) * 2.0 - 1.0) * vmax
    f = np.asarray(fitness(x), dtype=np.float64)
    f = np.where(np.isfinite(f), f, -np.inf)
    evals = n_particles
    pbest, pbest_f = x.copy(), f.copy()
    g = int(np.argmax(f))
    gbest, gbest_f = x[g].copy(), f[g]
    hist_f, hist_x = [gbest_f], [gbest.copy()]
    stall = 0
    for _ in range(int(n_iterations)):
        r1 = rng.random((n_particles, d))
        r2 = rng.random((n_particles, d))
        v = inertia * v + cognitive * r1 * (pbest - x) + social * r2 * (gbest - x)
        v = np.clip(v, -vmax, vmax)
        x = x + v
        hit = (x < lower) | (x > upper)
        x = np.clip(x, lower, upper)
        v = np.where(hit, 0.0, v)
        f = np.asarray(fitness(x), dtype=np.float64)
        f = np.where(np.isfinite(f), f, -np.inf)
        evals += n_particles
        better = f > pbest_f
        pbest[better] = x[better]
        pbest_f[better] = f[better]
        g = int(np.argmax(pbest_f))
        improved = pbest_f[g] - gbest_f
        if pbest_f[g] > gbest_f:
            gbest, gbest_f = pbest[g].copy(), pbest_f[g]
        hist_f.append(gbest_f)
        hist_x.append(gbest.copy())
        stall = stall + 1 if improved <= tol else 0
        if patience and stall >= patience:
            break
    return gbest, gbest_f, np.array(hist_f), np.array(hist_x), evals


def pso_maximize(
    fitness,
    lower,
    upper,
    n_particles=30,
    n_iterations=100,
    inertia=0.7298,
    cognitive=1.49618,
    social=1.49618,
    max_velocity=0.2,
    restarts=1,
    seed=0,
    init=None,
    patience=0,
    tol=0.0,
):
    """Maximize ``fitness`` over the box ``[lower, upper]`` with a particle swarm.

    Parameters
    ----------
    fitness : callable ``(P, D) -> (P,)``; non-finite values count as ``-inf``
    lower, upper : (D,) bounds of the search window
    n_particles, n_iterations : swarm size and iterations per run
    inertia, cognitive, social : ``w``, ``c1``, ``c2`` of the velocity update
    max_velocity : velocity limit as a fraction of the window's width per dimension
    restarts : independent runs (fresh random swarms, derived seeds); the best is kept
    seed : int seed of all random draws
    init : optional ``(k, D)`` positions that replace the first ``k`` random particles
        of every run (e.g. the best cells of a coarse sweep)
    patience, tol : stop a run after ``patience`` iterations without an improvement
        above ``tol`` (0 = run all iterations)

    Returns
    -------
    PSOResult
    """
    t0 = time.perf_counter()
    lower = np.asarray(lower, dtype=np.float64).ravel()
    upper = np.asarray(upper, dtype=np.float64).ravel()
    if lower.shape != upper.shape or np.any(upper < lower):
        raise ValueError(f"bounds must satisfy lower <= upper, got {lower}, {upper}")
    if int(n_particles) < 1 or int(restarts) < 1 or int(n_iterations) < 0:
        raise ValueError("n_particles and restarts must be >= 1, n_iterations >= 0")
    seeds = np.random.SeedSequence(int(seed)).spawn(int(restarts))
    best = None
    hist_f, hist_x, run_best = [], [], []
    evals = 0
    for s in seeds:
        rng = np.random.default_rng(s)
        x, fx, hf, hx, ev = _run(
            fitness,
            lower,
            upper,
            int(n_particles),
            int(n_iterations),
            float(inertia),
            float(cognitive),
            float(social),
            float(max_velocity),
            rng,
            init,
            int(patience),
            float(tol),
        )
        evals += ev
        run_best.append(float(fx))
        if best is not None:  # the history carries the overall best so far
            keep = hf < best[1]
            hf = np.where(keep, best[1], hf)
            hx = np.where(keep[:, None], best[0], hx)
        hist_f.append(hf)
        hist_x.append(hx)
        if best is None or fx > best[1]:
            best = (x, fx)
    return PSOResult(
        x=best[0],
        fitness=float(best[1]),
        history_fitness=np.concatenate(hist_f),
        history_x=np.concatenate(hist_x),
        n_evaluations=evals,
        restart_fitness=tuple(run_best),
        seconds=time.perf_counter() - t0,
    )
