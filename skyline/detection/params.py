"""The parameters of :func:`skyline.detection.detect` and their one resolution.

A :class:`DetectParams` holds what the caller sets; a field left None takes the shipped
value (:func:`skyline.detection.shipped_parameters`). :meth:`DetectParams.resolve` looks
every field up once, against the shipped cards and then the fixed fallbacks of a card
that predates the field, and returns a :class:`ResolvedParams`: the same fields, all set,
plus the parts of the method. The pipelines read that value only.

The context parameters have three names: their key in ``config.yaml``'s ``context``
section, the same key in the context card's ``parameters`` (the export rule copies the
config), and the :class:`DetectParams` field. :data:`CONTEXT_PARAMETERS` is the one table
of the three, read by :meth:`DetectParams.from_context`, by the resolution and by the
workflow (``rules/common.smk``: ``context_params``).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from skyline.confidence.assess import assess_context
from skyline.detection.methods import parse_context, parse_method, resolve_method
from skyline.detection.models import shipped_parameters, verifier_threshold
from skyline.detection.resize import DEFAULT_MAX_WORK_PIXELS

__all__ = [
    "DetectParams",
    "ResolvedParams",
    "Parameter",
    "CONTEXT_PARAMETERS",
    "THESIS_PARAMETERS",
    "context_config",
]


def _optional_float(value):
    return None if value is None else float(value)


@dataclass(frozen=True)
class Parameter:
    """One detection parameter of the shipped cards: ``key`` in the card's ``parameters``
    (and, for a context parameter, in ``config.yaml``'s ``context`` section at
    ``config``, a key path below it; None: the config does not set it), the
    :class:`DetectParams` field it fills, the ``fallback`` of a card without it and the
    type the pipelines read (``convert``)."""

    key: str
    field: str
    fallback: object
    convert: Callable = float
    config: tuple | None = None


# the verdict's fallbacks are assess_context's own defaults: a card without them detects
# as a call that does not pass them
_ASSESS = {k: v.default for k, v in inspect.signature(assess_context).parameters.items()}

#: The context parameters (ours, :mod:`skyline.context`), in the order of the config:
#: ``weight`` / ``tau`` / ``margin`` of the band cost (:func:`skyline.context.band_cost`),
#: ``flip`` (test-time mirroring), ``work_width`` (the width the network sees; not in the
#: config's ``context`` section: its ``train.work_width`` reaches the card through the
#: trained network), the verdict (``threshold``, ``agreement_floor``,
#: ``no_horizon_share``, ``confident``, ``min_run``, ``edge_cost``:
#: :func:`skyline.confidence.assess.assess_context`), the evidence region
#: (``evidence_nats``, ``basin_nats``: :func:`skyline.context.evidence_region`), the DP's
#: ``intra_stage`` links and the DCSI's ``clahe_clip`` (config ``context.patches``: it
#: belongs to the patch CNN, trained on that grey).
#:
#: Fallbacks, for a card written before a parameter existed: ``confident`` None is the
#: previous rule (:func:`skyline.context.column_evidence`), ``evidence_nats`` inf the whole
#: image, ``basin_nats`` 0 no basins, ``clahe_clip`` 0 the plain grey.
CONTEXT_PARAMETERS = (
    Parameter("weight", "ctx_weight", 1.0, float, ("weight",)),
    Parameter("tau", "ctx_tau", 4.0, float, ("tau",)),
    Parameter("margin", "ctx_margin", 0.0, float, ("margin",)),
    Parameter("flip", "ctx_flip", False, bool, ("flip",)),
    Parameter("work_width", "ctx_work_width", 256, int, None),
    Parameter("threshold", "threshold", 0.5, float, ("threshold",)),
    Parameter(
        "agreement_floor",
        "agreement_floor",
        _ASSESS["agreement_floor"],
        float,
        ("agreement_floor",),
    ),
    Parameter(
        "no_horizon_share",
        "no_horizon_share",
        _ASSESS["no_horizon_share"],
        float,
        ("no_horizon_share",),
    ),
    Parameter("confident", "confident", None, _optional_float, ("confident",)),
    Parameter("min_run", "min_run", _ASSESS["min_run"], float, ("min_run",)),
    Parameter("edge_cost", "edge_cost", _ASSESS["edge_cost"], float, ("edge_cost",)),
    Parameter("evidence_nats", "evidence_nats", math.inf, float, ("evidence_nats",)),
    Parameter("basin_nats", "basin_nats", 0.0, float, ("basin_nats",)),
    Parameter("intra_stage", "ctx_intra_stage", False, bool, ("intra_stage",)),
    Parameter("clahe_clip", "ctx_clahe_clip", 0.0, float, ("patches", "clahe_clip")),
)

#: The thesis's cost parameters in the model card's ``parameters`` (3.5, 4.5.5): they set
#: the cost scale the shipped verifiers were trained on (:attr:`DetectParams.COST_FIELDS`).
#: ``score_norm`` may be a dict by classifier; its resolution picks the method's.
THESIS_PARAMETERS = (
    Parameter("score_norm", "score_norm", "minmax", lambda v: v),
    Parameter("m", "m", 75, int),
    Parameter("c", "c", 0.0, float),
    Parameter("boost", "boost", 0.5, float),
    Parameter("w2", "w2", 0.5, float),
    Parameter("delta", "delta", 1, int),
    Parameter("link_weight", "link_weight", 0.0, float),
)

_BY_KEY = {p.key: p for p in CONTEXT_PARAMETERS}


def context_config(section):
    """The context parameters that ``config.yaml``'s ``context`` section sets, keyed as
    the card and :meth:`DetectParams.from_context` key them (None where it is absent or
    null).

    Parameters
    ----------
    section : dict
        ``config["context"]``.

    Returns
    -------
    dict
        By key, in the order of :data:`CONTEXT_PARAMETERS`; ``work_width`` is not among
        them (the trained network's own width).
    """
    out = {}
    for p in CONTEXT_PARAMETERS:
        if p.config is None:
            continue
        value = section
        for k in p.config[:-1]:
            value = value.get(k, {})
        out[p.key] = value.get(p.config[-1])
    return out


@dataclass(frozen=True)
class DetectParams:
    """Parameters of :func:`skyline.detection.detect`; a field left None takes the shipped
    value (:func:`skyline.detection.shipped_parameters`: the model card's, the context
    card's for ``ctx+``; :meth:`resolve`).

    Thesis methods (3.5, 4.5.5):

    ``score_norm``: ``"minmax"`` / ``"sigmoid"`` or a dict per classifier (``{"svm": ...,
    "cnn": ...}``) (3.5.1); ``m`` / ``c``: the mDCSI (eq. 3.13); ``boost``: ``b`` of the
    edge fusions (eqs. 4.2 / 4.3); ``w2``: the G_r fusion (eq. 3.11); ``delta`` /
    ``link_weight``: the DP neighbourhood and link cost (3.5.3, eq. 3.15). These seven set
    the cost scale the shipped verifiers were trained on (:meth:`overrides_cost`).
    ``partial``: find the visible extent (5.2) and run the DP between its columns; False:
    the whole width. ``threshold``: minimum confidence of the ``horizon`` verdict (thesis
    methods: the shipped verifiers' threshold, else 0.5; ``ctx+``: the context card's).

    Context methods (ours, :mod:`skyline.context`; :data:`CONTEXT_PARAMETERS` names their
    keys): ``ctx_weight`` / ``ctx_tau`` / ``ctx_margin``: weight, band width and free
    margin of the band cost (:func:`skyline.context.band_cost`); ``ctx_flip``: test-time
    mirroring; ``ctx_work_width``: width the network sees; ``agreement_floor`` /
    ``no_horizon_share`` / ``confident`` / ``min_run`` / ``edge_cost``: the verdict
    (:func:`skyline.confidence.assess.assess_context`; ``edge_cost``: the largest mean nodal
    cost of a path that keeps a thin sky's horizon and extent, a negative value: never);
    ``evidence_nats``: the DCSI and edges are computed only within that many nats of the
    network's best split
    (:func:`skyline.context.evidence_region`; ``math.inf``: the whole image);
    ``basin_nats``: and within that many nats of the network's other local splits (0: none);
    ``ctx_intra_stage``: the DP may also walk up or down inside a column (thesis 4.4.2's
    variant, :func:`skyline.dp.shortest_path`), so a cliff steeper than one row per column
    is followed instead of cut across. ``ctx_clahe_clip``: the DCSI of a ``ctx+cnn-*``
    method is computed on the grey equalized by :func:`skyline.data.image.clahe` with this
    clip limit, as the card's patch CNN was trained (0: on the plain grey; the edges always
    see the plain grey).

    Any method: ``max_work_pixels``: a photo of more pixels is detected at this many
    (:func:`skyline.detection.working_shape`, resized with area averaging) and its rows are
    mapped back to the photo's columns and rows, so that cost and memory stay bounded for
    very large photos; None: always the photo's own size.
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
    edge_cost: float | None = None
    evidence_nats: float | None = None
    basin_nats: float | None = None
    ctx_intra_stage: bool | None = None
    ctx_clahe_clip: float | None = None
    max_work_pixels: int | None = DEFAULT_MAX_WORK_PIXELS

    #: the fields that change the nodal cost scale of a thesis method
    COST_FIELDS = tuple(p.field for p in THESIS_PARAMETERS)

    def __post_init__(self):
        if self.max_work_pixels is not None and not int(self.max_work_pixels) >= 32 * 32:
            raise ValueError(
                f"max_work_pixels must be None or at least {32 * 32}, got {self.max_work_pixels}"
            )
        if self.ctx_clahe_clip is not None and not float(self.ctx_clahe_clip) >= 0:
            raise ValueError(
                "ctx_clahe_clip must be None, 0 (the plain grey) or a clip limit > 0, got "
                f"{self.ctx_clahe_clip}"
            )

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
        (the keys of :data:`CONTEXT_PARAMETERS`: ``weight``, ``tau``, ``margin``, ``flip``,
        ``work_width``, ``threshold``, ``agreement_floor``, ``no_horizon_share``,
        ``confident``, ``min_run``, ``edge_cost``, ``evidence_nats``, ``basin_nats``,
        ``intra_stage``,
        ``clahe_clip``; None values keep the shipped one, except ``evidence_nats: None``,
        the whole image, and ``basin_nats: None``, no basins), plus further fields as
        keywords.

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
        unknown = sorted(set(context) - set(_BY_KEY))
        if unknown:
            raise ValueError(
                f"unknown context parameter(s) {', '.join(unknown)}; known: {', '.join(_BY_KEY)}"
            )
        kw = {_BY_KEY[k].field: v for k, v in context.items() if v is not None}
        if "evidence_nats" in context and context["evidence_nats"] is None:
            kw["evidence_nats"] = math.inf
        if "basin_nats" in context and context["basin_nats"] is None:
            kw["basin_nats"] = 0.0  # the config's null: no basins (None would take the card's)
        return cls(**kw, **kwargs)

    def resolve(self, method="default", card=None, *, net_width=None, verified=True):
        """Every field looked up once: this value's, else the shipped card's, else the
        fallback of a card that predates it (:data:`THESIS_PARAMETERS`,
        :data:`CONTEXT_PARAMETERS`).

        Parameters
        ----------
        method : str
            ``"default"`` (the card's method, :func:`skyline.detection.resolve_method`) or
            one of :data:`skyline.detection.METHODS`.
        card : dict, optional
            The shipped parameters (:func:`skyline.detection.shipped_parameters`, read when
            None); the context card's under ``context``.
        net_width : int, optional
            The width a sky network passed to :func:`skyline.detection.detect` was trained
            at (its ``work_width``): it comes after ``ctx_work_width`` and before the card's.
        verified : bool
            Whether a verifier judges the result: a thesis method's ``threshold`` left None
            is then the shipped verifiers' (:func:`skyline.detection.verifier_threshold`),
            else NaN (no verdict threshold applies and their file is not read).

        Returns
        -------
        ResolvedParams

        Raises
        ------
        ValueError
            An unknown method.
        """
        card = shipped_parameters() if card is None else card
        method = resolve_method(method, card)
        context, base = parse_context(method)
        classifier, score_map, fusion = (
            (None, None, base[4:]) if base.startswith("bnd+") else parse_method(base)
        )
        values = {}
        for p in THESIS_PARAMETERS:
            v = getattr(self, p.field)
            v = card.get(p.key) if v is None else v
            values[p.field] = p.convert(p.fallback if v is None else v)
        if isinstance(values["score_norm"], dict):  # by classifier
            values["score_norm"] = values["score_norm"].get(classifier, "minmax")
        shipped = card.get("context", {})
        for p in CONTEXT_PARAMETERS:
            v = getattr(self, p.field)
            if p.key == "work_width" and v is None:
                v = net_width  # a network of one's own runs at the width it was trained at
            v = shipped.get(p.key) if v is None else v
            values[p.field] = p.convert(p.fallback if v is None else v)
        if not context:  # the thesis's verdict threshold is the verifiers', not the context card's
            t = self.threshold
            if t is None:
                t = verifier_threshold() if verified else math.nan
            values["threshold"] = float(t)
        return ResolvedParams(
            method=method,
            context=context,
            base=base,
            classifier=classifier,
            score_map=score_map,
            fusion=fusion,
            partial=bool(self.partial),
            max_work_pixels=self.max_work_pixels,
            overrides_cost=self.overrides_cost(),
            edge_params=MappingProxyType(
                {k: card[k] for k in ("canny", "msee", "gr") if k in card}
            ),
            **values,
        )


@dataclass(frozen=True)
class ResolvedParams:
    """A :class:`DetectParams` resolved for one method (:meth:`DetectParams.resolve`):
    every field set, of the type the pipelines read, plus the method's parts.

    The fields of :class:`DetectParams` keep their names and meanings; ``score_norm`` is
    the method's classifier's (a str), ``threshold`` the method family's (thesis: the
    shipped verifiers', NaN when unverified; ``ctx+``: the context card's). Of the
    parameters only two may hold None, as a value of its own: ``confident`` (a card that
    predates it: the previous no-horizon rule of :func:`skyline.context.column_evidence`)
    and ``max_work_pixels`` (the photo's own size).

    ``method``: the full name (``"default"`` resolved); ``context``: a ``ctx+`` method;
    ``base``: the method without ``ctx+``; ``classifier`` / ``score_map`` / ``fusion``: its
    parts (:func:`skyline.detection.parse_method`; ``bnd+`` methods: no classifier nor
    score map); ``overrides_cost``: :meth:`DetectParams.overrides_cost`; ``edge_params``:
    the keyword arguments of the edge maps by kind (``canny`` / ``msee`` / ``gr``, the
    model card's; :func:`skyline.edgeless.fusion.edge_map`).
    """

    method: str
    context: bool
    base: str
    classifier: str | None
    score_map: str | None
    fusion: str | None
    score_norm: str
    m: int
    c: float
    boost: float
    w2: float
    delta: int
    link_weight: float
    partial: bool
    threshold: float
    ctx_weight: float
    ctx_tau: float
    ctx_margin: float
    ctx_flip: bool
    ctx_work_width: int
    agreement_floor: float
    no_horizon_share: float
    confident: float | None
    min_run: float
    edge_cost: float
    evidence_nats: float
    basin_nats: float
    ctx_intra_stage: bool
    ctx_clahe_clip: float
    max_work_pixels: int | None
    overrides_cost: bool
    edge_params: Mapping = field(default_factory=dict, hash=False)
