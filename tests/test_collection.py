"""Photo collections: content-defined shards, photo discovery with truth, detection of a
shard with bad photos listed, the collection schema and the summary figure."""

import cv2
import numpy as np
import pandas as pd
import pytest
from constructed import ridge_photo, write_ridge_collection

from skyline.collection import (
    detect_photos,
    is_boundary,
    least_confident,
    plan_collection,
    shard_files,
    shard_photos,
    summary_figure,
)
from skyline.data.collection import find_photos, truth_file
from skyline.data.io import COLLECTION_COLUMNS, DETECT_COLUMNS, read_collection, write_collection
from skyline.errors import BadInputError, ConfigError, SchemaError


def _names(n, prefix="a"):
    return [f"{prefix}/photo_{k:05d}.jpg" for k in range(n)]


def test_shards_are_complete_disjoint_sorted_and_about_size():
    photos = _names(2000)
    shards = shard_photos(photos[::-1] + photos[:10], size=50)  # order and duplicates do not matter
    members = [p for ps in shards.values() for p in ps]
    assert members == sorted(photos)
    sizes = np.array([len(ps) for ps in shards.values()])
    assert sizes.max() <= 100
    assert 25 <= sizes.mean() <= 75  # geometric sizes with mean 50, capped at 100
    for name, ps in shards.items():
        assert name.startswith("s") and len(name) == 13
        # a shard ends at a boundary photo or at the cap (the last shard may end anywhere)
        assert is_boundary(ps[-1], 50) or len(ps) == 100 or ps[-1] == members[-1]
        assert not any(is_boundary(p, 50) for p in ps[:-1])


def test_adding_a_photo_changes_one_shard_a_boundary_splits_one():
    photos = _names(600)
    before = shard_photos(photos, size=40)
    new = [f"a/photo_{k:05d}b.jpg" for k in range(50)]
    plain = next(p for p in new if not is_boundary(p, 40))
    after = shard_photos(photos + [plain], size=40)
    changed = {n: ps for n, ps in after.items() if before.get(n) != ps}
    assert len(changed) == 1 and plain in next(iter(changed.values()))
    assert len(after) == len(before)
    boundary = next(p for p in new if is_boundary(p, 40))
    after = shard_photos(photos + [boundary], size=40)
    assert len(after) == len(before) + 1
    assert sum(before.get(n) != ps for n, ps in after.items()) == 2


def test_shard_size_one_and_bad_size():
    assert [len(v) for v in shard_photos(["x.png", "y.png"], 1).values()] == [1, 1]
    assert list(shard_photos(["x.png", "y.png"], 10_000).values()) == [["x.png", "y.png"]]
    with pytest.raises(ValueError, match="shard size"):
        shard_photos(["x.png"], 0)


def _write(path, image):
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), image)


def test_find_photos_recursive_with_truth_layouts(tmp_path):
    img = np.full((20, 30, 3), 128, np.uint8)
    _write(tmp_path / "a.png", img)
    _write(tmp_path / "a-mask.png", img[..., 0])  # CH1 truth of a.png
    _write(tmp_path / "sub" / "b.JPG", img)
    _write(tmp_path / "sub" / "deep" / "c.tif", img)
    _write(tmp_path / "place" / "original.png", img)
    _write(tmp_path / "place" / "mask.png", img[..., 0])  # sky-mask folder truth
    _write(tmp_path / "lonely-mask.png", img)  # no photo beside it: a photo
    _write(tmp_path / ".hidden" / "d.png", img)
    _write(tmp_path / ".e.png", img)
    (tmp_path / "notes.txt").write_text("x")
    assert find_photos(tmp_path) == [
        "a.png",
        "lonely-mask.png",
        "place/original.png",
        "sub/b.JPG",
        "sub/deep/c.tif",
    ]
    assert truth_file(tmp_path, "a.png") == "a-mask.png"
    assert truth_file(tmp_path, "place/original.png") == "place/mask.png"
    assert truth_file(tmp_path, "sub/b.JPG") is None
    with pytest.raises(BadInputError, match="missing_folder"):
        find_photos(tmp_path / "missing_folder")


def test_plan_collection_and_shard_files(tmp_path):
    photos = write_ridge_collection(tmp_path, 6, h=16, w=32)
    plan = plan_collection(tmp_path, 2)
    assert plan == shard_photos(photos, 2)
    first = next(iter(plan.values()))
    files = shard_files(tmp_path, first)
    assert files[0::2] == [str(tmp_path / p) for p in first]
    assert files[1::2] == [str(tmp_path / (p[:-4] + "-mask.png")) for p in first]
    with pytest.raises(ConfigError, match="'collection' is not set"):
        plan_collection(None, 2)
    (tmp_path / "empty").mkdir()
    with pytest.raises(BadInputError, match="no photos"):
        plan_collection(tmp_path / "empty", 2)


