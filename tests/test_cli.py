import os
import subprocess
import sys

from skyline import __version__
from skyline.cli import main


def test_version():
    out = subprocess.run(
        [sys.executable, "-m", "skyline.cli", "--version"], capture_output=True, text=True
    )
    assert out.returncode == 0 and __version__ in out.stdout


def test_datasets_command(repo_root, capsys, tmp_path, monkeypatch):
    # a synthetic set and the smallest real one (5 photos, read where they lie, or listed
    # as absent): the default config would decode all 113 real photos (~8 CPU s)
    overlay = tmp_path / "two_sets.yaml"
    overlay.write_text(
        "datasets:\n"
        "  - {name: basalt, kind: synthetic, preset: basalt, n_images: 45,"
        " split: {mode: random, n_train: 9}}\n"
        "  - {name: alps5, kind: sky-mask, path: ../shared/data/alps5, optional: true,"
        " split: {mode: all_test}}\n"
    )
    monkeypatch.chdir(repo_root)
    assert (
        main(["datasets", "--config", "config.yaml", str(overlay), "--results", str(tmp_path)]) == 0
    )
    out = capsys.readouterr().out
    assert "| basalt |" in out and "synthetic, not yet rendered" in out
    alps5 = next(line for line in out.splitlines() if line.startswith("| alps5 |"))
    if (repo_root.parent / "shared" / "data" / "alps5").is_dir():
        assert "| 5 |" in alps5  # read where it lies: its 5 photos
    else:
        assert "absent" in alps5


def test_datasets_bad_config(tmp_path, capsys):
    cfg = tmp_path / "config.yaml"
    cfg.write_text("seed: 0\ndatasets: []\n")
    assert main(["datasets", "--config", str(cfg)]) == 2
    assert "datasets" in capsys.readouterr().err


def test_command_lets_idle_kernel_threads_sleep(tmp_path, monkeypatch):
    # a command sets OpenMP's passive wait for the compiled kernels' threads, unless the
    # user chose a policy
    cfg = tmp_path / "config.yaml"
    cfg.write_text("seed: 0\ndatasets: []\n")
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    main(["datasets", "--config", str(cfg)])
    assert os.environ["OMP_WAIT_POLICY"] == "PASSIVE"
    monkeypatch.setenv("OMP_WAIT_POLICY", "ACTIVE")
    main(["datasets", "--config", str(cfg)])
    assert os.environ["OMP_WAIT_POLICY"] == "ACTIVE"


def test_a_command_runs_its_imports_without_the_collector(tmp_path, monkeypatch):
    """main() pauses the garbage collector; the first image restarts it (imports_done),
    freezing what the imports made; it is running again when main() returns."""
    import gc

    import cv2
    import numpy as np

    import skyline.detection as detection
    from skyline.cli import imports_done
    from skyline.data.io import read_detections

    seen = []
    real = detection.detect

    def spy(*args, **kwargs):
        seen.append(gc.isenabled())
        return real(*args, **kwargs)

    monkeypatch.setattr(detection, "detect", spy)

    img = np.zeros((60, 120, 3), np.uint8)
    img[:25] = (235, 200, 150)  # sky above row 25, ground below
    img[25:] = (40, 90, 50)
    paths = [tmp_path / "a.png", tmp_path / "b.png"]
    for p in paths:
        cv2.imwrite(str(p), img)
    assert main(["detect", *map(str, paths), "--out", str(tmp_path / "d.parquet"), "--quiet"]) == 0
    # the first image was detected with the collector paused, the second with it running
    assert seen == [False, True] and gc.isenabled()
    assert len(read_detections(tmp_path / "d.parquet")) == 2
    assert imports_done() is False  # running already: nothing to do


def test_detect_reads_a_sideways_stored_phone_photo_upright(tmp_path):
    """A JPEG stored sideways with EXIF orientation 6 (a phone's way) is detected as shown:
    the skyline of the upright 60x120 scene, not of the 120x60 stored pixels."""
    import numpy as np
    from PIL import Image

    from skyline.data.io import read_detections

    shown = np.zeros((60, 120, 3), np.uint8)
    shown[:25] = (235, 200, 150)  # sky above row 25, ground below
    shown[25:] = (40, 90, 50)
    exif = Image.Exif()
    exif[0x0112] = 6
    Image.fromarray(np.ascontiguousarray(np.rot90(shown, 1))).save(
        tmp_path / "p.jpg", exif=exif, quality=95
    )
    assert (
        main(
            [
                "detect",
                str(tmp_path / "p.jpg"),
                "--out",
                str(tmp_path / "d.parquet"),
                "--quiet",
                "--method",
                "cnn-dcsi+msee",
            ]
        )
        == 0
    )
    rows = np.asarray(read_detections(tmp_path / "d.parquet").iloc[0]["rows"], float)
    assert len(rows) == 120
    assert abs(np.nanmedian(rows) - 25) <= 2


def test_help_and_the_parser_import_no_library():
    """``skyline --help`` and every sub-command's parser are built from the standard library
    and the command's module tops: no numpy, torch, pandas, OpenCV, numba or scipy, and of
    the package only skyline.cli, its light helpers and the method grammar. Checked in a
    fresh interpreter (this one has imported everything already)."""
    import json

    code = (
        "import contextlib, io, json, sys\n"
        "from skyline.cli import COMMANDS, build_parser, main\n"
        "parser = build_parser()\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    for argv in (['--help'], *([c, '--help'] for c in COMMANDS)):\n"
        "        try:\n"
        "            main(argv)\n"
        "        except SystemExit:\n"
        "            pass\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    loaded = json.loads(out.stdout)
    heavy = {"numpy", "torch", "pandas", "pyarrow", "cv2", "numba", "scipy", "PIL", "rasterio"}
    assert sorted(m for m in loaded if m.split(".")[0] in heavy) == []
    light = ("skyline.cli", "skyline.detection.methods", "skyline.geoloc.constants")
    ours = [m for m in loaded if m.startswith("skyline.")]
    assert [m for m in ours if not m.startswith(light)] == ["skyline.detection", "skyline.geoloc"]


def test_detection_does_not_import_torch(tmp_path):
    """Neither a thesis method (an SVM) nor the default ``ctx+cnn`` method imports torch:
    the shipped networks run in numpy (skyline.context.forward, skyline.edgeless.patch_net)."""
    import cv2
    import numpy as np

    img = np.zeros((60, 120, 3), np.uint8)
    img[:25] = (235, 200, 150)
    img[25:] = (40, 90, 50)
    cv2.imwrite(str(tmp_path / "a.png"), img)
    code = (
        "import sys\n"
        "from skyline.cli import main\n"
        "status = main(sys.argv[1:])\n"
        "print(status, 'torch' in sys.modules)\n"
    )
    for argv, torch in (
        (["detect", str(tmp_path / "a.png"), "--method", "svm-dcsi+canny"], False),
        (["detect", str(tmp_path / "a.png")], False),
    ):
        out = subprocess.run(
            [sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=120
        )
        assert out.stdout.split()[-2:] == ["0", str(torch)], (argv, out.stderr)
