"""Verification of a found skyline by Gaussian classifiers on its path costs (thesis 4.5.7).

"The distribution of the nodal costs along the DP solution provides a metric about the
good-ness of the solution." For a detected path ``P_d`` with nodal costs ``Psi`` the
thesis computes (eqs. 4.4 / 4.5, :class:`skyline.dp.DPResult` ``cost_mean`` /
``cost_std``)::

    mu_d    = 1/N sum_j Psi(P_d(j), j)
    sigma_d = sqrt(1/N sum_j (Psi(P_d(j), j) - mu_d)^2)

and trains "a simple 1d/2d Gaussian classifier" that separates good solutions (eq. 4.1
error <= 5 px) from faulty ones (> 5 px): a 1-D classifier on ``mu_d``, a 1-D one on
``sigma_d`` and a 2-D one on both (Table 4.7). Chapter 5.1 applies the same family to
images without a horizon, whose paths should be classified faulty.

The classifier here is the Bayes classifier of class-conditional Gaussians with class
priors. The thesis gives neither the covariance model nor the priors. Defaults:
``covariance="full"``, a covariance per class (quadratic discriminant: the thesis's
intuition is that faulty paths' costs "diverge", i.e. spread more, which only
per-class covariances capture; ``"pooled"``, one covariance shared by the classes, is a
variant), and ``priors="equal"`` (the default of MATLAB's ``classify``, the tool of the
thesis; it also keeps the rare faulty class of an easy training set from being
outvoted; ``"empirical"``, the training class frequencies, is a variant). For class
``k`` with mean ``m_k``, covariance ``C_k`` and prior ``p_k`` the discriminant is::

    g_k(x) = -1/2 (x - m_k)^T C_k^-1 (x - m_k) - 1/2 log det C_k - d/2 log(2 pi) + log p_k

and the posterior ``P(k | x) = exp(g_k) / sum_l exp(g_l)``. Classes are named by strings;
the verification classes are ``"good"`` and ``"faulty"`` (``GOOD`` / ``FAULTY``), and a
verifier may carry a third class ``"no_horizon"`` (trained on paths of images without a
horizon, 5.1) that :func:`skyline.confidence.assess.assess` maps to the ``no_horizon`` verdict.

Models are saved as plain arrays in ``.npz`` with a JSON header (never a pickle):
:func:`save_classifiers` / :func:`load_classifiers`.
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "GOOD",
    "FAULTY",
    "NO_HORIZON",
    "FEATURES",
    "CLASSIFIERS",
    "GaussianClassifier",
    "fit_gaussian",
    "fit_verifiers",
    "trainable",
    "log_discriminants",
    "predict_proba",
    "predict",
    "probability_of",
    "log_odds",
    "thresholds_1d",
    "clip_below_class_mean",
    "decision_grid",
    "label_good",
    "feature_matrix",
    "confusion_rates",
    "path_errors",
    "cross_val_rates",
    "three_class_samples",
    "cross_val_predict",
    "fit_three_class",
    "LABELS",
    "classifiers_to_bytes",
    "classifiers_from_bytes",
    "save_classifiers",
    "load_classifiers",
]

GOOD = "good"
FAULTY = "faulty"
NO_HORIZON = "no_horizon"

#: The two path statistics of eqs. 4.4 / 4.5, named as in the Paths contract.
FEATURES = ("cost_mean", "cost_std")

#: The three classifiers of Table 4.7: name -> the features it uses.
CLASSIFIERS = {
    "1d_mean": ("cost_mean",),
    "1d_std": ("cost_std",),
    "2d_mean_std": ("cost_mean", "cost_std"),
}

#: Row labels of Table 4.7 for the classifiers of ``CLASSIFIERS``.
LABELS = {
    "1d_mean": "1D : mu vector",
    "1d_std": "1D : sigma vector",
    "2d_mean_std": "2D : mu & sigma vectors",
}

_LOG_2PI = float(np.log(2.0 * np.pi))


@dataclass(frozen=True)
class GaussianClassifier:
    """Bayes classifier of class-conditional Gaussians (thesis 4.5.7).

    ``features``: names of the inputs (columns of ``X``, e.g. ``("cost_mean",)``);
    ``classes``: class names; ``means`` ``(k, d)``, ``covariances`` ``(k, d, d)``,
    ``priors`` ``(k,)`` summing to 1; ``counts`` ``(k,)`` training samples per class.
    """

    features: tuple
    classes: tuple
    means: np.ndarray
    covariances: np.ndarray
    priors: np.ndarray
    counts: np.ndarray

    @property
    def n_features(self) -> int:
        return len(self.features)


# --------------------------------------------------------------------------- fitting
def _as_matrix(X, d=None):
    X = np.asarray(X, dtype=np.float64)
    if X.ndim == 1:
        X = X[:, None] if d in (None, 1) else X[None, :]
    if X.ndim != 2 or (d is not None and X.shape[1] != d):
        raise ValueError(f"expected samples of shape (n, {d}), got {np.shape(X)}")
    return X


def _class_names(y):
    y = np.asarray(y)
    if y.dtype == np.bool_:
        return np.where(y, GOOD, FAULTY).astype(object)
    return y.astype(str).astype(object)


def fit_gaussian(
    X, y, features=FEATURES, classes=None, priors="equal", covariance="full", min_var=1e-12
):
    """Fit a :class:`GaussianClassifier` to samples ``X`` ``(n, d)`` with labels ``y``.

    ``y``: class names, or booleans (True = ``"good"``, False = ``"faulty"``).
    ``classes``: the class order (default: sorted names present in ``y``); every class
    needs at least one sample. Means and covariances are the maximum-likelihood
    estimates (covariance normalized by ``n``). ``covariance``: ``"full"`` (one per class,
    default) or ``"pooled"`` (the count-weighted mean of the class covariances, shared).
    A class with a single sample takes the covariance of all the samples; a singular
    covariance gets ``min_var`` (times the feature scale) added to its diagonal, so the
    model stays usable. ``priors``: ``"equal"`` (default), ``"empirical"`` (training
    frequencies) or a sequence of ``k`` values. Rows with a NaN feature are rejected:
    drop paths without a solution before fitting.

    Parameters
    ----------
    X : array_like (n, d)
        Samples, the columns in the order of ``features``.
    y : array_like (n,)
        Class names or booleans.
    features : sequence of str
        The feature names of the columns (``cost_mean``, ``cost_std``).
    classes : sequence of str, optional
    priors : "equal", "empirical" or sequence of float
    covariance : {"full", "pooled"}
    min_var : float
        Diagonal regularization of a singular covariance (times the feature scale).

    Returns
    -------
    GaussianClassifier

    Raises
    ------
    ValueError
        A bad option, a class without samples, or a NaN feature.
    """
    if covariance not in ("full", "pooled"):
        raise ValueError(f"covariance must be 'full' or 'pooled', got {covariance!r}")
    features = tuple(features)
    X = _as_matrix(X, len(features))
    names = _class_names(y)
    if len(names) != len(X):
        raise ValueError(f"X has {len(X)} samples but y has {len(names)} labels")
    if not np.isfinite(X).all():
        raise ValueError("X contains NaN or inf (drop paths without a finite solution first)")
    classes = tuple(sorted(set(names))) if classes is None else tuple(map(str, classes))
    unknown = sorted(set(names) - set(classes))
    if unknown:
        raise ValueError(f"labels {unknown} are not among the classes {classes}")
    k, d = len(classes), X.shape[1]
    means = np.zeros((k, d))
    covs = np.zeros((k, d, d))
    counts = np.zeros(k, dtype=np.int64)
    scale = np.maximum(np.var(X, axis=0), 1.0) if len(X) else np.ones(d)
    overall = np.atleast_2d(np.cov(X.T, bias=True)) if len(X) > 1 else np.zeros((d, d))
    for c, name in enumerate(classes):
        Xc = X[names == name]
        if len(Xc) == 0:
            raise ValueError(f"class {name!r} has no training samples")
        counts[c] = len(Xc)
        means[c] = Xc.mean(axis=0)
        diff = Xc - means[c]
        covs[c] = diff.T @ diff / len(Xc) if len(Xc) > 1 else overall
    if covariance == "pooled":
        covs[:] = np.tensordot(counts / counts.sum(), covs, axes=1)
    for c in range(k):
        # keep the covariance positive definite (one sample, or collinear samples)
        if np.linalg.eigvalsh(covs[c]).min() <= min_var * scale.max():
            covs[c] = covs[c] + np.diag(min_var * scale)
    if isinstance(priors, str):
        if priors == "empirical":
            p = counts / counts.sum()
        elif priors == "equal":
            p = np.full(k, 1.0 / k)
        else:
            raise ValueError(f"priors must be 'empirical', 'equal' or k numbers, got {priors!r}")
    else:
        p = np.asarray(priors, dtype=np.float64)
        if p.shape != (k,) or (p < 0).any() or p.sum() <= 0:
            raise ValueError(f"priors must be {k} non-negative numbers, got {priors!r}")
        p = p / p.sum()
    return GaussianClassifier(features, classes, means, covs, p, counts)


def feature_matrix(table, features=FEATURES):
    """The named path statistics of a Paths table as a matrix (thesis 4.5.7's features).

    Parameters
    ----------
    table : pandas.DataFrame or mapping of str to array_like
        A Paths table (``cost_mean``, ``cost_std`` ...).
    features : sequence of str
        The columns, in order.

    Returns
    -------
    ndarray of float64 (n, d)
    """
    return np.column_stack([np.asarray(table[f], dtype=np.float64) for f in features])


def trainable(good, min_per_class=1):
    """Whether labels hold enough good and faulty paths to fit a verifier.

    Parameters
    ----------
    good : array_like of bool (n,)
    min_per_class : int

    Returns
    -------
    bool
    """
    good = np.asarray(good, dtype=bool)
    return int(good.sum()) >= min_per_class and int((~good).sum()) >= min_per_class


def fit_verifiers(table, good, priors="equal", classifiers=None, covariance="full"):
    """The three classifiers of Table 4.7 fitted to the path statistics of ``table``.

    ``table``: Paths table (``cost_mean``, ``cost_std`` columns); ``good``: bool per row
    (:func:`label_good`). Rows with a NaN statistic (no path found) are left out.
    Returns ``{name: GaussianClassifier}`` for the names of ``CLASSIFIERS``.

    Parameters
    ----------
    table : pandas.DataFrame
        A Paths table.
    good : array_like of bool (n,)
        Per row.
    priors : "equal", "empirical" or sequence of float
        :func:`fit_gaussian`'s.
    classifiers : dict of str to sequence of str, optional
        Name -> features (default :data:`CLASSIFIERS`).
    covariance : {"full", "pooled"}

    Returns
    -------
    dict of str to GaussianClassifier
    """
    classifiers = CLASSIFIERS if classifiers is None else classifiers
    good = np.asarray(good, dtype=bool)
    X = feature_matrix(table, FEATURES)
    ok = np.isfinite(X).all(axis=1)
    out = {}
    for name, feats in classifiers.items():
        Xf = feature_matrix(table, feats)[ok]
        out[name] = fit_gaussian(
            Xf,
            good[ok],
            features=feats,
            classes=(FAULTY, GOOD),
            priors=priors,
            covariance=covariance,
        )
    return out


# --------------------------------------------------------------------------- prediction
def _inputs(clf, X):
    if hasattr(X, "columns") or isinstance(X, dict):
        X = feature_matrix(X, clf.features)
    return _as_matrix(X, clf.n_features)


def log_discriminants(clf, X):
    """``g_k(x)`` (module docstring) for every sample and class: ``(n, k)``.

    ``X``: ``(n, d)`` in the order of ``clf.features``, or a table with those columns.

    Parameters
    ----------
    clf : GaussianClassifier
    X : array_like (n, d) or table
        Samples in the order of ``clf.features``, or a table (DataFrame / mapping) with
        those columns.

    Returns
    -------
    ndarray of float64 (n, k)
        Columns in ``clf.classes`` order; NaN rows where an input is NaN.
    """
    X = _inputs(clf, X)
    d = clf.n_features
    out = np.empty((len(X), len(clf.classes)))
    for c in range(len(clf.classes)):
        cov = clf.covariances[c]
        inv = np.linalg.inv(cov)
        _, logdet = np.linalg.slogdet(cov)
        diff = X - clf.means[c]
        maha = np.einsum("ni,ij,nj->n", diff, inv, diff)
        with np.errstate(divide="ignore"):
            logp = np.log(clf.priors[c])
        out[:, c] = -0.5 * maha - 0.5 * logdet - 0.5 * d * _LOG_2PI + logp
    return out


def predict_proba(clf, X):
    """Posterior class probabilities of samples (Bayes' rule on :func:`log_discriminants`).

    Parameters
    ----------
    clf : GaussianClassifier
    X : array_like (n, d) or table
        Samples in the order of ``clf.features``, or a table (DataFrame / mapping) with
        those columns.

    Returns
    -------
    ndarray of float64 (n, k)
        Columns in ``clf.classes`` order; rows with a NaN input are NaN.
    """
    g = log_discriminants(clf, X)
    top = np.max(g, axis=1, keepdims=True)
    e = np.exp(g - top)
    return e / e.sum(axis=1, keepdims=True)


def predict(clf, X):
    """The maximum-posterior class of every sample (Table 4.7's decision).

    Parameters
    ----------
    clf : GaussianClassifier
    X : array_like (n, d) or table
        Samples in the order of ``clf.features``, or a table (DataFrame / mapping) with
        those columns.

    Returns
    -------
    ndarray of object (n,)
        Class names; ``None`` where an input is NaN.
    """
    g = log_discriminants(clf, X)
    valid = np.isfinite(g).all(axis=1)
    out = np.empty(len(g), dtype=object)
    out[valid] = np.asarray(clf.classes, dtype=object)[np.argmax(g[valid], axis=1)]
    out[~valid] = None
    return out


def probability_of(clf, X, cls=GOOD):
    """Posterior probability of one class for every sample.

    Parameters
    ----------
    clf : GaussianClassifier
    X : array_like (n, d) or table
        Samples in the order of ``clf.features``, or a table (DataFrame / mapping) with
        those columns.
    cls : str
        A class of ``clf`` (default ``"good"``).

    Returns
    -------
    ndarray of float64 (n,)
    """
    return predict_proba(clf, X)[:, clf.classes.index(cls)]


def log_odds(clf, X, positive=GOOD, negative=FAULTY):
    """``g_positive - g_negative`` of every sample: > 0 where ``positive`` wins over
    ``negative``; its zero level is the decision boundary of a two-class classifier.

    Parameters
    ----------
    clf : GaussianClassifier
    X : array_like (n, d) or table
        Samples in the order of ``clf.features``, or a table (DataFrame / mapping) with
        those columns.
    positive, negative : str
        Classes of ``clf``.

    Returns
    -------
    ndarray of float64 (n,)
    """
    g = log_discriminants(clf, X)
    return g[:, clf.classes.index(positive)] - g[:, clf.classes.index(negative)]


def clip_below_class_mean(clf, X, cls=GOOD):
    """``X`` with every feature raised to at least class ``cls``'s mean (variant, ours).

    Class-conditional Gaussians with unequal variances make the broader class win in
    *both* tails, so a path whose costs are lower (better) than those of the typical
    good solution can be classified faulty. Lower nodal costs are better (4.5.7: faulty
    solutions "result in comparatively big values for mean and standard deviation"), so
    :func:`skyline.confidence.assess.assess` scores such a path as the typical good one. The
    thesis classifier (Table 4.7) does not clip.

    Parameters
    ----------
    clf : GaussianClassifier
    X : array_like (n, d) or table
        Samples in the order of ``clf.features``, or a table (DataFrame / mapping) with
        those columns.
    cls : str
        The class whose mean is the floor.

    Returns
    -------
    ndarray of float64 (n, d)
    """
    X = _inputs(clf, X)
    return np.maximum(X, clf.means[clf.classes.index(cls)][None, :])


def thresholds_1d(clf, positive=GOOD, negative=FAULTY):
    """Decision points of a 1-D two-class classifier: the real roots of
    ``g_positive(x) = g_negative(x)`` (a quadratic in ``x``; one root when the variances
    are equal), sorted. Empty when one class wins everywhere.

    Parameters
    ----------
    clf : GaussianClassifier
        One feature.
    positive, negative : str
        Classes of ``clf``.

    Returns
    -------
    ndarray of float64
        0, 1 or 2 values.

    Raises
    ------
    ValueError
        When ``clf`` has more than one feature.
    """
    if clf.n_features != 1:
        raise ValueError("thresholds_1d needs a 1-D classifier")
    i, j = clf.classes.index(positive), clf.classes.index(negative)
    m1, v1, p1 = clf.means[i, 0], clf.covariances[i, 0, 0], clf.priors[i]
    m2, v2, p2 = clf.means[j, 0], clf.covariances[j, 0, 0], clf.priors[j]
    # g1 - g2 = a x^2 + b x + c
    a = -0.5 / v1 + 0.5 / v2
    b = m1 / v1 - m2 / v2
    with np.errstate(divide="ignore"):
        c = (
            -0.5 * m1**2 / v1
            + 0.5 * m2**2 / v2
            - 0.5 * np.log(v1)
            + 0.5 * np.log(v2)
            + np.log(p1)
            - np.log(p2)
        )
    if abs(a) < 1e-12 * max(abs(b), 1e-300):
        return np.array([-c / b]) if b != 0 else np.array([])
    disc = b * b - 4 * a * c
    if disc < 0:
        return np.array([])
    r = np.sqrt(disc)
    return np.sort(np.array([(-b - r) / (2 * a), (-b + r) / (2 * a)]))


def decision_grid(clf, mean_values, std_values, positive=GOOD, negative=FAULTY):
    """Log-odds of ``clf`` on the (cost_mean, cost_std) grid ``len(std_values) x
    len(mean_values)`` (for the boundary figure: its zero contour). A 1-D classifier
    reads only its own feature, so its boundaries are vertical or horizontal lines.

    Parameters
    ----------
    clf : GaussianClassifier
        On ``cost_mean`` and / or ``cost_std``.
    mean_values, std_values : array_like (m,), (s,)
        The grid's axes.
    positive, negative : str
        Classes of ``clf``.

    Returns
    -------
    ndarray of float64 (s, m)
    """
    mm, ss = np.meshgrid(np.asarray(mean_values, float), np.asarray(std_values, float))
    grid = {"cost_mean": mm.ravel(), "cost_std": ss.ravel()}
    X = np.column_stack([grid[f] for f in clf.features])
    return log_odds(clf, X, positive, negative).reshape(mm.shape)


# --------------------------------------------------------------------------- evaluation
def label_good(errors, good_error_px=5.0):
    """Thesis 4.5.7 labels: a solution is good when its eq. 4.1 error is ``<= 5`` px
    (``good_error_px``), faulty otherwise (a NaN error, i.e. no path, is faulty).

    Parameters
    ----------
    errors : array_like (n,)
        Eq. 4.1 errors (pixels; NaN = no path).
    good_error_px : float

    Returns
    -------
    ndarray of bool (n,)
    """
    errors = np.asarray(errors, dtype=np.float64)
    return np.isfinite(errors) & (errors <= float(good_error_px))


def confusion_rates(pred_good, true_good):
    """Table 4.7 rates in percent, with good solutions as the positive class:
    ``TP`` = good accepted and ``FN`` = good rejected (per cent of the good ones),
    ``TN`` = faulty rejected and ``FP`` = faulty accepted (per cent of the faulty ones),
    so ``TP + FN = 100`` and ``TN + FP = 100``. Also returns the counts ``n_good``,
    ``n_faulty`` and ``accuracy`` (per cent of all). A rate of a class with no sample is NaN.

    Parameters
    ----------
    pred_good, true_good : array_like of bool (n,)
        Accepted by the verifier / truly good.

    Returns
    -------
    dict
        ``TP``, ``FN``, ``TN``, ``FP``, ``accuracy`` (per cent), ``n_good``, ``n_faulty``.

    Raises
    ------
    ValueError
        When the shapes differ.
    """
    pred_good = np.asarray(pred_good, dtype=bool)
    true_good = np.asarray(true_good, dtype=bool)
    if pred_good.shape != true_good.shape:
        raise ValueError("pred_good and true_good must have the same shape")
    n_good, n_faulty = int(true_good.sum()), int((~true_good).sum())
    tp = int((pred_good & true_good).sum())
    tn = int((~pred_good & ~true_good).sum())

    def pct(a, n):
        return 100.0 * a / n if n else float("nan")

    return {
        "TP": pct(tp, n_good),
        "TN": pct(tn, n_faulty),
        "FP": pct(n_faulty - tn, n_faulty),
        "FN": pct(n_good - tp, n_good),
        "n_good": n_good,
        "n_faulty": n_faulty,
        "accuracy": pct(tp + tn, n_good + n_faulty),
    }


def path_errors(paths, manifest):
    """Eq. 4.1 error of every path of a Paths table against a manifest's ``gt_rows``
    (aligned to ``paths``' rows; NaN where the image has no truth or no path). Uses the
    table's ``error`` column when it has one.

    Parameters
    ----------
    paths : pandas.DataFrame
        A Paths table (``image_id``, ``rows``; optionally ``error``).
    manifest : pandas.DataFrame
        With ``image_id`` and ``gt_rows``.

    Returns
    -------
    ndarray of float64 (n,)

    Raises
    ------
    ValueError
        When a path's image is not in the manifest.
    """
    if "error" in paths.columns:
        return np.asarray(paths["error"], dtype=np.float64)
    from skyline.data.metrics import mean_abs_error

    gt = dict(zip(manifest["image_id"], manifest["gt_rows"]))
    missing = sorted(set(paths["image_id"]) - set(gt))
    if missing:
        raise ValueError(f"paths of images {missing[:5]} are not in the manifest")
    return np.array([mean_abs_error(r, gt[i]) for i, r in zip(paths["image_id"], paths["rows"])])


def cross_val_rates(
    table, good, n_folds=5, seed=0, priors="equal", classifiers=None, covariance="full"
):
    """Stratified ``n_folds``-fold cross-validated :func:`confusion_rates` of the
    classifiers of :func:`fit_verifiers` on one data set (for the model card):
    ``{name: rates}``. Folds too small to hold both classes are merged by the split.

    Parameters
    ----------
    table : pandas.DataFrame
        A Paths table.
    good : array_like of bool (n,)
    n_folds, seed : int
    priors, classifiers, covariance
        :func:`fit_verifiers`'s.

    Returns
    -------
    dict of str to dict
        Per classifier, :func:`confusion_rates` of the out-of-fold predictions.
    """
    classifiers = CLASSIFIERS if classifiers is None else classifiers
    good = np.asarray(good, dtype=bool)
    X = feature_matrix(table, FEATURES)
    ok = np.isfinite(X).all(axis=1)
    idx = np.flatnonzero(ok)
    rng = np.random.default_rng(seed)
    fold = np.empty(len(good), dtype=np.int64)
    for cls in (True, False):
        members = rng.permutation(idx[good[idx] == cls])
        fold[members] = np.arange(len(members)) % n_folds
    out = {}
    for name, feats in classifiers.items():
        Xf = feature_matrix(table, feats)
        pred = np.zeros(len(good), dtype=bool)
        for f in range(n_folds):
            test = ok & (fold == f)
            train = ok & (fold != f)
            if not test.any():
                continue
            if good[train].all() or not good[train].any():
                raise ValueError(
                    "cross-validation needs good and faulty paths in every training fold"
                )
            clf = fit_gaussian(
                Xf[train],
                good[train],
                features=feats,
                classes=(FAULTY, GOOD),
                priors=priors,
                covariance=covariance,
            )
            pred[test] = predict(clf, Xf[test]) == GOOD
        out[name] = confusion_rates(pred, good)
    return out


def three_class_samples(labelled, nohorizon, method, good_error_px=5.0):
    """The training samples of a three-class verifier (``skyline detect``): ``good`` /
    ``faulty`` paths of images with a horizon (eq. 4.1 error <= ``good_error_px``, 4.5.7)
    and ``no_horizon`` paths of images without one (5.1).

    Parameters
    ----------
    labelled : sequence of (DataFrame, DataFrame)
        ``(paths, manifest)`` of each data set with a horizon: Paths tables (``method``,
        ``cost_mean``, ``cost_std``, ``rows`` or ``error``) and their manifests
        (``gt_rows``, :func:`path_errors`).
    nohorizon : DataFrame
        The paths of the images without a horizon.
    method : str
        The detection method whose paths are used (rows of the ``method`` columns).
    good_error_px : float

    Returns
    -------
    X : ndarray of float64 (n, 2)
        ``cost_mean``, ``cost_std`` (eqs. 4.4 / 4.5) of the paths with finite statistics.
    y : ndarray of object (n,)
        Their classes (:data:`GOOD`, :data:`FAULTY`, :data:`NO_HORIZON`).
    """
    X, y = [], []
    for paths, manifest in labelled:
        sel = paths[paths["method"] == method].reset_index(drop=True)
        good = label_good(path_errors(sel, manifest), good_error_px)
        X.append(feature_matrix(sel))
        y.append(np.where(good, GOOD, FAULTY))
    nh = nohorizon[nohorizon["method"] == method]
    X = np.vstack(X + [feature_matrix(nh)])
    y = np.concatenate(y + [np.full(len(nh), NO_HORIZON)]).astype(object)
    ok = np.isfinite(X).all(axis=1)
    return X[ok], y[ok]


def cross_val_predict(X, y, classes, n_folds=5, seed=0, priors="equal", covariance="full"):
    """Cross-validated predictions of a Gaussian verifier (4.5.7), folds stratified by class.

    Parameters
    ----------
    X : ndarray (n, d)
    y : ndarray (n,)
        Class names.
    classes : tuple of str
        The classes fitted.
    n_folds : int
    seed : int
        The folds' seed.
    priors, covariance : str
        As in :func:`fit_gaussian`.

    Returns
    -------
    ndarray of object (n,)
        Each sample's class predicted by the classifier fitted on the other folds; ``""``
        in a fold whose training part lacks a class (no prediction).
    """
    rng = np.random.default_rng(seed)
    fold = np.empty(len(y), dtype=int)
    for cls in classes:
        idx = rng.permutation(np.flatnonzero(y == cls))
        fold[idx] = np.arange(len(idx)) % n_folds
    pred = np.full(len(y), "", dtype=object)
    for f in range(n_folds):
        tr = fold != f
        if all((y[tr] == c).any() for c in classes) and (fold == f).any():
            clf = fit_gaussian(X[tr], y[tr], classes=classes, priors=priors, covariance=covariance)
            pred[fold == f] = predict(clf, X[fold == f])
    return pred


def fit_three_class(X, y, seed=0, priors="equal", covariance="full"):
    """The verifier of ``skyline detect``: a 2-D Gaussian classifier (4.5.7) of the classes
    that have samples among ``good``, ``faulty`` and ``no_horizon`` (5.1), with its 5-fold
    cross-validated accuracy.

    Parameters
    ----------
    X, y : ndarray
        :func:`three_class_samples`.
    seed : int
        The cross-validation folds' seed.
    priors, covariance : str
        As in :func:`fit_gaussian`.

    Returns
    -------
    clf : GaussianClassifier
    summary : dict
        ``classes`` (comma-separated), ``cv5_accuracy`` (per cent) and per class ``n_<c>``,
        ``<c>_cost_mean``, ``<c>_cost_std`` (the class mean) and ``cv5_recall_<c>``.

    Raises
    ------
    ValueError
        Without good samples or without another class.
    """
    # the classes that have paths (a data set where every path is good has no "faulty")
    classes = tuple(c for c in (FAULTY, GOOD, NO_HORIZON) if (y == c).any())
    if GOOD not in classes or len(classes) < 2:
        raise ValueError(f"need good paths and another class, have {classes}")
    clf = fit_gaussian(X, y, classes=classes, priors=priors, covariance=covariance)
    pred = cross_val_predict(X, y, classes, 5, seed, priors, covariance)
    summary = dict(classes=",".join(classes), cv5_accuracy=100.0 * float(np.mean(pred == y)))
    for c, cls in enumerate(classes):
        summary[f"n_{cls}"] = int(clf.counts[c])
        summary[f"{cls}_cost_mean"] = float(clf.means[c, 0])
        summary[f"{cls}_cost_std"] = float(clf.means[c, 1])
        summary[f"cv5_recall_{cls}"] = 100.0 * float(np.mean(pred[y == cls] == cls))
    return clf, summary


# --------------------------------------------------------------------------- files
def _header(classifiers, meta):
    return {
        "kind": "skyline.verify.GaussianClassifier",
        "version": 1,
        "classifiers": {
            n: {"features": list(c.features), "classes": list(c.classes)}
            for n, c in classifiers.items()
        },
        "meta": meta or {},
    }


def classifiers_to_bytes(classifiers, meta=None):
    """Serialize verifiers as an ``.npz`` of plain arrays (no pickle) with a JSON header.

    Parameters
    ----------
    classifiers : dict of str to GaussianClassifier
        Names without ``/``.
    meta : dict, optional
        JSON-serializable facts kept in the header.

    Returns
    -------
    bytes
    """
    arrays = {}
    for n, c in classifiers.items():
        if "/" in n:
            raise ValueError(f"classifier name {n!r} must not contain '/'")
        arrays[f"{n}/means"] = np.asarray(c.means, np.float64)
        arrays[f"{n}/covariances"] = np.asarray(c.covariances, np.float64)
        arrays[f"{n}/priors"] = np.asarray(c.priors, np.float64)
        arrays[f"{n}/counts"] = np.asarray(c.counts, np.int64)
    header = json.dumps(_header(classifiers, meta)).encode()
    arrays["header"] = np.frombuffer(header, dtype=np.uint8)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def classifiers_from_bytes(data, source="<bytes>"):
    """Inverse of :func:`classifiers_to_bytes`.

    Parameters
    ----------
    data : bytes
    source : str
        What an error names (the file).

    Returns
    -------
    classifiers : dict of str to GaussianClassifier
    meta : dict

    Raises
    ------
    BadInputError
        Naming ``source`` when the data is not a verification model.
    """
    from skyline.errors import BadInputError

    try:
        if not bytes(data[:4]) == b"PK\x03\x04":
            raise ValueError("not an .npz archive")
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            header = json.loads(bytes(z["header"]).decode())
            if (
                not isinstance(header, dict)
                or header.get("kind") != "skyline.verify.GaussianClassifier"
            ):
                raise ValueError("not a verification model")
            out = {}
            for n, h in header["classifiers"].items():
                out[n] = GaussianClassifier(
                    features=tuple(h["features"]),
                    classes=tuple(h["classes"]),
                    means=z[f"{n}/means"],
                    covariances=z[f"{n}/covariances"],
                    priors=z[f"{n}/priors"],
                    counts=z[f"{n}/counts"],
                )
                k, d = len(out[n].classes), len(out[n].features)
                if out[n].means.shape != (k, d) or out[n].covariances.shape != (k, d, d):
                    raise ValueError(f"classifier {n!r} has inconsistent array shapes")
                if not all(
                    np.isfinite(np.asarray(a, np.float64)).all()
                    for a in (out[n].means, out[n].covariances, out[n].priors)
                ):
                    raise ValueError(f"classifier {n!r} has NaN or infinite values")
    except BadInputError:
        raise
    except Exception as exc:
        raise BadInputError(source, f"not a skyline verification model ({exc})") from None
    return out, header.get("meta", {})


def save_classifiers(classifiers, path, meta=None):
    """Write verification classifiers to an ``.npz`` file, atomically (5.2, 4.5.7).

    Parameters
    ----------
    classifiers : dict of str to GaussianClassifier
        The classifiers by name (e.g. ``"1d_mean"``, ``"2d_mean_std"``).
    path : str or Path
        The file; read it back with :func:`load_classifiers`.
    meta : dict, optional
        JSON-serializable training information, stored in the file's header.
    """
    import os

    from skyline.data.files import atomic_path

    if isinstance(classifiers, (str, os.PathLike)):  # the argument order before (path, classifiers)
        raise TypeError(
            "save_classifiers(classifiers, path): the classifiers come first, then the path"
        )

    with atomic_path(path) as tmp:
        Path(tmp).write_bytes(classifiers_to_bytes(classifiers, meta))


def load_classifiers(path):
    """Read a file of :func:`save_classifiers`; never unpickles.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    classifiers : dict of str to GaussianClassifier
    meta : dict

    Raises
    ------
    BadInputError
        Naming the file when it is missing or corrupt.
    """
    from skyline.errors import BadInputError

    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "verification model file does not exist")
    return classifiers_from_bytes(path.read_bytes(), source=path)
