"""`skyline.detect` with the shipped sky context network (skipped when none is shipped)."""

import numpy as np
import pytest

from skyline import detection as D
from skyline.data.image import load_image
from skyline.data.metrics import mean_abs_error
from skyline.detection import contextual, models

pytestmark = pytest.mark.skipif(not D.CONTEXT_CARD.is_file(), reason="no shipped context network")


def test_card_and_network_load():
    card = D.context_card()
    assert card["method"].startswith("ctx+") and card["crossval"]
    net, meta = D.default_context_model()
    assert set(meta["train_datasets"]) == set(card["train_datasets"])
    # the card's default follows the cross-validated comparison it records
    assert isinstance(card["default"], bool) and card["default_reason"]
    method = D.shipped_parameters()["method"]
    assert method == (card["method"] if card["default"] else D.model_card()["parameters"]["method"])


def test_context_method_on_constructed_scene():
    rng = np.random.default_rng(0)
    h, w = 200, 400
    rows = (90 + 25 * np.sin(np.arange(w) / 40)).round()
    ii = np.arange(h)[:, None]
    sky = ii < rows[None, :]
    img = np.where(sky[..., None], [0.55, 0.7, 0.95], [0.25, 0.3, 0.2]) + rng.normal(
        0, 0.02, (h, w, 3)
    )
    img = (np.clip(img, 0, 1) * 255).astype(np.uint8)
    res = D.detect(img, D.context_card()["method"])
    assert res.verdict == "horizon" and (res.start_col, res.end_col) == (0, w - 1)
    assert mean_abs_error(res.rows, rows) < 2.0
    # without the verification the path is the same, over the same full width
    raw = D.detect(img, D.context_card()["method"], verifier=None)
    np.testing.assert_array_equal(raw.rows, res.rows)
    # the fine evidence restricted to the network's band finds the same skyline here,
    # and an unbounded band is the full-image computation
    full = D.detect(
        img, D.context_card()["method"], params=D.DetectParams.from_context({"evidence_nats": None})
    )
    assert mean_abs_error(full.rows, rows) < 2.0
    inf = D.detect(
        img, D.context_card()["method"], params=D.DetectParams(evidence_nats=float("inf"))
    )
    np.testing.assert_array_equal(inf.rows, full.rows)
    narrow = D.detect(img, D.context_card()["method"], params=D.DetectParams(evidence_nats=16.0))
    assert mean_abs_error(narrow.rows, rows) < 2.0


def test_intra_stage_links_follow_a_steep_slope():
    # a ridge rising 60 rows over 30 columns: at one row per column the plain DP must cut
    # across sky or rock for 60 columns; with intra-stage links it climbs with the slope
    rng = np.random.default_rng(1)
    h, w = 200, 400
    rows = np.clip(130.0 - 2.0 * (np.arange(w) - 180), 70, 130)
    sky = np.arange(h)[:, None] < rows[None, :]
    img = np.where(sky[..., None], [0.55, 0.7, 0.95], [0.25, 0.3, 0.2]) + rng.normal(
        0, 0.02, (h, w, 3)
    )
    img = (np.clip(img, 0, 1) * 255).astype(np.uint8)
    method = D.context_card()["method"]
    climb = D.detect(img, method, D.DetectParams(ctx_intra_stage=True), verifier=None)
    cut = D.detect(img, method, D.DetectParams(ctx_intra_stage=False), verifier=None)
    err_climb = np.abs(climb.rows - rows)
    err_cut = np.abs(cut.rows - rows)
    assert err_climb.mean() < 1.0 and err_climb.max() < 15
    # at most 1 row per column the 60 rows need 60 columns, the ridge takes 30: some column
    # is at least 15 rows off, whatever the costs
    assert err_cut.max() >= 15 and err_cut.mean() > 1.5 and err_cut.mean() > 2 * err_climb.mean()
    # the shipped card switches the links on
    assert D.context_card()["parameters"]["intra_stage"] is True
    np.testing.assert_array_equal(D.detect(img, method, verifier=None).rows, climb.rows)


