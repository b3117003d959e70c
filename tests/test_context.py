"""The context network, its band cost, and the context confidence layer."""

import numpy as np
import pytest
import torch

from skyline import context as C
from skyline.confidence import assess as conf
from skyline.detection import DetectParams, boundary_score, detect, parse_context


def _p_sky(rows, h, sharp=0.999):
    """A constructed sky probability map: sky above ``rows`` per column."""
    ii = np.arange(h)[:, None]
    return np.where(ii < np.asarray(rows)[None, :], sharp, 1.0 - sharp)


def test_split_cost_known_answer():
    p = np.array([[0.9], [0.8], [0.3], [0.1]])
    s = C.split_cost(p)[:, 0]
    ls, lg = -np.log(p[:, 0]), -np.log(1 - p[:, 0])
    want = [ls[:r].sum() + lg[r:].sum() for r in range(4)]
    np.testing.assert_allclose(s, want)
    assert np.argmin(s) == 2  # the split the map implies


def test_context_cost_is_zero_on_the_implied_skyline():
    rows = (20 + 8 * np.sin(np.arange(60) / 7)).round().astype(int)
    p = _p_sky(rows, 50)
    cost = C.context_cost(p, tau=4.0)
    assert cost.shape == p.shape and cost.min() >= 0 and cost.max() <= 1
    np.testing.assert_array_equal(np.argmin(cost, axis=0), rows)
    assert (cost[rows + 3, np.arange(60)] == 1.0).all()  # 3 confident rows off: > tau nats
    # the cost scales with the rows per network row, so tau does not depend on the photo size
    half = C.context_cost(p, tau=4.0, rows_per_unit=4.0)
    assert (half[rows + 1, np.arange(60)] < cost[rows + 1, np.arange(60)]).all()


def test_column_evidence_and_extent():
    rows = np.full(100, 30.0)
    p = _p_sky(rows, 60)
    p[:, :20] = 0.99  # left fifth all sky
    ev = C.column_evidence(p, rows)
    assert ev.sky_col[:20].all() and not ev.sky_col[20:].any() and not ev.ground_col.any()
    np.testing.assert_allclose(ev.agreement[20:], 1.0)
    assert conf.context_extent(ev, min_run=0.05) == (20, 99)
    # a gap inside the photo is bridged, short runs at the sides are not cut
    p2 = _p_sky(rows, 60)
    p2[:, 50:60] = 0.99
    p2[:, :3] = 0.99
    ev2 = C.column_evidence(p2, rows)
    assert conf.context_extent(ev2, min_run=0.05) == (0, 99)


def test_agreement_ignores_sky_enclosed_by_the_ground():
    rows = np.full(80, 25.0)
    p = _p_sky(rows, 60)
    p[45:55, 10:70] = 0.95  # bright snow below the skyline that the network takes for sky
    ev = C.column_evidence(p, rows)
    np.testing.assert_allclose(ev.agreement, 1.0)  # the right path is not blamed for it
    # but sky the path cuts off from the top is counted: a path 10 rows too high disagrees
    high = C.column_evidence(p, rows - 10)
    np.testing.assert_allclose(high.agreement, 50 / 60)
    # a gap joining the blob to the sky above makes it the sky the skyline bounds
    p[25:45, 40] = 0.95
    joined = C.column_evidence(p, rows)
    assert joined.agreement[40] < 1.0 and joined.agreement[39] < 1.0 and joined.agreement[5] == 1.0


def _evidence_reference(p, rows, level=0.5, share=0.97, confident=0.9):
    """column_evidence by its definition, in float64, pixel by pixel (no shortcuts)."""
    from scipy.ndimage import label

    p = np.asarray(p, dtype=np.float64)
    H, W = p.shape
    sky = p > level
    lab, _ = label(sky, structure=[[0, 1, 0], [1, 1, 1], [0, 1, 0]])
    top = np.isin(lab, np.unique(lab[0][sky[0]])) & sky
    above = np.arange(H)[:, None] < np.where(np.isfinite(rows), rows, 0)[None, :]
    agreement = np.where(np.isfinite(rows), (top == above).mean(axis=0), np.nan)
    frac = sky.mean(axis=0)
    need = 1 - share
    skyline = ((p >= confident).mean(axis=0) >= need) & ((p <= 1 - confident).mean(axis=0) >= need)
    return frac >= share, frac <= 1 - share, agreement, skyline


