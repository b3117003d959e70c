"""Every bad or odd input (docs/own-data.md, "Bad input") gets a correct result or exactly one line
of error
naming the file or config key: checked for the exit status, the message, the absence of
a traceback and of any half-written output file."""

import io
import json
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest
import yaml

from skyline.cli import main
from skyline.cli.detect import image_ids, partial_path
from skyline.config import load_config, validate_config
from skyline.data.image import check_image
from skyline.detection import detect
from skyline.edgeless.dcsi import load_model, model_to_bytes
from skyline.errors import BadInputError, ConfigError

REPO = Path(__file__).resolve().parent.parent
SCHEMA = REPO / "config.schema.yaml"


def scene(h=100, w=200, flip=False):
    """A bright sky over a dark sinusoidal ridge (the detector finds it on any method)."""
    r, c = np.mgrid[0:h, 0:w]
    ridge = 0.4 * h + 0.1 * h * np.sin((c[:, ::-1] if flip else c) / 20.0)
    return np.where(r >= ridge, 60, 200).astype(np.uint8)


@pytest.fixture
def photo(tmp_path):
    path = tmp_path / "photo.png"
    cv2.imwrite(str(path), scene())
    return path


def run_cli(capsys, *argv):
    """``skyline ARGV`` in this process: (status, stdout, stderr lines). An exception
    escaping ``main`` would fail the test: that is the traceback a user would see."""
    status = main(list(map(str, argv)))
    out = capsys.readouterr()
    return status, out.out, [line for line in out.err.splitlines() if line.strip()]


def leftovers(folder):
    """Temporary files of the atomic writers left in ``folder`` (a half-written output)."""
    return [
        p.name
        for p in Path(folder).rglob("*")
        if p.name.endswith(".tmp") or "skyline-write-test" in p.name
    ]


def unwritable_folder(tmp_path):
    """A folder nobody can write into: a read-only (0555) folder for a normal user; for
    root, who writes anywhere, /sys (sysfs refuses new files even to root)."""
    if os.geteuid() != 0:
        ro = tmp_path / "readonly"
        ro.mkdir()
        ro.chmod(0o555)
        return ro
    try:
        fd, name = __import__("tempfile").mkstemp(dir="/sys")
    except OSError:
        return Path("/sys")
    os.close(fd)
    os.unlink(name)
    pytest.skip("no unwritable folder on this machine")


# --------------------------------------------------------------------------- output locations
def test_out_in_unwritable_folder_fails_before_any_work(capsys, photo, tmp_path):
    out = unwritable_folder(tmp_path) / "res.parquet"
    status, stdout, err = run_cli(capsys, "detect", photo, "--out", out, "--quiet")
    assert status == 2 and len(err) == 1 and str(out) in err[0] and "cannot write" in err[0]
    assert stdout == "" and not out.exists()


def test_overlay_in_unwritable_folder_fails_before_any_work(capsys, photo, tmp_path):
    ov = unwritable_folder(tmp_path) / "overlays"
    res = tmp_path / "res.parquet"
    status, _, err = run_cli(capsys, "detect", photo, "--overlay", ov, "--out", res, "--quiet")
    assert status == 2 and len(err) == 1 and str(ov) in err[0]
    assert not res.exists() and not ov.exists()


def test_overlay_on_a_file_and_out_on_a_folder(capsys, photo, tmp_path):
    status, _, err = run_cli(capsys, "detect", photo, "--overlay", photo, "--quiet")
    assert status == 2 and err == [f"skyline detect: --overlay {photo}: is a file, not a folder"]
    status, _, err = run_cli(capsys, "detect", photo, "--out", tmp_path, "--quiet")
    assert status == 2 and len(err) == 1 and f"--out {tmp_path}: is a folder" in err[0]
    under_file = photo / "res.parquet"  # a folder that cannot be created: its parent is a file
    status, _, err = run_cli(capsys, "detect", photo, "--out", under_file, "--quiet")
    assert status == 2 and len(err) == 1 and str(under_file) in err[0] and "is a file" in err[0]
    assert leftovers(tmp_path) == []


