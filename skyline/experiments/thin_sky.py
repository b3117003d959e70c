"""Thin skies: photos cropped from the top until a band of a few rows of sky is left (ours).

A telephoto view of a face, or a high ridge close by, leaves only a thin band of sky at
the top of the photo. :func:`thin_sky_crop` builds such a photo from one with a known
skyline: it cuts rows from the top until only ``sky_rows`` rows of sky remain above the
skyline's highest point, and shifts the truth up by the cut. :func:`thin_sky_records`
detects every photo, its thin crops (:data:`THIN_SKY_ROWS`) and its sky-only and
ground-only crops (:func:`skyline.experiments.crossval.crop_sky_ground`), each with the
verdict and extent and as the full-width path; :func:`thin_sky_summary` reduces the
records to the figures of docs/context-detector.md ("Thin skies"):

* per crop height, the share answered ``horizon`` and the change of the error against
  the uncropped photo's (the same columns, the truth shifted by the crop);
* per data set, the photos harmed by the verdict and the extent (worse than the
  full-width path by more than :data:`skyline.experiments.crossval.HARM_TOLERANCE_PX`, or
  a true horizon rejected), as the grouped cross-validation counts them;
* the share of the sky-only and ground-only crops answered ``no_horizon``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from skyline.data.metrics import mean_abs_error
from skyline.experiments.crossval import HARM_TOLERANCE_PX, crop_sky_ground

__all__ = [
    "THIN_SKY_ROWS",
    "ThinCrop",
    "thin_sky_crop",
    "thin_sky_crops",
    "synthetic_photos",
    "shipped_detector",
    "thin_sky_records",
    "thin_sky_crossval",
    "thin_sky_summary",
]

#: Rows of sky left above the skyline's highest point (docs/context-detector.md, "Thin skies").
THIN_SKY_ROWS = (10, 20, 40, 80)


@dataclass(frozen=True)
class ThinCrop:
    """A photo cut from the top: ``image`` (rows ``offset:`` of the photo), ``gt_rows`` its
    truth (the photo's minus ``offset``), ``offset`` the rows cut, ``sky_rows`` the rows
    asked to be left above the skyline's highest point."""

    image: np.ndarray
    gt_rows: np.ndarray
    offset: int
    sky_rows: int


def thin_sky_crop(image, gt_rows, sky_rows):
    """The photo cut from the top so that ``sky_rows`` rows of sky remain above its skyline.

    The skyline's highest point is the smallest truth row ``r`` (the first ground row of
    its column); ``floor(r) - sky_rows`` rows are cut, so the rows ``0 .. sky_rows - 1``
    of the crop are sky in every column.

    Parameters
    ----------
    image : ndarray (H, W[, C])
        The photo.
    gt_rows : array_like (W,)
        Its true skyline (NaN: no skyline in the column).
    sky_rows : int
        Rows of sky to leave above the skyline's highest point (>= 1).

    Returns
    -------
    ThinCrop or None
        None when the photo has no skyline or already has ``sky_rows`` rows of sky or
        fewer above it (nothing to cut).

    Examples
    --------
    >>> import numpy as np
    >>> photo = np.zeros((100, 8), np.uint8)
    >>> crop = thin_sky_crop(photo, np.full(8, 60.0), 10)
    >>> crop.offset, crop.image.shape, float(crop.gt_rows[0])
    (50, (50, 8), 10.0)
    """
    if int(sky_rows) < 1:
        raise ValueError(f"sky_rows must be >= 1, got {sky_rows}")
    gt = np.asarray(gt_rows, dtype=np.float64)
    if not np.isfinite(gt).any():
        return None
    offset = int(np.floor(np.nanmin(gt))) - int(sky_rows)
    if offset <= 0:
        return None
    shifted = (gt - offset).astype(np.float32)
    return ThinCrop(image=image[offset:], gt_rows=shifted, offset=offset, sky_rows=int(sky_rows))


def thin_sky_crops(image, gt_rows, sky_rows=THIN_SKY_ROWS):
    """:func:`thin_sky_crop` of one photo at each of ``sky_rows`` (those that cut something).

    Parameters
    ----------
    image : ndarray (H, W[, C])
    gt_rows : array_like (W,)
    sky_rows : sequence of int

    Returns
    -------
    list of ThinCrop
        In the order of ``sky_rows``.
    """
    crops = (thin_sky_crop(image, gt_rows, n) for n in sky_rows)
    return [c for c in crops if c is not None]


def synthetic_photos(preset, n_images, height, width, seed, out_dir, dataset=None):
    """Rendered scenes of a ``synth.presets`` entry as real-photo records.

    Parameters
    ----------
    preset : dict
        A ``synth.presets`` entry with its ``name`` (:func:`skyline.synth.generate_dataset`).
    n_images, height, width, seed
        As :func:`skyline.synth.generate_dataset`'s.
    out_dir : str or Path
        Where the scenes are written (images and masks).
    dataset : str, optional
        The records' ``dataset`` (default: ``synth-`` and the preset's name).

    Returns
    -------
    list of skyline.data.real.RealPhoto
        ``group`` the scene's index, ``lat`` / ``lon`` NaN; scenes without a skyline are
        left out.
    """
    from pathlib import Path

    from skyline.data.image import load_image
    from skyline.data.real import RealPhoto
    from skyline.synth import generate_dataset

    name = dataset or f"synth-{preset['name']}"
    rows = generate_dataset(preset, n_images, height, width, seed, Path(out_dir), progress=False)
    out = []
    for i, rec in enumerate(rows.to_dict("records")):
        gt = np.asarray(rec["gt_rows"], dtype=np.float32)
        if not np.isfinite(gt).any():
            continue
        image = load_image(rec["path"])  # written under out_dir: as given, from here
        ok = np.isfinite(gt)
        sky = np.arange(image.shape[0])[:, None] < np.where(ok, gt, 0)[None, :]
        valid = np.broadcast_to(ok[None, :], sky.shape).copy()
        out.append(RealPhoto(name, str(rec["image_id"]), image, gt, sky, valid, np.nan, np.nan, i))
    return out


def shipped_detector(method="default"):
    """``detect_one(image, verified)`` of the shipped detector: ``skyline.detect(image,
    method)`` with its verdict and extent, or its full-width path (``verifier=None``).

    Parameters
    ----------
    method : str

    Returns
    -------
    callable
    """
    from skyline.detection import detect

    def detect_one(image, verified):
        return detect(image, method, verifier="shipped" if verified else None)

    return detect_one


def _scored(det, gt_rows):
    """Error with verdict and extent (NaN when no skyline is returned) and the verdict."""
    rows = np.asarray(det.rows, dtype=np.float64)
    err = mean_abs_error(rows, gt_rows) if np.isfinite(rows).any() else float("nan")
    return float(err), det.verdict, int(det.start_col), int(det.end_col)


def _record(photo, kind, sky_rows, offset, image, gt_rows, detect_one):
    res = detect_one(image, True)
    full = detect_one(image, False)
    err, verdict, start, end = _scored(res, gt_rows)
    return dict(
        dataset=photo.dataset,
        image_id=photo.image_id,
        group=int(photo.group),
        kind=kind,
        sky_rows=int(sky_rows),
        offset=int(offset),
        height=int(image.shape[0]),
        width=int(image.shape[1]),
        verdict=verdict,
        confidence=float(res.confidence),
        start_col=start,
        end_col=end,
        error=err,
        error_full=float(mean_abs_error(full.rows, gt_rows)),
        rows=np.asarray(res.rows, dtype=np.float32),
        rows_full=np.asarray(full.rows, dtype=np.float32),
    )


def thin_sky_records(photos, detect_one, sky_rows=THIN_SKY_ROWS, crops=True, progress=None):
    """Detections of photos, their thin-sky crops and their sky-only / ground-only crops.

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
        Photos with a known skyline (``image``, ``gt_rows``).
    detect_one : callable
        ``detect_one(image, verified) -> Detection``: with verdict and extent when
        ``verified``, else the full-width path (:func:`shipped_detector`).
    sky_rows : sequence of int
        Rows of sky left by the thin crops (:func:`thin_sky_crop`).
    crops : bool
        Also the verdicts on the sky-only and ground-only crops.
    progress : callable, optional
        Called with a message per photo.

    Returns
    -------
    DataFrame
        One row per detected image: ``dataset``, ``image_id``, ``group``, ``kind``
        (``photo``, ``thin``, ``crop_sky``, ``crop_ground``), ``sky_rows`` (0 but for
        ``thin``), ``offset`` (rows cut from the top), ``height``, ``width``, ``verdict``,
        ``confidence``, ``start_col``, ``end_col``, ``error`` (eq. 4.1 against the
        shifted truth over the returned extent; NaN when no skyline is returned, and for
        the crops without a horizon), ``error_full`` (the full-width path's), ``rows``,
        ``rows_full``.
    """
    recs = []
    for i, p in enumerate(photos):
        recs.append(_record(p, "photo", 0, 0, p.image, p.gt_rows, detect_one))
        for c in thin_sky_crops(p.image, p.gt_rows, sky_rows):
            recs.append(_record(p, "thin", c.sky_rows, c.offset, c.image, c.gt_rows, detect_one))
        if crops:
            sky, ground = crop_sky_ground(p.image, p.gt_rows)
            for kind, crop in (("crop_sky", sky), ("crop_ground", ground)):
                if crop is None:
                    continue
                det = detect_one(crop, True)
                offset = 0 if kind == "crop_sky" else p.image.shape[0] - crop.shape[0]
                recs.append(
                    dict(
                        dataset=p.dataset,
                        image_id=p.image_id,
                        group=int(p.group),
                        kind=kind,
                        sky_rows=0,
                        offset=int(offset),
                        height=int(crop.shape[0]),
                        width=int(crop.shape[1]),
                        verdict=det.verdict,
                        confidence=float(det.confidence),
                        start_col=int(det.start_col),
                        end_col=int(det.end_col),
                        error=float("nan"),
                        error_full=float("nan"),
                        rows=np.asarray(det.rows, dtype=np.float32),
                        rows_full=np.full(crop.shape[1], np.nan, np.float32),
                    )
                )
        if progress:
            progress(f"{p.dataset} {p.image_id}: {i + 1}/{len(photos)}")
    return pd.DataFrame.from_records(recs)


def thin_sky_crossval(photos, folds, nets, patch_models, method, params=None, progress=None):
    """:func:`thin_sky_records` by grouped cross-validation: each photo, its thin crops and
    its sky-only / ground-only crops detected with the network and the patch CNN of its
    fold (trained on the other folds' places: rules `context_fold_net`,
    `context_fold_cnn`), verdict and extent as :func:`skyline.experiments.crossval.
    context_crossval` gives them.

    Parameters
    ----------
    photos : list of skyline.data.real.RealPhoto
    folds : ndarray of int
        Fold of each photo (:func:`skyline.data.split.group_folds`).
    nets, patch_models : dict of int
        The sky network and the patch classifier of each fold.
    method : str
        A ``ctx+`` method.
    params : skyline.detection.DetectParams, optional
    progress : callable, optional

    Returns
    -------
    DataFrame
        :func:`thin_sky_records`' columns and ``fold``.

    Raises
    ------
    ValueError
        When a fold has no network or no patch classifier.
    """
    from skyline.experiments.crossval import fold_detector

    folds = np.asarray(folds)
    missing = sorted({int(k) for k in folds} - (set(nets) & set(patch_models)))
    if missing:
        raise ValueError(f"no fold network or patch CNN for fold(s) {missing}")
    parts = []
    for k in np.unique(folds):
        detect_one = fold_detector(nets[int(k)], patch_models[int(k)], method, params)
        mine = [p for p, f in zip(photos, folds) if f == k]
        recs = thin_sky_records(mine, detect_one, progress=progress)
        recs.insert(3, "fold", int(k))
        parts.append(recs)
    return pd.concat(parts, ignore_index=True)


def _harmed(g):
    """Images made worse by the verdict and the extent (the grouped CV's rule)."""
    e = g["error"].to_numpy(dtype=np.float64)
    ef = g["error_full"].to_numpy(dtype=np.float64)
    return (~np.isfinite(e)) | (e > ef + HARM_TOLERANCE_PX)


def thin_sky_summary(records):
    """Per data set and crop height, the figures of the thin-sky measure.

    Parameters
    ----------
    records : DataFrame
        :func:`thin_sky_records`.

    Returns
    -------
    DataFrame
        One row per ``dataset`` and ``sky_rows`` (0: the uncropped photos): ``n_images``;
        ``horizon_share``; ``harmed`` (images worse with verdict and extent than the
        full-width path by more than ``HARM_TOLERANCE_PX``, or a horizon rejected);
        ``mean_px`` / ``mean_px_full`` (eq. 4.1, with verdict and extent over the images
        answered with a skyline, and the full-width path); for the thin crops
        ``n_within_0_5`` (crops whose error with verdict and extent stays within 0.5 px of
        the uncropped photo's, a rejected horizon counting as beyond), ``mean_change_px``
        and ``max_change_px`` (crop minus uncropped, over the images both answer),
        ``mean_change_full_px`` (the same of the full-width paths); for the uncropped
        photos ``nohorizon_crops`` (share of the sky-only and ground-only crops answered
        ``no_horizon``) and ``n_crops``.
    """
    out = []
    base = records[records["kind"] == "photo"].set_index(["dataset", "image_id"])
    for ds, g_ds in records.groupby("dataset", sort=True):
        for n, g in g_ds[g_ds["kind"].isin(["photo", "thin"])].groupby("sky_rows", sort=True):
            e = g["error"].to_numpy(dtype=np.float64)
            row = dict(
                dataset=ds,
                sky_rows=int(n),
                n_images=int(len(g)),
                horizon_share=float(np.mean(g["verdict"] == "horizon")),
                harmed=int(_harmed(g).sum()),
                mean_px=float(np.nanmean(e)) if np.isfinite(e).any() else float("nan"),
                mean_px_full=float(g["error_full"].mean()),
            )
            if n > 0:
                ref = base.loc[list(zip(g["dataset"], g["image_id"]))]
                d = e - ref["error"].to_numpy(dtype=np.float64)
                df = g["error_full"].to_numpy(np.float64) - ref["error_full"].to_numpy(np.float64)
                ok = np.isfinite(d)
                row.update(
                    n_within_0_5=int(np.sum(ok & (d <= 0.5))),
                    mean_change_px=float(d[ok].mean()) if ok.any() else float("nan"),
                    max_change_px=float(d[ok].max()) if ok.any() else float("nan"),
                    mean_change_full_px=float(df.mean()),
                )
            else:
                crops = g_ds[g_ds["kind"].isin(["crop_sky", "crop_ground"])]
                row.update(
                    nohorizon_crops=float(np.mean(crops["verdict"] == "no_horizon"))
                    if len(crops)
                    else float("nan"),
                    n_crops=int(len(crops)),
                )
            out.append(row)
    return pd.DataFrame.from_records(out)