def test_column_evidence_float32_map_equals_float64_definition():
    # a float32 network map holding values on either side of the thresholds' float32
    # neighbours: the float32 comparisons must answer as float64 ones would
    rng = np.random.default_rng(3)
    H, W = 50, 40
    special = np.array([0.5, 0.9, 0.1], dtype=np.float32)
    near = np.concatenate(
        [special, np.nextafter(special, np.float32(0)), np.nextafter(special, np.float32(1))]
    )
    p = rng.choice(np.concatenate([near, rng.random(20).astype(np.float32)]), size=(H, W)).astype(
        np.float32
    )
    p[:15] = np.maximum(p[:15], np.float32(0.9))  # sky at the top, ground at the bottom: skylines
    p[35:] = np.minimum(p[35:], np.float32(0.1))
    p[20:24, 5:30] = 0.95  # a blob the ground encloses (or not, by chance)
    rows = rng.uniform(-3, H + 3, W)
    rows[[4, 17]] = np.nan
    rows[6] = 12.0  # an integer row: i < 12 is 12 rows
    for share in (0.97, 0.5):
        ev = C.column_evidence(p, rows, share=share, confident=0.9)
        ref = _evidence_reference(p, rows, share=share)
        np.testing.assert_array_equal(ev.sky_col, ref[0])
        np.testing.assert_array_equal(ev.ground_col, ref[1])
        np.testing.assert_array_equal(ev.agreement, ref[2])
        np.testing.assert_array_equal(ev.skyline_col, ref[3])
        ev64 = C.column_evidence(p.astype(np.float64), rows, share=share, confident=0.9)
        for a, b in zip(
            (ev.sky_col, ev.ground_col, ev.agreement, ev.skyline_col),
            (ev64.sky_col, ev64.ground_col, ev64.agreement, ev64.skyline_col),
        ):
            np.testing.assert_array_equal(a, b)


def test_relative_split_cost_equals_split_cost():
    rng = np.random.default_rng(0)
    p = rng.random((40, 30)).astype(np.float32)
    p[0, 0], p[5, 5] = 0.0, 1.0  # clipped at _EPS
    s = C.split_cost(p)
    for rpu in (1.0, 2.5):
        rel = C.relative_split_cost(p, rows_per_unit=rpu)
        np.testing.assert_array_equal(rel, s / rpu - (s / rpu).min(axis=0))
    assert p.dtype == np.float32 and p[0, 0] == 0.0  # the input is not modified


def test_follows_border():
    assert conf.follows_border(np.zeros(50), 40)
    assert conf.follows_border(np.full(50, 39.0), 40)
    assert not conf.follows_border(np.full(50, 20.0), 40)
    r = np.full(50, 20.0)
    r[:30] = 0.0  # 60 % on the border: not most
    assert not conf.follows_border(r, 40, share=0.8)
    assert not conf.follows_border(np.full(50, np.nan), 40)


def test_context_verdict_never_cuts_a_full_width_skyline():
    """A constructed full-width scene: the verdict is horizon over the whole width, even
    where the network is unsure in places."""
    rng = np.random.default_rng(0)
    h, w = 80, 200
    rows = (35 + 10 * np.sin(np.arange(w) / 15)).round()
    p = _p_sky(rows, h, 0.95)
    p[:, :6] = 0.6  # unsure, not all sky
    p += rng.normal(0, 0.05, p.shape)
    p = np.clip(p, 0, 1)
    for confident in (None, 0.9):
        a = conf.assess_context(C.column_evidence(p, rows, confident=confident), rows, h)
        assert a.verdict == "horizon" and (a.start_col, a.end_col) == (0, w - 1)
        assert a.confidence > 0.5
    np.testing.assert_array_equal(conf.apply_extent(rows, a), rows.astype(np.float32))


def test_context_verdict_no_horizon_on_strong_evidence():
    h, w = 60, 100
    sky = np.full((h, w), 0.99)
    a = conf.assess_context(C.column_evidence(sky, np.full(w, 59.0)), np.full(w, 59.0), h)
    assert a.verdict == "no_horizon" and a.start_col == -1
    ground = np.full((h, w), 0.01)
    a = conf.assess_context(C.column_evidence(ground, np.zeros(w)), np.zeros(w), h)
    assert a.verdict == "no_horizon"
    # a path along the top border is no horizon even if the network is unsure
    unsure = np.full((h, w), 0.5)
    a = conf.assess_context(C.column_evidence(unsure, np.zeros(w)), np.zeros(w), h)
    assert a.verdict == "no_horizon"


