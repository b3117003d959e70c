"""The camera of a photo's EXIF (skyline.data.exif) and its use by ``skyline localize``: photos
written with known GPS and focal-length tags, and one without."""

import json

import numpy as np
import pytest
from constructed import peaks_dem
from PIL import Image, TiffImagePlugin

from skyline.cli import main
from skyline.data.exif import camera_from_exif
from skyline.errors import BadInputError

LAT, LON = 46.5, 8.5
H, W, FOCAL = 480, 640, 700.0


def _rational(x, den=10000):
    return TiffImagePlugin.IFDRational(int(round(x * den)), den)


def _dms(deg):
    d = int(deg)
    m = int((deg - d) * 60)
    return (_rational(d, 1), _rational(m, 1), _rational((deg - d - m / 60) * 3600))


def exif_tags(lat=None, lon=None, alt_m=None, focal_35mm=None, focal_mm=None, plane=None):
    """An EXIF block: the GPS IFD from decimal degrees (and altitude), the Exif IFD's focal
    lengths; ``plane`` = (FocalPlaneXResolution, unit, PixelXDimension)."""
    exif = Image.Exif()
    exif[0x010F] = "skyline test"  # Make: a PNG's EXIF chunk is written with a main tag only
    if lat is not None:
        gps = exif.get_ifd(0x8825)
        gps[1], gps[2] = ("N" if lat >= 0 else "S"), _dms(abs(lat))
        gps[3], gps[4] = ("E" if lon >= 0 else "W"), _dms(abs(lon))
        if alt_m is not None:
            gps[5], gps[6] = (1 if alt_m < 0 else 0), _rational(abs(alt_m), 100)
    tags = exif.get_ifd(0x8769)
    if focal_35mm is not None:
        tags[0xA405] = int(focal_35mm)
    if focal_mm is not None:
        tags[0x920A] = _rational(focal_mm, 100)
    if plane is not None:
        tags[0xA20E], tags[0xA210], tags[0xA002] = _rational(plane[0], 100), plane[1], plane[2]
    return exif


def test_gps_position_altitude_and_35mm_focal_length(tmp_path):
    path = tmp_path / "phone.jpg"
    tags = exif_tags(lat=-33.856784, lon=-70.123456, alt_m=-12.5, focal_35mm=28)
    Image.new("RGB", (640, 480)).save(path, exif=tags)
    cam = camera_from_exif(path)
    assert cam["lat"] == pytest.approx(-33.856784, abs=1e-6)  # S and W are negative
    assert cam["lon"] == pytest.approx(-70.123456, abs=1e-6)
    assert cam["alt_m"] == pytest.approx(-12.5)  # GPSAltitudeRef 1: below sea level
    # 28 mm on the 36 mm long side of the film frame: the photo's long side, 640 px
    assert cam["focal_px"] == pytest.approx(28 * 640 / 36) and cam["focal_tag"].endswith("35mmFilm")
    # turned to portrait the long side is the same: the same focal length
    Image.new("RGB", (480, 640)).save(path, exif=tags)
    assert camera_from_exif(path)["focal_px"] == pytest.approx(28 * 640 / 36)


def test_focal_plane_resolution_wins_and_follows_a_resize(tmp_path):
    # a 5.0 mm lens on a sensor 6.4 mm wide of 4000 px (15875 px per inch), the photo saved
    # at 640 px: 5 / 6.4 * 4000 px at full size, scaled by 640 / 4000
    tags = exif_tags(
        lat=46.5, lon=8.5, focal_35mm=35, focal_mm=5.0, plane=(4000 / 6.4 * 25.4, 2, 4000)
    )
    for name in ("camera.jpg", "camera.png", "camera.webp"):
        Image.new("RGB", (640, 480)).save(tmp_path / name, exif=tags)
        cam = camera_from_exif(tmp_path / name)
        assert cam["focal_px"] == pytest.approx(5.0 / 6.4 * 640, rel=1e-4), name
        assert cam["focal_tag"] == "FocalPlaneXResolution"
        assert cam["lat"] == pytest.approx(46.5) and cam["alt_m"] is None
    # in cm, without the size it was taken at: as recorded
    Image.new("RGB", (640, 480)).save(
        tmp_path / "cm.jpg", exif=exif_tags(focal_mm=5.0, plane=(1000.0, 3, 0))
    )
    assert camera_from_exif(tmp_path / "cm.jpg")["focal_px"] == pytest.approx(500.0)


