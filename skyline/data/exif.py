"""The camera a photo's EXIF records: its GPS position and its focal length in pixels.

Phones and many cameras store the position (the GPS IFD: ``GPSLatitude`` /
``GPSLongitude`` with their ``Ref``, ``GPSAltitude`` with ``GPSAltitudeRef``) and the focal
length (the Exif IFD: ``FocalLength`` in mm with the sensor's ``FocalPlaneXResolution`` and
``FocalPlaneResolutionUnit``, or ``FocalLengthIn35mmFilm``), which is what ``skyline
localize`` needs besides the DEM. Read with Pillow from the file header, without decoding
the pixels.
"""

from __future__ import annotations

import math
from pathlib import Path

from skyline.errors import BadInputError

__all__ = ["camera_from_exif", "FILM_WIDTH_MM"]

#: The long side of a 35 mm film frame (36 x 24 mm), to which ``FocalLengthIn35mmFilm``
#: refers: the photo's long side spans it.
FILM_WIDTH_MM = 36.0

_GPS_IFD = 0x8825
_EXIF_IFD = 0x8769
# GPS IFD tags (EXIF 2.3, 4.6.6)
_LAT_REF, _LAT, _LON_REF, _LON, _ALT_REF, _ALT = 1, 2, 3, 4, 5, 6
# Exif IFD tags (EXIF 2.3, 4.6.5)
_FOCAL_LENGTH = 0x920A
_FOCAL_35MM = 0xA405
_FOCAL_PLANE_X = 0xA20E
_FOCAL_PLANE_UNIT = 0xA210
_PIXEL_X = 0xA002
# FocalPlaneResolutionUnit: 2 inch (the default), 3 cm; 4 mm and 5 um are written by some
# cameras though EXIF 2.3 names only 2 and 3
_UNIT_MM = {2: 25.4, 3: 10.0, 4: 1.0, 5: 0.001}


def _number(value):
    """A finite float from an EXIF rational / integer (or None)."""
    try:
        x = float(value)
    except (TypeError, ValueError, ZeroDivisionError):
        return None
    return x if math.isfinite(x) else None


def _degrees(dms, ref, negative):
    """Decimal degrees from the (degrees, minutes, seconds) rationals and their reference
    letter (``negative``: the letter of the southern / western half)."""
    try:
        parts = [_number(v) for v in dms]
    except TypeError:  # a single number instead of three
        parts = [_number(dms)]
    if not parts or any(p is None for p in parts):
        return None
    value = sum(p / 60.0**i for i, p in enumerate(parts[:3]))
    if isinstance(ref, bytes):
        ref = ref.decode("ascii", "replace")
    if str(ref or "").strip().upper().startswith(negative):
        value = -value
    return value


def camera_from_exif(path):
    """The GPS position and the focal length (in pixels) in the EXIF of a photo file.

    The focal length in pixels comes from ``FocalLength`` (mm) times the sensor's
    ``FocalPlaneXResolution`` (pixels per ``FocalPlaneResolutionUnit``), scaled by the stored
    width over ``PixelXDimension`` when the photo was resized after it was taken; failing
    that from ``FocalLengthIn35mmFilm``, the 35 mm equivalent: the photo's long side spans
    the 36 mm of the film frame's long side (:data:`FILM_WIDTH_MM`). Either is independent of
    the EXIF orientation (square pixels). A value that is absent, zero or not a number is
    None.

    Parameters
    ----------
    path : str or Path
        A photo (JPEG, TIFF, PNG, WebP, HEIF where Pillow reads it).

    Returns
    -------
    dict
        ``lat``, ``lon`` (degrees WGS84, north and east positive), ``alt_m`` (m above sea
        level, negative below), ``focal_px`` (pixels of the photo as stored), each a float or
        None, and ``focal_tag``: the tag the focal length came from
        (``"FocalPlaneXResolution"``, ``"FocalLengthIn35mmFilm"``) or None.

    Raises
    ------
    BadInputError
        Naming the file when it is missing or Pillow cannot read it as an image.

    Examples
    --------
    A photo without EXIF has no camera:

    >>> import tempfile
    >>> from pathlib import Path
    >>> from PIL import Image
    >>> path = Path(tempfile.mkdtemp()) / "plain.jpg"
    >>> Image.new("RGB", (64, 48)).save(path)
    >>> camera_from_exif(path)["lat"] is None
    True
    """
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "file does not exist")
    try:
        with Image.open(path) as im:
            width, height = im.size
            if im.format in ("PNG", "WEBP"):
                # their getexif() decodes the whole image to look for a late chunk; the
                # EXIF chunk before the pixels comes with the header
                exif = Image.Exif()
                if im.info.get("exif"):
                    exif.load(im.info["exif"])
            else:  # JPEG, TIFF, ...: the tags come with the header
                exif = im.getexif()
            gps = dict(exif.get_ifd(_GPS_IFD))
            tags = dict(exif.get_ifd(_EXIF_IFD))
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise BadInputError(path, f"cannot read its EXIF ({exc})") from None
    out = dict(lat=None, lon=None, alt_m=None, focal_px=None, focal_tag=None)
    if _LAT in gps and _LON in gps:
        lat = _degrees(gps[_LAT], gps.get(_LAT_REF), "S")
        lon = _degrees(gps[_LON], gps.get(_LON_REF), "W")
        # 0, 0 is what some cameras write without a fix
        if lat is not None and lon is not None and abs(lat) <= 90 and abs(lon) <= 180:
            if (lat, lon) != (0.0, 0.0):
                out["lat"], out["lon"] = lat, lon
    alt = _number(gps.get(_ALT))
    if alt is not None and out["lat"] is not None:
        ref = gps.get(_ALT_REF, 0)
        below = ref in (1, b"\x01") or _number(ref) == 1
        out["alt_m"] = -alt if below else alt
    focal_mm = _number(tags.get(_FOCAL_LENGTH))
    per_unit = _number(tags.get(_FOCAL_PLANE_X))
    unit = _UNIT_MM.get(int(_number(tags.get(_FOCAL_PLANE_UNIT, 2)) or 0))
    if focal_mm and focal_mm > 0 and per_unit and per_unit > 0 and unit:
        focal_px = focal_mm * per_unit / unit
        taken = _number(tags.get(_PIXEL_X))
        if taken and taken > 0:
            # the resolution is of the sensor's frame; a resized photo has fewer pixels.
            # PixelXDimension is the stored width whatever the orientation tag says
            focal_px *= width / taken
        out["focal_px"], out["focal_tag"] = focal_px, "FocalPlaneXResolution"
    else:
        f35 = _number(tags.get(_FOCAL_35MM))
        if f35 and f35 > 0:
            out["focal_px"] = f35 * max(width, height) / FILM_WIDTH_MM
            out["focal_tag"] = "FocalLengthIn35mmFilm"
    return out
