"""Thin skies: the crop builder, the verdict and extent rule of a sky the network is
unsure of, and the default detector on a constructed thin-sky photo."""

import numpy as np
import pytest

from skyline import context as C
from skyline.confidence import assess as conf
from skyline.data.metrics import mean_abs_error
from skyline.experiments.thin_sky import THIN_SKY_ROWS, thin_sky_crop, thin_sky_crops


def _scene(h=240, w=480, sky=10, seed=0):
    """A blue sky over dark rock, the skyline's highest point ``sky`` rows from the top."""
    rng = np.random.default_rng(seed)
    j = np.arange(w)
    gt = np.ceil(sky + 8 * (1 + np.sin(j / 37.0)) + 3 * (1 + np.sin(j / 11.0 + 1)))
    rows = np.arange(h)[:, None]
    t = (rows / h)[..., None]
    img = np.array([110, 160, 225.0]) * (1 - t) + np.array([150, 190, 235.0]) * t
    img = np.broadcast_to(img, (h, w, 3)).copy()
    rock = np.array([95, 90, 85.0]) + rng.normal(0, 12, (h, w, 1))
    img = np.where((rows >= gt[None, :])[..., None], rock, img)
    return np.clip(img, 0, 255).astype(np.uint8), gt.astype(np.float32)


def test_thin_sky_crop_offsets_on_a_constructed_photo():
    img, gt = _scene(h=300, sky=150)
    top = int(np.nanmin(gt))
    crops = thin_sky_crops(img, gt)
    assert [c.sky_rows for c in crops] == list(THIN_SKY_ROWS)
    for c in crops:
        assert c.offset == top - c.sky_rows
        np.testing.assert_array_equal(c.image, img[c.offset :])
        np.testing.assert_array_equal(c.gt_rows, gt - c.offset)
        assert float(np.nanmin(c.gt_rows)) == c.sky_rows  # that many rows of sky left
    # a column without truth stays without; a photo with too little sky is not cropped
    gt2 = gt.copy()
    gt2[:5] = np.nan
    c = thin_sky_crop(img, gt2, 10)
    assert np.isnan(c.gt_rows[:5]).all() and c.offset == int(np.nanmin(gt2)) - 10
    assert thin_sky_crop(img, np.full(img.shape[1], 8.0), 10) is None
    assert thin_sky_crop(img, np.full(img.shape[1], np.nan), 10) is None
    with pytest.raises(ValueError, match="sky_rows"):
        thin_sky_crop(img, gt, 0)


def _p_map(rows, h, sky_p, ground_p=0.01):
    p = np.full((h, rows.size), ground_p, dtype=np.float32)
    for j, r in enumerate(rows.astype(int)):
        p[:r, j] = sky_p
    return p


def test_unsure_thin_sky_keeps_its_horizon_on_a_clear_ridge():
    """A band of 8 rows of sky over 200 of ground, the network at p = 0.75 in it (never
    confident): no_horizon by the network alone, horizon when the path's cost is that of a
    clear ridge, and still no_horizon when it is not (a hazy far ridge on a ground-only
    crop looks the same to the network)."""
    h, w = 208, 150
    rows = np.full(w, 8.0)
    p = _p_map(rows, h, 0.75)
    ev = C.column_evidence(p, rows, confident=0.9)
    assert not ev.skyline_col.any() and ev.weak_col.all()
    assert conf.assess_context(ev, rows, h).verdict == "no_horizon"  # no path cost given
    clear = np.full(w, 0.35)
    a = conf.assess_context(ev, rows, h, path_cost=clear)
    assert a.verdict == "horizon" and (a.start_col, a.end_col) == (0, w - 1)
    weak = np.full(w, 0.7)
    assert conf.assess_context(ev, rows, h, path_cost=weak).verdict == "no_horizon"
    assert conf.assess_context(ev, rows, h, path_cost=clear, edge_cost=-1).verdict == "no_horizon"
    # no sky at all above the path, or no confident ground: no weak column either
    ground = np.full((h, w), 0.01, np.float32)
    ev0 = C.column_evidence(ground, rows, confident=0.9)
    assert not ev0.weak_col.any()
    assert conf.assess_context(ev0, rows, h, path_cost=clear).verdict == "no_horizon"
    sky = np.full((h, w), 0.75, np.float32)
    evs = C.column_evidence(sky, rows, confident=0.9)
    assert not evs.weak_col.any()
    assert conf.assess_context(evs, rows, h, path_cost=clear).verdict == "no_horizon"
    # the old rule (confident None) has no weak columns
    assert C.column_evidence(p, rows).weak_col is None