def test_a_failed_overlay_does_not_abort_the_batch(capsys, tmp_path):
    for name, flip in (("a.png", False), ("b.png", True)):
        cv2.imwrite(str(tmp_path / name), scene(flip=flip))
    ov = tmp_path / "ov"
    (ov / "a_skyline.png").mkdir(parents=True)  # the overlay of a.png cannot be written
    res = tmp_path / "res.json"
    status, _, err = run_cli(
        capsys,
        "detect",
        tmp_path / "a.png",
        tmp_path / "b.png",
        "--overlay",
        ov,
        "--out",
        res,
        "--quiet",
        "--method",
        "svm-dcsi",
    )
    assert status == 1
    assert len(err) == 2 and "a_skyline.png" in err[0] and "cannot write the overlay" in err[0]
    assert [r["image_id"] for r in json.loads(res.read_text())] == ["a", "b"]
    assert (ov / "b_skyline.png").is_file() and cv2.imread(str(ov / "b_skyline.png")) is not None
    assert leftovers(tmp_path) == []


def test_ctrl_c_keeps_finished_results_flagged_partial(tmp_path):
    images = []
    # enough work (seconds even on an idle machine) that the batch is still running when
    # the signal arrives just after the first overlay
    for i in range(48):
        p = tmp_path / f"img{i:02d}.png"
        cv2.imwrite(str(p), scene(400, 800, flip=bool(i % 2)))
        images.append(str(p))
    out, ov = tmp_path / "res.parquet", tmp_path / "ov"
    env = dict(os.environ, PYTHONPATH=str(REPO), OMP_NUM_THREADS="1")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "skyline.cli",
            "detect",
            *images,
            "--out",
            str(out),
            "--overlay",
            str(ov),
            "--quiet",
            "--method",
            "cnn-dcsi+msee",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        # a job started in the background of a non-interactive shell
        # (as CI may run us) inherits SIGINT ignored: restore it, as a
        # terminal gives it to a user's command
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 120
    while (
        not list(ov.glob("*_skyline.png")) and time.monotonic() < deadline and proc.poll() is None
    ):
        time.sleep(0.05)
    assert proc.poll() is None, "the batch ended before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert proc.returncode == 130
    assert "Traceback" not in stderr and len(lines) == 1 and "interrupted after" in lines[0]
    assert not out.exists(), "the requested file must never hold an incomplete batch"
    part = partial_path(out)
    assert part.name == "res.partial.parquet" and str(part) in lines[0]
    df = pd.read_parquet(part)
    assert 1 <= len(df) < len(images)
    assert list(df["image_id"]) == [Path(p).stem for p in images[: len(df)]]
    assert leftovers(tmp_path) == []


# --------------------------------------------------------------------------- images
@pytest.mark.parametrize("shape", [(3, 3), (1, 1388), (1, 1), (2, 2), (31, 500), (500, 20)])
def test_tiny_and_one_row_images_never_get_a_horizon(capsys, tmp_path, shape):
    path = tmp_path / "small.png"
    cv2.imwrite(str(path), np.full(shape, 120, np.uint8))
    res = tmp_path / "res.parquet"
    status, _, err = run_cli(capsys, "detect", path, "--out", res, "--quiet")
    assert status == 1 and len(err) == 1
    assert (
        str(path) in err[0]
        and f"{shape[0]}x{shape[1]} pixels, smaller than the minimum 32x32" in err[0]
    )
    assert not res.exists() and leftovers(tmp_path) == []


def test_a_folder_given_as_image(capsys, tmp_path):
    status, _, err = run_cli(capsys, "detect", tmp_path, "--quiet")
    assert status == 1 and err == [
        f"skyline detect: cannot process {tmp_path}: is a folder, not an image file"
    ]


