"""Confidence, verdict and visible extent of a detection (thesis 4.5.7, 5.1, 5.2)."""

import numpy as np
import pytest
from constructed import H, W, band_map, noise_map  # noqa: E402

from skyline.confidence import assess as confidence
from skyline.confidence import partial, verify
from skyline.dp import shortest_path
from skyline.edgeless.dcsi import mdcsi


def broken_band_map(rng, noise=0.3, h=H, w=W):
    """A faulty-looking map: the band is missing in the middle third of the columns,
    where only the background noise is left (any path there wanders)."""
    s, rows = band_map(rng, noise=noise, h=h, w=w)
    a, b = w // 3, 2 * w // 3
    s[:, a:b] = noise * rng.random((h, b - a))
    return s, rows


M = 12


def _path(score):
    s = mdcsi(score, m=M)
    return s, shortest_path(1.0 - s, link_weight=1.0)


@pytest.fixture(scope="module")
def verifiers():
    return _train_verifiers()


def _train_verifiers():
    """Verifiers trained on the path statistics of constructed maps: clean bands (good),
    bands broken over a third of the width (faulty) and noise (no horizon)."""
    rng = np.random.default_rng(7)
    X, y = [], []
    for cls, make in (
        ("good", lambda: band_map(rng)[0]),
        ("faulty", lambda: broken_band_map(rng)[0]),
        ("no_horizon", lambda: noise_map(rng)),
    ):
        for _ in range(8):
            _, res = _path(make())
            X.append([res.cost_mean, res.cost_std])
            y.append(cls)
    X, y = np.array(X), np.array(y)
    three = verify.fit_gaussian(X, y, classes=("faulty", "good", "no_horizon"))
    two_mask = y != "no_horizon"
    two = verify.fit_gaussian(X[two_mask], y[two_mask] == "good", classes=("faulty", "good"))
    return {"three": three, "two": {"2d_mean_std": two}}


def test_clean_band_is_a_confident_horizon(verifiers):
    rng = np.random.default_rng(1)
    for _ in range(3):
        s, res = _path(band_map(rng)[0])
        for v in verifiers.values():
            a = confidence.assess(s, res, v)
            assert a.verdict == "horizon" and a.confidence > 0.9
            assert (a.start_col, a.end_col) == (0, W - 1)


def test_no_band_is_no_horizon(verifiers):
    rng = np.random.default_rng(2)
    for _ in range(3):
        s, res = _path(noise_map(rng))
        a = confidence.assess(s, res, verifiers["three"])
        assert a.verdict == "no_horizon" and a.confidence < 0.1
        assert (a.start_col, a.end_col) == (-1, -1)
        # the thesis's two-class verifier rejects the path as faulty (5.1)
        a2 = confidence.assess(s, res, verifiers["two"])
        assert a2.verdict == "unreliable" and a2.confidence < 0.5


def test_broken_band_is_unreliable(verifiers):
    rng = np.random.default_rng(3)
    verdicts = [
        confidence.assess(*_path(broken_band_map(rng)[0]), verifiers["three"]).verdict
        for _ in range(4)
    ]
    assert verdicts.count("unreliable") >= 3


def test_band_over_half_the_width_gives_that_extent(verifiers):
    rng = np.random.default_rng(4)
    for cols in ((0, 47), (48, 95)):
        score, rows = band_map(rng, cols=cols)
        s, res = _path(score)  # a full-width path through a partial map
        a = confidence.assess(s, res, verifiers["three"])
        assert a.verdict == "horizon", a
        assert abs(a.start_col - cols[0]) <= 6 and abs(a.end_col - cols[1]) <= 6, a
        out = confidence.apply_extent(res.rows, a)
        assert np.isnan(out[: a.start_col]).all() and np.isnan(out[a.end_col + 1 :]).all()
        assert np.isfinite(out[a.start_col : a.end_col + 1]).all()
        # without narrowing, the off-band columns make the full path look faulty
        assert confidence.assess(s, res, verifiers["three"], extent=False).verdict != "horizon"


