"""Shortest path through the multi-stage graph of a cost map (thesis 2.1.1, 3.2.2, 3.5.3).

Each column ``j`` of an ``(H, W)`` nodal-cost map ``Psi`` (argument ``cost``) is a stage
and each pixel ``(i, j)`` a node. Node ``i`` of stage ``j`` is linked to node ``k`` of
stage ``j + 1`` when ``|i - k| <= delta``, with link cost ``Phi = link_weight * |i - k|``
(thesis eq. 2.3 / 3.5 / 3.15). A source is linked to every node of the first stage and
every node of the last stage to a sink, all with zero cost. The path cost is the sum of
the nodal costs of the nodes it visits plus the sum of its link costs, and
:func:`shortest_path` returns the exact minimum-cost source-to-sink path.

``np.inf`` forbids a node, so a sparse graph (e.g. the edge nodes of Lie et al., eq. 2.2,
or the horizon-classified edges of eq. 3.4) is a cost map that is ``inf`` off its nodes;
a dense graph (G_r, eq. 3.9; DCSI, eq. 3.12/3.14) is finite everywhere.

Variant ``intra_stage=True`` (the fix for steep peaks, thesis 4.4.2, Figure 4.6) adds
links between vertically adjacent nodes of the same stage, with cost ``link_weight``
each. A path may then walk up or down inside a column before it moves on, so it can
follow a slope steeper than ``delta`` rows per column. Within one column such a walk is
monotone (with non-negative costs, going down and back up never pays), and the DP solves
it exactly with one downward and one upward pass per column.

Ties are broken towards the upper (smaller) row, so results are deterministic.

The inner loops are compiled with numba (``cache=True``: compiled once per machine);
the work is O(H * W * (2 * delta + 1)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

__all__ = ["DPResult", "shortest_path", "cost_from_nodes"]


@dataclass(frozen=True)
class DPResult:
    """The minimum-cost path of :func:`shortest_path`.

    Attributes
    ----------
    rows : float32 (W,)
        Row of the path in each column, NaN outside ``[start_col, end_col]`` (and
        everywhere when no finite path exists). With ``intra_stage`` the path may visit
        several rows of a column; ``rows`` then holds the upper-most one (the sky /
        non-sky boundary of that column) and ``spans`` the first and last rows visited.
    node_costs : float64 (W,)
        Nodal cost Psi of the path in each column (with ``intra_stage``: the sum over the
        nodes visited in that column), NaN outside.
    total_cost : float
        Sum of nodal and link costs of the path; ``inf`` when no finite path exists.
    cost_mean, cost_std : float
        Mean and (population) standard deviation of the nodal costs of the nodes on the
        path (thesis eqs. 4.4 / 4.5); NaN when no path exists.
    start_col, end_col : int
        First and last column of the path (inclusive).
    spans : float32 (W, 2)
        Entry and exit row of the path in each column (equal without ``intra_stage``),
        NaN outside.
    """

    rows: np.ndarray
    node_costs: np.ndarray
    total_cost: float
    cost_mean: float
    cost_std: float
    start_col: int
    end_col: int
    spans: np.ndarray | None = None

    @property
    def found(self) -> bool:
        """Whether a finite-cost path exists."""
        return bool(np.isfinite(self.total_cost))


@numba.njit(cache=True)
def _vertical_passes(a, col_cost, lw, entry, down, down_e, out):
    """Exact shortest walk inside one stage (intra-stage links, thesis 4.4.2).

    ``a[i]`` is the cost of entering the stage at row ``i`` (its nodal cost included).
    Writes into ``out`` the cost of leaving the stage at each row; ``entry[i]`` receives
    the row at which the optimal walk ending at ``i`` entered the stage. ``down`` and
    ``down_e`` are work buffers of length H (the downward walks, :func:`_down_pass`; the
    upward ones are compared as they are found, :func:`_up_pass`).
    """
    _down_pass(a, col_cost, lw, down, down_e)
    return _up_pass(a, col_cost, lw, entry, down, down_e, out)


@numba.njit(cache=True, inline="always")
def _walk_step(i, a_i, col_i, lw, prev, prev_e):
    """One row of a walk along a stage: enter at row ``i`` (cost ``a_i``) or arrive from the
    neighbouring row (``prev``, entered at ``prev_e``); ties enter here. Returns the
    cost and entry row of the best walk ending at ``i`` from that side."""
    v = prev + lw + col_i
    if v < a_i:
        return v, prev_e
    return a_i, i


@numba.njit(cache=True)
def _down_pass(a, col_cost, lw, down, down_e):
    prev = np.inf
    prev_e = -1
    for i in range(a.shape[0]):
        prev, prev_e = _walk_step(i, a[i], col_cost[i], lw, prev, prev_e)
        down[i] = prev
        down_e[i] = prev_e


@numba.njit(cache=True)
def _up_pass(a, col_cost, lw, entry, down, down_e, out):
    # the upward walks and the choice in one sweep: down[i] is final when row i is reached
    prev = np.inf
    prev_e = -1
    for i in range(a.shape[0] - 1, -1, -1):
        prev, prev_e = _walk_step(i, a[i], col_cost[i], lw, prev, prev_e)
        # prefer the walk that entered higher up on ties (up-walks enter below i)
        if down[i] <= prev:
            out[i] = down[i]
            entry[i] = down_e[i]
        else:
            out[i] = prev
            entry[i] = prev_e
    return out


@numba.njit(cache=True)
def _dp_forward(cost, delta, lw, intra, c0, c1):
    """Forward pass over stages ``c0..c1`` of the (H, W) cost map.

    Columns are read with a stride; the 2 * delta + 1 neighbouring rows of a column and
    the next columns share cache lines, so this is as fast as a transposed copy and
    avoids allocating one. ``entry`` is only filled with ``intra`` (else it is 1x1).
    """
    h = cost.shape[0]
    n = c1 - c0 + 1
    back = np.empty((n, h), np.int32)  # predecessor row (previous stage) of the entry node
    entry = np.empty((n, h) if intra else (1, 1), np.int32)  # entry row of the walk exiting at i
    d = np.empty(h)
    col = np.empty(h)
    for i in range(h):
        d[i] = cost[i, c0]
        back[0, i] = -1
        if intra:
            entry[0, i] = i
    down = np.empty(h)
    down_e = np.empty(h, np.int32)
    nd = np.empty(h)
    if intra:
        nd[:] = d
        _vertical_passes(nd, d.copy(), lw, entry[0], down, down_e, d)
    for jj in range(1, n):
        for i in range(h):
            col[i] = cost[i, c0 + jj]
        bj = back[jj]
        if delta == 1:
            # the thesis's neighbourhood (3.5.3), unrolled: up, same, down in that order;
            # with intra-stage links the downward walks are found in the same sweep (their
            # chain of dependent additions then overlaps the independent neighbour choices)
            prev = np.inf
            prev_e = -1
            for i in range(h):
                best = np.inf
                arg = -1
                if i > 0:
                    best = d[i - 1] + lw
                    arg = i - 1
                v = d[i]
                if v < best:
                    best = v
                    arg = i
                if i < h - 1:
                    v = d[i + 1] + lw
                    if v < best:
                        best = v
                        arg = i + 1
                nd[i] = best + col[i]
                bj[i] = arg
                if intra:
                    prev, prev_e = _walk_step(i, nd[i], col[i], lw, prev, prev_e)
                    down[i] = prev
                    down_e[i] = prev_e
        else:
            for i in range(h):
                lo = i - delta
                if lo < 0:
                    lo = 0
                hi = i + delta
                if hi > h - 1:
                    hi = h - 1
                best = np.inf
                arg = -1
                for k in range(lo, hi + 1):
                    dk = i - k
                    if dk < 0:
                        dk = -dk
                    v = d[k] + lw * dk
                    if v < best:
                        best = v
                        arg = k
                nd[i] = best + col[i]
                bj[i] = arg
        if intra and delta == 1:
            _up_pass(nd, col, lw, entry[jj], down, down_e, d)
        elif intra:
            _vertical_passes(nd, col, lw, entry[jj], down, down_e, d)
        else:
            d[:] = nd
    return d, back, entry


@numba.njit(cache=True)
def _backtrack(cost, back, entry, intra, exit_row, c0, rows, node_costs, spans):
    """Follow the back pointers from ``exit_row`` of the last stage; fill the per-column
    outputs and return the mean and population std of the visited nodal costs."""
    n = back.shape[0]
    r = exit_row
    total = 0.0
    count = 0
    for jj in range(n - 1, -1, -1):
        j = c0 + jj
        e = entry[jj, r] if intra else r
        lo, hi = (e, r) if e <= r else (r, e)
        s = 0.0
        for i in range(lo, hi + 1):
            s += cost[i, j]
            count += 1
        total += s
        node_costs[j] = s
        rows[j] = lo
        spans[j, 0] = e
        spans[j, 1] = r
        r = back[jj, e]
    mean = total / count
    # second pass for a numerically stable standard deviation
    r = exit_row
    ss = 0.0
    for jj in range(n - 1, -1, -1):
        j = c0 + jj
        e = entry[jj, r] if intra else r
        lo, hi = (e, r) if e <= r else (r, e)
        for i in range(lo, hi + 1):
            dv = cost[i, j] - mean
            ss += dv * dv
        r = back[jj, e]
    return mean, np.sqrt(ss / count)


def shortest_path(cost, delta=1, link_weight=0.0, intra_stage=False, start_col=0, end_col=None):
    """Minimum-cost path through the multi-stage graph of ``cost`` (thesis 2.1.1).

    Parameters
    ----------
    cost : array (H, W)
        Nodal costs Psi; lower is better; ``np.inf`` forbids a node. NaN is rejected.
        With ``intra_stage`` the costs must be non-negative.
    delta : int
        Neighbourhood: node ``i`` of stage ``j`` links to rows ``i - delta .. i + delta``
        of stage ``j + 1`` (eq. 2.3).
    link_weight : float
        Link cost per row of vertical displacement, ``Phi = link_weight * |i - k|``.
        The default ``0`` gives free links, the "edges with zero costs" of 3.5.3 (the
        DCSI path and the shipped detector); eq. 2.3 / 3.15 write ``|i - k|``, which is
        ``link_weight = 1`` (the edge-based stage's config value). Every function of
        the package with a ``link_weight`` has this default.
    intra_stage : bool
        Variant of thesis 4.4.2: also link vertically adjacent nodes of one stage.
    start_col, end_col : int
        The path runs from stage ``start_col`` to stage ``end_col`` (inclusive; default:
        the last column). Source and sink attach to these stages.

    Returns
    -------
    DPResult
        ``rows`` etc. are NaN outside the column range; when no finite path exists every
        row is NaN, ``total_cost`` is ``inf`` and ``cost_mean`` / ``cost_std`` are NaN.

    Examples
    --------
    A cheap valley through a uniform cost: the path follows it, one row per column at most
    (``delta=1``), and stops at the cost's last column.

    >>> import numpy as np
    >>> cost = np.ones((5, 6))
    >>> cost[[1, 1, 2, 3, 3, 2], np.arange(6)] = 0.0
    >>> result = shortest_path(cost)
    >>> result.rows.tolist(), float(result.total_cost)
    ([1.0, 1.0, 2.0, 3.0, 3.0, 2.0], 0.0)
    """
    cost = np.ascontiguousarray(cost, dtype=np.float64)
    if cost.ndim != 2 or cost.shape[0] == 0 or cost.shape[1] == 0:
        raise ValueError(f"cost must be a non-empty (H, W) array, got shape {cost.shape}")
    if np.isnan(cost).any():
        raise ValueError("cost contains NaN (use np.inf to forbid a node)")
    h, w = cost.shape
    delta = int(delta)
    if delta < 0:
        raise ValueError(f"delta must be >= 0, got {delta}")
    link_weight = float(link_weight)
    if not np.isfinite(link_weight) or link_weight < 0:
        raise ValueError(f"link_weight must be finite and >= 0, got {link_weight}")
    start_col = int(start_col)
    end_col = w - 1 if end_col is None else int(end_col)
    if not 0 <= start_col <= end_col < w:
        raise ValueError(f"need 0 <= start_col <= end_col < {w}, got {start_col}, {end_col}")
    if intra_stage and (cost < 0).any():
        raise ValueError("intra_stage=True needs non-negative costs")

    d, back, entry = _dp_forward(cost, delta, link_weight, bool(intra_stage), start_col, end_col)

    rows = np.full(w, np.nan, dtype=np.float32)
    node_costs = np.full(w, np.nan, dtype=np.float64)
    spans = np.full((w, 2), np.nan, dtype=np.float32)
    exit_row = int(np.argmin(d))  # first minimum: the upper row on ties
    total = float(d[exit_row])
    if not np.isfinite(total):
        return DPResult(
            rows, node_costs, float("inf"), float("nan"), float("nan"), start_col, end_col, spans
        )

    mean, std = _backtrack(
        cost, back, entry, bool(intra_stage), exit_row, start_col, rows, node_costs, spans
    )
    return DPResult(rows, node_costs, total, mean, std, start_col, end_col, spans)


def cost_from_nodes(shape, points, values=0.0, fill=np.inf):
    """Dense cost map of a sparse graph, e.g. the edge nodes of eq. 2.2 or 3.4.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of the map.
    points : array_like (n, 2)
        ``(row, col)`` of the nodes.
    values : float or array_like (n,)
        Their nodal costs.
    fill : float
        Cost elsewhere (default ``inf``: no node).

    Returns
    -------
    ndarray of float64 (H, W)
    """
    cost = np.full(shape, float(fill), dtype=np.float64)
    points = np.asarray(points, dtype=np.int64).reshape(-1, 2)
    cost[points[:, 0], points[:, 1]] = values
    return cost