def test_pixel_limit_is_checked_from_the_header(tmp_path, monkeypatch):
    from skyline.data import image as image_mod
    from skyline.data.image import load_image

    path = tmp_path / "big.png"
    cv2.imwrite(str(path), np.zeros((200, 300), np.uint8))
    with pytest.raises(
        BadInputError,
        match=r"big.png: image has 60000 pixels \(200x300\), more than the maximum 59999",
    ):
        load_image(path, max_pixels=59_999)
    assert load_image(path, max_pixels=60_000).shape == (200, 300)
    with pytest.raises(BadInputError, match="more than the maximum 100"):
        check_image(np.zeros((40, 40)), max_pixels=100)
    assert image_mod.MAX_PIXELS == 100_000_000


def _png_header_only(path, width, height):
    """A PNG whose header declares ``width`` x ``height`` grey pixels, with a few bytes of
    image data: a decoder that trusts the header allocates the declared size."""
    import struct
    import zlib

    def chunk(kind, data):
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    Path(path).write_bytes(
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(b"\x00" * 64))
        + chunk(b"IEND", b"")
    )
    return path


def test_a_header_declaring_a_huge_size_is_refused_before_decoding(capsys, tmp_path):
    from skyline.data.image import load_image

    huge = _png_header_only(tmp_path / "huge.png", 100_000, 100_000)
    # without a limit of one's own: OpenCV's (2^30 pixels), not its assertion
    with pytest.raises(
        BadInputError,
        match=r"huge.png: image has 10000000000 pixels, more than the maximum 1073741824",
    ):
        load_image(huge)
    with pytest.raises(BadInputError, match="huge.png: image has 10000000000 pixels"):
        detect(huge)
    out = tmp_path / "d.parquet"
    status, _, err = run_cli(capsys, "detect", huge, photo_file(tmp_path), "--out", out, "--quiet")
    assert status == 1 and err == [
        f"skyline detect: cannot process {huge}: image has 10000000000 pixels, more than the "
        "maximum 100000000",
        "skyline detect: 1 problem(s) in 2 image(s), listed above",
    ]
    assert len(pd.read_parquet(out)) == 1 and leftovers(tmp_path) == []  # the other photo


def photo_file(folder):
    path = Path(folder) / "photo.png"
    cv2.imwrite(str(path), scene())
    return path


@pytest.mark.parametrize(
    "array,reason",
    [
        (np.zeros((0, 0), np.uint8), r"image is empty \(shape \(0, 0\)\)"),
        (np.zeros((64, 0, 3), np.uint8), "image is empty"),
        (np.zeros((64, 64, 2), np.uint8), r"shape \(64, 64, 2\) is not .* 1, 3 or 4 channels"),
        (np.zeros((64,), np.uint8), r"shape \(64,\) is not"),
        (np.zeros((2, 2), np.uint8), "2x2 pixels, smaller than the minimum 32x32"),
        (np.zeros((64, 64), bool), "dtype bool is not supported"),
        (np.zeros((64, 64), np.int64), "dtype int64 is not supported"),
        (np.zeros((64, 64), complex), "dtype complex128 is not supported"),
        (np.array([["a"] * 64] * 64, dtype=object), "dtype object is not supported"),
        (np.full((64, 64), np.nan), "NaN or infinite values"),
    ],
)
def test_arrays_are_checked_in_the_python_api(array, reason):
    with pytest.raises(BadInputError, match=f"^image: .*{reason}"):
        detect(array, method="svm-dcsi")
    before = array.copy()
    with pytest.raises(BadInputError):
        check_image(array, "x.png")
    np.testing.assert_array_equal(array, before)


def test_accepted_layouts_pass_the_check():
    for a in (
        np.zeros((32, 32), np.uint8),
        np.zeros((40, 50, 1), np.uint16),
        np.zeros((40, 50, 3), np.float32),
        np.zeros((40, 50, 4), np.uint8),
    ):
        assert check_image(a) is a


