"""Dense classification score images: DCSI and mDCSI (thesis 3.4, 3.5).

A classifier trained on 16x16 normalized intensity patches (:mod:`skyline.edgeless.patches`)
scores *every* pixel; the score image ``S(i, j)`` in [0, 1] (higher = more horizon-like)
is the DCSI (3.5.1), the mDCSI keeps the ``m`` highest scores per column (eq. 3.13), and
a shortest path through ``1 - S`` (eqs. 3.12 / 3.14, link cost eq. 3.15) is the skyline.

Fast exact paths (CONTRIBUTING.md, "Library conventions"), each tested equal to the
per-patch reference (extract the patch, call the classifier) within 1e-5:

* **Linear SVM** — ``d = w . x' + b`` on the normalized patch ``x'``. With the
  ``"global"`` normalization ``x' = 2 x - 1`` this is one correlation of the padded grey
  image with the 16x16 weight image: ``d = 2 (W * g) - sum(w) + b``. With ``"minmax"``
  the per-patch range comes from running min / max filters over the same 16x16 window,
  ``d = 2 (W * g - min sum(w)) / (max - min) - sum(w) + b``; with ``"zscore"`` two box
  filters give the patch mean and standard deviation, ``d = (W * g - mean sum(w)) / std + b``.
* **CNN** — the network of 3.4.1 run fully convolutionally with dilated layers
  (:func:`skyline.edgeless.cnn.dense_logits`).

Border handling: every pixel gets a score; patches reaching outside the image see the
image extended by edge replication (:func:`skyline.edgeless.patches.pad`), identically in the
reference and in the fast paths.

Score normalization (3.5.1: "Classification scores are normalized in the interval
[0, 1]", without saying how): ``score_norm="minmax"`` rescales the image's raw scores
linearly to [0, 1]; ``"sigmoid"`` maps them through the logistic function (the CNN's
output unit; Platt-scaled decision values for the SVM), which keeps scores comparable
across images. Measured on the real web-dev10 photos with the basalt-trained models,
the SVM is far more robust with ``"sigmoid"`` (one extreme decision value squeezes a
min-max DCSI) while the CNN, whose probabilities saturate at 0 / 1, is better with
``"minmax"`` of its logits; the config therefore chooses per classifier.
"""

from __future__ import annotations

import io
import json
import logging
import sys
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from skyline.data.image import to_gray
from skyline.edgeless.patches import (
    FLAT_EPS,
    NORMALIZATIONS,
    PATCH_SIZE,
    extract_patches,
    pad,
    patches_at_row,
)

__all__ = [
    "SVMModel",
    "train_svm",
    "block_spans",
    "is_cnn",
    "decision_values",
    "decision_reference",
    "raw_to_score",
    "dcsi",
    "mdcsi",
    "score_to_cost",
    "detect_path",
    "save_model",
    "load_model",
    "model_to_bytes",
    "model_from_bytes",
]

log = logging.getLogger(__name__)


# --------------------------------------------------------------------------- SVM
@dataclass(frozen=True)
class SVMModel:
    """A linear SVM on normalized 16x16 patches (thesis 3.4.1, linear kernel).

    ``coef`` (256,) row-major patch weights, ``intercept``; ``normalization`` of the
    patches it was trained on; ``platt_a``, ``platt_b``: logistic calibration of the
    decision values, ``P(horizon) = 1 / (1 + exp(-(a d + b)))``.
    """

    coef: np.ndarray
    intercept: float
    normalization: str = "global"
    platt_a: float = 1.0
    platt_b: float = 0.0
    meta: dict = field(default_factory=dict, compare=False)

    def decision(self, patches):
        """Decision values of normalized patches (the per-patch linear SVM of 3.4).

        Parameters
        ----------
        patches : array_like (n, 256)

        Returns
        -------
        ndarray of float64 (n,)
        """
        return np.asarray(patches, dtype=np.float64) @ self.coef + self.intercept

    @property
    def kind(self):
        return "svm"


