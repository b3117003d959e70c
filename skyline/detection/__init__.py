"""``skyline.detect(image)``: the skyline of one photo, with the shipped default model.

``skyline.detect`` is :func:`detect` of this package (``skyline.detection``), exported by
``skyline``; its parameters are one frozen :class:`DetectParams`.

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
the extent is cut, or ``no_horizon`` answered, only on strong evidence). ``"default"`` is the method
recorded in the shipped model card (chosen by measured accuracy on real photos, see
``skyline/models/model_card.json``).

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
cost parameter overridden, :meth:`DetectParams.overrides_cost`), ``confidence`` is NaN and the
verdict comes from the no-path check alone: ``no_horizon`` when the DP found no path, else
``horizon`` (unverified). Pass ``verifier=`` (a :class:`skyline.verify.GaussianClassifier`, a dict
of them or an ``.npz`` of :func:`skyline.confidence.verify.save_classifiers`) to judge such results
yourself, or ``verifier=None`` to skip the verification.

The package's modules, each name re-exported here:

- :mod:`~skyline.detection.methods`: the method grammar (:func:`parse_method`,
  :func:`parse_context`, :data:`METHODS`);
- :mod:`~skyline.detection.models`: the shipped files and their cards, each loaded once
  (:func:`model_card`, :func:`default_model`, :func:`shipped_verifiers`,
  :func:`context_card`, :func:`default_context_model`, :func:`shipped_parameters`);
- :mod:`~skyline.detection.params`: :class:`DetectParams`, the table of the context
  parameters (:data:`CONTEXT_PARAMETERS`) and the one resolution against the cards
  (:meth:`DetectParams.resolve` -> :class:`ResolvedParams`, every field set);
- :mod:`~skyline.detection.resize`: the bounded working size (:func:`working_shape`);
- :mod:`~skyline.detection.result`: :class:`Detection`;
- :mod:`~skyline.detection.thesis`: the thesis pipeline (:func:`thesis_cost`);
- :mod:`~skyline.detection.contextual`: the context pipeline (:func:`boundary_score`, the
  edge worker thread);
- :mod:`~skyline.detection.api`: :func:`detect`, :func:`detect_band_weights`.

``import skyline.detection`` imports none of them: each name is imported from its module on
first use, the context network (in numpy: no torch) on the first ``ctx+`` detection.
"""

# Each name is imported from its module on first use (PEP 562), so that importing one light
# module of the package (the method grammar for the command's parser, `skyline detect --help`)
# does not import the detector, numpy, OpenCV and numba with it.
_LAZY = {
    "detect": "api",
    "detect_band_weights": "api",
    "model_problem": "api",
    "boundary_score": "contextual",
    "BOUNDARY_METHODS": "methods",
    "CONTEXT_METHODS": "methods",
    "FALLBACK_METHOD": "methods",
    "METHODS": "methods",
    "THESIS_METHODS": "methods",
    "parse_context": "methods",
    "parse_method": "methods",
    "resolve_method": "methods",
    "CARD": "models",
    "CONTEXT_CARD": "models",
    "MODELS_DIR": "models",
    "PROBE_POINTS": "models",
    "VERIFIERS": "models",
    "context_card": "models",
    "default_context_model": "models",
    "default_context_patches": "models",
    "default_model": "models",
    "model_card": "models",
    "probe_image": "models",
    "shipped_files": "models",
    "shipped_parameters": "models",
    "shipped_verifiers": "models",
    "verifier_threshold": "models",
    "CONTEXT_PARAMETERS": "params",
    "THESIS_PARAMETERS": "params",
    "DetectParams": "params",
    "Parameter": "params",
    "ResolvedParams": "params",
    "context_config": "params",
    "DEFAULT_MAX_WORK_PIXELS": "resize",
    "working_shape": "resize",
    "Detection": "result",
    "thesis_cost": "thesis",
}


__all__ = [
    "Detection",
    "DetectParams",
    "ResolvedParams",
    "Parameter",
    "CONTEXT_PARAMETERS",
    "THESIS_PARAMETERS",
    "context_config",
    "DEFAULT_MAX_WORK_PIXELS",
    "detect",
    "detect_band_weights",
    "model_problem",
    "thesis_cost",
    "shipped_parameters",
    "working_shape",
    "parse_method",
    "parse_context",
    "resolve_method",
    "default_context_model",
    "default_context_patches",
    "boundary_score",
    "default_model",
    "model_card",
    "context_card",
    "METHODS",
    "THESIS_METHODS",
    "CONTEXT_METHODS",
    "BOUNDARY_METHODS",
    "FALLBACK_METHOD",
    "MODELS_DIR",
    "CARD",
    "CONTEXT_CARD",
    "VERIFIERS",
    "shipped_verifiers",
    "verifier_threshold",
    "shipped_files",
    "probe_image",
    "PROBE_POINTS",
]


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'skyline.detection' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later look-ups skip this hook
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
