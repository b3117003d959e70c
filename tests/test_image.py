import cv2
import numpy as np
import pytest

from skyline.data.image import load_image, to_gray, to_rgb8
from skyline.errors import BadInputError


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


@pytest.mark.parametrize(
    "content,reason",
    [(None, "does not exist"), (b"", "empty"), (b"garbage!", "not a readable image")],
)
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


def _exif_file(path, rgb, orientation, **save):
    from PIL import Image

    im = Image.fromarray(rgb)
    exif = Image.Exif()
    exif[0x0112] = orientation
    im.save(path, exif=exif, **save)


@pytest.mark.parametrize("orientation", range(1, 9))
def test_exif_orientation_turns_photo_upright(tmp_path, orientation):
    """Every EXIF orientation gives the pixels a viewer shows: Pillow's exif_transpose is
    the independent reference (a lossless PNG, so equal to the bit)."""
    from PIL import Image, ImageOps

    rng = np.random.default_rng(orientation)
    stored = rng.integers(0, 256, (6, 9, 3), dtype=np.uint8)  # not square: turns show
    path = tmp_path / f"o{orientation}.png"
    _exif_file(path, stored, orientation)
    with Image.open(path) as im:
        shown = np.asarray(ImageOps.exif_transpose(im).convert("RGB"))
    got = load_image(path)
    assert got.flags.c_contiguous
    np.testing.assert_array_equal(got, shown)
    np.testing.assert_array_equal(load_image(path, orient=False), stored)
    assert got.shape[:2] == ((9, 6) if orientation >= 5 else (6, 9))


def test_exif_orientation_of_a_phone_jpeg(tmp_path):
    """A photo stored sideways (orientation 6, as phones store portrait shots) is read
    upright: its sky, painted at the top of the upright photo, comes out at the top."""
    upright_rgb = np.zeros((60, 40, 3), np.uint8)
    upright_rgb[:20] = (90, 150, 250)  # sky at the top
    upright_rgb[20:] = (60, 70, 40)  # ground below
    stored = np.rot90(upright_rgb, 1)  # the sensor's pixels: turned counter-clockwise
    path = tmp_path / "phone.jpg"
    _exif_file(path, np.ascontiguousarray(stored), 6, quality=95)
    got = load_image(path)
    assert got.shape == (60, 40, 3)
    # away from the edge (JPEG's chroma subsampling blurs it): within a few levels
    assert np.abs(got[:16].astype(int) - upright_rgb[:16]).max() < 12
    assert np.abs(got[24:].astype(int) - upright_rgb[24:]).max() < 12


def test_unknown_or_missing_orientation_keeps_pixels(tmp_path):
    from skyline.data.image import exif_orientation, upright

    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    cv2.imwrite(str(tmp_path / "plain.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    assert exif_orientation(tmp_path / "plain.png") == 1
    _exif_file(tmp_path / "odd.png", rgb, 9)
    assert exif_orientation(tmp_path / "odd.png") == 1
    np.testing.assert_array_equal(load_image(tmp_path / "odd.png"), rgb)
    assert upright(rgb, 1) is rgb


def test_clahe_lifts_a_faint_step_and_keeps_flat_tiles_flat():
    """A faint far ridge 5 grey levels under the sky, above a dark near ridge: after CLAHE
    its step is stronger, in levels and against the dark ridge's (the DCSI is min-max
    normalized per photo); a flat image stays flat; the input is not modified."""
    from skyline.data.image import clahe

    rng = np.random.default_rng(0)
    g = np.full((64, 96), 150.0)
    g[24:] = 145.0  # the faint far ridge
    g[44:] = 40.0  # the dark near one
    g = (g + rng.normal(0, 1.5, g.shape)) / 255.0
    before = g.copy()
    out = clahe(g, 2.0)
    np.testing.assert_array_equal(g, before)
    assert out.dtype == np.float64 and out.shape == g.shape and 0 <= out.min() and out.max() <= 1

    def steps(a):
        return a[16:24].mean() - a[24:32].mean(), a[36:44].mean() - a[44:52].mean()

    (f0, s0), (f1, s1) = steps(g), steps(out)
    assert f1 > 1.4 * f0 and f1 / s1 > 1.3 * (f0 / s0)
    flat = clahe(np.full((64, 96), 0.4), 2.0)
    assert np.ptp(flat) == 0
    with pytest.raises(ValueError, match="clip_limit"):
        clahe(g, 0)
    with pytest.raises(ValueError, match="grey"):
        clahe(np.zeros((4, 4, 3)), 2.0)
