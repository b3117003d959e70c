"""The context pipeline of :func:`skyline.detection.detect` (ours, beyond the thesis): a
``ctx+`` method's nodal cost is its base method's plus ``ctx_weight`` times the band cost
of the sky context network (:mod:`skyline.context`), the DP runs over the whole width and
the verdict and the extent come from the network's segmentation
(:func:`skyline.confidence.assess.assess_context`).

The cost stage (:func:`context_costs`) and the path stage (:func:`context_path`) are
apart so that :func:`skyline.detection.detect_band_weights` runs the costs once for many
band weights. With 2+ torch threads the MSEE's gradients are computed in a worker thread
beside the band cost (:func:`edge_worker`)."""

from __future__ import annotations

import math
import sys

import numpy as np

from skyline.confidence import assess as _confidence
from skyline.data.image import clahe
from skyline.detection.models import default_context_model, default_context_patches
from skyline.detection.result import Detection
from skyline.detection.thesis import score_and_cost, thesis_dcsi
from skyline.edgeless import fusion as _fusion

__all__ = ["boundary_score", "context_costs", "context_path", "detect_context", "edge_worker"]


def boundary_score(p_sky):
    """The context network's own boundary score (ours): the drop of ``p_sky`` from one row to
    the next, ``max(0, p[i-1] - p[i])``, divided by its column maximum.

    Parameters
    ----------
    p_sky : array_like (H, W)
        Sky probabilities.

    Returns
    -------
    ndarray of float64 (H, W)
        In [0, 1], higher = more horizon-like.
    """
    p = np.asarray(p_sky, dtype=np.float64)
    d = np.zeros_like(p)
    d[1:] = np.clip(p[:-1] - p[1:], 0.0, None)
    return d / np.maximum(d.max(axis=0, keepdims=True), 1e-6)


