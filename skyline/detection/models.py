"""The shipped models: their files and cards in one place, each loaded once.

Every file :func:`skyline.detection.detect` reads by default lies in
``skyline/models/`` (:data:`MODELS_DIR`), written by the workflow's export rules:

- the thesis model card (:data:`CARD`, rule ``export_model``): the patch classifiers of
  each kind (:func:`default_model`), the detection parameters and the probe scores of
  :func:`probe_image`;
- the path verifiers (:data:`VERIFIERS`, rule ``detect_verifiers``, 4.5.7 / 5.1):
  :func:`shipped_verifiers`, with their ``horizon`` threshold (:func:`verifier_threshold`);
- the context card (:data:`CONTEXT_CARD`, rule ``export_context``, ours): the sky
  context network (:func:`default_context_model`), the real-photo patch CNN of the
  ``ctx+cnn-*`` methods (:func:`default_context_patches`) and the context parameters.

As with torchvision's weights, a card names its files and carries their facts, and the
loaders find the files through it; :func:`shipped_files` lists them all.
:func:`shipped_parameters` merges the cards' parameters into the dict that
:class:`skyline.detection.DetectParams` is resolved against.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np

from skyline.confidence import verify as _verify
from skyline.edgeless import dcsi as _dcsi

__all__ = [
    "MODELS_DIR",
    "CARD",
    "VERIFIERS",
    "CONTEXT_CARD",
    "PROBE_POINTS",
    "probe_image",
    "model_card",
    "default_model",
    "shipped_verifiers",
    "verifier_threshold",
    "context_card",
    "shipped_parameters",
    "default_context_model",
    "default_context_patches",
    "shipped_files",
]

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
CARD = MODELS_DIR / "model_card.json"
#: The shipped path verifiers: one classifier per method, keyed by the method name.
VERIFIERS = MODELS_DIR / "verifiers.npz"
#: The card of the shipped sky context network (rule ``export_context``): its training
#: data, cross-validated figures, detection parameters and whether it won the default.
CONTEXT_CARD = MODELS_DIR / "context_card.json"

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
        raise FileNotFoundError(
            f"{CARD}: the shipped model card is missing "
            "(the workflow rule `export_model` writes it)"
        )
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


def _card_threshold():
    try:
        return float(model_card().get("verifiers", {}).get("threshold", 0.5))
    except FileNotFoundError:
        return 0.5


def verifier_threshold():
    """The minimum confidence of the ``horizon`` verdict that the shipped verifiers were
    chosen with (4.5.7): their file's, else the model card's, else 0.5.

    Returns
    -------
    float
    """
    return shipped_verifiers()[1].get("threshold", _card_threshold())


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
    method is then ``thesis_method``). :class:`skyline.detection.DetectParams` fields left
    None take these (:func:`skyline.detection.params.resolve`).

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
    from skyline.context.forward import load_arrays  # numpy: no torch to import

    card = context_card()
    if not card:
        raise ValueError(
            f"no shipped context network ({CONTEXT_CARD} is missing; the workflow "
            "rule `export_context` writes it)"
        )
    return load_arrays(MODELS_DIR / card["file"])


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


def shipped_files():
    """Every shipped file, by its role: the cards, the verifiers and the model files the
    cards name (those of a missing card left out).

    Returns
    -------
    dict of str to Path
        ``model_card``, ``verifiers``, ``context_card`` and, as the cards name them, the
        patch classifiers by kind (``svm``, ``cnn``), ``context`` (the sky network) and
        ``context_patches`` (the real-photo patch CNN of the ``ctx+`` methods). A path
        need not exist (a card naming a file that was not exported).
    """
    files = {"model_card": CARD, "verifiers": VERIFIERS, "context_card": CONTEXT_CARD}
    try:
        files.update(
            {
                kind: MODELS_DIR / entry["file"]
                for kind, entry in model_card().get("models", {}).items()
            }
        )
    except FileNotFoundError:
        pass
    cc = context_card()
    if cc.get("file"):
        files["context"] = MODELS_DIR / cc["file"]
    if cc.get("patch_file"):
        files["context_patches"] = MODELS_DIR / cc["patch_file"]
    return files