def test_confident_evidence_rejects_crops_keeps_thin_skies():
    """Sky-only and ground-only crops where the network drifts towards the middle (bright
    snow at the top at p = 0.7, dark cloud at the bottom at p = 0.3) hold no skyline to
    the confident rule, though the 0.5 level sees one in every column; a real skyline,
    even under a thin band of sky, keeps its verdict."""
    h, w = 100, 120
    ground = np.full((h, w), 0.02)
    ground[:10] = 0.7  # spurious sky on top
    path = np.full(w, 9.0)
    old = C.column_evidence(ground, path)
    assert old.skyline_col.all()  # 10 % "sky": not all ground
    assert conf.assess_context(old, path, h).verdict != "no_horizon"
    new = C.column_evidence(ground, path, confident=0.9)
    assert not new.skyline_col.any()
    assert conf.assess_context(new, path, h).verdict == "no_horizon"
    sky = np.full((h, w), 0.97)
    sky[85:] = 0.3  # spurious ground below
    path = np.full(w, 85.0)
    assert (
        conf.assess_context(C.column_evidence(sky, path, confident=0.9), path, h).verdict
        == "no_horizon"
    )
    # the extent's all-sky / all-ground columns do not change with `confident`
    np.testing.assert_array_equal(
        C.column_evidence(sky, path, confident=0.9).sky_col, C.column_evidence(sky, path).sky_col
    )
    thin = _p_sky(np.full(w, 5.0), h, 0.995)  # 5 % of the rows are sky
    a = conf.assess_context(
        C.column_evidence(thin, np.full(w, 5.0), confident=0.9), np.full(w, 5.0), h
    )
    assert a.verdict == "horizon" and (a.start_col, a.end_col) == (0, w - 1)
    with pytest.raises(ValueError, match="confident"):
        C.column_evidence(thin, confident=0.3)


def test_boundary_score():
    p = _p_sky(np.full(5, 3), 8)
    b = boundary_score(p)
    assert (np.argmax(b, axis=0) == 3).all() and b.max() == pytest.approx(1.0)


def test_parse_context():
    assert parse_context("ctx+svm-dcsi+canny") == (True, "svm-dcsi+canny")
    assert parse_context("ctx+bnd+msee") == (True, "bnd+msee")
    assert parse_context("svm-mdcsi") == (False, "svm-mdcsi")
    with pytest.raises(ValueError, match="unknown method"):
        parse_context("ctx+nope")


def _scene(h=64, w=96, seed=0):
    rng = np.random.default_rng(seed)
    rows = (28 + 8 * np.sin(np.arange(w) / 9 + seed)).round().astype(int)
    ii = np.arange(h)[:, None]
    sky = ii < rows[None, :]
    img = np.where(sky[..., None], [0.55, 0.7, 0.95], [0.3, 0.28, 0.2]) + rng.normal(
        0, 0.03, (h, w, 3)
    )
    return (np.clip(img, 0, 1) * 255).astype(np.uint8), sky, rows


def test_training_learns_and_round_trips(tmp_path):
    torch.manual_seed(0)
    imgs, skies = zip(*[_scene(seed=s)[:2] for s in range(4)])
    params = C.ContextTrainParams(
        work_width=96,
        crop=(48, 64),
        batch_size=4,
        steps=200,
        widths=(4, 8, 8, 8, 8),
        threads=1,
        learning_rate=1e-2,
    )
    model, hist = C.train_context_net(imgs, skies, params=params)
    assert hist[-1]["loss"] < hist[0]["loss"]
    img, sky, rows = _scene(seed=9)
    p = C.sky_probability(img, model, work_width=96)
    assert p.shape == sky.shape and ((p > 0.5) == sky).mean() > 0.9
    C.save(model, tmp_path / "net.pt", meta={"note": "test"})
    back, meta = C.load(tmp_path / "net.pt")
    assert meta == {"note": "test"} and model.work_width == back.work_width == 96
    np.testing.assert_array_equal(C.sky_probability(img, back, 96), p)
    # the context method end to end with this network runs it at the width it was trained
    # at, stored in its file (not the shipped card's 384 px), and finds the constructed skyline
    res = detect(img, "ctx+bnd+canny", DetectParams(ctx_weight=1.0), context_model=back)
    assert res.verdict == "horizon" and np.nanmean(np.abs(res.rows - rows)) < 2.0
    same = detect(
        img, "ctx+bnd+canny", DetectParams(ctx_weight=1.0, ctx_work_width=96), context_model=back
    )
    np.testing.assert_array_equal(same.rows, res.rows)
    assert same.total_cost == res.total_cost
    for width in (64, 384):  # an explicit width still wins
        other = detect(
            img,
            "ctx+bnd+canny",
            DetectParams(ctx_weight=1.0, ctx_work_width=width),
            context_model=back,
        )
        assert other.total_cost != res.total_cost
    # a file of a network without a stored width (as the shipped one) loads with None
    old = C.SkyContextNet((4, 8, 8, 8, 8))
    C.save(old, tmp_path / "old.pt")
    assert C.load(tmp_path / "old.pt")[0].work_width is None and "work_width" not in old.config


