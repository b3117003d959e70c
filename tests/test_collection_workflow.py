"""The `detect_collection` target end to end on a small folder of constructed photos:
the merged table, the bad photo listed, and that adding a photo reruns one shard."""

import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest
import workflow_runs as wr
from constructed import ridge_photo

from skyline.collection import is_boundary, shard_photos
from skyline.data.io import COLLECTION_COLUMNS, read_collection, read_table

pytestmark = pytest.mark.workflow

REPO = Path(__file__).resolve().parent.parent
SNAKEMAKE = wr.SNAKEMAKE
SHARD = wr.COLLECTION_SHARD


def _snakemake(workdir, photos, *args, check=True):
    return wr.run(wr.collection_command(workdir, photos, *args), check=check)


def _planned(workdir, photos):
    return wr.planned_jobs(_snakemake(workdir, photos, "-n"))


# collection_run (tests/conftest.py): detect_collection on 10 constructed photos and a
# corrupt JPEG, in shards of SHARD photos, started in the background at collection time.


def test_merged_table_and_bad_photo_listed(collection_run):
    workdir, photos, names = collection_run
    out = workdir / "results" / "collection"
    det = read_collection(out / "detections.parquet")
    assert list(det.columns) == list(COLLECTION_COLUMNS)
    assert det["source_path"].tolist() == names  # every good photo, sorted by path
    assert det["path"].tolist() == [str(photos / n) for n in names]
    shards = shard_photos(names + ["part00/broken.jpg"], SHARD)
    assert set(det["shard"]) <= set(shards) and len(shards) >= 2
    for name, members in shards.items():
        assert set(det.loc[det["shard"] == name, "source_path"]) == set(members) - {
            "part00/broken.jpg"
        }
    assert (det["truth_path"] == [n[:-4] + "-mask.png" for n in names]).all()
    assert (det["error"] < 3).all(), det["error"].tolist()
    assert (det["verdict"] == "horizon").all()
    bad = read_table(out / "bad_inputs.parquet")
    assert bad["path"].tolist() == ["part00/broken.jpg"]
    assert "not a readable image" in bad["reason"].iloc[0]
    png = cv2.imread(str(out / "summary.png"))
    assert png is not None and png.shape[0] > 300
    for rule in ("collection_shard", "collection_merge", "collection_figure"):
        assert any((workdir / "results" / "logs" / rule).iterdir())
        assert any((workdir / "results" / "benchmarks" / rule).iterdir())


def test_adding_a_photo_reruns_only_its_shard(collection_run):
    workdir, photos, names = collection_run
    assert _planned(workdir, photos) == {}
    # a new photo that is not a shard boundary joins exactly one shard
    new = next(
        f"part00/ridge_{k:04d}.png"
        for k in range(100, 200)
        if not is_boundary(f"part00/ridge_{k:04d}.png", SHARD)
    )
    rgb, mask, _ = ridge_photo(np.random.default_rng(99), 64, 160)
    cv2.imwrite(str(photos / new), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    try:
        assert _planned(workdir, photos) == {
            "collection_shard": 1,
            "collection_merge": 1,
            "collection_figure": 1,
            "detect_collection": 1,
        }
    finally:
        (photos / new).unlink()
    assert _planned(workdir, photos) == {}


def test_collection_key_missing_or_folder_absent(tmp_path):
    cmd = [
        str(SNAKEMAKE),
        "detect_collection",
        "-s",
        str(REPO / "Snakefile"),
        "-d",
        str(tmp_path),
        "--configfile",
        str(REPO / "config.yaml"),
        "--cores",
        "1",
        "-n",
    ]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert out.returncode != 0 and "config key 'collection' is not set" in out.stdout + out.stderr
    (tmp_path / "empty").mkdir()
    out = _snakemake(tmp_path, tmp_path / "empty", "-n", check=False)
    assert out.returncode != 0 and "no photos in" in out.stdout + out.stderr
    out = _snakemake(tmp_path, tmp_path / "no_such_folder", "-n", check=False)
    text = out.stdout + out.stderr
    assert out.returncode != 0 and "no_such_folder" in text and "does not exist" in text
    assert "Traceback" not in text
