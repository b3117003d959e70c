"""``skyline.detect(image)``: the skyline of one photo, with the shipped default model.

Methods (``method=``), named as in the thesis tables (4.4 - 4.6)::

    {clf}-{map}[+{fusion}]     clf    = svm | cnn        (3.4.1)
                               map    = dcsi | mdcsi     (3.5.1 / eq. 3.13)
                               fusion = canny | msee | gr (4.5.5: eqs. 4.2 / 4.3 / 3.11)

e.g. ``"svm-mdcsi"`` (edge-less, Table 4.4), ``"svm-dcsi+canny"`` (the thesis's best
fusion, Table 4.6).

Context-aware methods (ours, beyond the thesis; :mod:`skyline.context`) put ``ctx+`` in
front of a thesis method (``"ctx+svm-dcsi+canny"``) or of ``bnd+{canny,msee}`` (the
context network's own boundary score fused with edges): the nodal cost is the base
method's plus ``ctx_weight`` times the context band cost of the sky network run on the
downscaled photo, the path runs over the whole width, and the verdict, confidence and
extent come from the network's segmentation (:func:`skyline.confidence.assess_context`:
the extent is cut, or ``no_horizon`` answered, only on strong evidence). ``"default"`` is the method recorded in the shipped model card
(chosen by measured accuracy on real photos, see ``skyline/models/model_card.json``).

The result is a :class:`Detection`: per-column rows (float32, NaN where no skyline),
the method, the path cost statistics of the DP (eqs. 4.4 / 4.5: mean and standard
deviation of the nodal costs along the path), the **visible extent**, the
**confidence** and the **verdict** (:mod:`skyline.confidence`), and the seconds taken:

1. the visible extent ``start_col..end_col`` comes from the column means of the mDCSI
   (5.2, :func:`skyline.partial.visible_extent`; the whole width when no column stands
   out) and the DP runs between those columns (``rows`` NaN outside them);
2. the path statistics over the extent are judged by the shipped verifier of the method
   (``skyline/models/verifiers.npz``, :data:`VERIFIERS`: 2-D Gaussians on (mean, std)
   with the classes ``good`` / ``faulty`` / ``no_horizon``, 4.5.7 / 5.1, trained by the
   workflow rule ``detect_verifiers`` on paths of the shipped model, see the model card):
   ``confidence`` is the posterior of ``good``; the verdict is ``no_horizon`` (rows all
   NaN, extent ``-1, -1``) when that class wins or no path exists, ``horizon`` when
   ``confidence >= threshold`` (0.5) and ``unreliable`` otherwise
   (:func:`skyline.confidence.assess`; statistics atypical of every good training path
   lose confidence, see there). A score map without any contrast (a featureless image:
   every patch scored alike) is ``no_horizon`` (ours).

A shipped verifier only fits the cost scale of the shipped model and parameters. When
there is none for the result (a method without a shipped verifier, ``model=`` given, or a
parameter overridden), ``confidence`` is NaN and the verdict comes from the no-path check
alone: ``no_horizon`` when the DP found no path, else ``horizon`` (unverified). Pass
``verifier=`` (a :class:`skyline.verify.GaussianClassifier`, a dict of them or an
``.npz`` of :func:`skyline.verify.save_classifiers`) to judge such results yourself, or
``verifier=None`` to skip the verification.
"""

from __future__ import annotations

import functools
import json
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import confidence as _confidence
from . import dcsi as _dcsi
from . import fusion as _fusion
from . import partial as _partial
from . import verify as _verify
from .image import MAX_PIXELS, check_image, load_image, to_gray

__all__ = ["Detection", "detect", "parse_method", "parse_context", "default_context_model", "boundary_score", "default_model", "model_card", "METHODS",
           "MODELS_DIR", "VERIFIERS", "shipped_verifiers", "probe_image", "PROBE_POINTS"]

MODELS_DIR = Path(__file__).resolve().parent / "models"
CARD = MODELS_DIR / "model_card.json"
#: The shipped path verifiers: one classifier per method, keyed by the method name.
VERIFIERS = MODELS_DIR / "verifiers.npz"
_METHOD_RE = re.compile(r"^(svm|cnn)-(dcsi|mdcsi)(?:\+(canny|msee|gr))?$")
THESIS_METHODS = tuple(f"{c}-{m}{'+' + f if f else ''}" for c in ("svm", "cnn") for m in ("dcsi", "mdcsi")
                       for f in ("", "canny", "msee", "gr"))
