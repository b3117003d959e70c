"""The method grammar of :func:`skyline.detection.detect`.

Thesis methods, named as in the thesis tables (4.4 - 4.6)::

    {clf}-{map}[+{fusion}]     clf    = svm | cnn        (3.4.1)
                               map    = dcsi | mdcsi     (3.5.1 / eq. 3.13)
                               fusion = canny | msee | gr (4.5.5: eqs. 4.2 / 4.3 / 3.11)

Context-aware methods (ours): ``ctx+`` in front of a thesis method, or ``ctx+bnd+canny`` /
``ctx+bnd+msee`` (the context network's own boundary score fused with edges).
``"default"`` names the method of the shipped cards (:func:`resolve_method`).
"""

from __future__ import annotations

import re

__all__ = [
    "THESIS_METHODS",
    "BOUNDARY_METHODS",
    "CONTEXT_METHODS",
    "METHODS",
    "FALLBACK_METHOD",
    "parse_method",
    "parse_context",
    "resolve_method",
]

_METHOD_RE = re.compile(r"^(svm|cnn)-(dcsi|mdcsi)(?:\+(canny|msee|gr))?$")
THESIS_METHODS = tuple(
    f"{c}-{m}{'+' + f if f else ''}"
    for c in ("svm", "cnn")
    for m in ("dcsi", "mdcsi")
    for f in ("", "canny", "msee", "gr")
)
#: The base methods of ``ctx+`` that are no thesis method: the context network's boundary
#: score (:func:`skyline.detection.boundary_score`) fused with edges.
BOUNDARY_METHODS = ("bnd+canny", "bnd+msee")
#: Context-aware methods (ours): ``ctx+`` a thesis method, or the network's boundary score
#: fused with edges.
CONTEXT_METHODS = tuple(f"ctx+{b}" for b in BOUNDARY_METHODS) + tuple(
    f"ctx+{m}" for m in THESIS_METHODS
)
METHODS = THESIS_METHODS + CONTEXT_METHODS
#: The method of ``"default"`` when the model card names none (the thesis's best fusion,
#: Table 4.6).
FALLBACK_METHOD = "svm-dcsi+canny"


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
        if base in BOUNDARY_METHODS:
            return True, base
        parse_method(base)
        return True, base
    parse_method(method)
    return False, method


def resolve_method(method, card, classifier=None):
    """The method a name stands for: ``"default"`` is the shipped one, any other itself.

    Parameters
    ----------
    method : str
        ``"default"`` or a method of :data:`METHODS` (not checked here).
    card : dict
        The shipped parameters (:func:`skyline.detection.shipped_parameters`): their
        ``method`` is the default (:data:`FALLBACK_METHOD` when they name none).
    classifier : {"svm", "cnn"}, optional
        The kind of a patch classifier passed to :func:`skyline.detection.detect`: a
        thesis default then takes it (``"svm-dcsi+canny"`` with a CNN is
        ``"cnn-dcsi+canny"``); a ``ctx+`` default keeps its own.

    Returns
    -------
    str
    """
    if method != "default":
        return method
    method = card.get("method", FALLBACK_METHOD)
    if classifier is not None and not method.startswith("ctx+"):
        method = classifier + method[3:]
    return method