def test_partial_path_result_keeps_its_own_extent(verifiers):
    rng = np.random.default_rng(5)
    score, _ = band_map(rng, cols=(10, 80))
    s = mdcsi(score, m=M)
    res = partial.partial_path(s)
    a = confidence.assess(s, res, verifiers["three"])
    assert (a.start_col, a.end_col) == (res.start_col, res.end_col) and a.verdict == "horizon"


def test_no_path_and_inputs_and_bad_verifier(verifiers):
    s = np.zeros((8, 12))
    res = partial.partial_path(s)
    a = confidence.assess(s, res, verifiers["three"])
    assert a == confidence.Assessment(0.0, "no_horizon", -1, -1)
    assert np.isnan(confidence.apply_extent(np.zeros(12), a)).all()
    with pytest.raises(KeyError):
        confidence.assess(s, res, {"a": verifiers["three"], "b": verifiers["three"]})
    with pytest.raises(TypeError):
        confidence.assess(s, res, "verifier")


def test_threshold_changes_the_verdict_not_the_confidence(verifiers):
    rng = np.random.default_rng(6)
    s, res = _path(band_map(rng)[0])
    a = confidence.assess(s, res, verifiers["three"])
    b = confidence.assess(s, res, verifiers["three"], threshold=1.01)
    assert a.confidence == b.confidence and b.verdict == "unreliable"


def test_result_without_node_costs_is_assessed_on_its_own_statistics(verifiers):
    from types import SimpleNamespace

    rng = np.random.default_rng(8)
    score, _ = band_map(rng, cols=(0, 47))
    s, res = _path(score)
    det = SimpleNamespace(
        cost_mean=res.cost_mean, cost_std=res.cost_std, start_col=0, end_col=W - 1
    )
    a = confidence.assess(s, det, verifiers["three"])
    b = confidence.assess(s, res, verifiers["three"], extent=False)  # nothing to narrow with
    assert a == b and a.verdict != "horizon"


def test_verified_path_on_a_partial_and_an_empty_map(verifiers):
    rng = np.random.default_rng(9)
    score, rows = band_map(rng, cols=(30, 95))
    res, a = confidence.verified_path(
        score, 1.0 - mdcsi(score, m=M), verifiers["three"], m=M, link_weight=1.0
    )
    assert a.verdict == "horizon" and abs(a.start_col - 30) <= 6 and a.end_col >= W - 7
    assert (res.start_col, res.end_col) == (a.start_col, a.end_col)
    assert np.isnan(res.rows[: a.start_col]).all()
    inside = slice(a.start_col, a.end_col + 1)
    assert np.nanmean(np.abs(res.rows[inside] - rows[inside])) < 1.0
    full, b = confidence.verified_path(
        score, 1.0 - mdcsi(score, m=M), verifiers["three"], m=M, link_weight=1.0, partial=False
    )
    assert (full.start_col, full.end_col) == (0, W - 1) and b.verdict != "horizon"
    noise = noise_map(rng)
    res, a = confidence.verified_path(
        noise, 1.0 - mdcsi(noise, m=M), verifiers["three"], m=M, link_weight=1.0
    )
    assert a.verdict == "no_horizon" and np.isnan(res.rows).all()
    with pytest.raises(ValueError, match="shape"):
        confidence.verified_path(score, score[:, :10], verifiers["three"])