#: Context-aware methods (ours): ``ctx+`` a thesis method, or the network's boundary score
#: fused with edges.
CONTEXT_METHODS = ("ctx+bnd+canny", "ctx+bnd+msee") + tuple(f"ctx+{m}" for m in THESIS_METHODS)
METHODS = THESIS_METHODS + CONTEXT_METHODS


# pixels of :func:`probe_image` whose raw scores the model card records
PROBE_POINTS = ((0, 0), (5, 17), (18, 30), (21, 40), (30, 63), (39, 11))


def probe_image():
    """A fixed analytic 40x64 test image (a bright sky over a ridge over textured ground)
    on which the model card records each shipped model's raw scores (:data:`PROBE_POINTS`)."""
    r, c = np.mgrid[0:40, 0:64].astype(np.float64)
    ridge = 18 + 5 * np.sin(c / 7.0)
    sky = 0.8 + 0.05 * np.cos(c / 5.0) - 0.002 * r
    ground = 0.35 + 0.1 * np.sin(1.3 * c + 0.7 * r) * np.cos(0.9 * r)
    return np.where(r >= ridge, ground, sky)


@dataclass(frozen=True)
class Detection:
    """A detected skyline.

    ``rows`` float32 (W,): skyline row per column, NaN outside ``[start_col, end_col]``
    (all NaN for the verdict ``no_horizon``); ``method``; ``cost_mean`` / ``cost_std``:
    nodal cost statistics along the path over the extent (eqs. 4.4 / 4.5, what the
    verifier judged); ``total_cost``; ``start_col`` / ``end_col``: inclusive visible
    extent (``-1`` for ``no_horizon``); ``confidence``: posterior probability in [0, 1]
    that the path is good (4.5.7), NaN when unverified; ``verdict``: ``"horizon"``,
    ``"no_horizon"`` or ``"unreliable"``; ``seconds``: wall time of the detection (from
    the loaded image to the verdict).
    """

    rows: np.ndarray
    method: str
    cost_mean: float
    cost_std: float
    total_cost: float
    start_col: int
    end_col: int
    seconds: float
    confidence: float = float("nan")
    verdict: str = "horizon"

    def as_record(self, image_id=""):
        """One row of the Paths contract (``skyline.io.write_paths``), plus
        ``confidence`` and ``verdict``."""
        return dict(image_id=str(image_id), method=self.method, rows=self.rows,
                    start_col=self.start_col, end_col=self.end_col, cost_mean=self.cost_mean,
                    cost_std=self.cost_std, seconds=self.seconds, confidence=self.confidence,
                    verdict=self.verdict)


def parse_method(method):
    """``"svm-dcsi+canny"`` -> ``("svm", "dcsi", "canny")`` (fusion ``None`` if absent)."""
    m = _METHOD_RE.match(str(method))
    if not m:
        raise ValueError(f"unknown method {method!r}; use 'default' or one of {', '.join(METHODS)}")
    return m.group(1), m.group(2), m.group(3)


@functools.lru_cache(maxsize=1)
def model_card():
    """The shipped model card (``skyline/models/model_card.json``) as a dict."""
    if not CARD.is_file():
        raise FileNotFoundError(f"{CARD}: the shipped model card is missing "
                                "(the workflow rule `export_model` writes it)")
    return json.loads(CARD.read_text())


@functools.lru_cache(maxsize=4)
def default_model(kind="svm"):
    """The shipped model of classifier ``kind`` (``"svm"`` or ``"cnn"``)."""
    card = model_card()
    entry = card["models"].get(kind)
    if entry is None:
        raise ValueError(f"no shipped {kind} model (the card lists {sorted(card['models'])})")
    model, _ = _dcsi.load_model(MODELS_DIR / entry["file"])
    return model


def shipped_verifiers():
    """The shipped verifiers ``({method: GaussianClassifier}, meta)`` of
    :data:`VERIFIERS` (``({}, {})`` when the file is absent); read without pickle."""
    return _shipped_verifiers(VERIFIERS)


@functools.lru_cache(maxsize=2)
def _shipped_verifiers(path):
    if not Path(path).is_file():
        return {}, {}
    return _verify.load_classifiers(path)


def _verifier_for(verifier, method, shipped_setup):
    """The classifier that judges a result of ``method`` (None: unverified)."""
    if verifier is None:
        return None
    if isinstance(verifier, str) and verifier == "shipped":
        if not shipped_setup:
            return None
        return shipped_verifiers()[0].get(method)
    if isinstance(verifier, (str, Path)):
        verifier, _ = _verify.load_classifiers(verifier)
    if isinstance(verifier, dict) and method in verifier:
        return verifier[method]
    return _confidence.select_verifier(verifier)