# --------------------------------------------------------------------------- models
def _svm_npz(**arrays):
    base = dict(
        coef=np.zeros(256),
        intercept=np.float64(0.0),
        platt=np.array([1.0, 0.0]),
        header=np.frombuffer(
            json.dumps({"kind": "svm", "normalization": "global"}).encode(), np.uint8
        ),
    )
    base.update(arrays)
    base = {k: v for k, v in base.items() if v is not None}
    buf = io.BytesIO()
    np.savez(buf, **base)
    return buf.getvalue()


@pytest.mark.parametrize(
    "name,data,reason",
    [
        (
            "wrongkeys.npz",
            "wrong keys",
            r"without the SVM array\(s\) \['coef', 'intercept', 'platt', 'header'\]",
        ),
        ("three.npz", "three coefficients", r"coef \(3,\).*expected \(256,\)"),
        ("nan.npz", "nan weights", "'coef' is not all finite"),
        ("norm.npz", "bad normalization", "normalization 'median' is not one of"),
        ("random.pt", "random bytes", r"not a zip archive"),
        ("zip.pt", "a plain zip", "neither an .npz SVM nor a torch state_dict"),
        ("noheader.pt", "state dict without header", "without the skyline header"),
        ("wrongstate.pt", "state dict of another network", "do not fit a PatchCNN"),
        ("nanweights.pt", "NaN CNN weights", "has NaN or infinite values"),
        ("svm_named.pt", "an SVM under a .pt name", None),
    ],
)
def test_models_are_validated_by_content_at_load(capsys, tmp_path, photo, name, data, reason):
    import torch

    from skyline.data.io import state_dict_to_bytes
    from skyline.edgeless.cnn import PatchCNN

    payload = {
        "wrong keys": lambda: _svm_npz(
            coef=None, intercept=None, platt=None, header=None, w=np.ones(3)
        ),
        "three coefficients": lambda: _svm_npz(coef=np.ones(3)),
        "nan weights": lambda: _svm_npz(coef=np.full(256, np.nan)),
        "bad normalization": lambda: _svm_npz(
            header=np.frombuffer(
                json.dumps({"kind": "svm", "normalization": "median"}).encode(), np.uint8
            )
        ),
        "random bytes": lambda: (
            np.random.default_rng(0).integers(0, 256, 4000, dtype=np.uint8).tobytes()
        ),
        "a plain zip": lambda: _zip_bytes(),
        "state dict without header": lambda: _torch_bytes({"w": torch.zeros(3)}),
        "state dict of another network": lambda: state_dict_to_bytes(
            {"w": torch.zeros(3)}, {"config": {}}
        ),
        "NaN CNN weights": lambda: state_dict_to_bytes(
            {k: torch.full_like(v, float("nan")) for k, v in PatchCNN().state_dict().items()},
            {"config": PatchCNN().config},
        ),
        "an SVM under a .pt name": lambda: _svm_npz(),
    }[data]()
    path = tmp_path / name
    path.write_bytes(payload)
    if reason is None:  # recognised by content: a valid SVM file with a CNN's suffix loads
        model, _ = load_model(path)
        assert model.kind == "svm" and model.coef.shape == (256,)
        return
    with pytest.raises(BadInputError, match=f"^{path}: not a skyline model file .*{reason}"):
        load_model(path)
    status, _, err = run_cli(capsys, "detect", photo, "--model", path, "--quiet")
    assert status == 2 and len(err) == 1 and str(path) in err[0]
    assert "weights_only" not in err[0] and "pickle" not in err[0].lower()


def test_a_model_of_the_wrong_kind_is_reported_once_naming_the_file(capsys, tmp_path, photo):
    from skyline.detection import model_problem

    svm = tmp_path / "mine.npz"
    svm.write_bytes(_svm_npz())
    model, _ = load_model(svm)
    assert model_problem(model, "svm-dcsi+canny") is None
    assert model_problem(model, "default") is not None  # the shipped ctx+cnn-... default
    for method in ("cnn-dcsi", "ctx+cnn-dcsi+msee"):
        out = tmp_path / "d.json"
        status, stdout, err = run_cli(
            capsys, "detect", photo, photo, "--model", svm, "--method", method, "--out", out
        )
        assert status == 2 and stdout == "" and not out.exists()
        assert err == [
            f"skyline detect: --model {svm}: an SVM model, but method {method!r} needs a CNN model"
        ]


