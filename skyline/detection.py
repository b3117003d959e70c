"""``skyline.detect(image)``: the skyline of one photo, with the shipped default model.

``skyline.detect`` is :func:`detect` of this module (``skyline.detection``), exported by the
package; its parameters are one frozen :class:`DetectParams`.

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
extent come from the network's segmentation (:func:`skyline.confidence.assess.assess_context`:
the extent is cut, or ``no_horizon`` answered, only on strong evidence). ``"default"`` is the method recorded in the shipped model card
(chosen by measured accuracy on real photos, see ``skyline/models/model_card.json``).

The result is a :class:`Detection`: per-column rows (float32, NaN where no skyline),
the method, the path cost statistics of the DP (eqs. 4.4 / 4.5: mean and standard
deviation of the nodal costs along the path), the **visible extent**, the
**confidence** and the **verdict** (:mod:`skyline.confidence.assess`), and the seconds taken:

1. the visible extent ``start_col..end_col`` comes from the column means of the mDCSI
   (5.2, :func:`skyline.confidence.partial.visible_extent`; the whole width when no column stands
   out) and the DP runs between those columns (``rows`` NaN outside them);
2. the path statistics over the extent are judged by the shipped verifier of the method
   (``skyline/models/verifiers.npz``, :data:`VERIFIERS`: 2-D Gaussians on (mean, std)
   with the classes ``good`` / ``faulty`` / ``no_horizon``, 4.5.7 / 5.1, trained by the
   workflow rule ``detect_verifiers`` on paths of the shipped model, see the model card):
   ``confidence`` is the posterior of ``good``; the verdict is ``no_horizon`` (rows all
   NaN, extent ``-1, -1``) when that class wins or no path exists, ``horizon`` when
   ``confidence >= threshold`` (0.5) and ``unreliable`` otherwise
   (:func:`skyline.confidence.assess.assess`; statistics atypical of every good training path
   lose confidence, see there). A score map without any contrast (a featureless image:
   every patch scored alike) is ``no_horizon`` (ours).

A shipped verifier only fits the cost scale of the shipped model and parameters. When
there is none for the result (a method without a shipped verifier, ``model=`` given, or a
cost parameter overridden, :meth:`DetectParams.overrides_cost`), ``confidence`` is NaN and the verdict comes from the no-path check
alone: ``no_horizon`` when the DP found no path, else ``horizon`` (unverified). Pass
``verifier=`` (a :class:`skyline.verify.GaussianClassifier`, a dict of them or an
``.npz`` of :func:`skyline.confidence.verify.save_classifiers`) to judge such results yourself, or
``verifier=None`` to skip the verification.
"""

from __future__ import annotations

import functools
import json
import re
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from skyline.confidence import assess as _confidence
from skyline.edgeless import dcsi as _dcsi
from skyline.edgeless import fusion as _fusion
from skyline.confidence import partial as _partial
from skyline.confidence import verify as _verify
from skyline.data.image import MAX_PIXELS, check_image, clahe, load_image, to_gray