def train_svm(patches, labels, *, C=1.0, normalization="global", seed=0, max_iter=5000):
    """Train the linear SVM of the DCSI on normalized patches (thesis 3.4.1).

    Uses scikit-learn's ``LinearSVC`` (hinge loss, L2 penalty, ``C``) followed by a Platt
    fit (logistic regression of the labels on the decision values) for ``"sigmoid"``
    scores.

    Parameters
    ----------
    patches : array_like (n, 256)
        Flattened 16x16 patches, normalized with ``normalization``.
    labels : array_like of bool (n,)
        True for a horizon patch; both classes needed.
    C : float
        SVM penalty.
    normalization : str
        The patch normalization the model expects (:data:`NORMALIZATIONS`).
    seed : int
    max_iter : int

    Returns
    -------
    SVMModel
    """
    from sklearn.linear_model import LogisticRegression
    from sklearn.svm import LinearSVC

    x = np.asarray(patches, dtype=np.float64)
    y = np.asarray(labels, dtype=bool)
    if x.ndim != 2 or x.shape[1] != PATCH_SIZE * PATCH_SIZE or len(x) != len(y):
        raise ValueError("patches must be (n, 256) with one label each")
    if len(np.unique(y)) < 2:
        raise ValueError("training needs both horizon and non-horizon patches")
    svc = LinearSVC(C=C, loss="hinge", dual=True, max_iter=max_iter, random_state=seed)
    svc.fit(x, y)
    d = svc.decision_function(x)
    lr = LogisticRegression(C=1.0).fit(d[:, None], y)
    acc = float(((d > 0) == y).mean())
    return SVMModel(
        coef=svc.coef_[0].astype(np.float64).copy(),
        intercept=float(svc.intercept_[0]),
        normalization=normalization,
        platt_a=float(lr.coef_[0, 0]),
        platt_b=float(lr.intercept_[0]),
        meta={"train_accuracy": acc, "n_train": int(len(y)), "C": float(C)},
    )


def _svm_dense(gray, model):
    """Fast path: decision values at every pixel by correlation + window filters."""
    padded = pad(gray)
    h, w = gray.shape
    kernel = model.coef.reshape(PATCH_SIZE, PATCH_SIZE)
    sw = float(model.coef.sum())
    corr = cv2.filter2D(padded, cv2.CV_64F, kernel, anchor=(0, 0), borderType=cv2.BORDER_CONSTANT)[
        :h, :w
    ]
    if model.normalization == "global":
        return 2.0 * corr - sw + model.intercept
    window = np.ones((PATCH_SIZE, PATCH_SIZE), np.uint8)
    if model.normalization == "minmax":
        lo = cv2.erode(padded, window, anchor=(0, 0), borderType=cv2.BORDER_REPLICATE)[:h, :w]
        hi = cv2.dilate(padded, window, anchor=(0, 0), borderType=cv2.BORDER_REPLICATE)[:h, :w]
        rng = hi - lo
        flat = rng <= FLAT_EPS
        d = 2.0 * (corr - lo * sw) / np.where(flat, 1.0, rng) - sw + model.intercept
    elif model.normalization == "zscore":
        n = float(PATCH_SIZE * PATCH_SIZE)
        s1 = cv2.boxFilter(
            padded,
            cv2.CV_64F,
            (PATCH_SIZE, PATCH_SIZE),
            anchor=(0, 0),
            normalize=False,
            borderType=cv2.BORDER_CONSTANT,
        )[:h, :w]
        s2 = cv2.boxFilter(
            padded * padded,
            cv2.CV_64F,
            (PATCH_SIZE, PATCH_SIZE),
            anchor=(0, 0),
            normalize=False,
            borderType=cv2.BORDER_CONSTANT,
        )[:h, :w]
        mean = s1 / n
        std = np.sqrt(np.maximum(s2 / n - mean * mean, 0.0))
        flat = std <= FLAT_EPS
        d = (corr - mean * sw) / np.where(flat, 1.0, std) + model.intercept
    else:
        raise ValueError(f"normalization must be one of {NORMALIZATIONS}")
    d[flat] = model.intercept  # a flat patch normalizes to zeros
    return d