def test_bfloat16_training_learns_deterministically_and_keeps_float32_weights():
    imgs, skies = zip(*[_scene(seed=s)[:2] for s in range(4)])
    params = C.ContextTrainParams(
        work_width=96,
        crop=(48, 64),
        batch_size=4,
        steps=200,
        widths=(4, 8, 8, 8, 8),
        threads=1,
        learning_rate=1e-2,
        precision="bfloat16",
    )
    model, hist = C.train_context_net(imgs, skies, params=params)
    assert hist[-1]["loss"] < hist[0]["loss"]
    assert all(
        t.dtype == torch.float32 for t in model.state_dict().values() if t.is_floating_point()
    )
    img, sky, _ = _scene(seed=9)
    p = C.sky_probability(img, model, work_width=96)
    assert ((p > 0.5) == sky).mean() > 0.9
    short = C.ContextTrainParams(**{**params.__dict__, "steps": 10})
    one, _ = C.train_context_net(imgs, skies, params=short)
    two, _ = C.train_context_net(imgs, skies, params=short)
    f32, _ = C.train_context_net(
        imgs, skies, params=C.ContextTrainParams(**{**short.__dict__, "precision": "float32"})
    )
    q = C.sky_probability(img, one, 96)
    np.testing.assert_array_equal(C.sky_probability(img, two, 96), q)
    assert not np.array_equal(C.sky_probability(img, f32, 96), q)  # the precision is used
    with pytest.raises(ValueError, match="precision"):
        C.ContextTrainParams(precision="float16")


def test_load_rejects_other_files(tmp_path):
    bad = tmp_path / "x.pt"
    bad.write_bytes(b"not a torch file")
    with pytest.raises(ValueError, match="x.pt: not a sky context network"):
        C.load(bad)
    torch.save({"w": torch.zeros(2)}, tmp_path / "y.pt")
    with pytest.raises(ValueError, match="y.pt: not a sky context network"):
        C.load(tmp_path / "y.pt")


def test_evidence_region_is_the_block_hull_of_the_band():
    h, w = 80, 150
    split = np.abs(np.arange(h)[:, None] - np.full(w, 40.0)[None, :])  # 0 at row 40
    split[:, 100:] = np.abs(np.arange(h)[:, None] - 10.0)  # best split at row 10 there
    region = C.evidence_region(split, nats=5.0, block=64, pad=2)
    # block 0 (cols 0-63): rows 36..44 -> 34..46; block 1 (64-127) mixes rows 40 and 10:
    # 6..44 -> 4..46; block 2 (128-149): rows 6..14 -> 4..16
    expect = np.zeros((h, w), bool)
    expect[34:47, :64] = True
    expect[4:47, 64:128] = True
    expect[4:17, 128:] = True
    np.testing.assert_array_equal(region, expect)
    assert C.evidence_region(split, np.inf).all()
    np.testing.assert_allclose(
        C.context_cost(_p_sky(np.full(w, 30), h), 8.0, 1.0, 2.0),
        C.band_cost(C.relative_split_cost(_p_sky(np.full(w, 30), h)), 8.0, 2.0),
    )


def test_restricted_edges_equal_full_ones_inside():
    from skyline.edges import msee as edges

    rng = np.random.default_rng(0)
    img = (
        (
            np.where(np.arange(60)[:, None] < 25 + 5 * np.sin(np.arange(120) / 9)[None, :], 200, 60)
            + rng.normal(0, 8, (60, 120))
        )
        .clip(0, 255)
        .astype(np.uint8)
    )
    region = np.zeros(img.shape, bool)
    region[10:45] = True
    full = edges.canny_stack(img)
    part = edges.canny_stack(img, region=region)
    np.testing.assert_array_equal(part.maxima, full.maxima & region)
    np.testing.assert_array_equal(
        edges.canny_sweep(img, region=np.ones_like(region)), edges.canny_sweep(img)
    )
    assert not edges.msee(img, region=region)[~region].any()


