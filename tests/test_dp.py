"""The multi-stage graph DP (skyline.dp) and Lie et al. (skyline.edges.lie) on hand-built grids."""

import itertools

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from skyline.dp import cost_from_nodes, shortest_path
from skyline.edges.lie import fill_gaps, lie_cost, lie_path


def _brute_force(cost, delta, lw):
    h, w = cost.shape
    best, best_rows = np.inf, None
    for rows in itertools.product(range(h), repeat=w):
        if any(abs(a - b) > delta for a, b in zip(rows[:-1], rows[1:])):
            continue
        c = sum(cost[r, j] for j, r in enumerate(rows))
        c += lw * sum(abs(a - b) for a, b in zip(rows[:-1], rows[1:]))
        if c < best:
            best, best_rows = c, rows
    return best, best_rows


def _dijkstra_intra(cost, delta, lw):
    """Reference: Dijkstra on the explicit graph with intra-stage links."""
    h, w = cost.shape
    node = lambda i, j: 1 + j * h + i  # noqa: E731
    src, sink = 0, h * w + 1
    a, b, wt = [], [], []
    for i in range(h):
        a.append(src)
        b.append(node(i, 0))
        wt.append(cost[i, 0])
        a.append(node(i, w - 1))
        b.append(sink)
        wt.append(1e-12)
    for j in range(w):
        for i in range(h):
            if j + 1 < w:
                for k in range(max(0, i - delta), min(h, i + delta + 1)):
                    a.append(node(i, j))
                    b.append(node(k, j + 1))
                    wt.append(cost[k, j + 1] + lw * abs(i - k) + 1e-12)
            for k in (i - 1, i + 1):
                if 0 <= k < h:
                    a.append(node(i, j))
                    b.append(node(k, j))
                    wt.append(cost[k, j] + lw + 1e-12)
    g = coo_matrix((wt, (a, b)), shape=(sink + 1, sink + 1)).tocsr()
    return dijkstra(g, indices=src)[sink]


@pytest.mark.parametrize("seed", range(6))
def test_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    cost = rng.random((4, 5)) * 3
    cost[rng.random(cost.shape) < 0.2] = np.inf
    delta = int(rng.integers(0, 3))
    lw = float(rng.choice([0.0, 0.5, 1.0]))
    best, rows = _brute_force(cost, delta, lw)
    res = shortest_path(cost, delta=delta, link_weight=lw)
    if np.isinf(best):
        assert not res.found and np.isnan(res.rows).all()
        return
    assert res.total_cost == pytest.approx(best)
    path_cost = sum(cost[int(r), j] for j, r in enumerate(res.rows))
    path_cost += lw * np.abs(np.diff(res.rows)).sum()
    assert path_cost == pytest.approx(best)
    assert np.all(np.abs(np.diff(res.rows)) <= delta)
    np.testing.assert_allclose(res.node_costs, cost[res.rows.astype(int), np.arange(5)])
    assert res.cost_mean == pytest.approx(res.node_costs.mean())
    assert res.cost_std == pytest.approx(res.node_costs.std())


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("delta, lw", [(1, 1.0), (1, 0.0), (2, 0.5)])  # delta 1: the fused sweep
def test_intra_stage_matches_dijkstra(seed, delta, lw):
    rng = np.random.default_rng(100 + seed)
    cost = rng.random((7, 6)) * 4
    cost[rng.random(cost.shape) < 0.25] = np.inf
    ref = _dijkstra_intra(cost, delta, lw)
    res = shortest_path(cost, delta=delta, link_weight=lw, intra_stage=True)
    if np.isinf(ref):
        assert not res.found
    else:
        assert res.total_cost == pytest.approx(ref, abs=1e-6)
        # the reported path reproduces the total cost
        visited = sum(
            cost[min(a, b) : max(a, b) + 1, j].sum()
            for j, (a, b) in enumerate(res.spans.astype(int))
        )
        links = sum(abs(b - a) for a, b in res.spans.astype(int))
        links += sum(abs(res.spans[j + 1, 0] - res.spans[j, 1]) for j in range(5))
        assert visited + lw * links == pytest.approx(res.total_cost)
        assert all(abs(res.spans[j + 1, 0] - res.spans[j, 1]) <= delta for j in range(5))


def test_steep_peak_only_intra_stage_follows():
    # a cheap ridge that climbs 6 rows within column 3 (a steep peak flank)
    h, w = 10, 8
    cost = np.full((h, w), 5.0)
    cost[8, :4] = 0.0
    cost[2:9, 3] = 0.0
    cost[2, 3:] = 0.0
    plain = shortest_path(cost, delta=1, link_weight=1.0)
    intra = shortest_path(cost, delta=1, link_weight=1.0, intra_stage=True)
    assert intra.total_cost == pytest.approx(6.0)  # only the 6 vertical links
    np.testing.assert_array_equal(intra.rows, [8, 8, 8, 2, 2, 2, 2, 2])
    assert intra.spans[3, 1] == 2 and intra.spans[3, 0] in (7, 8)  # equal-cost entries
    assert plain.total_cost > intra.total_cost + 5  # it has to cut through costly nodes
    assert not np.array_equal(plain.rows, intra.rows)