def test_side_run_kept_where_the_path_follows_a_clear_ridge():
    """The network sees no sky over the left 40 columns (all ground to it): cut when the path
    has no ridge to follow there, kept when its cost is that of a clear ridge."""
    h, w = 120, 200
    rows = np.full(w, 30.0)
    p = _p_map(rows, h, 0.99)
    p[:, :40] = 0.01
    ev = C.column_evidence(p, rows, confident=0.9)
    cost = np.full(w, 0.35)
    assert conf.assess_context(ev, rows, h).start_col == 40
    cost[:40] = 0.8
    assert conf.assess_context(ev, rows, h, path_cost=cost).start_col == 40
    cost[:40] = 0.4
    a = conf.assess_context(ev, rows, h, path_cost=cost)
    assert (a.start_col, a.end_col, a.verdict) == (0, w - 1, "horizon")
    assert conf.context_extent(ev, 0.05, cost, None) == (40, w - 1)


@pytest.mark.parametrize("sky", [10, 20])
def test_default_answers_horizon_on_a_constructed_thin_sky(sky):
    img, gt = _scene(sky=sky)
    import skyline

    d = skyline.detect(img)
    assert d.verdict == "horizon" and (d.start_col, d.end_col) == (0, img.shape[1] - 1)
    assert mean_abs_error(d.rows, gt) < 1.5


def test_thin_sky_of_a_real_photo(shared_data):
    """The CH1 photo whose 10- and 20-row crops 0.2.0 answered no_horizon (full-width path
    1.4 px off): horizon now, the error as the full-width path's."""
    import skyline
    from skyline.data.ch1 import mask_truth
    from skyline.data.image import load_image

    folder = shared_data / "ch1-dev"
    if not (folder / "04032011391_01024.png").exists():
        pytest.skip("04032011391_01024 is not in ch1-dev")
    img = load_image(folder / "04032011391_01024.png")
    gt, _ = mask_truth(load_image(folder / "04032011391_01024-mask.png"))
    c = thin_sky_crop(img, gt, 10)
    d = skyline.detect(c.image)
    full = skyline.detect(c.image, verifier=None)
    assert d.verdict == "horizon"
    assert mean_abs_error(d.rows, c.gt_rows) <= mean_abs_error(full.rows, c.gt_rows) + 0.5


def test_thin_sky_crossval_detects_each_photo_with_its_folds_networks():
    """Each photo and its crops go to the networks of the photo's fold (a network that would
    answer differently shows it), and a fold without networks is refused."""
    from skyline.context import forward, network
    from skyline.data.real import RealPhoto
    from skyline.detection import default_context_model, default_context_patches
    from skyline.experiments.thin_sky import thin_sky_crossval, thin_sky_summary

    photos = []
    for i in range(3):
        img, gt = _scene(h=160, w=200, sky=60, seed=i)
        sky = np.arange(img.shape[0])[:, None] < gt[None, :]
        photos.append(RealPhoto("set", f"p{i}", img, gt, sky, np.ones_like(sky), 0.0, 0.0, i))
    folds = np.array([0, 1, 0])
    shipped, patches = default_context_model()[0], default_context_patches()
    # fold 1's sky network calls every pixel ground: its photo cannot be answered `horizon`
    blind = network.SkyContextNet(widths=(4, 4, 4, 4, 4))
    import torch

    with torch.no_grad():
        for p in blind.parameters():
            p.zero_()
        blind.head.bias.fill_(-20.0)
    blind, _ = forward.from_bytes(network.to_bytes(blind.eval()))
    nets, models = {0: shipped, 1: blind}, {0: patches, 1: patches}
    recs = thin_sky_crossval(photos, folds, nets, models, "ctx+cnn-dcsi+msee")
    assert list(recs.columns[:4]) == ["dataset", "image_id", "group", "fold"]
    by_photo = recs.groupby("image_id")["fold"].unique()
    assert {k: list(v) for k, v in by_photo.items()} == {"p0": [0], "p1": [1], "p2": [0]}
    thin = recs[recs["kind"] == "thin"]
    assert sorted(thin["sky_rows"].unique()) == [10, 20, 40]  # 60 rows of sky: no 80-row crop
    ok = recs[(recs["fold"] == 0) & recs["kind"].isin(["photo", "thin"])]
    assert (ok["verdict"] == "horizon").all() and (ok["error"] < 1.5).all()
    assert (recs[(recs["fold"] == 1) & (recs["kind"] == "photo")]["verdict"] != "horizon").all()
    summary = thin_sky_summary(recs)
    assert set(summary["sky_rows"]) == {0, 10, 20, 40}
    with pytest.raises(ValueError, match=r"fold\(s\) \[1\]"):
        thin_sky_crossval(photos, folds, {0: shipped}, {0: patches}, "ctx+cnn-dcsi+msee")
