"""Chapter 6 by grouped cross-validation (skyline.experiments.segment_crossval) on constructed
photos.
"""

import numpy as np
import pytest

from skyline.data.real import RealPhoto
from skyline.experiments import segment_crossval as cv

PP = {"min_object_ratio": 0.5, "hole_connectivity": 4, "object_connectivity": 8}
SETTINGS = {
    "dcsi": {
        "n_pos": 60,
        "n_neg": 60,
        "C": 1.0,
        "normalization": "global",
        "score_norm": "minmax",
        "delta": 1,
        "link_weight": 0.0,
    },
    "ale": {
        "work_width": 64,
        "n_rectangles": 10,
        "rect_max_frac": 0.25,
        "samples_per_image": 200,
        "n_trees": 5,
        "max_depth": 6,
        "delta": 4,
        "link_weight": 0.5,
        "grad_weight": 5.0,
    },
}


def _photo(seed, group):
    rng = np.random.default_rng(seed)
    h, w = 48, 96
    rows = np.round(20 + 6 * np.sin(np.arange(w) / 9 + seed)).astype(np.float32)
    sky = np.arange(h)[:, None] < rows[None, :]
    img = np.where(sky[..., None], [0.6, 0.75, 0.95], [0.3, 0.3, 0.2]) + rng.normal(
        0, 0.03, (h, w, 3)
    )
    for c0 in range(5, w - 8, 16):  # rocks in the ground: edges that are not the skyline
        img[38:44, c0 : c0 + 6] = 0.18
    img = (np.clip(img, 0, 1) * 255).astype(np.uint8)
    return RealPhoto("toy", f"p{seed}", img, rows, sky, np.ones_like(sky), np.nan, np.nan, group)


def test_grouped_crossval_scores_every_photo_once_per_method():
    photos = [_photo(s, g) for s, g in ((0, 0), (1, 0), (2, 1), (3, 1))]
    folds = np.array([0, 0, 1, 1])
    scores, seconds = cv.segmentation_crossval(photos, folds, ["dcsi", "ale"], SETTINGS, PP, seed=0)
    assert list(scores.columns) == list(cv.SCORE_COLUMNS)
    # 4 photos x 2 methods x 3 post-processings, each photo scored in its own fold
    assert len(scores) == 24
    assert (scores.groupby(["image_id", "method", "postprocessing"]).size() == 1).all()
    assert dict(zip(scores["image_id"], scores["fold"])) == {"p0": 0, "p1": 0, "p2": 1, "p3": 1}
    raw = scores[scores["postprocessing"] == "raw"]
    # both find the constructed skyline (the small DCSI training set leaves a few rows off)
    assert (raw["accuracy"] > 0.85).all() and (raw["pixel_distance"] < 6).all()
    assert (raw.loc[raw["method"] == "ale", "accuracy"] > 0.95).all()
    assert set(seconds["method"]) == {"dcsi", "ale"} and len(seconds) == 4
    # same seed, same scores (timings kept apart)
    again, _ = cv.segmentation_crossval(photos, folds, ["dcsi", "ale"], SETTINGS, PP, seed=0)
    assert again.equals(scores)
    table = cv.crossval_table(scores)
    assert len(table) == 6 and {"accuracy_thesis", "pd_mean_thesis"} <= set(table.columns)
    row = table[(table["method"] == "dcsi") & (table["postprocessing"] == "raw")].iloc[0]
    assert row["thesis_approach"] == "Horizon-DCSI-CH1" and row["accuracy_thesis"] == pytest.approx(
        0.8756
    )
    assert row["n_images"] == 4


def test_crossval_rejects_mismatched_folds_and_unknown_methods():
    photos = [_photo(0, 0), _photo(1, 1)]
    with pytest.raises(ValueError, match="folds for"):
        cv.segmentation_crossval(photos, [0], ["dcsi"], SETTINGS, PP)
    with pytest.raises(ValueError, match="unknown segmentation method"):
        cv.train_segmenter(
            "unet",
            [p.image for p in photos],
            [p.sky for p in photos],
            [p.gt_rows for p in photos],
            {},
        )