def test_no_exif_and_unusable_values(tmp_path):
    Image.new("RGB", (64, 48)).save(tmp_path / "plain.jpg")
    assert camera_from_exif(tmp_path / "plain.jpg") == dict(
        lat=None, lon=None, alt_m=None, focal_px=None, focal_tag=None
    )
    # 0, 0 (no fix) and a zero focal length are absent values
    Image.new("RGB", (64, 48)).save(
        tmp_path / "zero.jpg", exif=exif_tags(lat=0.0, lon=0.0, alt_m=5.0, focal_35mm=0)
    )
    assert set(camera_from_exif(tmp_path / "zero.jpg").values()) == {None}
    (tmp_path / "notes.jpg").write_text("not a photo")
    with pytest.raises(BadInputError, match="notes.jpg: cannot read its EXIF"):
        camera_from_exif(tmp_path / "notes.jpg")
    with pytest.raises(BadInputError, match="absent.jpg: file does not exist"):
        camera_from_exif(tmp_path / "absent.jpg")


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """The peaks DEM as a tile, and a photo of its skyline at a known orientation."""
    from skyline.geoloc.camera import fov_from_focal
    from skyline.geoloc.dem import load_tiles, write_geotiff
    from skyline.geoloc.localize import MIN_DISTANCE_M
    from skyline.geoloc.panorama import camera_height, camera_panorama
    from skyline.geoloc.projection import skyline_rows

    folder = tmp_path_factory.mktemp("dem")
    write_geotiff(peaks_dem(LAT, LON), folder / "N46E008.tif")
    dem = load_tiles(folder, LAT, LON, 30_000)
    pan = camera_panorama(
        dem,
        LAT,
        LON,
        camera_height(dem, LAT, LON),
        radius_m=30_000,
        n_azimuths=7200,
        min_distance_m=MIN_DISTANCE_M,
    )
    truth = (120.0, 8.0, 0.0)
    rows = skyline_rows(pan, truth, H, W, fov_from_focal(FOCAL, W)).astype(np.float64)
    sky = np.arange(H)[:, None] < rows[None, :]
    img = np.where(sky[..., None], np.uint8([200, 215, 235]), np.uint8([60, 75, 50]))
    return folder, img.astype(np.uint8), truth, dem.elevation_at(LON, LAT)


def _localize(capsys, *argv):
    status = main(["localize", *map(str, argv), "--radius-km", "30", "--quiet"])
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    return status, err


def test_localize_takes_position_and_focal_length_from_exif(scene, tmp_path, capsys):
    tiles, img, truth, ground = scene
    photo = tmp_path / "phone.jpg"
    # the EXIF's 35 mm focal length gives the photo's 700 px; its altitude 30 m above ground
    Image.fromarray(img).save(
        photo,
        quality=95,
        exif=exif_tags(lat=LAT, lon=LON, alt_m=ground + 30.0, focal_35mm=FOCAL * 36 / W),
    )
    out = tmp_path / "pose.json"
    status, err = _localize(capsys, photo, "--dem-dir", tiles, "--out", out)
    assert status == 0, err
    (rec,) = json.loads(out.read_text())
    assert (rec["position_source"], rec["focal_source"], rec["alt_source"]) == (
        "exif",
        "exif",
        "exif",
    )
    assert rec["lat"] == pytest.approx(LAT) and rec["lon"] == pytest.approx(LON)
    assert rec["alt_m"] == pytest.approx(ground + 30.0, abs=0.01)
    assert rec["yaw_deg"] == pytest.approx(truth[0], abs=0.3)
    # flags win: the focal length, and a height above the ground instead of the EXIF's
    status, err = _localize(
        capsys, photo, "--dem-dir", tiles, "--fov-deg", 50, "--height-m", 2, "--out", out
    )
    assert status == 0, err
    (rec,) = json.loads(out.read_text())
    assert (rec["position_source"], rec["focal_source"], rec["alt_source"]) == (
        "exif",
        "flag",
        "flag",
    )
    assert rec["fov_deg"] == pytest.approx(50.0)
    assert rec["alt_m"] == pytest.approx(ground + 2.0, abs=0.01)
    # a GPS altitude below the DEM's ground would bury the camera: 1.7 m above the ground
    Image.fromarray(img).save(
        photo,
        quality=95,
        exif=exif_tags(lat=LAT, lon=LON, alt_m=ground - 40.0, focal_35mm=FOCAL * 36 / W),
    )
    status, err = _localize(capsys, photo, "--dem-dir", tiles, "--out", out)
    (rec,) = json.loads(out.read_text())
    assert status == 0 and rec["alt_source"] == "default"
    assert rec["alt_m"] == pytest.approx(ground + 1.7, abs=0.01)


def test_localize_without_exif_says_what_is_missing(scene, tmp_path, capsys):
    tiles, img, _, _ = scene
    plain, half = tmp_path / "plain.png", tmp_path / "half.jpg"
    Image.fromarray(img).save(plain)
    Image.fromarray(img).save(half, exif=exif_tags(lat=LAT, lon=LON))
    out = tmp_path / "pose.parquet"
    status, err = _localize(capsys, plain, half, "--dem-dir", tiles, "--out", out)
    assert status == 2 and len(err) == 2 and not out.exists()
    assert err[0] == (
        f"skyline localize: {plain}: no GPS position (GPSLatitude, GPSLongitude) and no focal "
        "length (FocalLength with FocalPlaneXResolution, or FocalLengthIn35mmFilm) in its EXIF; "
        "give --lat and --lon, and --focal-px or --fov-deg"
    )
    assert err[1].startswith(f"skyline localize: {half}: no focal length")
    assert err[1].endswith("give --focal-px or --fov-deg")
    # a flag gives what the EXIF lacks; what it does not give is still named
    status, err = _localize(capsys, plain, "--dem-dir", tiles, "--lat", LAT, "--lon", LON)
    assert status == 2 and err == [
        f"skyline localize: {plain}: no focal length (FocalLength with FocalPlaneXResolution, or "
        "FocalLengthIn35mmFilm) in its EXIF; give --focal-px or --fov-deg"
    ]
    status, err = _localize(capsys, plain, "--dem-dir", tiles, "--lat", LAT)
    assert status == 2 and err == [
        "skyline localize: give both --lat and --lon, or neither (the EXIF's)"
    ]
