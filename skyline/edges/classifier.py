"""Horizon / non-horizon edge classifiers on texture descriptors (thesis 3.1.3, 3.2.1, 4.2.2).

One linear SVM per descriptor (SIFT, LBP, HOG and their concatenations) is trained on the
key points of the training images (:mod:`skyline.edges.sampling`). Features are standardized
before the SVM, as MATLAB's ``svmtrain`` does by default (``autoscale``), which matters
for the concatenations whose parts have very different ranges.

Evaluation (4.2.2): 5-fold cross validation on the Basalt Hills data; every fold trains
on 9 images and tests on the other 36 (the 5 training sets are disjoint and cover the
data set). On the test images the MSEE pixels are labelled with the ground truth (a
pixel within ``tolerance`` rows of the truth of its column is a horizon edge, one farther
than ``margin`` rows a non-horizon edge, pixels in between are not scored) and
``%FN = 100 FN / (horizon edges)``, ``%FP = 100 FP / (non-horizon edges)``.

At test time (3.2.1) every MSEE pixel is classified: ``E_+`` (eq. 3.3) holds the pixels
with a positive decision value, and the raw decision values give the scores of eq. 3.10.
"""

from __future__ import annotations

import numpy as np

from skyline.edges.features import descriptor, parse_kind
from skyline.edges.sampling import sample_keypoints

__all__ = [
    "train_svm",
    "cv_folds",
    "fn_fp",
    "label_edges",
    "classify_edges",
    "crossval_descriptors",
    "LinearEdgeSVM",
]


def train_svm(features, labels, C=1.0, max_iter=20000, seed=0):
    """Standardization + linear SVM, the edge classifier of thesis 3.1.4.

    Parameters
    ----------
    features : array_like (n, d)
        Descriptors (:func:`skyline.edges.features.descriptor`).
    labels : array_like of bool (n,)
        True = horizon edge; both classes needed.
    C : float
        The SVM's regularization.
    max_iter : int
        Solver iterations.
    seed : int
        The solver's seed.

    Returns
    -------
    sklearn.pipeline.Pipeline
        ``StandardScaler`` then ``LinearSVC`` (:meth:`LinearEdgeSVM.from_pipeline` makes it
        a plain-array model).

    Raises
    ------
    ValueError
        When one class is missing.
    """
    features = np.asarray(features, dtype=np.float64)
    labels = np.asarray(labels, dtype=bool)
    if labels.all() or not labels.any():
        raise ValueError("training needs both horizon and non-horizon samples")
    # imported here: scikit-learn takes about 2 CPU seconds to import, and classifying
    # with a trained LinearEdgeSVM (a workflow job of its own) does not need it
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import LinearSVC

    model = make_pipeline(
        StandardScaler(), LinearSVC(C=C, max_iter=max_iter, random_state=seed, dual="auto")
    )
    model.fit(features, labels)
    return model


def cv_folds(image_ids, n_folds=5, seed=0):
    """Cross-validation folds of thesis 4.2.2 as ``[(train_ids, test_ids), ...]``.

    The images are shuffled with ``seed`` and cut into ``n_folds`` chunks; fold ``f``
    trains on chunk ``f`` and tests on all the others (45 images: 9 train / 36 test).

    Parameters
    ----------
    image_ids : iterable of str
    n_folds : int
    seed : int
        The shuffle's seed.

    Returns
    -------
    list of (list of str, list of str)
        ``(train_ids, test_ids)`` per fold, each sorted.

    Raises
    ------
    ValueError
        With fewer images than folds.
    """
    ids = np.array(sorted(map(str, image_ids)))
    if len(ids) < n_folds:
        raise ValueError(f"{len(ids)} images cannot make {n_folds} folds")
    perm = np.random.default_rng(seed).permutation(len(ids))
    chunks = np.array_split(ids[perm], n_folds)
    return [(sorted(chunk.tolist()), sorted(set(ids) - set(chunk.tolist()))) for chunk in chunks]


def fn_fp(labels, predicted):
    """Error rates of the edge classifier (Table 4.2): missed horizon edges among horizon
    edges and accepted non-horizon edges among non-horizon edges.

    Parameters
    ----------
    labels, predicted : array_like of bool (n,)
        True and predicted horizon labels.

    Returns
    -------
    fn, fp : float
        Percentages; NaN when a class is empty.
    """
    labels = np.asarray(labels, dtype=bool)
    predicted = np.asarray(predicted, dtype=bool)
    npos, nneg = labels.sum(), (~labels).sum()
    fn = 100.0 * (labels & ~predicted).sum() / npos if npos else float("nan")
    fp = 100.0 * (~labels & predicted).sum() / nneg if nneg else float("nan")
    return float(fn), float(fp)