# --------------------------------------------------------------------------- stage scripts
def _tiny_stage_inputs(root, rng):
    """Hand-made inputs of rules/verify.smk: manifests, DCSI rasters and paths of four
    tiny data sets (the files the dcsi / fusion rules write)."""
    import cv2
    import pandas as pd

    from skyline.data.io import write_manifest, write_paths, write_rasters
    from skyline.data.metrics import mean_abs_error

    kinds = {
        "web": ["good"] * 8 + ["faulty"] * 5,
        "alps": ["good"] * 5 + ["faulty"] * 3,
        "nohorizon": ["none"] * 3,
        "partial": ["partial"] * 3,
    }
    for ds, ks in kinds.items():
        man, maps, recs = [], {}, []
        for k, kind in enumerate(ks):
            iid = f"{ds}{k}"
            if kind == "good":
                s, rows = band_map(rng)
            elif kind == "faulty":
                s, rows = broken_band_map(rng)
                rows = rows + 12.0
            elif kind == "partial":
                s, rows = band_map(rng, cols=(int(rng.integers(0, 20)), int(rng.integers(70, 96))))
            else:
                s, rows = noise_map(rng), np.full(W, np.nan)
            img = root / "img" / f"{iid}.png"
            img.parent.mkdir(parents=True, exist_ok=True)
            cv2.imwrite(str(img), (s * 255).astype(np.uint8))
            maps[iid] = s.astype(np.float32)
            man.append(
                dict(
                    image_id=iid,
                    split="test",
                    path=str(img),
                    height=H,
                    width=W,
                    has_horizon=kind != "none",
                    gt_rows=np.asarray(rows, np.float32),
                )
            )
            res = shortest_path(1.0 - mdcsi(s, m=M), link_weight=0.0)
            recs.append(
                dict(
                    image_id=iid,
                    method="svm-mdcsi",
                    rows=res.rows,
                    start_col=res.start_col,
                    end_col=res.end_col,
                    cost_mean=res.cost_mean,
                    cost_std=res.cost_std,
                    seconds=0.0,
                    error=mean_abs_error(res.rows, rows),
                    split="test",
                )
            )
        write_manifest(pd.DataFrame(man), root / f"{ds}_manifest.parquet")
        write_rasters(maps, root / f"{ds}_svm.parquet")
        write_paths(pd.DataFrame(recs), root / f"{ds}_svm-mdcsi.parquet")


def _run_script(name, root, input, output, params):
    import runpy
    from pathlib import Path
    from types import SimpleNamespace

    def resolve(v):
        return [str(root / x) for x in v] if isinstance(v, list) else str(root / v)

    smk = SimpleNamespace(
        input=SimpleNamespace(**{k: resolve(v) for k, v in input.items()}),
        output=SimpleNamespace(**{k: str(root / v) for k, v in output.items()}),
        params=SimpleNamespace(**params),
        log=[str(root / f"{name}.log")],
        rule=name,
        threads=1,
    )
    script = Path(__file__).resolve().parent.parent / "scripts" / f"{name}.py"
    import logging

    root_logger = logging.getLogger()
    saved = (list(root_logger.handlers), root_logger.level)
    try:  # script_logging reconfigures the root logger: restore it for the other tests
        runpy.run_path(str(script), init_globals={"snakemake": smk})
    finally:
        for h in root_logger.handlers:
            if h not in saved[0]:
                h.close()
        root_logger.handlers[:] = saved[0]
        root_logger.setLevel(saved[1])
    for v in output.values():
        assert (root / v).is_file(), v


