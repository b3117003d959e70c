"""Horizon / non-horizon edge classifiers on texture descriptors (thesis 3.1.3, 3.2.1, 4.2.2).

One linear SVM per descriptor (SIFT, LBP, HOG and their concatenations) is trained on the
key points of the training images (:mod:`skyline.sampling`). Features are standardized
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

from .features import descriptor

__all__ = ["train_svm", "cv_folds", "fn_fp", "label_edges", "classify_edges", "LinearEdgeSVM"]


def train_svm(features, labels, C=1.0, max_iter=20000, seed=0):
    """Standardization + linear SVM fitted on ``features`` (n, d) and bool ``labels``."""
    features = np.asarray(features, dtype=np.float64)
    labels = np.asarray(labels, dtype=bool)
    if labels.all() or not labels.any():
        raise ValueError("training needs both horizon and non-horizon samples")
    # imported here: scikit-learn takes about 2 CPU seconds to import, and classifying
    # with a trained LinearEdgeSVM (a workflow job of its own) does not need it
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import LinearSVC

    model = make_pipeline(StandardScaler(),
                          LinearSVC(C=C, max_iter=max_iter, random_state=seed, dual="auto"))
    model.fit(features, labels)
    return model


def cv_folds(image_ids, n_folds=5, seed=0):
    """Cross-validation folds of thesis 4.2.2 as ``[(train_ids, test_ids), ...]``.

    The images are shuffled with ``seed`` and cut into ``n_folds`` chunks; fold ``f``
    trains on chunk ``f`` and tests on all the others (45 images: 9 train / 36 test).
    """
    ids = np.array(sorted(map(str, image_ids)))
    if len(ids) < n_folds:
        raise ValueError(f"{len(ids)} images cannot make {n_folds} folds")
    perm = np.random.default_rng(seed).permutation(len(ids))
    chunks = np.array_split(ids[perm], n_folds)
    return [(sorted(chunk.tolist()), sorted(set(ids) - set(chunk.tolist()))) for chunk in chunks]


def fn_fp(labels, predicted):
    """``(%FN, %FP)``: missed horizon edges among horizon edges, accepted non-horizon
    edges among non-horizon edges (NaN when a class is empty)."""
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
        scaler, svm = model[0], model[-1]
        scale = np.where(scaler.scale_ == 0, 1.0, scaler.scale_)
        return cls(scaler.mean_, scale, svm.coef_, svm.intercept_, kind)

    def to_arrays(self):
        """The arrays to store (``np.savez(path, **model.to_arrays())``)."""
        return {"mean": self.mean, "scale": self.scale, "coef": self.coef,
                "intercept": np.array([self.intercept]), "kind": np.array(self.kind)}

    @classmethod
    def from_arrays(cls, arrays):
        return cls(arrays["mean"], arrays["scale"], arrays["coef"], arrays["intercept"],
                   str(np.asarray(arrays["kind"])))

    def decision_function(self, features):
        x = (np.asarray(features, dtype=np.float64) - self.mean) / self.scale
        return x @ self.coef + self.intercept

    def predict(self, features):
        return self.decision_function(features) > 0