def test_column_range_and_nan_outside():
    cost = np.ones((5, 9))
    cost[3, :] = 0.0
    res = shortest_path(cost, link_weight=1.0, start_col=2, end_col=6)
    assert np.isnan(res.rows[:2]).all() and np.isnan(res.rows[7:]).all()
    np.testing.assert_array_equal(res.rows[2:7], 3)
    assert (res.start_col, res.end_col) == (2, 6)
    assert res.total_cost == 0.0


def test_no_path_and_bad_input():
    cost = np.ones((4, 5))
    cost[:, 2] = np.inf
    res = shortest_path(cost, link_weight=1.0)
    assert not res.found and np.isnan(res.rows).all() and np.isnan(res.cost_mean)
    with pytest.raises(ValueError):
        shortest_path(np.full((3, 3), np.nan))
    with pytest.raises(ValueError):
        shortest_path(-np.ones((3, 3)), intra_stage=True)


def test_input_not_modified_and_ties_go_up():
    cost = np.zeros((6, 4))
    before = cost.copy()
    res = shortest_path(cost, link_weight=1.0)
    np.testing.assert_array_equal(cost, before)
    np.testing.assert_array_equal(res.rows, 0)


# ---------------------------------------------------------------- Lie et al. (2.1.1)
def test_gap_is_filled_with_dummy_nodes():
    edges = np.zeros((9, 12), bool)
    edges[4, :4] = True  # columns 0-3
    edges[6, 7:] = True  # columns 7-11: a 3-column gap, 2 rows lower
    dummy = fill_gaps(edges, delta=1, tog=4)
    # straight line from (4, 3) to (6, 7): rows round(4 + 2 t / 4), t = 1..3
    assert [tuple(map(int, p)) for p in zip(*np.nonzero(dummy))] == [(5, 4), (5, 5), (6, 6)]
    res = lie_path(edges, delta=1, tog=4, top_bias=False, link_weight=1.0, fallback_cost=None)
    assert res.found
    assert np.all(np.abs(np.diff(res.rows)) <= 1)
    np.testing.assert_array_equal(res.rows[:4], 4)
    np.testing.assert_array_equal(res.rows[7:], 6)
    # three dummy nodes of cost 10, nine edge nodes of cost 1, two unit links
    assert res.total_cost == pytest.approx(3 * 10 + 9 * 1 + 2)


def test_gap_wider_than_tog_is_not_filled():
    edges = np.zeros((9, 14), bool)
    edges[4, :4] = True
    edges[4, 10:] = True  # a 6-column gap
    assert not fill_gaps(edges, delta=1, tog=4).any()
    assert not lie_path(edges, tog=4, top_bias=False, link_weight=1.0, fallback_cost=None).found
    res = lie_path(edges, tog=4, top_bias=False, link_weight=1.0, fallback_cost=1e6)
    assert res.found and np.all(res.rows == 4)


def test_top_bias_picks_upper_of_two_equal_paths():
    edges = np.zeros((12, 10), bool)
    edges[2, :] = True
    edges[7, :] = True
    cost = lie_cost(edges, top_bias=True)
    np.testing.assert_array_equal(cost[:, 0], (np.arange(12) + 1.0) ** 2)
    res = lie_path(edges, top_bias=True, link_weight=1.0)
    # eq. 2.4 makes every node of the end stages a node: the path leaves the line one
    # row up there (cost 4 + link 1 < 9)
    np.testing.assert_array_equal(res.rows, [1] + [2] * 8 + [1])
    # the bias is what decides: make the lower path cheaper, it still loses with the bias
    node = np.where(edges, 1.0, np.inf)
    node[2, 1:-1] = 3.0
    biased = lie_path(edges, node_cost=node, top_bias=True, link_weight=1.0)
    unbiased = lie_path(edges, node_cost=node, top_bias=False, link_weight=1.0)
    np.testing.assert_array_equal(biased.rows[1:-1], 2)
    np.testing.assert_array_equal(unbiased.rows, 7)


def test_sparse_nodes():
    pts = np.array([[3, 0], [3, 1], [4, 2], [4, 3], [1, 1], [1, 2]])
    cost = cost_from_nodes((6, 4), pts, values=1.0)
    assert np.isinf(cost).sum() == 24 - 6
    res = shortest_path(cost, link_weight=1.0)
    np.testing.assert_array_equal(res.rows, [3, 3, 4, 4])
    assert res.total_cost == pytest.approx(4 + 1)


def test_one_link_weight_default_everywhere():
    """Every function with a ``link_weight`` has the same default (0: the "zero costs"
    of 3.5.3), so leaving it out never changes the link cost between two entry points."""
    import inspect

    from skyline import dp
    from skyline.confidence import assess as confidence
    from skyline.confidence import partial
    from skyline.edgeless import dcsi
    from skyline.edges import lie
    from skyline.segment import dcsi_dp

    funcs = [
        dp.shortest_path,
        dcsi.detect_path,
        partial.partial_path,
        confidence.verified_path,
        lie.lie_path,
        dcsi_dp.segment_dcsi,
    ]
    defaults = {
        f.__qualname__: inspect.signature(f).parameters["link_weight"].default for f in funcs
    }
    assert set(defaults.values()) == {0.0}, defaults
    cost = np.array([[0.0, 9.0, 9.0], [9.0, 0.0, 9.0], [9.0, 9.0, 0.0]])
    # free links follow the diagonal; |i - k| links pay 1 per step and still do (2 < 9)
    assert shortest_path(cost).total_cost == 0.0
    assert shortest_path(cost, link_weight=1.0).total_cost == 2.0