# --------------------------------------------------------------------------- dispatch
def _cnn():
    # torch is imported only when a torch CNN is used (training, a network just trained):
    # it costs ~1.2 s per process; a CNN read from a file is a numpy PatchNet
    from skyline.edgeless import cnn

    return cnn


def _net(model):
    """The module whose ``dense_logits`` / ``patch_logits`` evaluate a CNN ``model``."""
    from skyline.edgeless import patch_net

    return patch_net if isinstance(model, patch_net.PatchNet) else _cnn()


def is_cnn(model):
    """Whether a patch classifier is a CNN (thesis 3.4.1): a numpy
    :class:`skyline.edgeless.patch_net.PatchNet` (a file read by :func:`load_model`) or a
    torch :class:`skyline.edgeless.cnn.PatchCNN`, without importing torch when no torch CNN
    was ever made (then it cannot be one).

    Parameters
    ----------
    model : object

    Returns
    -------
    bool
    """
    from skyline.edgeless.patch_net import PatchNet

    if isinstance(model, PatchNet):
        return True
    cnn = sys.modules.get(f"{__package__}.cnn")  # not imported -> model cannot be a CNN
    return cnn is not None and isinstance(model, cnn.PatchCNN)


def _normalization(model):
    return "global" if is_cnn(model) else model.normalization