def _card_threshold():
    try:
        return float(model_card().get("verifiers", {}).get("threshold", 0.5))
    except FileNotFoundError:
        return 0.5


#: The card of the shipped sky context network (rule ``export_context``): its training
#: data, cross-validated figures, detection parameters and whether it won the default.
CONTEXT_CARD = MODELS_DIR / "context_card.json"


@functools.lru_cache(maxsize=1)
def context_card():
    """The shipped context network's card as a dict (``{}`` when there is none)."""
    if not CONTEXT_CARD.is_file():
        return {}
    return json.loads(CONTEXT_CARD.read_text())


def _defaults():
    """The shipped parameters: the thesis model card's, with the context card's
    ``context`` parameters, and its method as the default when it won the grouped
    cross-validation on real photos (``context_card()["default"]``)."""
    try:
        p = dict(model_card().get("parameters", {}))
    except FileNotFoundError:
        p = {}
    cc = context_card()
    if cc:
        p["context"] = dict(cc.get("parameters", {}))
        if cc.get("default"):
            p["thesis_method"] = p.get("method")
            p["method"] = cc["method"]
    return p


def parse_context(method):
    """``"ctx+svm-dcsi+canny"`` -> ``(True, "svm-dcsi+canny")``; a thesis method ->
    ``(False, method)``. Raises ValueError for an unknown method."""
    method = str(method)
    if method.startswith("ctx+"):
        base = method[4:]
        if base in ("bnd+canny", "bnd+msee"):
            return True, base
        parse_method(base)
        return True, base
    parse_method(method)
    return False, method


@functools.lru_cache(maxsize=1)
def default_context_model():
    """The shipped sky context network (:mod:`skyline.context`) and its metadata."""
    from . import context as _context

    card = context_card()
    if not card:
        raise ValueError(f"no shipped context network ({CONTEXT_CARD} is missing; the workflow "
                         "rule `export_context` writes it)")
    return _context.load(MODELS_DIR / card["file"])


def boundary_score(p_sky):
    """The context network's own boundary score in [0, 1]: the drop of ``p_sky`` from one
    row to the next, ``max(0, p[i-1] - p[i])``, divided by its column maximum (ours)."""
    p = np.asarray(p_sky, dtype=np.float64)
    d = np.zeros_like(p)
    d[1:] = np.clip(p[:-1] - p[1:], 0.0, None)
    return d / np.maximum(d.max(axis=0, keepdims=True), 1e-6)


