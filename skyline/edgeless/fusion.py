"""Fusion of edge-less and edge-based information (thesis 4.5.5).

"The main advantage of the edge-less approach is that the DCSI map contains no gaps ...
we propose fusing information from edge-based and edge-less methods." Three fused
nodal costs, all dense (finite everywhere) and lower-is-better, for
:func:`skyline.dp.shortest_path` with the DCSI's delta = 1 graph (3.5.3):

* **DCSI + G_r** — eq. 3.11 with the DCSI as the classification score:
  ``Psi = w2 (1 - S) + (1 - w2) G_r`` (``w2 = 0.5``, 3.3.4), where ``G_r`` is the
  gradient nodal cost of eq. 3.8 (already lower-is-better) and ``1 - S`` the reversed
  score (3.3.3).
* **DCSI + MSEE edges** — eq. 4.3: the horizon-ness ``S + b`` on MSEE edge pixels
  ``E_m``, ``S`` elsewhere.
* **DCSI + Canny edges** — eq. 4.2: the same with Canny edges ``E``.

Eqs. 4.2 / 4.3 define a horizon-ness to be maximized; :func:`boosted_cost` returns the
equivalent cost ``(1 + b) - Psi``, which lies in [0, 1 + b] and has the same shortest
path (every source-to-sink path visits exactly one node per column, so a constant
shift changes all path costs alike).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "boosted_score",
    "boosted_cost",
    "gradient_fused_cost",
    "fused_cost",
    "edge_map",
    "edge_gradients",
    "gr_map",
    "FUSIONS",
]

FUSIONS = ("gr", "msee", "canny")


def _check_same_shape(a, b, what):
    if a.shape != b.shape:
        raise ValueError(f"{what} has shape {b.shape}, the DCSI {a.shape}")


def boosted_score(score, edges, boost=0.5):
    """Fused horizon-ness of eqs. 4.2 / 4.3: ``S + b`` where ``edges``, ``S`` elsewhere.

    ``score``: DCSI ``(H, W)`` in [0, 1]; ``edges``: bool ``(H, W)`` (Canny for eq. 4.2,
    MSEE for eq. 4.3); ``boost``: the constant ``b``. Returns a new float64 array.

    Parameters
    ----------
    score : array_like (H, W)
    edges : array_like of bool (H, W)
    boost : float

    Returns
    -------
    ndarray of float64 (H, W)
    """
    score = np.asarray(score, dtype=np.float64)
    edges = np.asarray(edges, dtype=bool)
    _check_same_shape(score, edges, "edges")
    out = np.multiply(edges, float(boost), dtype=np.float64)  # b E, then + S in place (the
    return np.add(out, score, out=out)  # same sum: IEEE + commutes)


def boosted_cost(score, edges, boost=0.5):
    """Nodal cost of eqs. 4.2 / 4.3 for the shortest path: ``(1 + b) - (S + b E)``, in [0, 1 + b].

    Parameters
    ----------
    score : array_like (H, W)
        DCSI in [0, 1].
    edges : array_like of bool (H, W)
        Canny (eq. 4.2) or MSEE (eq. 4.3) edges.
    boost : float
        The constant ``b``.

    Returns
    -------
    ndarray of float64 (H, W)
        Lower = more horizon-like.
    """
    fused = boosted_score(score, edges, boost)  # a new array: subtracted in place
    return np.subtract(1.0 + float(boost), fused, out=fused)


def gradient_fused_cost(score, gr, w2=0.5):
    """Nodal cost of DCSI + G_r (eq. 3.11 with ``S`` the DCSI, 4.5.5):
    ``w2 (1 - S) + (1 - w2) G_r``.

    Parameters
    ----------
    score : array_like (H, W)
        DCSI in [0, 1].
    gr : array_like (H, W)
        The eq. 3.8 cost map in [0, 1] (finite).
    w2 : float
        Weight of the DCSI.

    Returns
    -------
    ndarray of float64 (H, W)

    Raises
    ------
    ValueError
        When the shapes differ or ``gr`` is not finite.
    """
    score = np.asarray(score, dtype=np.float64)
    gr = np.asarray(gr, dtype=np.float64)
    _check_same_shape(score, gr, "G_r")
    if not np.isfinite(gr).all():
        raise ValueError("G_r must be finite (a dense cost map, eq. 3.8)")
    return float(w2) * (1.0 - score) + (1.0 - float(w2)) * gr


def fused_cost(kind, score, *, edges=None, gr=None, boost=0.5, w2=0.5):
    """The nodal cost of a fusion of 4.5.5, by kind.

    Parameters
    ----------
    kind : {"gr", "msee", "canny"}
    score : array_like (H, W)
        DCSI in [0, 1].
    edges : array_like of bool (H, W), optional
        Needed by ``"msee"`` / ``"canny"``.
    gr : array_like (H, W), optional
        Needed by ``"gr"``.
    boost, w2 : float
        :func:`boosted_cost`'s and :func:`gradient_fused_cost`'s.

    Returns
    -------
    ndarray of float64 (H, W)

    Raises
    ------
    ValueError
        An unknown kind or a missing map.
    """
    if kind == "gr":
        if gr is None:
            raise ValueError("fusion 'gr' needs the G_r cost map")
        return gradient_fused_cost(score, gr, w2)
    if kind in ("msee", "canny"):
        if edges is None:
            raise ValueError(f"fusion {kind!r} needs an edge map")
        return boosted_cost(score, edges, boost)
    raise ValueError(f"fusion kind must be one of {FUSIONS}, got {kind!r}")


def edge_gradients(gray, kind, params=None):
    """The part of :func:`edge_map` that does not depend on a region (None for Canny).

    Parameters
    ----------
    gray : ndarray (H, W)
    kind : {"canny", "msee"}
    params : dict, optional
        ``{kind: keyword arguments}`` (:func:`edge_map`).

    Returns
    -------
    tuple of ndarray or None
        :func:`skyline.edges.msee.canny_gradients` at the MSEE's ``sigma``, for
        :func:`edge_map`'s ``gradients``.
    """
    from skyline.edges import msee as edges

    if kind != "msee":
        return None
    kw = dict((params or {}).get(kind, {}) or {})
    return edges.canny_gradients(gray, **{k: v for k, v in kw.items() if k == "sigma"})


def edge_map(gray, kind, params=None, region=None, gradients=None):
    """The edge map a fusion boosts: ``"canny"`` (MATLAB-style Canny, eq. 4.2) or
    ``"msee"`` (eq. 3.1, for eq. 4.3), from :mod:`skyline.edges.msee`; ``params`` holds
    keyword arguments of that function under the key ``kind``. ``region`` (bool (H, W)):
    edges only there (the MSEE sweep is restricted to it, Canny edges are masked).

    Parameters
    ----------
    gray : ndarray (H, W)
    kind : {"canny", "msee"}
    params : dict, optional
        ``{kind: keyword arguments}``.
    region : array_like of bool (H, W), optional
    gradients : tuple of ndarray, optional
        :func:`edge_gradients` of ``gray`` (MSEE only).

    Returns
    -------
    ndarray of bool (H, W)
    """
    from skyline.edges import msee as edges

    kw = dict((params or {}).get(kind, {}) or {})
    if kind == "canny":
        e = np.asarray(edges.canny(gray, **kw), dtype=bool)
        return e if region is None else e & np.asarray(region, dtype=bool)
    if kind == "msee":
        return np.asarray(edges.msee(gray, **kw, region=region, gradients=gradients), dtype=bool)
    raise ValueError(f"edge fusion kind must be 'canny' or 'msee', got {kind!r}")


def gr_map(gray, params=None):
    """The gradient nodal cost G_r of eq. 3.8 (:func:`skyline.edges.costs.gradient_cost`).

    Parameters
    ----------
    gray : ndarray (H, W)
    params : dict, optional
        ``params["gr"]`` holds its keyword arguments.

    Returns
    -------
    ndarray of float64 (H, W)
    """
    from skyline.edges import costs

    kw = dict((params or {}).get("gr", {}) or {})
    return np.asarray(costs.gradient_cost(gray, **kw), dtype=np.float64)