def test_detect_photos_scores_truth_and_lists_bad_photos(tmp_path):
    photos = write_ridge_collection(tmp_path, 3, seed=1, h=64, w=160)
    (tmp_path / "part00" / "corrupt.png").write_bytes(b"\x89PNG not really")
    # a truth mask of the wrong size is listed; its photo keeps its detection
    rgb, mask, _ = ridge_photo(np.random.default_rng(5), 64, 160)
    _write(tmp_path / "odd.png", rgb)
    _write(tmp_path / "odd-mask.png", mask[:, :100])
    found = find_photos(tmp_path)
    assert found == ["odd.png", "part00/corrupt.png"] + photos
    det, bad = detect_photos(tmp_path, found, shard="s000000000000")
    assert list(det.columns) == list(COLLECTION_COLUMNS) + ["seconds"]  # seconds: not written
    assert det["source_path"].tolist() == ["odd.png"] + photos
    assert det["image_id"].tolist() == ["odd"] + [p[:-4] for p in photos]
    assert (det["shard"] == "s000000000000").all()
    assert bad["path"].tolist() == ["odd-mask.png", "part00/corrupt.png"]
    assert "truth of odd.png" in bad["reason"].iloc[0] and "differs" in bad["reason"].iloc[0]
    assert "not a readable image" in bad["reason"].iloc[1]
    odd = det.iloc[0]
    assert pd.isna(odd["truth_path"]) and np.isnan(odd["error"])
    scored = det.iloc[1:]
    assert (scored["truth_path"] == [p[:-4] + "-mask.png" for p in photos]).all()
    # the constructed ridges are clean: the shipped default finds them to a pixel or two
    assert (scored["error"] < 3).all(), scored["error"].tolist()
    assert (det["height"] == 64).all() and (det["width"] == 160).all()


def test_collection_schema_round_trip_and_check(tmp_path):
    rec = {c: None for c in COLLECTION_COLUMNS}
    rec.update(
        image_id="x",
        path="/c/x.png",
        method="m",
        rows=np.array([1.0, np.nan]),
        start_col=0,
        end_col=1,
        cost_mean=0.1,
        cost_std=0.2,
        confidence=np.nan,
        verdict="horizon",
        seconds=0.5,
        height=2,
        width=2,
        source_path="x.png",
        shard="s1",
        truth_path=None,
        error=np.nan,
    )
    df = pd.DataFrame(
        [rec, dict(rec, image_id="y", source_path="y.png", truth_path="y-mask.png", error=1.5)]
    )
    write_collection(df, tmp_path / "c.parquet")
    back = read_collection(tmp_path / "c.parquet")
    assert pd.isna(back["truth_path"].iloc[0]) and back["truth_path"].iloc[1] == "y-mask.png"
    assert back["rows"][0].dtype == np.float32 and np.isnan(back["rows"][0][1])
    assert str(back["height"].dtype) == "int32" and back["error"].iloc[1] == 1.5
    # every photo without truth: the column is still text
    write_collection(df.iloc[:1], tmp_path / "one.parquet")
    import pyarrow.parquet as pq

    assert str(pq.read_schema(tmp_path / "one.parquet").field("truth_path").type) == "string"
    with pytest.raises(SchemaError, match="source_path"):
        write_collection(df.drop(columns=["source_path"]), tmp_path / "bad.parquet")
    assert set(DETECT_COLUMNS) - {"seconds"} < set(COLLECTION_COLUMNS)
    assert "seconds" not in back.columns  # a workflow result holds no wall-clock time


def test_least_confident_and_summary_figure():
    rng = np.random.default_rng(0)
    recs = []
    for k, conf in enumerate([0.9, np.nan, 0.2, 0.5, 0.2]):
        rgb, _, rows = ridge_photo(rng, 32, 64)
        recs.append(
            dict(
                source_path=f"p{k}.png",
                confidence=conf,
                verdict="horizon",
                rows=rows,
                error=float(k) if k % 2 else np.nan,
            )
        )
    df = pd.DataFrame(recs)
    sheet = least_confident(df, 3)
    assert sheet["source_path"].tolist() == ["p1.png", "p2.png", "p4.png"]
    images = {s: ridge_photo(rng, 32, 64)[0] for s in sheet["source_path"]}
    fig = summary_figure(df, images, n_bad=1)
    assert len(fig.axes) == 2 + 3
    assert "1 could not be processed" in fig.axes[0].get_title()
    assert "2 photos with truth" in fig.axes[1].get_title()


def test_a_shard_of_bad_photos_only_writes_and_merges(tmp_path):
    (tmp_path / "bad.png").write_bytes(b"")
    det, bad = detect_photos(tmp_path, ["bad.png"])
    assert len(det) == 0 and bad["reason"].tolist() == ["file is empty"]
    write_collection(det, tmp_path / "empty.parquet")
    empty = read_collection(tmp_path / "empty.parquet")
    assert len(empty) == 0 and list(empty.columns) == list(COLLECTION_COLUMNS)
    photos = write_ridge_collection(tmp_path / "ok", 1, h=32, w=64)
    good, _ = detect_photos(tmp_path / "ok", photos)
    merged = pd.concat([empty, good], ignore_index=True)
    write_collection(merged, tmp_path / "merged.parquet")
    back = read_collection(tmp_path / "merged.parquet")
    assert back["source_path"].tolist() == photos and back["rows"][0].shape == (64,)