def test_dcsi_on_the_equalized_grey_as_the_card_says(monkeypatch):
    # the card's patch CNN is trained on CLAHE patches: detect runs its DCSI on the
    # equalized grey by default; 0 switches it off, as a card written before it existed does
    rng = np.random.default_rng(2)
    h, w = 160, 320
    far = (60 + 10 * np.sin(np.arange(w) / 25)).round()
    near = far + 30
    ii = np.arange(h)[:, None]
    img = np.where(ii < far[None, :], 0.80, np.where(ii < near[None, :], 0.74, 0.3))
    img = np.repeat(img[..., None], 3, axis=2) + rng.normal(0, 0.01, (h, w, 3))
    img = (np.clip(img, 0, 1) * 255).astype(np.uint8)
    method = D.context_card()["method"]
    clip = D.context_card()["parameters"]["clahe_clip"]
    assert clip == 2.0
    default = D.detect(img, method, verifier=None)
    explicit = D.detect(img, method, D.DetectParams(ctx_clahe_clip=clip), verifier=None)
    plain = D.detect(img, method, D.DetectParams(ctx_clahe_clip=0), verifier=None)
    np.testing.assert_array_equal(default.rows, explicit.rows)
    assert default.total_cost == explicit.total_cost and plain.total_cost != default.total_cost
    card = D.context_card()
    old = dict(card, parameters={k: v for k, v in card["parameters"].items() if k != "clahe_clip"})
    monkeypatch.setattr(models, "context_card", lambda: old)  # the card shipped_parameters reads
    before = D.detect(img, method, verifier=None)
    np.testing.assert_array_equal(before.rows, plain.rows)
    assert before.total_cost == plain.total_cost


def test_context_method_on_a_real_photo(shared_data):
    from skyline.data.thesis_gt import read

    rows, _ = read({"path": str(shared_data / "web-dev10")}, ".")
    rec = rows[0]
    res = D.detect(load_image(rec["path"]), D.context_card()["method"])
    assert res.verdict == "horizon" and np.isfinite(res.rows).all()
    # a cloud on the ridge costs this photo ~5 px (the report's failure gallery shows such cases)
    assert mean_abs_error(res.rows, rec["gt_rows"]) < 10.0


def test_ctx_methods_use_the_shipped_real_photo_patch_cnn():
    from skyline.edgeless import dcsi

    card = D.context_card()
    assert card["patch_file"] and (D.MODELS_DIR / card["patch_file"]).is_file()
    real, thesis = D.default_context_patches(), D.default_model("cnn")
    assert dcsi.is_cnn(real) and real is not thesis
    rng = np.random.default_rng(3)
    h, w = 160, 320
    rows = (70 + 20 * np.sin(np.arange(w) / 30)).round()
    sky = np.arange(h)[:, None] < rows[None, :]
    img = np.where(sky[..., None], [0.6, 0.7, 0.9], [0.3, 0.25, 0.2]) + rng.normal(
        0, 0.03, (h, w, 3)
    )
    img[40:55, 100:200] = [0.85, 0.85, 0.85]
    img = (np.clip(img, 0, 1) * 255).astype(np.uint8)
    # two different classifiers: their DCSIs differ
    assert np.abs(dcsi.dcsi(img, real) - dcsi.dcsi(img, thesis)).max() > 0.05
    # a ctx+cnn method without model= runs the real-photo CNN, bit for bit; the same
    # method with the thesis's CNN passed is another detection (its costs differ)
    for verifier in ("shipped", None):
        a = D.detect(img, "ctx+cnn-dcsi+msee", verifier=verifier)
        b = D.detect(img, "ctx+cnn-dcsi+msee", model=real, verifier=verifier)
        np.testing.assert_array_equal(a.rows, b.rows)
        assert (a.total_cost, a.verdict) == (b.total_cost, b.verdict)
    c = D.detect(img, "ctx+cnn-dcsi+msee", model=thesis, verifier=None)
    assert c.total_cost != a.total_cost
    # the thesis methods keep the thesis's CNN
    t1, t2 = (
        D.detect(img, "cnn-dcsi+msee", verifier=None),
        D.detect(img, "cnn-dcsi+msee", model=thesis, verifier=None),
    )
    assert t1.total_cost == t2.total_cost