def _zip_bytes():
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("readme.txt", "hello")
    return buf.getvalue()


def _torch_bytes(state):
    import torch

    buf = io.BytesIO()
    torch.save(state, buf)
    return buf.getvalue()


def test_a_pickle_payload_is_refused_without_running(tmp_path):
    import pickle

    import torch

    marker = tmp_path / "ran"

    class Payload:
        def __reduce__(self):
            return (os.mkdir, (str(marker),))

    buf = io.BytesIO()
    torch.save(
        {"__header__": torch.zeros(2, dtype=torch.uint8), "x": Payload()}, buf, pickle_module=pickle
    )
    path = tmp_path / "evil.pt"
    path.write_bytes(buf.getvalue())
    with pytest.raises(
        BadInputError,
        match=r"evil.pt: not a skyline model file \(not a plain state_dict \(it pickles ",
    ):
        load_model(path)
    assert not marker.exists()


def test_verifier_and_context_files_are_checked(tmp_path):
    from skyline import context
    from skyline.confidence.verify import load_classifiers

    bad = tmp_path / "v.npz"
    bad.write_bytes(b"not a zip at all")
    with pytest.raises(BadInputError, match="v.npz: not a skyline verification model"):
        load_classifiers(bad)
    with pytest.raises(
        ValueError, match=r"v.npz: not a sky context network file \(not a torch state_dict file"
    ):
        context.load(bad)
    svm = tmp_path / "svm.pt"
    svm.write_bytes(_svm_npz())
    with pytest.raises(ValueError, match="svm.pt: not a sky context network file"):
        context.load(svm)


def test_a_saved_model_roundtrips(tmp_path):
    from skyline.edgeless.dcsi import SVMModel

    model = SVMModel(
        coef=np.arange(256.0), intercept=0.5, normalization="zscore", platt_a=2.0, platt_b=-1.0
    )
    path = tmp_path / "m.npz"
    path.write_bytes(model_to_bytes(model))
    back, _ = load_model(path)
    np.testing.assert_array_equal(back.coef, model.coef)
    assert (back.intercept, back.normalization, back.platt_a, back.platt_b) == (
        0.5,
        "zscore",
        2.0,
        -1.0,
    )


# --------------------------------------------------------------------------- unique ids
def test_repeated_file_names_get_distinct_ids_and_overlays(capsys, tmp_path):
    for sub, flip in (("d1", False), ("d2", True)):
        (tmp_path / sub).mkdir()
        cv2.imwrite(str(tmp_path / sub / "img.png"), scene(flip=flip))
    cv2.imwrite(str(tmp_path / "img.jpg"), scene())
    inputs = [tmp_path / "d1" / "img.png", tmp_path / "d2" / "img.png", tmp_path / "img.jpg"]
    res, ov = tmp_path / "res.parquet", tmp_path / "ov"
    status, _, err = run_cli(
        capsys, "detect", *inputs, "--out", res, "--overlay", ov, "--quiet", "--method", "svm-dcsi"
    )
    assert status == 0 and len(err) == 1 and "img" in err[0] and "repeat" in err[0]
    df = pd.read_parquet(res)
    assert list(df["image_id"]) == ["img", "img-2", "img-3"]
    assert list(df["path"]) == [str(p) for p in inputs]
    a, b = (cv2.imread(str(ov / f"{i}_skyline.png")) for i in ("img", "img-2"))
    assert a is not None and b is not None and not np.array_equal(a, b)
    assert sorted(p.name for p in ov.iterdir()) == [
        "img-2_skyline.png",
        "img-3_skyline.png",
        "img_skyline.png",
    ]


def test_image_ids_never_collide():
    assert image_ids(["a/x.png", "b/x.png", "x-2.png", "c/x.png"]) == ["x", "x-3", "x-2", "x-4"]
    assert image_ids(["p.png", "q.png"]) == ["p", "q"]


