"""Speed of the DP engine (skyline.dp.shortest_path) against a straightforward pure-Python DP.

    OMP_NUM_THREADS=1 .venv/bin/python bench/bench_dp.py

Prints, measured in this run:
* the milliseconds of ``shortest_path`` on a dense random 519x1388 cost map (delta = 1,
  thesis image size), with and without intra-stage links (best of 7, after compiling);
* the milliseconds of a pure-Python DP (nested loops over stages, rows and neighbours,
  lists of floats) on a 100x200 map, extrapolated linearly in the number of nodes to
  519x1388 (the work is O(H W (2 delta + 1))), and the resulting speed ratio;
* both on the 100x200 map directly, with a check that the two give the same cost.
The target is <= 20 ms for the dense 519x1388 map.
"""

import time

import numpy as np

from skyline.dp import shortest_path


def python_dp(cost, delta=1, lw=1.0):
    """Reference: the multi-stage graph DP of thesis 2.1.1 written plainly in Python."""
    h, w = len(cost), len(cost[0])
    d = [cost[i][0] for i in range(h)]
    back = [[0] * h for _ in range(w)]
    for j in range(1, w):
        nd = [0.0] * h
        for i in range(h):
            best, arg = float("inf"), -1
            for k in range(max(0, i - delta), min(h, i + delta + 1)):
                v = d[k] + lw * abs(i - k)
                if v < best:
                    best, arg = v, k
            nd[i] = best + cost[i][j]
            back[j][i] = arg
        d = nd
    r = min(range(h), key=lambda i: d[i])
    total = d[r]
    rows = [0] * w
    for j in range(w - 1, -1, -1):
        rows[j] = r
        r = back[j][r]
    return total, rows


def best_ms(f, n=7):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return 1e3 * min(out)


def main():
    rng = np.random.default_rng(0)
    big = rng.random((519, 1388))
    small = rng.random((100, 200))
    shortest_path(small, link_weight=1.0)  # compile (cached on disk after the first run)
    shortest_path(small, link_weight=1.0, intra_stage=True)
    t_big = best_ms(lambda: shortest_path(big, link_weight=1.0))
    t_big_intra = best_ms(lambda: shortest_path(big, link_weight=1.0, intra_stage=True))
    t_small = best_ms(lambda: shortest_path(small, link_weight=1.0), n=20)
    small_list = small.tolist()
    t_py_small = best_ms(lambda: python_dp(small_list), n=3)
    ref_cost, _ = python_dp(small_list)
    ours = shortest_path(small, link_weight=1.0).total_cost
    assert abs(ref_cost - ours) < 1e-9, (ref_cost, ours)
    scale = big.size / small.size
    t_py_big = t_py_small * scale
    print(f"shortest_path 519x1388 dense, delta=1:          {t_big:8.2f} ms (target <= 20 ms)")
    print(f"shortest_path 519x1388 dense, intra-stage links: {t_big_intra:8.2f} ms")
    print(
        f"pure-Python DP 100x200: {t_py_small:8.1f} ms; shortest_path 100x200: {t_small:.3f} ms; "
        f"ratio {t_py_small / t_small:.0f}x (same cost: {ours:.6f})"
    )
    print(
        f"pure-Python DP extrapolated to 519x1388: {t_py_big / 1e3:.2f} s; ratio "
        f"{t_py_big / t_big:.0f}x"
    )


if __name__ == "__main__":
    main()
