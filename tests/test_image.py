import cv2
import numpy as np
import pytest

from skyline.errors import BadInputError
from skyline.data.image import load_image, to_gray, to_rgb8


def test_load_modes(tmp_path):
    rgb = np.zeros((4, 5, 3), np.uint8)
    rgb[..., 0] = 200  # red channel
    cv2.imwrite(str(tmp_path / "c.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    assert load_image(tmp_path / "c.png")[0, 0, 0] == 200
    g16 = np.full((4, 5), 65535, np.uint16)
    cv2.imwrite(str(tmp_path / "g.png"), g16)
    img = load_image(tmp_path / "g.png")
    assert img.dtype == np.uint16 and to_gray(img).max() == pytest.approx(1.0)
    rgba = np.zeros((4, 5, 4), np.uint8)
    rgba[..., 1] = 255
    cv2.imwrite(str(tmp_path / "a.png"), rgba)
    assert to_rgb8(load_image(tmp_path / "a.png")).shape == (4, 5, 3)


def test_gray_weights():
    img = np.zeros((1, 1, 3), np.uint8)
    img[..., 1] = 255
    assert to_gray(img)[0, 0] == pytest.approx(0.587)


@pytest.mark.parametrize("content,reason", [(None, "does not exist"), (b"", "empty"),
                                            (b"garbage!", "not a readable image")])
def test_bad_files_named(tmp_path, content, reason):
    p = tmp_path / "bad.png"
    if content is not None:
        p.write_bytes(content)
    with pytest.raises(BadInputError, match=f"bad.png: .*{reason}"):
        load_image(p)


def test_truncated_png_detected(tmp_path):
    p = tmp_path / "t.png"
    cv2.imwrite(str(p), np.random.default_rng(0).integers(0, 255, (64, 64, 3), dtype=np.uint8))
    p.write_bytes(p.read_bytes()[:-100])
    with pytest.raises(BadInputError, match="t.png"):
        load_image(p)
