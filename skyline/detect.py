"""``skyline.detect(image)``: the skyline of one photo, with the shipped default model.

Methods (``method=``), named as in the thesis tables (4.4 - 4.6)::

    {clf}-{map}[+{fusion}]     clf    = svm | cnn        (3.4.1)
                               map    = dcsi | mdcsi     (3.5.1 / eq. 3.13)
                               fusion = canny | msee | gr (4.5.5: eqs. 4.2 / 4.3 / 3.11)

e.g. ``"svm-mdcsi"`` (edge-less, Table 4.4), ``"svm-dcsi+canny"`` (the thesis's best
fusion, Table 4.6). ``"default"`` is the method recorded in the shipped model card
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
from .image import load_image, to_gray

__all__ = ["Detection", "detect", "parse_method", "default_model", "model_card", "METHODS",
           "MODELS_DIR", "VERIFIERS", "shipped_verifiers", "probe_image", "PROBE_POINTS"]

MODELS_DIR = Path(__file__).resolve().parent / "models"
CARD = MODELS_DIR / "model_card.json"
#: The shipped path verifiers: one classifier per method, keyed by the method name.
VERIFIERS = MODELS_DIR / "verifiers.npz"
_METHOD_RE = re.compile(r"^(svm|cnn)-(dcsi|mdcsi)(?:\+(canny|msee|gr))?$")
METHODS = tuple(f"{c}-{m}{'+' + f if f else ''}" for c in ("svm", "cnn") for m in ("dcsi", "mdcsi")
                for f in ("", "canny", "msee", "gr"))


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


def _defaults():
    try:
        return dict(model_card().get("parameters", {}))
    except FileNotFoundError:
        return {}


def detect(image, method="default", model=None, *, score_norm=None, m=None, c=None,
           boost=None, w2=None, delta=None, link_weight=None, edges=None, gr=None,
           verifier="shipped", partial=True, threshold=None, score=None):
    """Detect the skyline of ``image`` (array of any layout / dtype, or a file path).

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
    confidence of the ``horizon`` verdict (default: the shipped card's, else 0.5). ``score``: the precomputed DCSI of ``image``
    with the method's model and ``score_norm`` (3.5.1; computed when not given).
    """
    shipped_setup = (model is None and score_norm is None and m is None and c is None and boost is None
                     and w2 is None and delta is None and link_weight is None and edges is None
                     and gr is None and score is None)
    if isinstance(image, (str, Path)):
        image = load_image(image)
    t0 = time.perf_counter()
    p = _defaults()
    if method == "default":
        method = p.get("method", "svm-dcsi+canny")
        if model is not None:  # the shipped method, with the given model's classifier
            method = ("cnn" if _dcsi._is_cnn(model) else "svm") + method[3:]
    clf, kind, fusion = parse_method(method)
    if model is not None and (clf == "cnn") != _dcsi._is_cnn(model):
        raise ValueError(f"method {method!r} needs a {clf} model")
    if model is None:
        model = default_model(clf)
    score_norm = score_norm or p.get("score_norm", "minmax")
    m = int(p.get("m", 75) if m is None else m)
    c = float(p.get("c", 0.0) if c is None else c)
    boost = float(p.get("boost", 0.5) if boost is None else boost)
    w2 = float(p.get("w2", 0.5) if w2 is None else w2)
    delta = int(p.get("delta", 1) if delta is None else delta)
    link_weight = float(p.get("link_weight", 0.0) if link_weight is None else link_weight)

    gray = to_gray(image)
    score = _dcsi.dcsi(gray, model, score_norm) if score is None else np.asarray(score, np.float64)
    if kind == "mdcsi":
        score = _dcsi.mdcsi(score, m=m, c=c)
    if fusion is None:
        cost = _dcsi.score_to_cost(score)
    elif fusion == "gr":
        cost = _fusion.gradient_fused_cost(score, _fusion.gr_map(gray, p) if gr is None else gr, w2)
    else:
        e = _fusion.edge_map(gray, fusion, p) if edges is None else edges
        cost = _fusion.boosted_cost(score, e, boost)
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
