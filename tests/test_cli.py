import subprocess
import sys

from skyline import __version__
from skyline.cli import main


def test_version():
    out = subprocess.run([sys.executable, "-m", "skyline.cli", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and __version__ in out.stdout


def test_datasets_command(repo_root, capsys, tmp_path, monkeypatch):
    # a synthetic set and the smallest real one (5 photos, read where they lie, or listed
    # as absent): the default config would decode all 113 real photos (~8 CPU s)
    overlay = tmp_path / "two_sets.yaml"
    overlay.write_text("datasets:\n"
                       "  - {name: basalt, kind: synthetic, preset: basalt, n_images: 45,"
                       " split: {mode: random, n_train: 9}}\n"
                       "  - {name: alps5, kind: sky-mask, path: ../shared/data/alps5, optional: true,"
                       " split: {mode: all_test}}\n")
    monkeypatch.chdir(repo_root)
    assert main(["datasets", "--config", "config.yaml", str(overlay), "--results", str(tmp_path)]) == 0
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
