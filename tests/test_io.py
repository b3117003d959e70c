import numpy as np
import pandas as pd
import pytest

from skyline.data.io import (
    atomic_path,
    iter_rasters,
    read_manifest,
    read_paths,
    read_rasters,
    read_table,
    read_table_meta,
    write_manifest,
    write_paths,
    write_rasters,
    write_table,
)
from skyline.errors import SchemaError


@pytest.mark.parametrize("dtype", ["bool", "uint8", "uint16", "int32", "float32", "float64"])
def test_raster_round_trip(tmp_path, rng, dtype):
    if dtype == "bool":
        r = rng.random((17, 23)) > 0.5
    elif dtype.startswith("float"):
        r = rng.normal(3.0, 2.0, (17, 23)).astype(dtype)
        r[2, 3] = np.nan
    else:
        info = np.iinfo(dtype)
        lo, hi = (
            (max(info.min, -30000), min(info.max, 30000))
            if dtype == "int32"
            else (info.min, info.max)
        )
        r = rng.integers(lo, hi, (17, 23), endpoint=True).astype(dtype)
    before = r.copy()
    path = tmp_path / "r.parquet"
    write_rasters({"a": r, "b": r[::-1].copy()}, path, step="test")
    back = read_rasters(path)
    np.testing.assert_array_equal(r, before)  # input not modified
    assert set(back) == {"a", "b"}
    assert back["a"].dtype == r.dtype and back["a"].shape == r.shape
    if dtype.startswith("float"):
        finite = np.isfinite(r)
        assert np.isnan(back["a"][2, 3])
        scale = (np.nanmax(r) - np.nanmin(r)) / 65534
        assert (
            np.max(np.abs(back["a"][finite] - r[finite])) <= scale / 2 + 1e-6 * abs(r[finite]).max()
        )
    else:
        np.testing.assert_array_equal(back["a"], r)
    # Plain pandas reads it; the data column is a PNG.
    df = pd.read_parquet(path)
    assert list(df.columns) == ["image_id", "height", "width", "dtype", "scale", "offset", "data"]
    assert df["data"].iloc[0][:8] == b"\x89PNG\r\n\x1a\n"
    assert [k for k, _ in iter_rasters(path)] == ["a", "b"]


def test_float_scores_quantized_finely(tmp_path, rng):
    r = rng.random((50, 60))
    write_rasters({"x": r}, tmp_path / "s.parquet")
    assert np.abs(read_rasters(tmp_path / "s.parquet")["x"] - r).max() < 1e-5


def test_raster_rejects_inf_and_3d(tmp_path):
    with pytest.raises(SchemaError):
        write_rasters({"a": np.array([[np.inf, 1.0]])}, tmp_path / "x.parquet")
    with pytest.raises(SchemaError):
        write_rasters({"a": np.zeros((2, 2, 3))}, tmp_path / "x.parquet")
    assert not (tmp_path / "x.parquet").exists()
    assert list(tmp_path.iterdir()) == []  # no temporary file left behind


def _manifest(n=3, w=5):
    return pd.DataFrame(
        dict(
            image_id=[f"im{i}" for i in range(n)],
            split=["train"] + ["test"] * (n - 1),
            path=[f"x/im{i}.png" for i in range(n)],
            height=[4] * n,
            width=[w] * n,
            has_horizon=[True] * n,
            gt_rows=[np.array([1, 2, np.nan, 3, 1.5]) for _ in range(n)],
            yaw_deg=[10.0, np.nan, 3.0][:n],
        )
    )


def test_manifest_round_trip(tmp_path):
    m = _manifest()
    write_manifest(m, tmp_path / "m.parquet")
    back = read_manifest(tmp_path / "m.parquet")
    assert back["gt_rows"].iloc[0].dtype == np.float32
    np.testing.assert_array_equal(
        back["gt_rows"].iloc[1], np.array([1, 2, np.nan, 3, 1.5], np.float32)
    )
    assert back["yaw_deg"].iloc[0] == 10.0 and np.isnan(back["yaw_deg"].iloc[1])
    assert list(back["split"]) == ["train", "test", "test"]
    plain = pd.read_parquet(tmp_path / "m.parquet")
    assert len(plain["gt_rows"].iloc[0]) == 5


@pytest.mark.parametrize("breakage", ["missing_col", "bad_split", "dup_id", "wrong_len"])
def test_manifest_schema_checked(tmp_path, breakage):
    m = _manifest()
    if breakage == "missing_col":
        m = m.drop(columns="has_horizon")
    elif breakage == "bad_split":
        m.loc[0, "split"] = "validation"
    elif breakage == "dup_id":
        m.loc[1, "image_id"] = "im0"
    else:
        m["width"] = 6
    with pytest.raises(SchemaError):
        write_manifest(m, tmp_path / "m.parquet")
    assert not (tmp_path / "m.parquet").exists()


def test_manifest_read_checks_schema(tmp_path):
    pd.DataFrame({"image_id": ["a"]}).to_parquet(tmp_path / "bad.parquet")
    with pytest.raises(SchemaError, match="bad.parquet"):
        read_manifest(tmp_path / "bad.parquet")