def test_band_weights_equal_detect_at_each_weight():
    from dataclasses import asdict, replace

    rng = np.random.default_rng(1)
    h, w = 160, 320
    rows = (70 + 20 * np.sin(np.arange(w) / 30)).round()
    sky = np.arange(h)[:, None] < rows[None, :]
    img = np.where(sky[..., None], [0.6, 0.7, 0.9], [0.3, 0.25, 0.2]) + rng.normal(
        0, 0.03, (h, w, 3)
    )
    img[40:55, 100:200] = [0.85, 0.85, 0.85]  # a cloud: weights move the path differently
    img = (np.clip(img, 0, 1) * 255).astype(np.uint8)
    method = D.context_card()["method"]
    params = D.DetectParams(max_work_pixels=20_000)  # also through the bounded working size
    weights = [0.0, 0.25, 3.0]
    dets = D.detect_band_weights(img, weights, method, params)
    assert len(dets) == len(weights)
    for wt, det in zip(weights, dets):
        ref = D.detect(img, method, replace(params, ctx_weight=wt), verifier=None)
        a, b = asdict(det), asdict(ref)
        a.pop("seconds"), b.pop("seconds")
        np.testing.assert_array_equal(a.pop("rows"), b.pop("rows"))
        assert a == b or all(x == y or (x != x and y != y) for x, y in zip(a.values(), b.values()))
    with pytest.raises(ValueError, match="ctx"):
        D.detect_band_weights(img, [0.5], "cnn-dcsi+msee")
    with pytest.raises(ValueError, match=">= 0"):
        D.detect_band_weights(img, [-1.0], method)


def test_edge_thread_gives_the_serial_result_and_survives_errors(monkeypatch):
    from dataclasses import asdict

    import torch

    from skyline.edgeless import fusion

    rng = np.random.default_rng(2)
    h, w = 150, 300
    rows = (60 + 15 * np.cos(np.arange(w) / 25)).round()
    sky = np.arange(h)[:, None] < rows[None, :]
    img = np.where(sky[..., None], [0.6, 0.7, 0.9], [0.3, 0.25, 0.2]) + rng.normal(
        0, 0.03, (h, w, 3)
    )
    img = (np.clip(img, 0, 1) * 255).astype(np.uint8)
    method = D.context_card()["method"]
    old = torch.get_num_threads()
    torch.set_num_threads(2)  # the edge thread runs only beside a 2-thread torch
    try:
        monkeypatch.setenv("SKYLINE_EDGE_THREAD", "0")
        serial = asdict(D.detect(img, method))
        monkeypatch.setenv("SKYLINE_EDGE_THREAD", "1")
        assert contextual.edge_worker() is not None
        threaded = asdict(D.detect(img, method))
        for k in serial:
            if k != "seconds":
                np.testing.assert_array_equal(np.asarray(threaded[k]), np.asarray(serial[k]))

        def broken(*args, **kwargs):  # an error in the worker reaches the caller
            raise RuntimeError("broken gradients")

        with monkeypatch.context() as m:
            m.setattr(fusion, "edge_gradients", broken)
            with pytest.raises(RuntimeError, match="broken gradients"):
                D.detect(img, method)
        # and the worker goes on with the next photo
        again = asdict(D.detect(img, method))
        np.testing.assert_array_equal(again["rows"], serial["rows"])
    finally:
        torch.set_num_threads(old)


def _edge_job_in_child():
    worker = contextual.edge_worker()
    return worker.submit(sum, [3, 4]).result(timeout=20)


def test_edge_thread_in_a_forked_child():
    # a forked child inherits the parent's executor but not its thread: it must get its own
    import multiprocessing

    import torch

    old = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        assert (
            contextual.edge_worker().submit(sum, [1, 2]).result(timeout=20) == 3
        )  # the parent's thread runs
        with multiprocessing.get_context("fork").Pool(1) as pool:
            assert pool.apply_async(_edge_job_in_child).get(timeout=60) == 7
    finally:
        torch.set_num_threads(old)