def detect(image, method="default", model=None, *, score_norm=None, m=None, c=None,
           boost=None, w2=None, delta=None, link_weight=None, edges=None, gr=None,
           verifier="shipped", partial=True, threshold=None, score=None, context_model=None,
           ctx_weight=None, ctx_tau=None, context_params=None):
    """Detect the skyline of ``image`` (array of any layout / dtype, or a file path).

    The image is checked first (:func:`skyline.image.check_image`): an empty, 2-channel,
    non-image dtype, smaller than 32x32 or larger than 100-megapixel input raises
    :class:`skyline.errors.BadInputError` naming it.

    ``method``: see the module docstring. ``model``: an SVM / CNN model (default: the
    shipped one of the method's classifier). The other keywords override the shipped
    parameters: ``score_norm`` (3.5.1), ``m`` / ``c`` (eq. 3.13), ``boost`` (``b``, eqs.
    4.2 / 4.3), ``w2`` (eq. 3.11), ``delta`` / ``link_weight`` (3.5.3, eq. 3.15).
    ``edges`` / ``gr``: precomputed edge map / G_r cost for the fusions (computed from the
    image with :mod:`skyline.edges` / :mod:`skyline.costs` when not given).
    ``verifier``: ``"shipped"`` (the shipped verifier of the method, used only with the
    shipped model and parameters), a classifier / dict / ``.npz`` path, or None (no
    verification: confidence NaN). ``partial``: find the visible extent (5.2) and run
    the DP between its columns; False: the whole width. ``threshold``: minimum
    confidence of the ``horizon`` verdict (default: the shipped card's, else 0.5).
    ``score``: the precomputed DCSI of ``image`` with the method's model and
    ``score_norm`` (3.5.1; computed when not given). ``context_model``: the sky network
    of a ``ctx+`` method (default: the shipped one); ``ctx_weight`` / ``ctx_tau``: weight
    and band width of its cost (:func:`skyline.context.context_cost`); ``context_params``:
    a dict overriding the shipped context parameters (``work_width``, ``weight``, ``tau``,
    ``margin``, ``flip``, ``threshold``, ``agreement_floor``, ``no_horizon_share``, ``min_run``,
    ``evidence_nats``: the DCSI and edges are computed only within that many nats of the
    network's best split, :func:`skyline.context.evidence_region`; None: the whole image).
    """
    shipped_setup = (model is None and score_norm is None and m is None and c is None and boost is None
                     and w2 is None and delta is None and link_weight is None and edges is None
                     and gr is None and score is None)
    # refuse what is no photo before any work (skyline.image.check_image: shape, dtype, size)
    source = str(image) if isinstance(image, (str, Path)) else "image"
    if isinstance(image, (str, Path)):
        image = load_image(image, max_pixels=MAX_PIXELS)
    image = check_image(image, source)
    t0 = time.perf_counter()
    p = _defaults()
    if method == "default":
        method = p.get("method", "svm-dcsi+canny")
        if model is not None and not method.startswith("ctx+"):  # the shipped method, with the given model's classifier
            method = ("cnn" if _dcsi._is_cnn(model) else "svm") + method[3:]
    use_ctx, base = parse_context(method)
    if use_ctx:
        return _detect_context(image, method, base, model, p, t0, score_norm=score_norm, boost=boost,
                               delta=delta, link_weight=link_weight, edges=edges, threshold=threshold,
                               score=score, context_model=context_model, ctx_weight=ctx_weight,
                               ctx_tau=ctx_tau, verifier=verifier, context_params=context_params)
    _, kind, _ = parse_method(method)
    m = int(p.get("m", 75) if m is None else m)
    c = float(p.get("c", 0.0) if c is None else c)
    delta = int(p.get("delta", 1) if delta is None else delta)
    link_weight = float(p.get("link_weight", 0.0) if link_weight is None else link_weight)

    score, cost = _thesis_cost(to_gray(image), method, model, p, score=score, score_norm=score_norm, m=m, c=c,
                               boost=boost, w2=w2, edges=edges, gr=gr)
    from .dp import shortest_path

    # visible extent from the mDCSI's column means (5.2); the DP runs between its columns
    ms = score if kind == "mdcsi" else _dcsi.mdcsi(score, m=m, c=c)
    start, end = 0, score.shape[1] - 1
    if partial:
        vs, ve = _partial.visible_extent(ms)
        if vs >= 0:
            start, end = vs, ve
    res = shortest_path(cost, delta=delta, link_weight=link_weight, start_col=start, end_col=end)
    clf = _verifier_for(verifier, method, shipped_setup)
    if not np.ptp(score) > 1e-12:  # featureless: every patch scored alike, no horizon evidence
        a = _confidence.Assessment(0.0 if clf is not None else float("nan"), "no_horizon", -1, -1)
    elif clf is not None:
        if threshold is None:
            threshold = shipped_verifiers()[1].get("threshold", _card_threshold())
        a = _confidence.assess(ms, res, clf, threshold=threshold, extent=False)
    else:  # unverified: the no-path check alone
        found = res.start_col >= 0 and np.isfinite(res.cost_mean)
        a = _confidence.Assessment(float("nan"), "horizon" if found else "no_horizon",
                                   res.start_col if found else -1, res.end_col if found else -1)
    if a.verdict != "no_horizon" and _confidence.follows_border(res.rows, score.shape[0]):
        # a path along the top or bottom border is not a horizon (ours)
        a = _confidence.Assessment(0.0 if clf is not None else float("nan"), "no_horizon", -1, -1)
    rows = _confidence.apply_extent(res.rows, a)
    return Detection(rows=rows, method=method, cost_mean=res.cost_mean, cost_std=res.cost_std,
                     total_cost=res.total_cost, start_col=a.start_col, end_col=a.end_col,
                     seconds=time.perf_counter() - t0, confidence=a.confidence, verdict=a.verdict)


