"""Confidence, verdict and visible extent of one detected skyline (thesis 4.5.7, 5).

A detector that always returns a path must also say when the path is wrong, when there
is no horizon, and where a partial one starts and ends. :func:`assess` combines:

* the **visible extent** of the horizon from the mDCSI's column profile (5.2,
  :func:`skyline.confidence.partial.visible_extent`): when the path spans the whole width but the
  score map shows a narrower extent, the extent is reported and the path statistics
  are taken over it (from the path's ``node_costs``);
* the **verification** of the path by a Gaussian classifier on the mean and standard
  deviation of its nodal costs (eqs. 4.4 / 4.5, 4.5.7; :mod:`skyline.confidence.verify`). The
  ``confidence`` is the posterior probability of the class ``"good"``;
* the **verdict**: ``"no_horizon"`` when no path exists, or when the verifier has a
  ``"no_horizon"`` class (trained on images without a horizon, 5.1) and that class has
  the highest posterior; otherwise ``"horizon"`` when ``confidence >= threshold`` and
  ``"unreliable"`` below it (a faulty path, 4.5.7; with a two-class verifier, the
  thesis's, a missing horizon is reported as ``"unreliable"``: 5.1 classifies such paths
  "faulty").

Lower costs are better; a path cheaper than the typical good path is scored as the
typical good path (:func:`skyline.confidence.verify.clip_below_class_mean`, ``clip=True``), so the
broader faulty Gaussian cannot win in the cheap tail.

Gaussians of unequal spread also misjudge the expensive tail: far above every training
path the broad good class can out-vote the narrow faulty one. A path whose (clipped)
statistics are atypical of the good class, squared Mahalanobis distance ``D2`` to it
beyond the ``typicality`` quantile (0.999) of the chi-square distribution with ``d``
degrees of freedom, gets its confidence scaled by ``P(chi2_d >= D2) / (1 - typicality)``
(ours, not in the thesis; continuous at the quantile, towards 0 far out), so it is
reported ``unreliable``.

Use from a detector (what :func:`verified_path` does)::

    start, end = skyline.confidence.partial.visible_extent(mdcsi)          # or run the full width
    res = skyline.dp.shortest_path(cost, start_col=start, end_col=end)
    a = skyline.confidence.assess.assess(mdcsi, res, verifier)
    rows = skyline.confidence.assess.apply_extent(res.rows, a)           # NaN outside the extent
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skyline.confidence import partial as _partial
from skyline.confidence import verify as _verify

__all__ = [
    "Assessment",
    "VERDICTS",
    "assess",
    "apply_extent",
    "select_verifier",
    "verified_path",
    "follows_border",
    "context_extent",
    "assess_context",
]

VERDICTS = ("horizon", "no_horizon", "unreliable")

#: The classifier of a verifier file that :func:`assess` uses when given a dict.
DEFAULT_CLASSIFIER = "2d_mean_std"


@dataclass(frozen=True)
class Assessment:
    """How far one detected skyline can be trusted.

    ``confidence``: posterior probability in [0, 1] that the path is good (eq. 4.1 error
    within the verifier's ``good_error_px``, 4.5.7), 0 when no path exists;
    ``verdict``: one of ``VERDICTS``; ``start_col`` / ``end_col``: inclusive visible
    extent of the skyline (``-1, -1`` for ``no_horizon``).
    """

    confidence: float
    verdict: str
    start_col: int
    end_col: int

    @property
    def has_extent(self) -> bool:
        return self.start_col >= 0


def select_verifier(verifier, name=DEFAULT_CLASSIFIER):
    """The classifier to verify with (5.2, 4.5.7).

    Parameters
    ----------
    verifier : GaussianClassifier or dict
        A classifier, or ``{name: classifier}`` as
        :func:`skyline.confidence.verify.load_classifiers` returns.
    name : str
        The classifier of a dict to use.

    Returns
    -------
    skyline.verify.GaussianClassifier
    """
    if isinstance(verifier, _verify.GaussianClassifier):
        return verifier
    if isinstance(verifier, dict):
        if name in verifier:
            return verifier[name]
        if len(verifier) == 1:
            return next(iter(verifier.values()))
        raise KeyError(f"verifier has no classifier {name!r} (has {sorted(verifier)})")
    raise TypeError(
        f"verifier must be a GaussianClassifier or a dict of them, got {type(verifier).__name__}"
    )


def _stats_over(result, start, end):
    """Mean / std of the path's nodal costs over columns ``start..end`` (eqs. 4.4 / 4.5)."""
    nc = getattr(result, "node_costs", None)
    if nc is None:
        return float(result.cost_mean), float(result.cost_std)
    vals = np.asarray(nc, dtype=np.float64)[start : end + 1]
    vals = vals[np.isfinite(vals)]
    if vals.size == 0:
        return float("nan"), float("nan")
    return float(vals.mean()), float(vals.std())


def assess(
    score,
    result,
    verifier,
    *,
    threshold=0.5,
    extent=True,
    window=3,
    rel_level=0.5,
    min_contrast=0.25,
    snap="peak",
    clip=True,
    classifier=DEFAULT_CLASSIFIER,
    typicality=0.999,
):
    """Confidence, verdict and visible extent of a detected skyline (module docstring).

    Parameters
    ----------
    score : array (H, W)
        The (m)DCSI the path was found on (higher = more horizon-like).
    result : DPResult or Detection
        Anything with ``cost_mean``, ``cost_std``, ``start_col``, ``end_col`` and
        optionally ``node_costs`` (needed to narrow the statistics to the extent).
    verifier : GaussianClassifier or dict
        Classes ``"good"`` / ``"faulty"`` and optionally ``"no_horizon"``, on the
        features ``cost_mean`` and / or ``cost_std``; trained on paths of the same method
        (the cost scale differs between methods).
    threshold : float
        Minimum confidence of the ``horizon`` verdict (0.5: the Bayes decision).
    extent : bool
        Narrow a full-width path to the visible extent of ``score`` (5.2).
    window, rel_level, min_contrast, snap
        Parameters of :func:`skyline.confidence.partial.visible_extent`.
    clip : bool
        Score paths cheaper than the typical good one as the typical good one (ours).
    classifier : str
        The classifier of a verifier dict to use (default :data:`DEFAULT_CLASSIFIER`).
    typicality : float or None
        Chi-square quantile of the good class beyond which the confidence shrinks
        (module docstring; ours); None: the posterior alone.

    Returns
    -------
    Assessment
        Confidence, verdict (:data:`VERDICTS`) and the visible extent.
    """
    clf = select_verifier(verifier, classifier)
    score = np.asarray(score, dtype=np.float64)
    w = score.shape[1]
    mean, std = float(result.cost_mean), float(result.cost_std)
    start, end = int(result.start_col), int(result.end_col)
    if not (np.isfinite(mean) and np.isfinite(std)) or start < 0:
        return Assessment(0.0, "no_horizon", -1, -1)
    if extent and start == 0 and end == w - 1:
        vs, ve = _partial.visible_extent(score, window, rel_level, min_contrast, snap)
        if vs >= 0 and (vs, ve) != (start, end) and getattr(result, "node_costs", None) is not None:
            m2, s2 = _stats_over(result, vs, ve)
            if np.isfinite(m2):
                start, end, mean, std = vs, ve, m2, s2
    stats = {"cost_mean": mean, "cost_std": std}
    x = np.array([[stats[f] for f in clf.features]])
    if clip and _verify.GOOD in clf.classes:
        x = _verify.clip_below_class_mean(clf, x)
    proba = _verify.predict_proba(clf, x)[0]
    confidence = (
        float(proba[clf.classes.index(_verify.GOOD)]) if _verify.GOOD in clf.classes else 0.0
    )
    if typicality is not None and confidence > 0:
        confidence *= _typicality_factor(clf, x[0], float(typicality))
    best = clf.classes[int(np.argmax(proba))]
    if best == _verify.NO_HORIZON:
        return Assessment(confidence, "no_horizon", -1, -1)
    verdict = "horizon" if confidence >= float(threshold) else "unreliable"
    return Assessment(confidence, verdict, start, end)


def _typicality_factor(clf, x, level):
    """``min(1, P(chi2_d >= D2) / (1 - level))`` for the squared Mahalanobis distance
    ``D2`` of ``x`` to the good class (module docstring)."""
    from scipy.stats import chi2

    if not 0.0 < level < 1.0:
        raise ValueError(f"typicality must be in (0, 1), got {level}")
    g = clf.classes.index(_verify.GOOD)
    dx = np.asarray(x, dtype=np.float64) - clf.means[g]
    d2 = float(dx @ np.linalg.solve(clf.covariances[g], dx))
    return float(min(1.0, chi2.sf(d2, df=len(dx)) / (1.0 - level)))


def apply_extent(rows, assessment):
    """A path with NaN outside its assessed extent (all NaN for ``no_horizon``).

    Parameters
    ----------
    rows : array_like (W,)
        The path.
    assessment : Assessment

    Returns
    -------
    ndarray of float32 (W,)
        A copy.
    """
    out = np.array(rows, dtype=np.float32, copy=True)
    if not assessment.has_extent:
        out[:] = np.nan
        return out
    out[: assessment.start_col] = np.nan
    out[assessment.end_col + 1 :] = np.nan
    return out


def verified_path(
    score,
    cost,
    verifier,
    *,
    delta=1,
    link_weight=0.0,
    m=75,
    c=0.0,
    partial=True,
    window=3,
    rel_level=0.5,
    min_contrast=0.25,
    snap="peak",
    threshold=0.5,
    clip=True,
    classifier=DEFAULT_CLASSIFIER,
):
    """The skyline of one image with its assessment (4.5.7, 5.2).

    With ``partial`` the visible extent comes from the mDCSI (``m``, ``c``, eq. 3.13) of
    ``score`` (5.2) and the DP runs between its start and end columns; otherwise over the
    full width.

    Parameters
    ----------
    score : array_like (H, W)
        The image's DCSI (or mDCSI).
    cost : array_like (H, W)
        The nodal cost the DP runs on (e.g. ``1 - S_+`` or a fused cost of eqs. 4.2 /
        4.3: the method the verifier was trained for).
    verifier : GaussianClassifier or dict
        See :func:`assess`.
    delta, link_weight
        The DP's (:func:`skyline.dp.shortest_path`).
    m, c
        The mDCSI of the extent (eq. 3.13).
    partial : bool
        Find the visible extent first.
    window, rel_level, min_contrast, snap
        Parameters of :func:`skyline.confidence.partial.visible_extent`.
    threshold, clip, classifier
        See :func:`assess`.

    Returns
    -------
    result : skyline.dp.DPResult
        ``rows`` NaN outside the assessed extent (all NaN for ``no_horizon``).
    assessment : Assessment
    """
    from dataclasses import replace

    from skyline.dp import shortest_path
    from skyline.edgeless.dcsi import mdcsi

    score = np.asarray(score, dtype=np.float64)
    cost = np.asarray(cost, dtype=np.float64)
    if cost.shape != score.shape:
        raise ValueError(f"cost has shape {cost.shape}, score {score.shape}")
    ms = mdcsi(score, m=m, c=c)
    start, end = 0, score.shape[1] - 1
    if partial:
        vs, ve = _partial.visible_extent(ms, window, rel_level, min_contrast, snap)
        if vs >= 0:
            start, end = vs, ve
    res = shortest_path(cost, delta=delta, link_weight=link_weight, start_col=start, end_col=end)
    a = assess(
        ms,
        res,
        verifier,
        threshold=threshold,
        extent=partial,
        window=window,
        rel_level=rel_level,
        min_contrast=min_contrast,
        snap=snap,
        clip=clip,
        classifier=classifier,
    )
    return replace(res, rows=apply_extent(res.rows, a)), a


def follows_border(rows, height, tol=1.5, share=0.8):
    """Whether a path runs along the image's top or bottom border over most of its extent.

    Such a path is what the DP returns when the photo holds no sky (top border) or no
    ground (bottom border): it is not a horizon (ours). ``tol``: rows from the border
    that count as on it; ``share``: the share of the path's columns that must be on one
    border.

    Parameters
    ----------
    rows : ndarray (W,)
        The path (NaN outside its extent).
    height : int
    tol : float
    share : float

    Returns
    -------
    bool
    """
    r = np.asarray(rows, dtype=np.float64)
    r = r[np.isfinite(r)]
    if r.size == 0:
        return False
    top = (r <= tol).mean()
    bottom = (r >= float(height) - 1.0 - tol).mean()
    return bool(max(top, bottom) >= share)


def context_extent(evidence, min_run=0.05, path_cost=None, edge_cost=None):
    """Visible extent from the context network's column evidence (ours).

    Only runs of columns *at the image's left or right edge* that the network finds all
    sky or all ground, at least ``min_run`` of the width long, are cut (strong evidence:
    a skyline that leaves the frame at a side); gaps inside the photo are bridged by the
    path. With ``path_cost`` and ``edge_cost``, a side run along which the path's mean
    nodal cost is at most ``edge_cost`` is kept: the DCSI and the edges find a clear ridge
    there, and the network, not the skyline, is what is missing (a thin band of sky
    above the skyline's highest point, where the network sees no sky at all;
    docs/context-detector.md, "Thin skies"). A run where a slope rises above the top edge
    holds no ridge for the path to follow, and is still cut.

    Parameters
    ----------
    evidence : ColumnEvidence
        :func:`skyline.context.column_evidence` of the photo.
    min_run : float
        Shortest run cut, as a share of the width.
    path_cost : array_like (W,), optional
        The path's mean nodal cost in each column (NaN where it has none).
    edge_cost : float, optional
        The largest mean nodal cost of a run that is kept; None: every run is cut.

    Returns
    -------
    (int, int)
        First and last column of the extent; ``(-1, -1)`` when no column has a skyline.
    """
    none = np.asarray(evidence.sky_col, bool) | np.asarray(evidence.ground_col, bool)
    w = none.size
    has = np.flatnonzero(~none)
    if has.size == 0:
        return -1, -1
    start, end = int(has[0]), int(has[-1])
    run = max(1, int(np.ceil(min_run * w)))
    if start < run or _clear_ridge(path_cost, 0, start, edge_cost):
        start = 0
    if w - 1 - end < run or _clear_ridge(path_cost, end + 1, w, edge_cost):
        end = w - 1
    return start, end


def _clear_ridge(path_cost, lo, hi, edge_cost):
    """Whether the path's mean nodal cost over columns ``lo .. hi - 1`` is at most
    ``edge_cost`` (False without a cost, a limit or a finite cost there)."""
    if path_cost is None or edge_cost is None:
        return False
    c = np.asarray(path_cost, dtype=np.float64)[lo:hi]
    c = c[np.isfinite(c)]
    return bool(c.size) and float(c.mean()) <= float(edge_cost)


def assess_context(
    evidence,
    rows,
    height,
    *,
    threshold=0.5,
    no_horizon_share=0.9,
    min_run=0.05,
    agreement_floor=0.85,
    border_tol=1.5,
    border_share=0.8,
    path_cost=None,
    edge_cost=0.5,
):
    """Confidence, verdict and visible extent of a path from the context network (ours).

    The extent is cut and ``no_horizon`` answered only on strong evidence, so that a
    correct full-width skyline is never thrown away:

    * ``no_horizon`` when at least ``no_horizon_share`` of the columns hold no skyline to
      the network (``evidence.skyline_col`` False: no confident sky or no confident
      ground in them, :func:`skyline.context.column_evidence`), or the path follows the
      top or bottom border (:func:`follows_border`);
    * but not when the sky is only thin: more than ``1 - no_horizon_share`` of the columns
      hold confident ground and, above the path, sky the network is not sure of
      (``evidence.weak_col``), and the path's mean nodal cost (``path_cost``, the DCSI and
      edge fusion with the band) is at most ``edge_cost``, a clear ridge. A band of sky a
      few dozen rows high at the photo's top is where the network stays between 0.5 and
      ``confident`` although the skyline below it is plain; the sky-only and ground-only
      crops it stays unsure on (a hazy far ridge at a ground-only crop's top) have paths
      of higher cost (docs/context-detector.md, "Thin skies");
    * the extent is cut only at runs at the image's sides, and not where the path follows
      a clear ridge (:func:`context_extent`);
    * ``confidence`` is the mean agreement between the path and the network's
      segmentation over the extent, mapped linearly from ``agreement_floor`` (0) to 1
      (1); ``horizon`` when ``confidence >= threshold``, else ``unreliable``.

    Parameters
    ----------
    evidence : ColumnEvidence
        :func:`skyline.context.column_evidence` of the photo with ``rows``.
    rows : ndarray (W,)
        The full-width path.
    height : int
        Image height.
    threshold : float
        Minimum confidence of the ``horizon`` verdict.
    no_horizon_share : float
        Share of columns without a skyline that makes the verdict ``no_horizon``.
    min_run : float
        Shortest side run cut from the extent, as a share of the width
        (:func:`context_extent`).
    agreement_floor : float
        The agreement mapped to confidence 0.
    border_tol, border_share : float
        :func:`follows_border`'s ``tol`` and ``share``.
    path_cost : array_like (W,), optional
        The path's mean nodal cost in each column (NaN where it has none); None: the
        verdict and the extent from the network alone.
    edge_cost : float or None
        The largest mean nodal cost of a clear ridge (0.5: the 95th percentile of the
        real photos' paths is 0.58, the 5th of their ground-only crops' 0.57); None: the
        network alone.

    Returns
    -------
    Assessment
    """
    rows = np.asarray(rows, dtype=np.float64)
    if not np.isfinite(rows).any():
        return Assessment(0.0, "no_horizon", -1, -1)
    if follows_border(rows, height, border_tol, border_share):
        return Assessment(0.0, "no_horizon", -1, -1)
    no_skyline = ~np.asarray(evidence.skyline_col, bool)
    ridge = path_cost is not None and edge_cost is not None
    if no_skyline.mean() >= no_horizon_share and not (
        ridge
        and evidence.weak_col is not None
        and np.mean(evidence.weak_col) > 1.0 - no_horizon_share
        and _clear_ridge(path_cost, 0, rows.size, edge_cost)
    ):
        return Assessment(0.0, "no_horizon", -1, -1)
    start, end = context_extent(
        evidence, min_run, path_cost if ridge else None, edge_cost if ridge else None
    )
    if start < 0:
        return Assessment(0.0, "no_horizon", -1, -1)
    agree = np.asarray(evidence.agreement, dtype=np.float64)[start : end + 1]
    agree = agree[np.isfinite(agree)]
    a = float(agree.mean()) if agree.size else 0.0
    conf = float(np.clip((a - agreement_floor) / (1.0 - agreement_floor), 0.0, 1.0))
    return Assessment(conf, "horizon" if conf >= threshold else "unreliable", start, end)