def test_paths_round_trip(tmp_path):
    df = pd.DataFrame(
        dict(
            image_id=["a", "b"],
            method=["dcsi", "dcsi"],
            rows=[np.array([1.0, np.nan, 2.0]), np.array([0.0, 1.0, 2.0])],
            start_col=[0, 0],
            end_col=[2, 2],
            cost_mean=[0.1, 0.2],
            cost_std=[0.01, 0.02],
            seconds=[0.5, 0.6],
            error=[1.0, 2.0],
        )
    )
    write_paths(df, tmp_path / "p.parquet")
    back = read_paths(tmp_path / "p.parquet")
    assert back["rows"].iloc[0].dtype == np.float32 and np.isnan(back["rows"].iloc[0][1])
    assert back["start_col"].dtype == np.int32 and back["error"].tolist() == [1.0, 2.0]
    with pytest.raises(SchemaError, match="cost_std"):
        write_paths(df.drop(columns="cost_std"), tmp_path / "q.parquet")
    # timings are optional in the contract (the workflow keeps them out of its results)
    write_paths(df.drop(columns="seconds"), tmp_path / "q.parquet")
    assert "seconds" not in read_paths(tmp_path / "q.parquet").columns


def test_split_timings_moves_wall_clock_columns_out(tmp_path):
    from skyline.data.io import read_table, split_timings, write_timings

    df = pd.DataFrame(
        dict(
            image_id=["a", "b"],
            method=["m", "m"],
            error=[1.0, 2.0],
            seconds=[0.5, 0.6],
            seconds_panorama=[1.0, 2.0],
        )
    )
    before = df.copy()
    result, timings = split_timings(df, ("image_id", "method", "absent"))
    pd.testing.assert_frame_equal(df, before)
    assert list(result.columns) == ["image_id", "method", "error"]
    assert list(timings.columns) == ["image_id", "method", "seconds", "seconds_panorama"]
    write_timings(timings, tmp_path / "t.parquet", title="x")
    pd.testing.assert_frame_equal(read_table(tmp_path / "t.parquet"), timings)


# one ExtraTreesClassifier written by skops_bytes and read back by load_skops, in a fresh
# process: the bytes it writes, and whether torch got imported
_SKOPS_CHILD = """
import sys
import numpy as np
from sklearn.ensemble import ExtraTreesClassifier
from skyline.data.io import load_skops, skops_bytes
x = np.random.default_rng(0).normal(size=(100, 3))
clf = ExtraTreesClassifier(n_estimators=3, random_state=0).fit(x, x[:, 0] > 0)
with open(sys.argv[1], "wb") as fh:
    fh.write(skops_bytes(clf))
back = load_skops(sys.argv[1], ["sklearn.tree._tree.Tree"])
assert np.array_equal(back.predict_proba(x), clf.predict_proba(x))
print("torch imported" if "torch" in sys.modules else "no torch")
"""


def test_skops_bytes_are_the_same_for_the_same_model(tmp_path):
    import subprocess
    import sys

    import skops.io as sio
    from sklearn.ensemble import ExtraTreesClassifier

    from skyline.data.io import load_skops, skops_bytes
    from skyline.errors import BadInputError

    x = np.random.default_rng(0).normal(size=(100, 3))
    y = x[:, 0] > 0
    a, b = (ExtraTreesClassifier(n_estimators=3, random_state=0).fit(x, y) for _ in range(2))
    assert sio.dumps(a) != sio.dumps(b)  # skops names arrays by id(): why skops_bytes exists
    data = skops_bytes(a)
    assert data == skops_bytes(b)
    # the same model written in a process that never imports torch (the ALE jobs): the
    # same bytes, read back by load_skops to the same probabilities
    child = tmp_path / "child.skops"
    out = subprocess.run(
        [sys.executable, "-c", _SKOPS_CHILD, str(child)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["no", "torch"]
    assert child.read_bytes() == data
    back = load_skops(child, ["sklearn.tree._tree.Tree"])
    np.testing.assert_array_equal(back.predict_proba(x), a.predict_proba(x))
    with pytest.raises(BadInputError, match="unexpected types"):
        load_skops(child, [])


def test_table_round_trip_and_meta(tmp_path):
    df = pd.DataFrame(
        {
            "dataset": ["basalt", "web"],
            "reduction": [60.0, 40.0],
            "reduction_thesis": [66.37, 43.45],
        }
    )
    write_table(df, tmp_path / "t.parquet", title="Importance of MSEE", thesis_section="4.2.1")
    pd.testing.assert_frame_equal(read_table(tmp_path / "t.parquet"), df)
    assert read_table_meta(tmp_path / "t.parquet")["thesis_section"] == "4.2.1"
    with pytest.raises(SchemaError, match="orphan"):
        write_table(pd.DataFrame({"x": [1], "orphan_thesis": [2]}), tmp_path / "u.parquet")


def test_atomic_path_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_writers_take_the_object_then_the_path(tmp_path):
    """``write_*(obj, path)`` / ``save_*(obj, path)`` everywhere; the old order of
    ``write_rasters`` / ``save_classifiers`` / ``save_network`` is refused, not written
    to a file named after the data."""
    from skyline.confidence.verify import save_classifiers
    from skyline.segment.training import save_network

    with pytest.raises(TypeError, match="rasters come first"):
        write_rasters(tmp_path / "x.parquet", {"a": np.zeros((2, 2))})
    with pytest.raises(TypeError, match="classifiers come first"):
        save_classifiers(tmp_path / "v.npz", {})
    with pytest.raises(TypeError, match="network comes first"):
        save_network(str(tmp_path / "n.pt"), "segnet", None)
    assert list(tmp_path.iterdir()) == []