__all__ = ["Detection", "DetectParams", "DEFAULT_MAX_WORK_PIXELS", "detect", "detect_band_weights", "shipped_parameters", "working_shape", "parse_method", "parse_context", "default_context_model", "default_context_patches", "boundary_score", "default_model", "model_card", "METHODS",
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
    on which the model card records each shipped model's raw scores (:data:`PROBE_POINTS`).

    Returns
    -------
    ndarray of float64 (40, 64)
        Grey values in [0, 1].
    """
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
        """One row of the Paths contract (``skyline.data.io.write_paths``), plus
        ``confidence`` and ``verdict``.

        Parameters
        ----------
        image_id : str
            The row's ``image_id``.

        Returns
        -------
        dict
            ``image_id``, ``method``, ``rows`` float32 (W,), ``start_col``, ``end_col``,
            ``cost_mean``, ``cost_std``, ``seconds``, ``confidence``, ``verdict``.
        """
        return dict(image_id=str(image_id), method=self.method, rows=self.rows,
                    start_col=self.start_col, end_col=self.end_col, cost_mean=self.cost_mean,
                    cost_std=self.cost_std, seconds=self.seconds, confidence=self.confidence,
                    verdict=self.verdict)


def parse_method(method):
    """The parts of a thesis method name (4.5.5: classifier, score map, fusion).

    Parameters
    ----------
    method : str
        E.g. ``"svm-dcsi+canny"``, ``"cnn-mdcsi"``.

    Returns
    -------
    classifier : str
        ``"svm"`` or ``"cnn"``.
    score : str
        ``"dcsi"`` or ``"mdcsi"``.
    fusion : str or None
        ``"canny"``, ``"msee"``, ``"gr"``, or None if absent.

    Raises
    ------
    ValueError
        An unknown method.
    """
    m = _METHOD_RE.match(str(method))
    if not m:
        raise ValueError(f"unknown method {method!r}; use 'default' or one of {', '.join(METHODS)}")
    return m.group(1), m.group(2), m.group(3)


@functools.lru_cache(maxsize=1)
def model_card():
    """The shipped model card (``skyline/models/model_card.json``) as a dict.

    Returns
    -------
    dict
        Its ``models`` (file, training facts and probe scores per classifier),
        ``parameters``, the ``selection`` of the default method on ``selection_datasets``
        and the ``verifiers``.

    Raises
    ------
    FileNotFoundError
        When the card is missing.
    """
    if not CARD.is_file():
        raise FileNotFoundError(f"{CARD}: the shipped model card is missing "
                                "(the workflow rule `export_model` writes it)")
    return json.loads(CARD.read_text())


@functools.lru_cache(maxsize=4)
def default_model(kind="svm"):
    """The shipped patch classifier of a kind (3.4), as the model card names it.

    Parameters
    ----------
    kind : {"svm", "cnn"}

    Returns
    -------
    skyline.edgeless.dcsi.SVMModel or skyline.edgeless.cnn.PatchCNN

    Raises
    ------
    ValueError
        When the card ships no model of that kind.
    """
    card = model_card()
    entry = card["models"].get(kind)
    if entry is None:
        raise ValueError(f"no shipped {kind} model (the card lists {sorted(card['models'])})")
    model, _ = _dcsi.load_model(MODELS_DIR / entry["file"])
    return model


def shipped_verifiers():
    """The shipped verifiers of :data:`VERIFIERS`, read without pickle (4.5.7).

    Returns
    -------
    verifiers : dict of str to GaussianClassifier
        By method; ``{}`` when the file is absent.
    meta : dict
    """
    return _shipped_verifiers(VERIFIERS)


@functools.lru_cache(maxsize=2)
def _shipped_verifiers(path):
    if not Path(path).is_file():
        return {}, {}
    return _verify.load_classifiers(path)


def _verifier_for(verifier, method, shipped_cost):
    """The classifier that judges a result of ``method`` (None: unverified);
    ``shipped_cost``: the nodal costs are those of the shipped model and parameters."""
    if verifier is None:
        return None
    if isinstance(verifier, str) and verifier == "shipped":
        if not shipped_cost:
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
    """The shipped context network's card.

    Returns
    -------
    dict
        ``{}`` when there is none.
    """
    if not CONTEXT_CARD.is_file():
        return {}
    return json.loads(CONTEXT_CARD.read_text())


def shipped_parameters():
    """The shipped parameters as a dict: the thesis model card's (``method``,
    ``score_norm``, ``m``, ``c``, ``delta``, ``link_weight``, ``boost``, ``w2`` and the
    keyword arguments of the edge maps under ``canny`` / ``msee`` / ``gr``), with the
    context card's parameters under ``context``, and its method as ``method`` when it won
    the grouped cross-validation on real photos (``context_card()["default"]``; the thesis
    method is then ``thesis_method``). :class:`DetectParams` fields left None take these.

    Returns
    -------
    dict
    """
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
    """Split a method name into its context flag and its base method.

    Parameters
    ----------
    method : str
        ``"ctx+svm-dcsi+canny"``, ``"ctx+bnd+canny"`` or a thesis method.

    Returns
    -------
    context : bool
    base : str
        The method without ``ctx+``.

    Raises
    ------
    ValueError
        An unknown method.
    """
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
    """The shipped sky context network (:mod:`skyline.context`) and its metadata.

    Returns
    -------
    model : skyline.context.SkyContextNet
    meta : dict

    Raises
    ------
    ValueError
        When no context network ships.
    """
    from skyline import context as _context

    card = context_card()
    if not card:
        raise ValueError(f"no shipped context network ({CONTEXT_CARD} is missing; the workflow "
                         "rule `export_context` writes it)")
    return _context.load(MODELS_DIR / card["file"])


@functools.lru_cache(maxsize=1)
def default_context_patches():
    """The patch CNN of the DCSI in the shipped ``ctx+`` methods, or None.

    The context card names it (``patch_file``) when the rule ``export_context`` exported
    one trained on the real photos' key points (rule ``context_cnn``; ours: the thesis's
    CNN is trained on rendered scenes). Without it the ``ctx+`` methods use the shipped
    thesis model (:func:`default_model`).

    Returns
    -------
    skyline.edgeless.cnn.PatchCNN or None
    """
    name = context_card().get("patch_file")
    if not name:
        return None
    model, _ = _dcsi.load_model(MODELS_DIR / name)
    return model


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


#: Default bound of the working resolution (pixels): a larger photo is detected at this
#: many pixels (aspect kept) and its rows are mapped back to its own size. 4 MP leaves
#: every photo of the real sets (CH1 ~0.75 MP, Web 0.72 MP, the Alps photos up to
#: 3.1 MP) at its own size; the cost curve is in bench/bench_cost.py and the README.
DEFAULT_MAX_WORK_PIXELS = 4_000_000

# the context card's keys -> the DetectParams fields that override them
_CONTEXT_FIELDS = {"weight": "ctx_weight", "tau": "ctx_tau", "margin": "ctx_margin", "flip": "ctx_flip",
                   "work_width": "ctx_work_width", "threshold": "threshold",
                   "agreement_floor": "agreement_floor", "no_horizon_share": "no_horizon_share",
                   "confident": "confident", "min_run": "min_run", "evidence_nats": "evidence_nats",
                   "basin_nats": "basin_nats", "intra_stage": "ctx_intra_stage", "clahe_clip": "ctx_clahe_clip"}


@dataclass(frozen=True)
class DetectParams:
    """Parameters of :func:`detect`; a field left None takes the shipped value
    (:func:`shipped_parameters`: the model card's, the context card's for ``ctx+``).

    Thesis methods (3.5, 4.5.5):

    ``score_norm``: ``"minmax"`` / ``"sigmoid"`` or a dict per classifier (``{"svm": ...,
    "cnn": ...}``) (3.5.1); ``m`` / ``c``: the mDCSI (eq. 3.13); ``boost``: ``b`` of the
    edge fusions (eqs. 4.2 / 4.3); ``w2``: the G_r fusion (eq. 3.11); ``delta`` /
    ``link_weight``: the DP neighbourhood and link cost (3.5.3, eq. 3.15). These seven set
    the cost scale the shipped verifiers were trained on (:meth:`overrides_cost`).
    ``partial``: find the visible extent (5.2) and run the DP between its columns; False:
    the whole width. ``threshold``: minimum confidence of the ``horizon`` verdict (thesis
    methods: the shipped verifiers' threshold, else 0.5; ``ctx+``: the context card's).

    Context methods (ours, :mod:`skyline.context`): ``ctx_weight`` / ``ctx_tau`` /
    ``ctx_margin``: weight, band width and free margin of the band cost
    (:func:`skyline.context.band_cost`); ``ctx_flip``: test-time mirroring;
    ``ctx_work_width``: width the network sees; ``agreement_floor`` /
    ``no_horizon_share`` / ``confident`` / ``min_run``: the verdict
    (:func:`skyline.confidence.assess.assess_context`); ``evidence_nats``: the DCSI and edges
    are computed only within that many nats of the network's best split
    (:func:`skyline.context.evidence_region`; ``math.inf``: the whole image);
    ``basin_nats``: and within that many nats of the network's other local splits (0: none);
    ``ctx_intra_stage``: the DP may also walk up or down inside a column (thesis 4.4.2's
    variant, :func:`skyline.dp.shortest_path`), so a cliff steeper than one row per column
    is followed instead of cut across. ``ctx_clahe_clip``: the DCSI of a ``ctx+cnn-*``
    method is computed on the grey equalized by :func:`skyline.data.image.clahe` with this
    clip limit, as the card's patch CNN was trained (0: on the plain grey; the edges always
    see the plain grey).

    Any method: ``max_work_pixels``: a photo of more pixels is detected at this many
    (:func:`working_shape`, resized with area averaging) and its rows are mapped back to
    the photo's columns and rows, so that cost and memory stay bounded for very large
    photos; None: always the photo's own size.
    """

    score_norm: object = None
    m: int | None = None
    c: float | None = None
    boost: float | None = None
    w2: float | None = None
    delta: int | None = None
    link_weight: float | None = None
    partial: bool = True
    threshold: float | None = None
    ctx_weight: float | None = None
    ctx_tau: float | None = None
    ctx_margin: float | None = None
    ctx_flip: bool | None = None
    ctx_work_width: int | None = None
    agreement_floor: float | None = None
    no_horizon_share: float | None = None
    confident: float | None = None
    min_run: float | None = None
    evidence_nats: float | None = None
    basin_nats: float | None = None
    ctx_intra_stage: bool | None = None
    ctx_clahe_clip: float | None = None
    max_work_pixels: int | None = DEFAULT_MAX_WORK_PIXELS

    #: the fields that change the nodal cost scale of a thesis method
    COST_FIELDS = ("score_norm", "m", "c", "boost", "w2", "delta", "link_weight")

    def __post_init__(self):
        if self.max_work_pixels is not None and not int(self.max_work_pixels) >= 32 * 32:
            raise ValueError(f"max_work_pixels must be None or at least {32 * 32}, got {self.max_work_pixels}")
        if self.ctx_clahe_clip is not None and not float(self.ctx_clahe_clip) >= 0:
            raise ValueError(f"ctx_clahe_clip must be None, 0 (the plain grey) or a clip limit > 0, got {self.ctx_clahe_clip}")

    def overrides_cost(self):
        """Whether a field of :attr:`COST_FIELDS` is set: the nodal costs then differ from
        those the shipped verifiers were trained on (4.5.7), which do not judge them.

        Returns
        -------
        bool
        """
        return any(getattr(self, f) is not None for f in self.COST_FIELDS)

    @classmethod
    def from_context(cls, context, **kwargs):
        """Parameters from a dict keyed like the context card's ``parameters``
        (``weight``, ``tau``, ``margin``, ``flip``, ``work_width``, ``threshold``,
        ``agreement_floor``, ``no_horizon_share``, ``confident``, ``min_run``, ``evidence_nats``, ``basin_nats``, ``intra_stage``, ``clahe_clip``; None
        values keep the shipped one, except ``evidence_nats: None``, the whole image, and
        ``basin_nats: None``, no basins),
        plus further fields as keywords.

        Parameters
        ----------
        context : dict
            Context parameters by the card's names.
        **kwargs
            Further :class:`DetectParams` fields.

        Returns
        -------
        DetectParams

        Raises
        ------
        ValueError
            An unknown context parameter.
        """
        unknown = sorted(set(context) - set(_CONTEXT_FIELDS))
        if unknown:
            raise ValueError(f"unknown context parameter(s) {', '.join(unknown)}; "
                             f"known: {', '.join(_CONTEXT_FIELDS)}")
        kw = {_CONTEXT_FIELDS[k]: v for k, v in context.items() if v is not None}
        if "evidence_nats" in context and context["evidence_nats"] is None:
            kw["evidence_nats"] = math.inf
        if "basin_nats" in context and context["basin_nats"] is None:
            kw["basin_nats"] = 0.0   # the config's null: no basins (None would take the card's)
        return cls(**kw, **kwargs)


def working_shape(shape, max_pixels=DEFAULT_MAX_WORK_PIXELS):
    """``(h, w)`` a photo of ``shape`` is detected at: its own when it has at most
    ``max_pixels`` pixels (or ``max_pixels`` is None), else scaled by
    ``sqrt(max_pixels / (H W))`` (aspect kept, at least 32x32).

    Parameters
    ----------
    shape : tuple of int
        ``(H, W[, C])`` of the photo.
    max_pixels : int or None

    Returns
    -------
    h, w : int
    """
    H, W = int(shape[0]), int(shape[1])
    if max_pixels is None or H * W <= int(max_pixels):
        return H, W
    s = math.sqrt(int(max_pixels) / float(H * W))
    return max(32, int(H * s)), max(32, int(W * s))


def _to_photo_size(det, small_shape, shape):
    """``det`` found on the working image of ``small_shape`` with its rows and extent
    mapped to the photo's ``shape``: each photo column takes the path linearly
    interpolated at its centre, rows scaled pixel centre to pixel centre."""
    (h, w), (H, W) = small_shape, shape
    rows = np.full(W, np.nan, dtype=np.float32)
    if det.start_col < 0:
        return replace(det, rows=rows)
    u = (np.arange(W) + 0.5) * (w / W) - 0.5  # working column of each photo column's centre
    keep = (u >= det.start_col - 0.5) & (u <= det.end_col + 0.5)
    cols = np.arange(det.start_col, det.end_col + 1)
    r = np.asarray(det.rows, np.float64)[cols]
    ok = np.isfinite(r)
    if ok.any():
        uu = np.clip(u[keep], det.start_col, det.end_col)
        full = (np.interp(uu, cols[ok], r[ok]) + 0.5) * (H / h) - 0.5
        full[~np.isfinite(det.rows[np.clip(np.rint(uu).astype(np.int64), 0, w - 1)])] = np.nan
        rows[keep] = full
    idx = np.flatnonzero(keep)
    return replace(det, rows=rows, start_col=int(idx[0]), end_col=int(idx[-1]))


def detect(image, method="default", params=None, *, model=None, context_model=None, verifier="shipped",
           score=None, edges=None, gr=None):
    """Detect the skyline of ``image`` (array of any layout / dtype, or a file path).

    Parameters
    ----------
    image : ndarray or str or Path
        The photo; checked first (:func:`skyline.data.image.check_image`): an empty,
        2-channel, non-image dtype, smaller than 32x32 or larger than 100-megapixel
        input raises :class:`skyline.errors.BadInputError` naming it.
    method : str
        ``"default"`` (the shipped card's) or one of :data:`METHODS` (module docstring).
    params : DetectParams, optional
        Parameters; the shipped ones when None (or for every field left None).
    model : SVMModel or PatchCNN, optional
        The patch classifier (3.4.1); default: the shipped one of the method's classifier,
        for a ``ctx+cnn-*`` method the CNN trained on real photos
        (:func:`default_context_patches`) when the context card ships one.
    context_model : SkyContextNet, optional
        The sky network of a ``ctx+`` method (default: the shipped one). It is run at
        ``params.ctx_work_width``, else at the width it was trained at (its
        ``work_width``, stored in its file by :func:`skyline.context.train_context_net`),
        else at the shipped network's width (384 px).
    verifier : "shipped" or GaussianClassifier or dict or path or None
        ``"shipped"``: the shipped verifier of the method, used only with the shipped
        model, cost parameters and no precomputed maps; a classifier / dict / ``.npz``
        path (:func:`skyline.confidence.verify.save_classifiers`); None: no verification (confidence
        NaN).
    score, edges, gr : ndarray (H, W), optional
        Precomputed DCSI of ``image`` with the method's model and ``score_norm``
        (3.5.1), edge map and G_r cost of the fusions (:mod:`skyline.edges.msee`,
        :mod:`skyline.edges.costs`); computed when not given. Only at the working size (a photo
        within ``params.max_work_pixels``).

    Returns
    -------
    Detection
        ``rows`` at the photo's width (also for a photo detected at a bounded working
        size; ``cost_mean`` / ``cost_std`` / ``total_cost`` are then those of the
        working-size path).
    """
    params = DetectParams() if params is None else params
    if not isinstance(params, DetectParams):
        raise TypeError(f"params must be a DetectParams, got {type(params).__name__}")
    image, source = _checked_photo(image)
    t0 = time.perf_counter()
    p = shipped_parameters()
    if method == "default":
        method = p.get("method", "svm-dcsi+canny")
        if model is not None and not method.startswith("ctx+"):  # the shipped method, with the given model's classifier
            method = ("cnn" if _dcsi.is_cnn(model) else "svm") + method[3:]
    use_ctx, base = parse_context(method)
    shape = image.shape[:2]
    small = working_shape(shape, params.max_work_pixels)
    if small != shape:
        if score is not None or edges is not None or gr is not None:
            raise ValueError(f"{source}: score / edges / gr are given at {shape[0]}x{shape[1]}, but the photo is "
                             f"detected at {small[0]}x{small[1]} (max_work_pixels={params.max_work_pixels}); "
                             "pass params=DetectParams(max_work_pixels=None)")
        image = _to_work_size(image, small)
    gray = to_gray(image)  # the one grey conversion of the call: every stage takes it
    if use_ctx:
        det = _detect_context(image, gray, method, base, model, p, params, edges=edges, score=score,
                              context_model=context_model, verifier=verifier)
    else:
        det = _detect_thesis(gray, method, model, p, params, score=score, edges=edges, gr=gr, verifier=verifier)
    if small != shape:
        det = _to_photo_size(det, small, shape)
    return replace(det, seconds=time.perf_counter() - t0)


def _checked_photo(image):
    """``(image, source)``: the photo read if a path, refused if it is no photo before any
    work (:func:`skyline.data.image.check_image`: shape, dtype, size)."""
    source = str(image) if isinstance(image, (str, Path)) else "image"
    if isinstance(image, (str, Path)):
        image = load_image(image, max_pixels=MAX_PIXELS)
    return check_image(image, source), source


def _to_work_size(image, small):
    """The photo area-averaged to the working size ``small`` (:func:`working_shape`)."""
    if image.shape[:2] == tuple(small):
        return image
    import cv2

    return cv2.resize(image, (small[1], small[0]), interpolation=cv2.INTER_AREA)


def _value(params, name, p, key=None, default=None):
    """``params.name``, else the shipped ``p[key or name]``, else ``default``."""
    v = getattr(params, name)
    return p.get(key or name, default) if v is None else v


def _detect_thesis(gray, method, model, p, params, *, score, edges, gr, verifier):
    """:func:`detect` for a thesis method (module docstring); ``seconds`` left 0."""
    from skyline.dp import shortest_path

    _, kind, _ = parse_method(method)
    shipped_cost = model is None and score is None and edges is None and gr is None and not params.overrides_cost()
    m = int(_value(params, "m", p, default=75))
    c = float(_value(params, "c", p, default=0.0))
    delta = int(_value(params, "delta", p, default=1))
    link_weight = float(_value(params, "link_weight", p, default=0.0))
    score, cost = thesis_cost(gray, method, model, p, params, score=score, edges=edges, gr=gr)

    # visible extent from the mDCSI's column means (5.2); the DP runs between its columns
    ms = score if kind == "mdcsi" else _dcsi.mdcsi(score, m=m, c=c)
    start, end = 0, score.shape[1] - 1
    if params.partial:
        vs, ve = _partial.visible_extent(ms)
        if vs >= 0:
            start, end = vs, ve
    res = shortest_path(cost, delta=delta, link_weight=link_weight, start_col=start, end_col=end)
    clf = _verifier_for(verifier, method, shipped_cost)
    if not np.ptp(score) > 1e-12:  # featureless: every patch scored alike, no horizon evidence
        a = _confidence.Assessment(0.0 if clf is not None else float("nan"), "no_horizon", -1, -1)
    elif clf is not None:
        threshold = params.threshold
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
                     seconds=0.0, confidence=a.confidence, verdict=a.verdict)


def thesis_cost(gray, method, model=None, p=None, params=None, *, score=None, edges=None, gr=None, region=None):
    """Score map and DP nodal cost of a thesis method on a grey image.

    Parameters
    ----------
    gray : ndarray of float64 (H, W)
        Grey levels in [0, 1] (:func:`skyline.data.image.to_gray`).
    method : str
        A thesis method (``"cnn-dcsi+msee"``, :func:`parse_method`).
    model : SVMModel or PatchCNN, optional
        Default: the shipped model of the method's classifier.
    p : dict, optional
        The shipped parameters (:func:`shipped_parameters`, read when None).
    params : DetectParams, optional
        Overrides of ``p`` (``score_norm``, ``m``, ``c``, ``boost``, ``w2``).
    score, edges, gr : ndarray (H, W), optional
        Precomputed DCSI, edge map, G_r cost (used when given).
    region : ndarray of bool (H, W), optional
        The DCSI and the edges only there (:func:`skyline.context.evidence_region`).

    Returns
    -------
    score : ndarray of float64 (H, W)
        The DCSI (3.5.1), or the mDCSI (eq. 3.13) for ``*-mdcsi``.
    cost : ndarray of float64 (H, W)
        ``1 - S`` (eqs. 3.12 / 3.14) or the fusion with edges / G_r (eqs. 4.2 / 4.3 /
        3.11).
    """
    p = shipped_parameters() if p is None else p
    params = DetectParams() if params is None else params
    clf, kind, fusion = parse_method(method)
    if model is not None and (clf == "cnn") != _dcsi.is_cnn(model):
        raise ValueError(f"method {method!r} needs a {clf} model")
    if score is None:
        score = _thesis_dcsi(gray, clf, model, p, params, region)
    score = np.asarray(score, np.float64)
    if kind == "mdcsi":
        score = _dcsi.mdcsi(score, m=int(_value(params, "m", p, default=75)),
                            c=float(_value(params, "c", p, default=0.0)))
    if fusion is None:
        cost = _dcsi.score_to_cost(score)
    elif fusion == "gr":
        cost = _fusion.gradient_fused_cost(score, _fusion.gr_map(gray, p) if gr is None else gr,
                                           float(_value(params, "w2", p, default=0.5)))
    else:
        e = _fusion.edge_map(gray, fusion, p, region=region) if edges is None else edges
        cost = _fusion.boosted_cost(score, e, float(_value(params, "boost", p, default=0.5)))
    return score, cost


def _context_fields(p, params):
    """The context parameters: ``params``' fields, else the shipped card's."""
    cp = p.get("context", {})
    return {k: (cp.get(k) if getattr(params, f) is None else getattr(params, f)) for k, f in _CONTEXT_FIELDS.items()}


def _context_costs(image, gray, base, model, p, params, *, edges, score, context_model):
    """The cost stage of a ``ctx+`` method: ``(base cost, band cost, p_sky)``, all (H, W).

    Everything of :func:`detect` that does not depend on the band weight: the sky
    network, the band cost and the evidence region, the DCSI and the edges.
    """
    import cv2

    from skyline import context as _context

    ctx = _context_fields(p, params)
    net = context_model if context_model is not None else default_context_model()[0]
    # the width: given in params, else the network's own (trained at it), else the card's
    own = getattr(net, "work_width", None) if context_model is not None else None
    width = params.ctx_work_width if params.ctx_work_width is not None else own
    width = ctx["work_width"] if width is None else width
    work_width = int(width if width is not None else 256)
    tau = float(ctx["tau"] if ctx["tau"] is not None else 4.0)

    H, W = gray.shape
    fusion = base[4:] if base.startswith("bnd+") else parse_method(base)[2]
    p_small = _context.sky_probability(image, net, work_width, full_size=False, flip=bool(ctx["flip"]))
    # the MSEE's gradients need only the photo: a worker computes them while this thread
    # computes the band cost and the evidence region (no torch running: no contention)
    worker = _edge_worker() if fusion == "msee" and edges is None else None
    gradients = worker.submit(_fusion.edge_gradients, gray, fusion, p) if worker is not None else None
    # the DCSI of a ctx+cnn method sees the equalized grey its patch CNN was trained on (a
    # faint far ridge gets the contrast of a near one; README, "Real photos"); the edges
    # keep the plain grey. None in a card written before it existed: the plain grey
    clf = None if base.startswith("bnd+") else parse_method(base)[0]
    clip = ctx["clahe_clip"]
    equalize = score is None and clf == "cnn" and clip is not None and float(clip) > 0
    # queued behind the gradients, it too overlaps the band cost (OpenCV releases the GIL)
    equalized = worker.submit(clahe, gray, float(clip)) if equalize and worker is not None else None
    p_sky = cv2.resize(p_small, (W, H), interpolation=cv2.INTER_LINEAR) if p_small.shape != (H, W) else p_small
    split = _context.relative_split_cost(p_sky, rows_per_unit=H / p_small.shape[0])
    band = _context.band_cost(split, tau=tau, margin=float(ctx["margin"] or 0.0))
    # the fine evidence only where the band leaves the decision to it (evidence_region)
    nats = ctx["evidence_nats"]
    basin = ctx["basin_nats"]   # None in the card of a network exported before it existed
    region = None if nats is None else _context.evidence_region(split, float(nats),
                                                                 basin_nats=None if basin is None else float(basin))
    if region is not None and region.all():
        region = None
    if gradients is not None:
        # the sweep here, not in the worker beside the DCSI: with torch on both cores that
        # measured no faster (median) and 5 % more CPU (README, "Benchmarks")
        edges = _fusion.edge_map(gray, fusion, p, region=region, gradients=gradients.result())
    if base.startswith("bnd+"):
        e = _fusion.edge_map(gray, fusion, p, region=region) if edges is None else edges
        cost = _fusion.boosted_cost(boundary_score(p_sky), e, float(_value(params, "boost", p, default=0.5)))
    else:
        if model is None and score is None and clf == "cnn":
            model = default_context_patches()   # trained on real photos; None: the thesis's
        if equalize:
            eq = equalized.result() if equalized is not None else clahe(gray, float(clip))
            score = _thesis_dcsi(eq, clf, model, p, params, region)
        _, cost = thesis_cost(gray, base, model, p, params, score=score, edges=edges, region=region)
    return np.asarray(cost, dtype=np.float64), band, p_sky


def _context_path(cost, p_sky, method, p, params, *, verifier):
    """The path stage of a ``ctx+`` method: the DP on the fused ``cost``, the verdict and
    the extent; ``seconds`` left 0."""
    from skyline import context as _context
    from skyline.dp import shortest_path

    ctx = _context_fields(p, params)
    H, W = cost.shape
    # intra-stage links (thesis 4.4.2) follow cliffs steeper than delta rows per column; a
    # card written before they existed (None): the plain multi-stage graph
    res = shortest_path(cost, delta=int(_value(params, "delta", p, default=1)),
                        link_weight=float(_value(params, "link_weight", p, default=0.0)),
                        intra_stage=bool(ctx["intra_stage"]))
    # the card of a network exported before `confident` existed: the old rule (None)
    ev = _context.column_evidence(p_sky, res.rows, confident=ctx["confident"])
    if verifier is None:
        a = _confidence.Assessment(float("nan"), "horizon" if res.found else "no_horizon",
                                   0 if res.found else -1, W - 1 if res.found else -1)
    else:
        kw = {k: ctx[k] for k in ("no_horizon_share", "min_run", "agreement_floor") if ctx[k] is not None}
        thr = float(ctx["threshold"] if ctx["threshold"] is not None else 0.5)
        a = _confidence.assess_context(ev, res.rows, H, threshold=thr, **kw)
    rows = _confidence.apply_extent(res.rows, a)
    return Detection(rows=rows, method=method, cost_mean=res.cost_mean, cost_std=res.cost_std,
                     total_cost=res.total_cost, start_col=a.start_col, end_col=a.end_col,
                     seconds=0.0, confidence=a.confidence, verdict=a.verdict)


def _band_weight(p, params):
    w = _context_fields(p, params)["weight"]
    return float(w if w is not None else 1.0)


def _thesis_dcsi(gray, clf, model, p, params, region):
    """The DCSI of :func:`thesis_cost` (before the mDCSI and the fusion)."""
    model = default_model(clf) if model is None else model
    norm = _value(params, "score_norm", p, default="minmax")
    norm = norm.get(clf, "minmax") if isinstance(norm, dict) else norm
    return _dcsi.dcsi(gray, model, norm, region=region)


_EDGE_WORKER = {}   # process id -> the one worker thread of _edge_worker, created on first use


def _edge_worker():
    """A thread for the edges beside the torch stages, or None.

    The MSEE's gradients need only the photo: they are computed while the band cost and
    the evidence region are (serial numpy / numba work, no torch running beside it). The
    numba / OpenCV kernels release the GIL, and the results are those of the serial order
    bit for bit. Used when torch has at least 2 threads (a job given one core runs
    serially) and not switched off by ``SKYLINE_EDGE_THREAD=0``.
    """
    import os

    import torch

    if os.environ.get("SKYLINE_EDGE_THREAD", "1") == "0" or torch.get_num_threads() < 2:
        return None
    pid = os.getpid()
    if pid not in _EDGE_WORKER:
        # per process: a forked child (multiprocessing) inherits the executor but not its
        # thread, and would wait for it forever
        from concurrent.futures import ThreadPoolExecutor

        _EDGE_WORKER.clear()
        _EDGE_WORKER[pid] = ThreadPoolExecutor(max_workers=1, thread_name_prefix="skyline-edges")
    return _EDGE_WORKER[pid]


def _detect_context(image, gray, method, base, model, p, params, *, edges, score, context_model, verifier):
    """:func:`detect` for a ``ctx+`` method (module docstring); ``seconds`` left 0."""
    cost, band, p_sky = _context_costs(image, gray, base, model, p, params, edges=edges, score=score,
                                       context_model=context_model)
    # cost + weight * band, in place (both are this call's own arrays)
    cost = np.add(cost, np.multiply(band, _band_weight(p, params), out=band), out=cost)
    return _context_path(cost, p_sky, method, p, params, verifier=verifier)


def detect_band_weights(image, weights, method="default", params=None, *, model=None, context_model=None):
    """Full-width detections of a ``ctx+`` method at several band weights (ours).

    The same as ``detect(image, method, replace(params, ctx_weight=w),
    model=model, context_model=context_model, verifier=None)`` for each ``w`` in ``weights``, bit for
    bit, but the sky network, the DCSI and the edges (everything but the DP and the
    verdict) are computed once: the band weight's grouped cross-validation
    (:func:`skyline.experiments.crossval.weight_crossval`) runs each photo at every weight of
    ``context.weight_grid``.

    Parameters
    ----------
    image : ndarray or str or Path
        The photo (:func:`detect`).
    weights : sequence of float
        Band weights (``DetectParams.ctx_weight``), each >= 0.
    method : str
        ``"default"`` (the shipped card's, a ``ctx+`` method) or a ``ctx+`` method.
    params : DetectParams, optional
        The other parameters (``ctx_weight`` is ignored).
    model : PatchCNN or SVMModel, optional
        The patch classifier of the DCSI (default: the shipped one of the ``ctx+`` methods).
    context_model : SkyContextNet, optional
        The sky network (default: the shipped one).

    Returns
    -------
    list of Detection
        One per weight, in order (no verification: ``confidence`` NaN).
    """
    params = DetectParams() if params is None else params
    weights = [float(w) for w in weights]
    if any(not w >= 0 for w in weights):
        raise ValueError(f"band weights must be >= 0, got {weights}")
    image, _ = _checked_photo(image)
    p = shipped_parameters()
    if method == "default":
        method = p.get("method", "svm-dcsi+canny")
    use_ctx, base = parse_context(method)
    if not use_ctx:
        raise ValueError(f"band weights need a ctx+ method, got {method!r}")
    shape = image.shape[:2]
    small = working_shape(shape, params.max_work_pixels)
    image = _to_work_size(image, small)
    gray = to_gray(image)
    cost, band, p_sky = _context_costs(image, gray, base, model, p, params, edges=None, score=None,
                                       context_model=context_model)
    out = []
    for w in weights:
        det = _context_path(cost + w * band, p_sky, method, p, params, verifier=None)
        out.append(_to_photo_size(det, small, shape) if small != shape else det)
    return out
