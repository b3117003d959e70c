"""Real photos as training and cross-validation material (photos never ship; their manifests do).

:func:`photo_set` gathers the photos of several manifests (e.g. ``ch1-dev``,
``web-dev10``, ``alps5``) with what training and grouped cross-validation need: the
truth skyline, the sky mask it implies (rows above the skyline are sky), which pixels
have truth (columns without a skyline have none), and a **place group** per photo:
photos within ``radius_m`` of each other (CH1 has GPS) share a group
(:func:`skyline.data.split.location_groups`); a photo without a position is a place
of its own.

Duplicates across data sets are dropped: ``alps5`` holds photos of the CH1 set
(``eth_ch1_NAME``). Those that are also in another set are kept once; those of CH1 that
are not (photos of the CH1 half that is held out for evaluation) are excluded with
``exclude_prefixes``, so that no model is trained on a photo of the held-out places.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from skyline.data.image import load_image
from skyline.data.split import location_groups

__all__ = ["RealPhoto", "photo_set", "canonical_name"]


@dataclass(frozen=True)
class RealPhoto:
    """One real photo: ``image`` as stored, ``gt_rows`` (W,) float32 (NaN: no truth),
    ``sky`` (H, W) bool from the truth, ``valid`` (H, W) bool (pixels with truth),
    ``dataset``, ``image_id``, ``lat`` / ``lon`` (NaN when unknown), ``group`` (place)."""

    dataset: str
    image_id: str
    image: np.ndarray
    gt_rows: np.ndarray
    sky: np.ndarray
    valid: np.ndarray
    lat: float
    lon: float
    group: int


def canonical_name(image_id):
    """A name for matching one photo across data sets: ``eth_ch1_2011-10-01_171312_01024``
    and ``2011-10-01_17.13.12_01024`` both become ``2011100117131201024``.

    Parameters
    ----------
    image_id : str

    Returns
    -------
    str
        Digits and letters only, lower case.
    """
    s = re.sub(r"^eth_ch1_", "", str(image_id))
    return re.sub(r"[^0-9A-Za-z]", "", s).lower()


def photo_set(manifests, radius_m=2000.0, exclude_prefixes=("eth_ch1_",), load=True):
    """The photos of ``manifests`` (``{dataset name: manifest DataFrame}``), deduplicated.

    Parameters
    ----------
    manifests : dict of str -> DataFrame
        Manifests (:func:`skyline.data.io.read_manifest`) in order of preference: a photo that
        appears in two sets is kept in the first.
    radius_m : float
        Photos within this distance share a place group.
    exclude_prefixes : tuple of str
        Image ids starting with one of these are left out unless the same photo is in an
        earlier set (module docstring).
    load : bool
        False: ``image`` / ``sky`` / ``valid`` are None (metadata only).

    Returns
    -------
    list of RealPhoto
    """
    seen, items = set(), []
    for name, df in manifests.items():
        for rec in df.itertuples(index=False):
            key = canonical_name(rec.image_id)
            if key in seen:
                continue
            if any(str(rec.image_id).startswith(p) for p in exclude_prefixes):
                continue
            seen.add(key)
            items.append((name, rec))
    lat = np.array(
        [
            float(getattr(r, "lat", np.nan)) if getattr(r, "lat", None) is not None else np.nan
            for _, r in items
        ],
        dtype=np.float64,
    )
    lon = np.array(
        [
            float(getattr(r, "lon", np.nan)) if getattr(r, "lon", None) is not None else np.nan
            for _, r in items
        ],
        dtype=np.float64,
    )
    groups = location_groups(lat, lon, radius_m) if items else np.zeros(0, int)
    out = []
    for (name, rec), la, lo, g in zip(items, lat, lon, groups):
        gt = np.asarray(rec.gt_rows, dtype=np.float32)
        image = sky = valid = None
        if load:
            image = load_image(rec.path)
            h = image.shape[0]
            ii = np.arange(h)[:, None]
            ok = np.isfinite(gt)
            sky = ii < np.where(ok, gt, 0)[None, :]
            valid = np.broadcast_to(ok[None, :], (h, len(gt))).copy()
        out.append(
            RealPhoto(
                dataset=name,
                image_id=str(rec.image_id),
                image=image,
                gt_rows=gt,
                sky=sky,
                valid=valid,
                lat=float(la),
                lon=float(lo),
                group=int(g),
            )
        )
    return out