def test_verify_stage_scripts_on_tiny_inputs(tmp_path):
    import pandas as pd

    rng = np.random.default_rng(11)
    _tiny_stage_inputs(tmp_path, rng)
    common = dict(good_error_px=5.0, priors="equal", covariance="full", seed=0)
    dcsi_cfg = dict(m=M, c=0.0, delta=1, link_weight=0.0)
    _run_script(
        "verify_train",
        tmp_path,
        dict(paths="web_svm-mdcsi.parquet", manifest="web_manifest.parquet"),
        dict(model="v.npz", card="v_card.parquet"),
        dict(common, dataset="web", method="svm-mdcsi"),
    )
    _run_script(
        "verify_table",
        tmp_path,
        dict(
            model="v.npz",
            train_paths="web_svm-mdcsi.parquet",
            train_manifest="web_manifest.parquet",
            paths="alps_svm-mdcsi.parquet",
            manifest="alps_manifest.parquet",
        ),
        dict(table="t47.parquet", verdicts="verdicts.parquet", figure="f47.png"),
        dict(common, train_dataset="web", test_dataset="alps", method="svm-mdcsi"),
    )
    t = pd.read_parquet(tmp_path / "t47.parquet")
    assert list(t["name"]) == ["1d_mean", "1d_std", "2d_mean_std"]
    assert (t["TP"] == 100).all() and (t["TN"] == 100).all()  # the constructed classes separate
    _run_script(
        "verify_nohorizon",
        tmp_path,
        dict(
            model="v.npz",
            paths="nohorizon_svm-mdcsi.parquet",
            manifest="nohorizon_manifest.parquet",
            ref_paths="alps_svm-mdcsi.parquet",
            ref_manifest="alps_manifest.parquet",
            rasters="nohorizon_svm.parquet",
            ref_rasters="alps_svm.parquet",
        ),
        dict(table="t51.parquet", fig_5_1="f51.png", fig_5_2="f52.png"),
        dict(
            common,
            method="svm-mdcsi",
            dataset="nohorizon",
            reference="alps",
            dcsi=dcsi_cfg,
            n_images=2,
        ),
    )
    t = pd.read_parquet(tmp_path / "t51.parquet")
    assert (t["no_horizon_rejected_pct"] == 100).all() and (
        t["good_horizon_rejected_pct"] == 0
    ).all()
    _run_script(
        "verify_partial",
        tmp_path,
        dict(
            rasters="partial_svm.parquet",
            manifest="partial_manifest.parquet",
            full_paths="partial_svm-mdcsi.parquet",
        ),
        dict(
            paths="pp.parquet",
            table="t52.parquet",
            fig_5_3="f53.png",
            fig_5_4="f54.png",
            timings="pp_timings.parquet",
        ),
        dict(
            good_error_px=5.0,
            found_min_overlap=0.5,
            window=3,
            rel_level=0.5,
            min_contrast=0.25,
            snap="peak",
            model="svm",
            dataset="partial",
            dcsi=dcsi_cfg,
            n_images=2,
        ),
    )
    _run_script(
        "verify_detect_model",
        tmp_path,
        dict(
            paths="web_svm-mdcsi.parquet",
            manifest="web_manifest.parquet",
            nohorizon="nohorizon_svm-mdcsi.parquet",
        ),
        dict(model="d.npz", card="d_card.parquet"),
        dict(common, dataset="web", nohorizon_dataset="nohorizon", method="svm-mdcsi"),
    )
    det, meta = verify.load_classifiers(tmp_path / "d.npz")
    assert (
        det["svm-mdcsi"].classes == ("faulty", "good", "no_horizon")
        and meta["method"] == "svm-mdcsi"
    )
    # the shipped verifiers' rule (detect_verifiers): lists of inputs, one classifier per method
    _run_script(
        "verify_detect_model",
        tmp_path,
        dict(
            paths=["web_svm-mdcsi.parquet"],
            manifests=["web_manifest.parquet"],
            nohorizon=["nohorizon_svm-mdcsi.parquet"],
        ),
        dict(model="d2.npz", card="d2_card.parquet"),
        dict(common, dataset="web", nohorizon_dataset="nohorizon", methods=["svm-mdcsi"]),
    )
    det2, meta2 = verify.load_classifiers(tmp_path / "d2.npz")
    np.testing.assert_allclose(det2["svm-mdcsi"].means, det["svm-mdcsi"].means)
    assert meta2["methods"] == ["svm-mdcsi"]
    card = pd.read_parquet(tmp_path / "d2_card.parquet")
    assert card.loc[0, "method"] == "svm-mdcsi" and card.loc[0, "cv5_accuracy"] > 50
    t = pd.read_parquet(tmp_path / "t52.parquet")
    assert t.loc[0, "found"] == 3 and t.loc[0, "found_pct_thesis"] == 87.5
    assert (
        t.loc[0, "end_error_cols_mean"] <= 6
        and t.loc[1, "end_error_cols_mean"] > t.loc[0, "end_error_cols_mean"]
    )