def context_costs(image, gray, params, model=None, *, edges=None, score=None, context_model=None):
    """The cost stage of a ``ctx+`` method: everything of :func:`skyline.detection.detect`
    that does not depend on the band weight (the sky network, the band cost and the
    evidence region, the DCSI and the edges).

    Parameters
    ----------
    image : ndarray (H, W[, 3])
        The photo at the working size.
    gray : ndarray of float64 (H, W)
        Its grey (:func:`skyline.data.image.to_gray`).
    params : ResolvedParams
        Of a ``ctx+`` method (:meth:`skyline.detection.DetectParams.resolve`).
    model : SVMModel or PatchCNN, optional
        The patch classifier; default: for ``ctx+cnn-*`` the card's real-photo CNN
        (:func:`skyline.detection.default_context_patches`), else the shipped thesis model.
    edges, score : ndarray (H, W), optional
        Precomputed edge map and DCSI.
    context_model : SkyContextNet, optional
        Default: the shipped one (:func:`skyline.detection.default_context_model`).

    Returns
    -------
    cost : ndarray of float64 (H, W)
        The base method's nodal cost (the boundary score fused with edges for ``bnd+``).
    band : ndarray of float64 (H, W)
        The band cost (:func:`skyline.context.band_cost`).
    p_sky : ndarray of float32 (H, W)
        The network's sky probabilities at the working size.
    """
    import cv2

    from skyline import context as _context  # torch: only when a ctx+ method runs

    net = context_model if context_model is not None else default_context_model()[0]
    H, W = gray.shape
    fusion = params.fusion
    p_small = _context.sky_probability(
        image, net, params.ctx_work_width, full_size=False, flip=params.ctx_flip
    )
    # the MSEE's gradients need only the photo: a worker computes them while this thread
    # computes the band cost and the evidence region (no torch running: no contention)
    worker = edge_worker() if fusion == "msee" and edges is None else None
    gradients = (
        worker.submit(_fusion.edge_gradients, gray, fusion, params.edge_params)
        if worker is not None
        else None
    )
    # the DCSI of a ctx+cnn method sees the equalized grey its patch CNN was trained on (a
    # faint far ridge gets the contrast of a near one; docs/context-detector.md); the edges
    # keep the plain grey. 0 (a card written before it existed): the plain grey
    clf = params.classifier
    clip = params.ctx_clahe_clip
    equalize = score is None and clf == "cnn" and clip > 0
    # queued behind the gradients, it too overlaps the band cost (OpenCV releases the GIL)
    equalized = worker.submit(clahe, gray, clip) if equalize and worker is not None else None
    p_sky = (
        cv2.resize(p_small, (W, H), interpolation=cv2.INTER_LINEAR)
        if p_small.shape != (H, W)
        else p_small
    )
    split = _context.relative_split_cost(p_sky, rows_per_unit=H / p_small.shape[0])
    band = _context.band_cost(split, tau=params.ctx_tau, margin=params.ctx_margin)
    # the fine evidence only where the band leaves the decision to it (evidence_region);
    # an unbounded band is the whole image, computed without a region
    region = None
    if math.isfinite(params.evidence_nats):
        region = _context.evidence_region(split, params.evidence_nats, basin_nats=params.basin_nats)
        if region.all():
            region = None
    if gradients is not None:
        # the sweep here, not in the worker beside the DCSI: with torch on both cores that
        # measured no faster (median) and 5 % more CPU (docs/performance.md)
        edges = _fusion.edge_map(
            gray, fusion, params.edge_params, region=region, gradients=gradients.result()
        )
    if clf is None:  # bnd+: the network's boundary score fused with edges
        e = (
            _fusion.edge_map(gray, fusion, params.edge_params, region=region)
            if edges is None
            else edges
        )
        cost = _fusion.boosted_cost(boundary_score(p_sky), e, params.boost)
    else:
        if model is None and score is None and clf == "cnn":
            model = default_context_patches()  # trained on real photos; None: the thesis's
        if equalize:
            eq = equalized.result() if equalized is not None else clahe(gray, clip)
            score = thesis_dcsi(eq, params, model, region)
        _, cost = score_and_cost(gray, params, model, score=score, edges=edges, region=region)
    return np.asarray(cost, dtype=np.float64), band, p_sky


def context_path(cost, p_sky, params, *, verifier="shipped"):
    """The path stage of a ``ctx+`` method: the DP on the fused ``cost``, the verdict and
    the extent from the network's column evidence.

    Parameters
    ----------
    cost : ndarray of float64 (H, W)
        The base cost plus the weighted band cost.
    p_sky : ndarray (H, W)
        The network's sky probabilities (:func:`context_costs`).
    params : ResolvedParams
        Of a ``ctx+`` method.
    verifier : object or None
        None: no verification (``confidence`` NaN, the verdict from the no-path check);
        anything else: :func:`skyline.confidence.assess.assess_context`.

    Returns
    -------
    Detection
        ``seconds`` left 0.
    """
    from skyline import context as _context
    from skyline.dp import shortest_path

    H, W = cost.shape
    # intra-stage links (thesis 4.4.2) follow cliffs steeper than delta rows per column; a
    # card written before they existed: the plain multi-stage graph
    res = shortest_path(
        cost, delta=params.delta, link_weight=params.link_weight, intra_stage=params.ctx_intra_stage
    )
    # the card of a network exported before `confident` existed: the old rule (None)
    ev = _context.column_evidence(p_sky, res.rows, confident=params.confident)
    if verifier is None:
        a = _confidence.Assessment(
            float("nan"),
            "horizon" if res.found else "no_horizon",
            0 if res.found else -1,
            W - 1 if res.found else -1,
        )
    else:
        # the path's own evidence per column, the mean over the nodes it visits there (one
        # without intra-stage links): a thin sky the network is unsure of keeps its verdict
        # and extent where the DCSI and edges find a clear ridge
        visited = 1.0 if res.spans is None else np.abs(res.spans[:, 1] - res.spans[:, 0]) + 1.0
        a = _confidence.assess_context(
            ev,
            res.rows,
            H,
            threshold=params.threshold,
            no_horizon_share=params.no_horizon_share,
            min_run=params.min_run,
            agreement_floor=params.agreement_floor,
            path_cost=res.node_costs / visited,
            edge_cost=params.edge_cost,
        )
    rows = _confidence.apply_extent(res.rows, a)
    return Detection(
        rows=rows,
        method=params.method,
        cost_mean=res.cost_mean,
        cost_std=res.cost_std,
        total_cost=res.total_cost,
        start_col=a.start_col,
        end_col=a.end_col,
        seconds=0.0,
        confidence=a.confidence,
        verdict=a.verdict,
    )