def label_edges(gt_rows, edges, tolerance=2, margin=5, max_neg=None, seed=0):
    """Ground-truth labels of the MSEE pixels of a test image.

    Returns ``(points, labels)``: every edge pixel within ``tolerance`` rows of the
    truth (label True) and the edge pixels farther than ``margin`` rows (False; a random
    subset of ``max_neg`` when given). Columns without truth give negatives only.

    Parameters
    ----------
    gt_rows : array_like (W,)
        True skyline rows (NaN = none).
    edges : ndarray of bool (H, W)
        The MSEE map.
    tolerance : float
        Largest row distance of a horizon edge.
    margin : float
        Least row distance of a non-horizon edge.
    max_neg : int, optional
        Negatives kept at most (a random subset).
    seed : int
        Seed of that subset.

    Returns
    -------
    points : ndarray of int64 (n, 2)
        ``(row, col)``, positives first.
    labels : ndarray of bool (n,)
    """
    edges = np.asarray(edges, dtype=bool)
    gt = np.asarray(gt_rows, dtype=np.float64)
    r, c = np.nonzero(edges)
    g = gt[c]
    d = np.abs(r - g)
    pos = np.isfinite(g) & (d <= tolerance)
    neg = ~np.isfinite(g) | (d > margin)
    ineg = np.flatnonzero(neg)
    if max_neg is not None and len(ineg) > max_neg:
        ineg = np.sort(np.random.default_rng(seed).choice(ineg, size=int(max_neg), replace=False))
    ipos = np.flatnonzero(pos)
    points = np.stack([np.r_[r[ipos], r[ineg]], np.r_[c[ipos], c[ineg]]], axis=1).astype(np.int64)
    labels = np.r_[np.ones(len(ipos), bool), np.zeros(len(ineg), bool)]
    return points, labels


def classify_edges(image, edges, model, kind="sift-hog"):
    """Classify every MSEE pixel (thesis 3.2.1).

    Returns ``(edges_plus, decision)``: bool ``E_+`` (eq. 3.3) and the float64 decision
    value map (NaN off ``edges``).

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
    edges : ndarray of bool (H, W)
        The MSEE map.
    model : LinearEdgeSVM or sklearn pipeline
        With ``decision_function``.
    kind : str
        The descriptor the model was trained on.

    Returns
    -------
    edges_plus : ndarray of bool (H, W)
    decision : ndarray of float64 (H, W)
    """
    edges = np.asarray(edges, dtype=bool)
    decision = np.full(edges.shape, np.nan)
    pts = np.argwhere(edges)
    if len(pts):
        decision[pts[:, 0], pts[:, 1]] = model.decision_function(descriptor(image, pts, kind))
    return edges & (np.nan_to_num(decision, nan=-np.inf) > 0), decision


class LinearEdgeSVM:
    """A fitted standardization + linear SVM as plain arrays (saved as ``.npz``).

    ``decision_function(x) = ((x - mean) / scale) @ coef + intercept``; it is exactly the
    decision of the scikit-learn pipeline returned by :func:`train_svm`.
    """

    def __init__(self, mean, scale, coef, intercept, kind="sift-hog"):
        self.mean = np.asarray(mean, dtype=np.float64)
        self.scale = np.asarray(scale, dtype=np.float64)
        self.coef = np.asarray(coef, dtype=np.float64).ravel()
        self.intercept = float(np.asarray(intercept).ravel()[0])
        self.kind = str(kind)

    @classmethod
    def from_pipeline(cls, model, kind="sift-hog"):
        """The plain-array model of a fitted :func:`train_svm` pipeline (saved without pickle).

        Parameters
        ----------
        model : sklearn.pipeline.Pipeline
            ``StandardScaler`` then ``LinearSVC``.
        kind : str
            The descriptor it was trained on.

        Returns
        -------
        LinearEdgeSVM
            Same decision values (a zero scale becomes 1, as the scaler does).
        """
        scaler, svm = model[0], model[-1]
        scale = np.where(scaler.scale_ == 0, 1.0, scaler.scale_)
        return cls(scaler.mean_, scale, svm.coef_, svm.intercept_, kind)

    def to_arrays(self):
        """The arrays to store (``np.savez(path, **model.to_arrays())``).

        Returns
        -------
        dict of str to ndarray
            ``mean``, ``scale``, ``coef``, ``intercept``, ``kind``.
        """
        return {
            "mean": self.mean,
            "scale": self.scale,
            "coef": self.coef,
            "intercept": np.array([self.intercept]),
            "kind": np.array(self.kind),
        }

    @classmethod
    def from_arrays(cls, arrays):
        """The model from the arrays of :meth:`to_arrays` (an ``np.load`` of them).

        Parameters
        ----------
        arrays : mapping of str to ndarray

        Returns
        -------
        LinearEdgeSVM
        """
        return cls(
            arrays["mean"],
            arrays["scale"],
            arrays["coef"],
            arrays["intercept"],
            str(np.asarray(arrays["kind"])),
        )

    def decision_function(self, features):
        """Signed distances to the SVM's hyperplane (higher = horizon).

        Parameters
        ----------
        features : array_like (n, d)

        Returns
        -------
        ndarray of float64 (n,)
        """
        x = (np.asarray(features, dtype=np.float64) - self.mean) / self.scale
        return x @ self.coef + self.intercept

    def predict(self, features):
        """Horizon labels: a positive decision value (thesis eq. 3.3).

        Parameters
        ----------
        features : array_like (n, d)

        Returns
        -------
        ndarray of bool (n,)
        """
        return self.decision_function(features) > 0


