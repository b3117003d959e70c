"""The `detect_collection` target end to end on a small folder of constructed photos:
the merged table, the bad photo listed, and that adding a photo reruns one shard."""

import os
import re
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from constructed import ridge_photo, write_ridge_collection
from skyline.collection import is_boundary, shard_photos
from skyline.io import COLLECTION_COLUMNS, read_collection, read_table

pytestmark = pytest.mark.workflow

REPO = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
SHARD = 4


def _snakemake(workdir, photos, *args, check=True):
    cmd = [str(SNAKEMAKE), "detect_collection", "-s", str(REPO / "Snakefile"), "-d", str(workdir),
           "--configfile", str(REPO / "config.yaml"), "--cores", "2", "--quiet", "rules",
           "--config", f"collection={photos}", f"collection_shard={SHARD}", *args]
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONHASHSEED="0")
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
    if check and out.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{out.stdout[-4000:]}\n{out.stderr[-6000:]}")
    return out


def _planned(workdir, photos):
    out = _snakemake(workdir, photos, "-n")
    m = re.search(r"job\s+count\n[- ]+\n(.*?)\ntotal", out.stdout + out.stderr, re.S)
    return {} if not m else {ln.split()[0]: int(ln.split()[1]) for ln in m.group(1).strip().splitlines()}


@pytest.fixture(scope="module")
def collection_run(tmp_path_factory):
    photos = tmp_path_factory.mktemp("photos")
    names = write_ridge_collection(photos, 10, seed=3, h=64, w=160)
    (photos / "part00" / "broken.jpg").write_bytes(b"\xff\xd8 this is not a JPEG")
    workdir = tmp_path_factory.mktemp("wf")
    _snakemake(workdir, photos)
    return workdir, photos, names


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
        assert set(det.loc[det["shard"] == name, "source_path"]) == set(members) - {"part00/broken.jpg"}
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
    new = next(f"part00/ridge_{k:04d}.png" for k in range(100, 200)
               if not is_boundary(f"part00/ridge_{k:04d}.png", SHARD))
    rgb, mask, _ = ridge_photo(np.random.default_rng(99), 64, 160)
    cv2.imwrite(str(photos / new), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    try:
        assert _planned(workdir, photos) == {"collection_shard": 1, "collection_merge": 1,
                                             "collection_figure": 1, "detect_collection": 1}
    finally:
        (photos / new).unlink()
    assert _planned(workdir, photos) == {}


def test_collection_key_missing_or_folder_absent(tmp_path):
    cmd = [str(SNAKEMAKE), "detect_collection", "-s", str(REPO / "Snakefile"), "-d", str(tmp_path),
           "--configfile", str(REPO / "config.yaml"), "--cores", "1", "-n"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert out.returncode != 0 and "config key 'collection' is not set" in out.stdout + out.stderr
    (tmp_path / "empty").mkdir()
    out = _snakemake(tmp_path, tmp_path / "empty", "-n", check=False)
    assert out.returncode != 0 and "no photos in" in out.stdout + out.stderr
    out = _snakemake(tmp_path, tmp_path / "no_such_folder", "-n", check=False)
    text = out.stdout + out.stderr
    assert out.returncode != 0 and "no_such_folder" in text and "does not exist" in text
    assert "Traceback" not in text