def block_spans(region, block=64):
    """Row span of a region in every block of columns (where the DCSI needs computing).

    Parameters
    ----------
    region : array_like of bool (H, W)
    block : int
        Columns per block.

    Returns
    -------
    ndarray of int64 (n_blocks, 2)
        ``[r0, r1)`` per block; ``(0, 0)`` for a block without any pixel of the region.
    """
    region = np.asarray(region, dtype=bool)
    w = region.shape[1]
    spans = np.zeros(((w + block - 1) // block, 2), dtype=np.int64)
    for b, c0 in enumerate(range(0, w, block)):
        rows = np.flatnonzero(region[:, c0 : c0 + block].any(axis=1))
        if rows.size:
            spans[b] = rows[0], rows[-1] + 1
    return spans


def _windows(spans, block, width, slack=1.25):
    """Rectangles ``(r0, r1, c0, c1)`` covering the block spans: neighbouring blocks are
    merged while the merged rectangle is at most ``slack`` times their own area (one
    larger convolution is cheaper than several small ones)."""
    out = []
    for b, (r0, r1) in enumerate(spans):
        if r1 <= r0:
            continue
        c0, c1 = b * block, min(width, (b + 1) * block)
        if out and out[-1][3] == c0:
            q0, q1, p0, p1, area = out[-1]
            m0, m1 = min(q0, r0), max(q1, r1)
            if (m1 - m0) * (c1 - p0) <= slack * (area + (r1 - r0) * (c1 - c0)):
                out[-1] = [m0, m1, p0, c1, area + (r1 - r0) * (c1 - c0)]
                continue
        out.append([int(r0), int(r1), c0, c1, (r1 - r0) * (c1 - c0)])
    return [tuple(w[:4]) for w in out]


def decision_values(image, model, region=None):
    """Raw classifier outputs at every pixel, by the fast path (SVM decision / CNN logit).

    Parameters
    ----------
    image : ndarray
        Any image (converted with ``to_gray``).
    model : SVMModel or skyline.edgeless.cnn.PatchCNN
    region : ndarray of bool (H, W), optional
        Compute only these pixels (NaN elsewhere). The CNN is run on the row span of the
        region in every 64 columns (:func:`block_spans`), each output pixel still seeing
        its whole 16x16 patch of the image, so values inside the region equal those of
        the full image exactly.

    Returns
    -------
    ndarray of float64 (H, W)
    """
    gray = to_gray(image)
    if region is not None:
        region = np.asarray(region, dtype=bool)
        if region.shape != gray.shape:
            raise ValueError(f"region has shape {region.shape}, the image {gray.shape}")
    if not is_cnn(model):
        out = _svm_dense(gray, model)  # one correlation: cheap enough for the full image
    elif region is None:
        return _net(model).dense_logits(model, 2.0 * pad(gray) - 1.0)
    else:
        padded = 2.0 * pad(gray) - 1.0
        out = np.full(gray.shape, np.nan)
        for r0, r1, c0, c1 in _windows(block_spans(region, 64), 64, gray.shape[1]):
            out[r0:r1, c0:c1] = _net(model).dense_logits(
                model, padded[r0 : r1 + PATCH_SIZE - 1, c0 : c1 + PATCH_SIZE - 1]
            )
    if region is not None:
        out[~region] = np.nan
    return out


def decision_reference(image, model, points=None):
    """Per-patch reference of :func:`decision_values` (thesis 3.5.1 literally).

    For each pixel the 16x16 patch is extracted, normalized and fed to the classifier.
    With ``points`` (int ``(n, 2)`` as ``(row, col)``) returns ``(n,)`` values there;
    without, the full ``(H, W)`` image, one classifier call per image row.

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
    model : SVMModel or skyline.edgeless.cnn.PatchCNN
    points : array_like of int (n, 2), optional

    Returns
    -------
    ndarray of float64
        ``(n,)`` or ``(H, W)``.
    """
    gray = to_gray(image)
    norm = _normalization(model)

    def classify(p):
        return _net(model).patch_logits(model, p) if is_cnn(model) else model.decision(p)

    if points is not None:
        return classify(extract_patches(gray, points, norm))
    padded = pad(gray)
    out = np.empty(gray.shape, dtype=np.float64)
    for r in range(gray.shape[0]):
        out[r] = classify(patches_at_row(padded, r, norm))
    return out


def raw_to_score(raw, model, score_norm="minmax"):
    """Map raw classifier outputs to scores in [0, 1] (thesis 3.5.1; module docstring).

    Parameters
    ----------
    raw : array_like
        Decision values (SVM) or logits (CNN); NaN where not computed.
    model : SVMModel or CNN
        The classifier (its Platt pair for the SVM's ``"sigmoid"``).
    score_norm : str or dict
        ``"minmax"`` (over the finite values), ``"sigmoid"``, or a dict choosing one per
        classifier (keys ``"svm"`` and ``"cnn"``).

    Returns
    -------
    ndarray of float64
        Same shape as ``raw``.
    """
    raw = np.asarray(raw, dtype=np.float64)
    if isinstance(score_norm, dict):  # per classifier, e.g. {"svm": "sigmoid", "cnn": "minmax"}
        score_norm = score_norm["cnn" if is_cnn(model) else "svm"]
    if score_norm not in ("minmax", "sigmoid"):
        raise ValueError(f"score_norm must be 'minmax' or 'sigmoid', got {score_norm!r}")
    known = np.isfinite(raw)
    if known.all():
        return _normalized(raw, model, score_norm)
    if not known.any():
        raise ValueError("no classifier output to normalize")
    # the computed pixels only set the min-max range; the map is then normalized whole
    # (elementwise: the same values as normalizing the computed pixels alone) and the
    # pixels not computed (outside a region) get 0, no horizon evidence
    out = _normalized(raw, model, score_norm, float(np.nanmin(raw)), float(np.nanmax(raw)))
    out[~known] = 0.0
    return out


def _normalized(values, model, score_norm, lo=None, hi=None):
    if score_norm == "minmax":
        if lo is None:
            lo, hi = float(np.min(values)), float(np.max(values))
        if hi - lo <= 0:
            return np.full(values.shape, 0.5)
        return (values - lo) / (hi - lo)
    z = values if is_cnn(model) else model.platt_a * values + model.platt_b
    return 0.5 * (1.0 + np.tanh(0.5 * z))  # = logistic(z), overflow-free


def dcsi(image, model, score_norm="minmax", region=None):
    """The DCSI ``S(i, j)`` in [0, 1] of an image (thesis 3.5.1), by the fast path.

    Parameters
    ----------
    image : array_like (H, W) or (H, W, C)
        Any image (converted with ``to_gray``).
    model : SVMModel or CNN
        The patch classifier (:func:`load_model`).
    score_norm : str or dict
        See :func:`raw_to_score`.
    region : ndarray of bool (H, W), optional
        Compute the score only there (:func:`decision_values`); ``"minmax"`` then
        normalizes over the region, and pixels outside it score 0 (no horizon evidence).

    Returns
    -------
    ndarray of float64 (H, W)
    """
    return raw_to_score(decision_values(image, model, region), model, score_norm)


def mdcsi(score, m=75, c=0.0):
    """The reduced DCSI ``S_+`` (thesis eq. 3.13): per column the ``m`` highest scores are
    kept and every other pixel is set to the low score ``c``.

    Ties at the m-th score are broken by row (the upper pixel wins), so exactly
    ``min(m, H)`` pixels per column keep their score.

    Parameters
    ----------
    score : array_like (H, W)
        A DCSI.
    m : int
        Scores kept per column (thesis: 75).
    c : float
        The score of every other pixel.

    Returns
    -------
    ndarray of float64 (H, W)
        A new array.
    """
    score = np.asarray(score, dtype=np.float64)
    h = score.shape[0]
    m = int(m)
    if m >= h:
        return score.copy()
    if m <= 0:
        return np.full(score.shape, float(c))
    # stable sort on -score: among equal scores the smaller row comes first
    order = np.argsort(-score, axis=0, kind="stable")[:m]
    out = np.full(score.shape, float(c))
    cols = np.broadcast_to(np.arange(score.shape[1]), order.shape)
    out[order, cols] = score[order, cols]
    return out


def score_to_cost(score):
    """Nodal cost of a score image (eqs. 3.12 / 3.14 with scores reversed, 3.3.3):
    ``Psi = 1 - S``, so the shortest path maximizes the sum of classification scores.

    Parameters
    ----------
    score : array_like (H, W)

    Returns
    -------
    ndarray of float64 (H, W)
    """
    return 1.0 - np.asarray(score, dtype=np.float64)


def detect_path(score, delta=1, link_weight=0.0):
    """Shortest path through ``1 - score`` (thesis 3.5.3).

    ``delta = 1``: node ``i`` of column ``j`` links to rows ``i - 1, i, i + 1`` of column
    ``j + 1``; source and sink links cost zero. Link cost ``link_weight * |i - k|``: the
    thesis text of 3.5.3 says the links "are considered as edges with zero costs ... in
    contrast to conventional approaches" (``link_weight = 0``, the default), while its
    eq. 3.15 writes ``|i - k|`` (``link_weight = 1``, a variant; it flattens steep ridges
    because one row of displacement costs as much as the whole score range).

    Parameters
    ----------
    score : array_like (H, W)
        A DCSI or mDCSI in [0, 1].
    delta : int
    link_weight : float

    Returns
    -------
    skyline.dp.DPResult
    """
    from skyline.dp import shortest_path

    return shortest_path(score_to_cost(score), delta=delta, link_weight=link_weight)


# --------------------------------------------------------------------------- model files
def model_to_bytes(model, meta=None):
    """Serialize a patch classifier: an SVM as an ``.npz`` of plain arrays, a CNN as a torch
    ``state_dict``; neither holds pickled objects.

    Parameters
    ----------
    model : SVMModel or CNN
    meta : dict, optional
        JSON-serializable training information, merged over the model's own.

    Returns
    -------
    bytes
    """
    if is_cnn(model):
        return _net(model).to_bytes(model, meta)
    buf = io.BytesIO()
    header = json.dumps(
        {
            "kind": "svm",
            "normalization": model.normalization,
            "meta": {**model.meta, **(meta or {})},
        }
    )
    np.savez(
        buf,
        coef=model.coef,
        intercept=np.float64(model.intercept),
        platt=np.array([model.platt_a, model.platt_b]),
        header=np.frombuffer(header.encode(), dtype=np.uint8),
    )
    return buf.getvalue()


def _npz_members(data):
    """The member names of a zip archive (``.npz`` and torch files are both zips), or
    None when ``data`` is not a zip archive."""
    import zipfile

    try:
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            return z.namelist()
    except (zipfile.BadZipFile, ValueError, OSError):
        return None


SVM_KEYS = ("coef.npy", "intercept.npy", "platt.npy", "header.npy")


def _svm_from_npz(data):
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        try:
            header = json.loads(bytes(z["header"].astype(np.uint8)).decode())
        except (ValueError, TypeError):
            header = None
        if not isinstance(header, dict) or header.get("kind", "svm") != "svm":
            raise ValueError("the header is not the JSON object of an SVM model")
        coef = np.asarray(z["coef"])
        intercept, platt = np.asarray(z["intercept"]), np.asarray(z["platt"])
    n = PATCH_SIZE * PATCH_SIZE
    if coef.shape != (n,) or intercept.size != 1 or platt.shape != (2,):
        raise ValueError(
            f"SVM arrays have shapes coef {coef.shape}, intercept {intercept.shape}, "
            f"platt {platt.shape}; expected ({n},), (), (2,) for {PATCH_SIZE}x{PATCH_SIZE} patches"
        )
    for name, a in (("coef", coef), ("intercept", intercept), ("platt", platt)):
        if not np.issubdtype(a.dtype, np.number) or not np.isfinite(a).all():
            raise ValueError(f"SVM array {name!r} is not all finite numbers")
    if header.get("normalization") not in NORMALIZATIONS:
        raise ValueError(
            f"SVM normalization {header.get('normalization')!r} is not one of {NORMALIZATIONS}"
        )
    model = SVMModel(
        coef=coef.astype(np.float64),
        intercept=float(intercept.reshape(())),
        normalization=header["normalization"],
        platt_a=float(platt[0]),
        platt_b=float(platt[1]),
        meta=header.get("meta", {}),
    )
    return model, model.meta


def model_from_bytes(data):
    """Inverse of :func:`model_to_bytes`; never unpickles.

    The kind is recognised by content, not by file name: an ``.npz`` with the SVM arrays
    (shapes, finite values and header checked) or a torch ``state_dict`` of a patch CNN
    (:func:`skyline.edgeless.cnn.from_bytes`).

    Parameters
    ----------
    data : bytes

    Returns
    -------
    model : SVMModel or CNN
    meta : dict

    Raises
    ------
    ValueError
        Saying why the bytes are not a model.
    """
    members = _npz_members(data)
    if members is None:
        raise ValueError("neither an .npz SVM nor a torch state_dict (not a zip archive)")
    if any(m.endswith("/data.pkl") for m in members):
        from skyline.edgeless import patch_net  # no torch: a file is read for inference

        return patch_net.from_bytes(data)
    if any(m.endswith(".npy") for m in members):
        missing = [k[:-4] for k in SVM_KEYS if k not in members]
        if missing:
            raise ValueError(
                f".npz without the SVM array(s) {missing} (has {sorted(m[:-4] for m in members)})"
            )
        return _svm_from_npz(data)
    raise ValueError("a zip archive that is neither an .npz SVM nor a torch state_dict")


def save_model(model, path, meta=None):
    """Write a model file atomically (``.npz`` for the SVM, ``.pt`` state_dict for the CNN).

    Parameters
    ----------
    model : SVMModel or CNN
    path : str or Path
    meta : dict, optional
        JSON-serializable training information (:func:`model_to_bytes`).
    """
    from skyline.data.files import atomic_path

    with atomic_path(path) as tmp:
        Path(tmp).write_bytes(model_to_bytes(model, meta))


def load_model(path):
    """Read a model written by :func:`save_model`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    model : SVMModel or CNN
    meta : dict

    Raises
    ------
    BadInputError
        Naming the file when it is missing, unreadable or invalid (wrong arrays or
        weights, NaN values, a foreign header; see :func:`model_from_bytes`).
    """
    from skyline.errors import BadInputError

    path = Path(path)
    if path.is_dir():
        raise BadInputError(path, "is a folder, not a model file")
    if not path.is_file():
        raise BadInputError(path, "model file does not exist")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise BadInputError(path, f"cannot be read ({exc.strerror or exc})") from None
    try:
        return model_from_bytes(data)
    except Exception as exc:  # noqa: BLE001 - a corrupt model file gets one line naming it
        raise BadInputError(path, f"not a skyline model file ({exc})") from None
