"""Scoring of sky segmentations (thesis 6.3.2): accuracy (eq. 6.3) and pixel distance (eq. 4.1).

For one image and one method, :func:`score_segmentation` post-processes the raw sky
mask (``raw``, Post-processing I ``pp1``, II ``pp2``; thesis 6.3.5 / 6.3.6) and gives
for each

* ``accuracy`` - the share of correctly labelled pixels, ``N_c / N_t``
  (:func:`skyline.data.metrics.pixel_accuracy`; eq. 6.3 averages it over the images);
* ``pixel_distance`` - the average absolute error (eq. 4.1,
  :func:`skyline.data.metrics.mean_abs_error`) of the mask's skyline, the first non-sky
  pixel from the top of each column, against the true per-column skyline. A predicted
  column that is all sky is scored as a skyline at the bottom edge (row ``H``), so a
  method cannot lower its error by leaving columns without a skyline.

Because filling holes never changes the first non-sky pixel of a column, the pixel
distance after Post-processing I equals that after II (as in the thesis's Tables 6.2 and
6.3, whose pixel distance columns are identical).

:func:`summarize` turns per-image scores into the rows of Tables 6.1 - 6.3: mean
accuracy (eq. 6.3) and mean and standard deviation of the per-image pixel distance.
"""

import numpy as np
import pandas as pd

from skyline.data.masks import as_mask, rows_from_sky
from skyline.data.metrics import mean_abs_error, pixel_accuracy
from skyline.segment.postprocess import POSTPROCESSING, postprocess

__all__ = ["score_segmentation", "summarize", "SCORE_COLUMNS"]

SCORE_COLUMNS = ("postprocessing", "accuracy", "pixel_distance")


def score_segmentation(
    sky,
    gt_sky,
    gt_rows,
    min_ratio=0.5,
    hole_connectivity=4,
    object_connectivity=8,
    kinds=POSTPROCESSING,
):
    """Scores of one raw segmentation, raw and after each post-processing.

    Parameters
    ----------
    sky : bool (H, W), the method's raw sky mask (True = sky).
    gt_sky : bool (H, W), the true sky mask.
    gt_rows : float (W,), the true skyline (NaN where a column has none).
    min_ratio, hole_connectivity, object_connectivity : the post-processings' parameters
        (:func:`skyline.segment.postprocess.postprocess`).
    kinds : the post-processings scored (default
        :data:`skyline.segment.postprocess.POSTPROCESSING`).

    Returns
    -------
    list of dicts with keys ``postprocessing``, ``accuracy``, ``pixel_distance``, and the
    post-processed masks as a dict ``{kind: mask}`` (second return value).
    """
    sky = as_mask(sky)
    gt_sky = as_mask(gt_sky)
    if sky.shape != gt_sky.shape:
        raise ValueError(f"segmentation {sky.shape} and truth {gt_sky.shape} differ in shape")
    h = sky.shape[0]
    records, masks = [], {}
    for kind in kinds:
        m = postprocess(sky, kind, min_ratio, hole_connectivity, object_connectivity)
        masks[kind] = m
        rows = rows_from_sky(m, all_sky=h)
        records.append(
            dict(
                postprocessing=kind,
                accuracy=pixel_accuracy(m, gt_sky),
                pixel_distance=mean_abs_error(rows, gt_rows),
            )
        )
    return records, masks


def summarize(scores):
    """Aggregate per-image scores into table rows.

    ``scores``: a frame with columns ``dataset``, ``method``, ``postprocessing``,
    ``accuracy``, ``pixel_distance`` (one row per image and post-processing). Returns one
    row per (dataset, method, postprocessing) with ``n_images``, ``accuracy`` (eq. 6.3),
    ``pd_mean``, ``pd_std`` (population std over images; images without a scorable column
    are left out of the pixel distance and counted in ``pd_missing``).

    Parameters
    ----------
    scores : pandas.DataFrame

    Returns
    -------
    pandas.DataFrame
    """
    keys = ["dataset", "method", "postprocessing"]

    def agg(g):
        pdist = g["pixel_distance"].to_numpy(dtype=np.float64)
        ok = np.isfinite(pdist)
        return pd.Series(
            {
                "n_images": int(len(g)),
                "accuracy": float(g["accuracy"].mean()),
                "pd_mean": float(pdist[ok].mean()) if ok.any() else float("nan"),
                "pd_std": float(pdist[ok].std()) if ok.any() else float("nan"),
                "pd_missing": int((~ok).sum()),
            }
        )

    out = scores.groupby(keys, sort=False).apply(agg, include_groups=False).reset_index()
    out["n_images"] = out["n_images"].astype("int64")
    out["pd_missing"] = out["pd_missing"].astype("int64")
    return out
