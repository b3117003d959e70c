import subprocess
import sys

from skyline import __version__
from skyline.cli import main


def test_version():
    out = subprocess.run([sys.executable, "-m", "skyline.cli", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and __version__ in out.stdout


def test_datasets_command(repo_root, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(repo_root)
    assert main(["datasets", "--results", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| basalt |" in out and "synthetic, not yet rendered" in out


def test_datasets_bad_config(tmp_path, capsys):
    cfg = tmp_path / "config.yaml"
    cfg.write_text("seed: 0\ndatasets: []\n")
    assert main(["datasets", "--config", str(cfg)]) == 2
    assert "datasets" in capsys.readouterr().err