# --------------------------------------------------------------------------- config
def _config(**changes):
    config = yaml.safe_load((REPO / "config.yaml").read_text())
    for key, value in changes.items():
        node = config
        *parents, leaf = key.split(".")
        for k in parents:
            node = node[int(k)] if isinstance(node, list) else node[k]
        node[leaf] = value
    return config


@pytest.mark.parametrize(
    "changes,keys",
    [
        ({"edges.high_min": 0.6, "edges.high_max": 0.3}, ["'edges.high_min'", "'edges.high_max'"]),
        (
            {"datasets.0.split": {"mode": "random", "n_train": 46}},
            ["'datasets[0].split.n_train'", "'datasets[0].n_images'"],
        ),
        ({"datasets.0.split": {"mode": "random"}}, ["'datasets[0].split'", "n_train or fraction"]),
        ({"datasets.1.split": {"mode": "list"}}, ["'datasets[1].split.train_ids'"]),
        (
            {"synth.presets.basalt.camera.fov_deg": [62.0, 55.0]},
            ["'synth.presets.basalt.camera.fov_deg'"],
        ),
        ({"verify.window": 10}, ["'verify.window'", "odd"]),
    ],
)
def test_cross_field_checks(changes, keys):
    with pytest.raises(ConfigError) as exc:
        validate_config(_config(**changes), SCHEMA)
    msg = str(exc.value)
    assert all(k in msg for k in keys), msg
    validate_config(_config(), SCHEMA)  # the shipped config passes


def test_a_key_naming_an_unknown_data_set_names_the_key_and_the_sets(capsys, tmp_path):
    from skyline.config import dataset_name_problems

    names = ", ".join(d["name"] for d in _config()["datasets"])
    for key, value, where, bad in (
        ("dcsi.train_dataset", "basalts", "dcsi.train_dataset", "basalts"),
        ("segment.train_dataset", "alp", "segment.train_dataset", "alp"),
        ("detect.train_sets", ["basalt", "basalt+alp"], "detect.train_sets[1]", "alp"),
    ):
        config = validate_config(_config(**{key: value}), SCHEMA)
        assert dataset_name_problems(config) == [
            f"config key '{where}': no data set named '{bad}' (the data sets: {names})"
        ]
    # the data sets to use when present: a name the config does not define leaves it out
    changes = {"segment.test_datasets": ["alps", "mine"], "verify.partial_dataset": "mine"}
    assert dataset_name_problems(validate_config(_config(**changes), SCHEMA)) == []
    overlay = tmp_path / "overlay.yaml"
    overlay.write_text("edge_svm: {cv_dataset: basalt-hills}\n")
    status, out, err = run_cli(capsys, "config", REPO / "config.yaml", overlay)
    assert status == 2 and out == "" and len(err) == 2
    assert (
        err[1]
        .strip()
        .startswith(
            "config key 'edge_svm.cv_dataset': no data set named 'basalt-hills' (the data sets: "
        )
    )


def test_yaml_syntax_error_names_file_and_line(capsys, tmp_path):
    cfg = tmp_path / "config.yaml"
    cfg.write_text("seed: 0\ndatasets:\n  - {name: a, kind: synthetic\n  bad: [\n")
    status, _, err = run_cli(capsys, "datasets", "--config", cfg)
    assert status == 2 and len(err) == 1
    assert f"{cfg}, line 4, column 6: YAML syntax error" in err[0]
    with pytest.raises(ConfigError, match="a config must be a mapping"):
        cfg.write_text("- 1\n- 2\n")
        load_config(cfg)
    status, _, err = run_cli(capsys, "datasets", "--config", tmp_path)
    assert status == 2 and err == [f"skyline: {tmp_path}: is a folder, not a config file"]