def detect_context(
    image,
    gray,
    params,
    model=None,
    *,
    edges=None,
    score=None,
    context_model=None,
    verifier="shipped",
):
    """:func:`skyline.detection.detect` for a ``ctx+`` method (its docstring):
    :func:`context_costs`, the base cost plus ``ctx_weight`` times the band cost, then
    :func:`context_path`.

    Parameters
    ----------
    image : ndarray (H, W[, 3])
        The photo at the working size.
    gray : ndarray of float64 (H, W)
        Its grey.
    params : ResolvedParams
        Of a ``ctx+`` method.
    model : SVMModel or PatchCNN, optional
    edges, score : ndarray (H, W), optional
    context_model : SkyContextNet, optional
    verifier : object or None
        As :func:`context_path`'s.

    Returns
    -------
    Detection
        ``seconds`` left 0.
    """
    cost, band, p_sky = context_costs(
        image, gray, params, model, edges=edges, score=score, context_model=context_model
    )
    # cost + weight * band, in place (both are this call's own arrays)
    cost = np.add(cost, np.multiply(band, params.ctx_weight, out=band), out=cost)
    return context_path(cost, p_sky, params, verifier=verifier)


def compute_threads():
    """The threads this process computes with: torch's count when torch is loaded (it
    follows ``OMP_NUM_THREADS`` and ``torch.set_num_threads``), else the least of
    ``OMP_NUM_THREADS`` (when set) and OpenCV's thread count
    (:func:`skyline.experiments.workflow.threads` sets it to a job's ``threads:``).

    Returns
    -------
    int
    """
    import os

    torch = sys.modules.get("torch")
    if torch is not None:
        return max(1, torch.get_num_threads())
    import cv2

    n = max(1, cv2.getNumThreads())
    env = os.environ.get("OMP_NUM_THREADS", "")
    if env.strip().isdigit():
        n = min(n, max(1, int(env)))
    return n


_EDGE_WORKER = {}  # process id -> the one worker thread of edge_worker, created on first use


def edge_worker():
    """A thread for the edges beside the torch stages, or None.

    The MSEE's gradients need only the photo: they are computed while the band cost and
    the evidence region are (serial numpy / numba work, no network running beside it).
    The numba / OpenCV kernels release the GIL, and the results are those of the serial
    order bit for bit. Used when the process computes with at least 2 threads
    (:func:`compute_threads`: a job given one core runs serially) and not switched off by
    ``SKYLINE_EDGE_THREAD=0``.

    Returns
    -------
    concurrent.futures.ThreadPoolExecutor or None
        One worker thread, the same for every call of this process.
    """
    import os

    if os.environ.get("SKYLINE_EDGE_THREAD", "1") == "0" or compute_threads() < 2:
        return None
    pid = os.getpid()
    if pid not in _EDGE_WORKER:
        # per process: a forked child (multiprocessing) inherits the executor but not its
        # thread, and would wait for it forever
        from concurrent.futures import ThreadPoolExecutor

        _EDGE_WORKER.clear()
        _EDGE_WORKER[pid] = ThreadPoolExecutor(max_workers=1, thread_name_prefix="skyline-edges")
    return _EDGE_WORKER[pid]