def crossval_descriptors(
    samples,
    kinds,
    n_folds=5,
    n_pos=343,
    n_neg=343,
    margin=5,
    tolerance=2,
    max_neg=None,
    C=1.0,
    max_iter=20000,
    seed=0,
):
    """The cross validation of the edge classifiers of thesis 4.2.2 (Table 4.2).

    Every fold trains one SVM per descriptor on the key points (3.1.2) of its training
    images and classifies the labelled MSEE pixels (:func:`label_edges`) of its test
    images (:func:`cv_folds`: 9 train / 36 test images of 45 for 5 folds).

    Parameters
    ----------
    samples : iterable of (str, ndarray, ndarray, ndarray)
        ``(image_id, image, gt_rows, edges)`` per image, read once (one image in memory
        at a time); the ``i``-th image draws its key points and labelled pixels with seed
        ``seed * 1000003 + i``.
    kinds : sequence of str
        Descriptors (``"sift"``, ``"sift-hog"``, ...).
    n_folds : int
    n_pos, n_neg, margin : int
        Key points per image and the non-horizon margin (rows), thesis 3.1.2.
    tolerance, max_neg : int
        Rows within which an MSEE pixel is a horizon edge, and the most non-horizon
        pixels scored per image (``None``: all).
    C, max_iter : float, int
        The linear SVM (:func:`train_svm`).
    seed : int

    Returns
    -------
    folds : list of (list, list)
        The training and test image ids of each fold.
    results : list of dict
        Per fold and descriptor: ``fold``, ``feature``, ``fn_pct``, ``fp_pct``, ``n_pos``,
        ``n_neg`` (the test pixels).
    """
    kinds = list(kinds)
    base = sorted({d for k in kinds for d in parse_kind(k)}, key=["sift", "lbp", "hog"].index)
    ids, train_f, train_y, test_f, test_y = [], {}, {}, {}, {}
    for i, (image_id, image, gt_rows, edges) in enumerate(samples):
        kp, kl = sample_keypoints(gt_rows, edges, n_pos, n_neg, margin, seed=seed * 1000003 + i)
        ev, el = label_edges(gt_rows, edges, tolerance, margin, max_neg, seed=seed * 1000003 + i)
        train_f[image_id] = {d: descriptor(image, kp, d) for d in base}
        test_f[image_id] = {d: descriptor(image, ev, d) for d in base}
        train_y[image_id], test_y[image_id] = kl, el
        ids.append(image_id)

    def stack(store, fold_ids, kind):
        return np.concatenate(
            [np.hstack([store[i][d] for d in parse_kind(kind)]) for i in fold_ids]
        )

    folds = cv_folds(ids, n_folds, seed=seed)
    results = []
    for f, (tr, te) in enumerate(folds):
        ytr = np.concatenate([train_y[i] for i in tr])
        yte = np.concatenate([test_y[i] for i in te])
        for kind in kinds:
            model = train_svm(stack(train_f, tr, kind), ytr, C=C, max_iter=max_iter, seed=seed)
            fn, fp = fn_fp(yte, model.predict(stack(test_f, te, kind)))
            results.append(
                dict(
                    fold=f,
                    feature=kind,
                    fn_pct=fn,
                    fp_pct=fp,
                    n_pos=int(yte.sum()),
                    n_neg=int((~yte).sum()),
                )
            )
    return folds, results