def test_yaml_errors_of_overlays_name_file_and_line(capsys, tmp_path):
    base, overlay = tmp_path / "config.yaml", tmp_path / "overlay.yaml"
    base.write_text((REPO / "config.yaml").read_text())
    overlay.write_text("edges:\n  sigma: [1\n  high_max: 0.3\n")
    for argv in (
        ["config", base, overlay],
        ["datasets", "--config", base, overlay, "--results", tmp_path / "results"],
    ):
        status, out, err = run_cli(capsys, *argv)
        assert status == 2 and out == "" and len(err) == 1, err
        assert err[0].startswith(f"skyline: {overlay}, line 3, column 11: YAML syntax error")
    # the workflow's own file, before its overlay
    overlay.write_text("edges: {sigma: 2.0}\n")
    base.write_text("seed: 0\n  datasets: x\n")
    status, _, err = run_cli(capsys, "config", base, overlay)
    assert status == 2 and len(err) == 1 and err[0].startswith(f"skyline: {base}, line 2, column ")
    assert not (tmp_path / "results").exists()


def test_config_check_merges_overlays_and_names_keys(capsys, tmp_path):
    base, overlay = tmp_path / "config.yaml", tmp_path / "overlay.yaml"
    base.write_text((REPO / "config.yaml").read_text())
    status, out, err = run_cli(capsys, "config", base)
    assert status == 0 and err == [] and out.startswith(f"{base}: valid")
    overlay.write_text("edges: {high_min: 0.99}\n")  # merged over edges: high_max stays 0.95
    status, out, err = run_cli(capsys, "config", base, overlay)
    assert (
        status == 2
        and out == ""
        and "'edges.high_min' (0.99)" in err[1]
        and "'edges.high_max'" in err[1]
    )


def small_real_set(root, kind, n):
    """A folder of data set ``kind`` with ``n`` images laid out as its reader lists them.
    The image files are empty: counting must list the folder, never decode."""
    root.mkdir()
    if kind == "ch1":
        for i in range(n):
            for name in (f"p{i}.png", f"p{i}-mask.png", f"p{i}.png.txt"):
                (root / name).write_bytes(b"")
    elif kind in ("sky-mask", "geopose3k"):
        for i in range(n):
            (root / f"p{i}").mkdir()
            (root / f"p{i}" / "original.png").write_bytes(b"")
        (root / "README.txt").write_text("not a photo folder")
    elif kind == "thesis-gt":
        (root / "images").mkdir()
        (root / "ground_truth").mkdir()
        for i in range(n):
            (root / "images" / f"img{i}.jpg").write_bytes(b"")
            (root / "ground_truth" / f"gt{i}.png").write_bytes(b"")
    elif kind == "csv":
        (root / "images").mkdir()
        for i in range(n):
            (root / "images" / f"img{i}.png").write_bytes(b"")
        (root / "images" / "notes.txt").write_text("not a photo")
    return dict(name="mine", kind=kind, path=str(root))


@pytest.mark.parametrize("kind", ["ch1", "sky-mask", "geopose3k", "thesis-gt", "csv"])
def test_n_train_of_a_real_set_is_checked_by_counting_its_folder(tmp_path, kind):
    from skyline.data import count_images, dataset_problems

    d = small_real_set(tmp_path / "set", kind, 3)
    assert count_images(d) == 3
    fits = dict(d, split={"mode": "random", "n_train": 3})
    too_many = dict(d, split={"mode": "random", "n_train": 4})
    assert dataset_problems([fits]) == []
    assert dataset_problems([fits, too_many]) == [
        "config key 'datasets[1].split.n_train': 4 exceeds the 3 images of data set 'mine' in "
        f"{d['path']}"
    ]


def test_absent_real_folders_are_problems_unless_optional(tmp_path):
    from skyline.data import dataset_problems

    absent = dict(
        name="gone",
        kind="sky-mask",
        path=str(tmp_path / "absent"),
        split={"mode": "random", "n_train": 2},
    )
    synthetic = dict(
        name="s",
        kind="synthetic",
        preset="basalt",
        n_images=2,
        split={"mode": "random", "n_train": 2},
    )
    (problem,) = dataset_problems([synthetic, absent])
    assert problem.startswith(
        f"config key 'datasets[1].path': folder {tmp_path / 'absent'} of data set 'gone'"
    )
    assert dataset_problems([synthetic, dict(absent, optional=True)]) == []


SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def _dry_run(workdir, config_text=None, overlay=None):
    """``snakemake -n`` of the repository's Snakefile in ``workdir`` (a config.yaml there
    is the workflow's config; ``overlay`` is given with --configfile)."""
    if config_text is not None:
        (workdir / "config.yaml").write_text(config_text)
    args = [
        str(SNAKEMAKE),
        "-s",
        str(REPO / "Snakefile"),
        "-d",
        str(workdir),
        "--cores",
        "1",
        "-n",
        "--quiet",
    ]
    if overlay is not None:
        (workdir / "overlay.yaml").write_text(yaml.safe_dump(overlay))
        args += ["--configfile", str(workdir / "config.yaml"), str(workdir / "overlay.yaml")]
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)


@pytest.mark.workflow
def test_dry_run_names_yaml_line_and_required_missing_folders(tmp_path):
    text = (REPO / "config.yaml").read_text()
    broken = text.replace("seed: 0 ", "seed: [0 ", 1)
    assert broken != text
    out = _dry_run(tmp_path, broken)
    msg = out.stdout + out.stderr
    assert out.returncode != 0 and "config.yaml, line " in msg and "YAML syntax error" in msg
    assert "Traceback" not in msg
    cfg = yaml.safe_load(text)
    missing = dict(name="mine", kind="sky-mask", path=str(tmp_path / "absent"))
    out = _dry_run(tmp_path, text, overlay={"datasets": cfg["datasets"] + [missing]})
    msg = out.stdout + out.stderr
    assert out.returncode != 0 and f"config key 'datasets[{len(cfg['datasets'])}].path'" in msg
    assert str(tmp_path / "absent") in msg and "Traceback" not in msg
    out = _dry_run(tmp_path, text, overlay={"edges": {"high_min": 0.5, "high_max": 0.2}})
    msg = out.stdout + out.stderr
    assert out.returncode != 0 and "'edges.high_min'" in msg and "Traceback" not in msg
    # a key naming a data set the config does not define: the key and the sets, not a
    # missing input of some rule
    out = _dry_run(tmp_path, text, overlay={"dcsi": {"train_dataset": "basalts"}})
    msg = out.stdout + out.stderr
    assert out.returncode != 0 and "Traceback" not in msg and "MissingInput" not in msg, msg
    assert "config key 'dcsi.train_dataset': no data set named 'basalts' (the data sets: " in msg
    # n_train above the images of a real set: known from listing its folder at the dry run
    small = dict(
        small_real_set(tmp_path / "small", "ch1", 3), split={"mode": "random", "n_train": 5}
    )
    out = _dry_run(tmp_path, text, overlay={"datasets": cfg["datasets"] + [small]})
    msg = out.stdout + out.stderr
    assert out.returncode != 0 and "Traceback" not in msg, msg
    assert (
        f"config key 'datasets[{len(cfg['datasets'])}].split.n_train': 5 exceeds the 3 images"
        in msg
    )
    # a YAML error in an overlay: Snakemake parses --configfile files before the Snakefile
    # runs, so its own message (no file, no line) is what a plain snakemake run prints;
    # `skyline config` names both (test_yaml_errors_of_overlays_name_file_and_line)
    (tmp_path / "broken.yaml").write_text("edges:\n  sigma: [1\n  high_max: 0.3\n")
    args = [
        str(SNAKEMAKE),
        "-s",
        str(REPO / "Snakefile"),
        "-d",
        str(tmp_path),
        "--cores",
        "1",
        "-n",
        "--quiet",
        "--configfile",
        str(tmp_path / "config.yaml"),
        str(tmp_path / "broken.yaml"),
    ]
    out = subprocess.run(
        args,
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(REPO)),
        timeout=300,
    )
    msg = out.stdout + out.stderr
    assert out.returncode != 0 and "not valid JSON or YAML" in msg and "Traceback" not in msg