def _two_tone(h=64, w=96):
    """A two-tone photo (blue sky above a sloping ridge, dark green ground) and its sky
    fraction map."""
    rows = (20 + 10 * np.arange(w) / w).astype(int)
    sky = (np.arange(h)[:, None] < rows[None, :]).astype(np.float32)
    rgb = np.where(
        sky[..., None] > 0.5,
        np.array([0.3, 0.5, 0.9], np.float32),
        np.array([0.1, 0.3, 0.1], np.float32),
    ).astype(np.float32)
    return rgb, sky


def test_paint_clouds_changes_only_the_sky():
    rgb, sky = _two_tone()
    before = rgb.copy()
    out = C.paint_clouds(rgb, sky, np.random.default_rng(3))
    np.testing.assert_array_equal(rgb, before)  # input not modified
    assert out.shape == rgb.shape and out.dtype == np.float32
    assert out.min() >= 0.0 and out.max() <= 1.0
    ground = sky < 0.5
    np.testing.assert_allclose(out[ground], rgb[ground], atol=1e-6)  # the label stays exact
    # over many draws the sky gets whiter (clouds are near-white, the sky blue)
    whiter = [
        C.paint_clouds(rgb, sky, np.random.default_rng(s))[sky > 0.5][:, 0].mean() for s in range(8)
    ]
    assert np.mean(whiter) > rgb[sky > 0.5][:, 0].mean() + 0.05


def test_paint_haze_fades_the_ground_towards_the_sky_near_the_skyline():
    rgb, sky = _two_tone()
    before = rgb.copy()
    out = C.paint_haze(rgb, sky, np.random.default_rng(5))
    np.testing.assert_array_equal(rgb, before)
    np.testing.assert_allclose(out[sky > 0.5], rgb[sky > 0.5], atol=1e-6)  # sky untouched
    sky_colour = rgb[sky > 0.5].mean(axis=0)
    col = 10
    first = int(np.argmax(sky[:, col] < 0.5))
    d_near = np.abs(out[first, col] - sky_colour).sum()
    d_far = np.abs(out[-1, col] - sky_colour).sum()
    d_orig = np.abs(rgb[first, col] - sky_colour).sum()
    assert d_near < d_orig  # the ridge row got paler
    assert d_near < d_far  # haze fades with depth


def test_weather_augmentation_off_draws_nothing():
    """With both shares 0 the training crops are those of the plain training: the
    augmentation does not even draw from the generator."""
    rgb8 = (np.random.default_rng(0).random((32, 48, 3)) * 255).astype(np.uint8)
    sky = np.zeros((32, 48), np.float32)
    sky[:10] = 1.0
    rng = np.random.default_rng(7)
    out = C.augment_weather(rgb8, sky, rng)
    assert out is rgb8
    assert rng.random() == np.random.default_rng(7).random()
    out = C.augment_weather(rgb8, sky, np.random.default_rng(7), cloud_share=1.0, haze_share=1.0)
    assert out.dtype == np.uint8 and out.shape == rgb8.shape and not np.array_equal(out, rgb8)


def test_evidence_region_keeps_the_basin_of_a_second_split():
    # a column with its best split at row 70 and a second, 150 nats worse, at row 20
    h, w = 96, 64
    r = np.arange(h)[:, None].astype(float)
    split = np.minimum(4.0 * np.abs(r - 70.0), 150.0 + 4.0 * np.abs(r - 20.0)) * np.ones((1, w))
    best = C.evidence_region(split, nats=128.0, pad=0)
    assert not best[20].any() and best[70].all()  # 128 nats: the second split is cut out
    both = C.evidence_region(split, nats=128.0, pad=0, basin_nats=8.0)
    assert both[20].all() and both[70].all()
    np.testing.assert_array_equal(C.evidence_region(split, nats=128.0, pad=0, basin_nats=0.0), best)
    # a basin far above the best split (beyond 8 x nats) is not evidence worth computing
    far = np.minimum(4.0 * np.abs(r - 70.0), 2000.0 + 4.0 * np.abs(r - 20.0)) * np.ones((1, w))
    assert not C.evidence_region(far, nats=128.0, pad=0, basin_nats=8.0)[20].any()