def _thesis_cost(gray, method, model, p, *, score=None, score_norm=None, m=None, c=None, boost=None, w2=None,
                 edges=None, gr=None, region=None):
    """Score map and DP nodal cost of thesis method ``method`` on ``gray``: the DCSI (3.5.1),
    the mDCSI (eq. 3.13) for ``*-mdcsi``, then ``1 - S`` (eqs. 3.12 / 3.14) or the fusion
    with edges / G_r (eqs. 4.2 / 4.3 / 3.11). Keywords left None take the shipped
    parameters ``p``; ``score`` / ``edges`` / ``gr`` are used when given. ``region``: the
    DCSI and the edges are computed only there (:func:`skyline.context.evidence_region`)."""
    clf, kind, fusion = parse_method(method)
    if model is not None and (clf == "cnn") != _dcsi._is_cnn(model):
        raise ValueError(f"method {method!r} needs a {clf} model")
    if score is None:
        model = default_model(clf) if model is None else model
        score = _dcsi.dcsi(gray, model, score_norm or _score_norm(p, clf), region=region)
    score = np.asarray(score, np.float64)
    if kind == "mdcsi":
        score = _dcsi.mdcsi(score, m=int(p.get("m", 75) if m is None else m),
                            c=float(p.get("c", 0.0) if c is None else c))
    if fusion is None:
        cost = _dcsi.score_to_cost(score)
    elif fusion == "gr":
        cost = _fusion.gradient_fused_cost(score, _fusion.gr_map(gray, p) if gr is None else gr,
                                           float(p.get("w2", 0.5) if w2 is None else w2))
    else:
        e = _fusion.edge_map(gray, fusion, p, region=region) if edges is None else edges
        cost = _fusion.boosted_cost(score, e, float(p.get("boost", 0.5) if boost is None else boost))
    return score, cost


def _score_norm(p, clf):
    norm = p.get("score_norm", "minmax")
    return norm.get(clf, "minmax") if isinstance(norm, dict) else norm


def _detect_context(image, method, base, model, p, t0, *, score_norm, boost, delta, link_weight, edges,
                    threshold, score, context_model, ctx_weight, ctx_tau, verifier, context_params=None):
    """:func:`detect` for a ``ctx+`` method (see the module docstring)."""
    import cv2

    from . import context as _context
    from .dp import shortest_path

    cp = {**p.get("context", {}), **(context_params or {})}
    net = context_model if context_model is not None else default_context_model()[0]
    work_width = int(cp.get("work_width", 256))
    weight = float(cp.get("weight", 1.0) if ctx_weight is None else ctx_weight)
    tau = float(cp.get("tau", 4.0) if ctx_tau is None else ctx_tau)
    delta = int(p.get("delta", 1) if delta is None else delta)
    link_weight = float(p.get("link_weight", 0.0) if link_weight is None else link_weight)

    gray = to_gray(image)
    H, W = gray.shape
    p_small = _context.sky_probability(image, net, work_width, full_size=False, flip=bool(cp.get("flip", False)))
    p_sky = cv2.resize(p_small, (W, H), interpolation=cv2.INTER_LINEAR) if p_small.shape != (H, W) else p_small
    split = _context.relative_split_cost(p_sky, rows_per_unit=H / p_small.shape[0])
    band = _context.band_cost(split, tau=tau, margin=float(cp.get("margin", 0.0)))
    # the fine evidence only where the band leaves the decision to it (evidence_region)
    nats = cp.get("evidence_nats")
    region = None if nats is None else _context.evidence_region(split, float(nats))
    if region is not None and region.all():
        region = None
    if base.startswith("bnd+"):
        fusion = base[4:]
        e = _fusion.edge_map(gray, fusion, p, region=region) if edges is None else edges
        cost = _fusion.boosted_cost(boundary_score(p_sky), e, float(p.get("boost", 0.5) if boost is None else boost))
    else:
        _, cost = _thesis_cost(gray, base, model, p, score=score, score_norm=score_norm, boost=boost, edges=edges,
                               region=region)
    cost = cost + weight * band
    res = shortest_path(cost, delta=delta, link_weight=link_weight)
    ev = _context.column_evidence(p_sky, res.rows)
    if verifier is None:
        a = _confidence.Assessment(float("nan"), "horizon" if res.found else "no_horizon",
                                   0 if res.found else -1, W - 1 if res.found else -1)
    else:
        kw = {k: cp[k] for k in ("no_horizon_share", "min_run", "agreement_floor") if k in cp}
        thr = float(cp.get("threshold", 0.5) if threshold is None else threshold)
        a = _confidence.assess_context(ev, res.rows, H, threshold=thr, **kw)
    rows = _confidence.apply_extent(res.rows, a)
    return Detection(rows=rows, method=method, cost_mean=res.cost_mean, cost_std=res.cost_std,
                     total_cost=res.total_cost, start_col=a.start_col, end_col=a.end_col,
                     seconds=time.perf_counter() - t0, confidence=a.confidence, verdict=a.verdict)


class _CallableModule(type(sys.modules[__name__])):
    """``skyline.detect`` is both this module and the function: once the submodule is
    imported, the package attribute ``skyline.detect`` is the module, so the module
    forwards calls to :func:`detect` and ``skyline.detect(image)`` always works."""

    def __call__(self, *args, **kwargs):
        return detect(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
