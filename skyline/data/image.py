"""Image loading, checking and conversion for any bit depth and channel layout."""

import os
import re
import warnings
from pathlib import Path

import cv2
import numpy as np

from skyline.errors import BadInputError

#: Smallest image :func:`check_image` accepts, ``(height, width)``: the thesis's 16x16
#: patches (3.4.1) need room on both sides of the skyline, and a strip of a few rows has
#: no skyline to find (a 1388x1 or 3x3 "photo" must not get a ``horizon`` verdict).
MIN_SIZE = (32, 32)
#: Largest pixel count :func:`check_image` and ``load_image(max_pixels=...)`` accept: 100
#: megapixels, about 8 GB of float64 maps in the detector, well above any camera photo.
MAX_PIXELS = 100_000_000
#: Image dtypes the library reads (``to_gray`` scales integers by their maximum).
IMAGE_DTYPES = ("uint8", "uint16", "float16", "float32", "float64")


def check_image(image, source="image", min_size=MIN_SIZE, max_pixels=MAX_PIXELS):
    """Check that ``image`` is a photo the detector can work on; return it as an array.

    Accepted: ``(H, W)`` grey or ``(H, W, C)`` with ``C`` in 1 (grey), 3 (RGB) or 4
    (RGBA), dtype uint8, uint16 or float (finite values), at least ``min_size`` and at
    most ``max_pixels`` pixels. Anything else raises :class:`BadInputError` whose message
    starts with ``source`` (the file name, or ``"image"`` for an array) and says what is
    wrong, before any work is done (the input is not modified).

    Parameters
    ----------
    image : array_like
    source : str
        What an error names.
    min_size : int
        Least height and width (pixels).
    max_pixels : int
        Most pixels.

    Returns
    -------
    ndarray
        The image (not a copy when it was an array).
    """
    if not isinstance(image, np.ndarray):
        try:
            image = np.asarray(image)
        except (ValueError, TypeError) as exc:
            raise BadInputError(source, f"not an image array ({exc})") from None
    if image.dtype.name not in IMAGE_DTYPES:
        raise BadInputError(
            source,
            f"image dtype {image.dtype} is not supported (use one of {', '.join(IMAGE_DTYPES)})",
        )
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] not in (1, 3, 4)):
        raise BadInputError(
            source,
            f"image shape {image.shape} is not (H, W) grey or (H, W, C) with 1, 3 or 4 channels",
        )
    h, w = image.shape[:2]
    if h * w == 0:
        raise BadInputError(source, f"image is empty (shape {image.shape})")
    if h < min_size[0] or w < min_size[1]:
        raise BadInputError(
            source,
            f"image is {h}x{w} pixels, smaller than the minimum "
            f"{min_size[0]}x{min_size[1]} (height x width)",
        )
    if h * w > max_pixels:
        raise BadInputError(
            source, f"image has {h * w} pixels ({h}x{w}), more than the maximum {max_pixels}"
        )
    if image.dtype.kind == "f" and not np.isfinite(image).all():
        raise BadInputError(source, "image has NaN or infinite values")
    return image


#: The EXIF orientation tag (0x0112) and, for each of its values 2-8, the numpy steps that
#: turn the stored pixels upright as a viewer shows them (EXIF 2.3, 4.6.4 A; the same
#: mapping as Pillow's ``ImageOps.exif_transpose``). ``np.rot90`` turns counter-clockwise.
_ORIENTATION_TAG = 0x0112
_UPRIGHT = {
    2: lambda a: a[:, ::-1],  # mirrored left-right
    3: lambda a: a[::-1, ::-1],  # turned 180 degrees
    4: lambda a: a[::-1],  # mirrored top-bottom
    5: lambda a: np.swapaxes(a, 0, 1),  # mirrored along the main diagonal
    6: lambda a: np.rot90(a, -1),  # stored turned 90 degrees counter-clockwise
    7: lambda a: np.swapaxes(a, 0, 1)[::-1, ::-1],
    8: lambda a: np.rot90(a, 1),  # stored turned 90 degrees clockwise
}


def _exif_value(im):
    """The orientation tag (1-8) of an open Pillow image, 1 when it has none."""
    from PIL import Image

    if im.format in ("PNG", "WEBP"):
        # their getexif() decodes the whole image to look for a late chunk (16 ms a Web
        # photo); the EXIF chunk before the pixels is read with the header
        raw = im.info.get("exif")
        if not raw:
            return 1
        exif = Image.Exif()
        exif.load(raw)
    else:  # JPEG, TIFF, ...: the tags come with the header
        exif = im.getexif()
    try:
        value = int(exif.get(_ORIENTATION_TAG, 1))
    except (TypeError, ValueError):
        return 1
    return value if 1 <= value <= 8 else 1


def _header(path):
    """``((width, height), orientation, pixels)`` from one read of the file header, without
    decoding the pixels: the size refuses a decompression bomb before it is decoded, the
    orientation turns the photo upright after. When Pillow refuses the file as a
    decompression bomb (more than twice ``PIL.Image.MAX_IMAGE_PIXELS``), the size is None and
    ``pixels`` the count its message gives (else None); ``(None, 1, None)`` when Pillow cannot
    tell."""
    try:
        from PIL import Image
    except ImportError:  # Pillow comes with matplotlib; without it: decoded size, as stored
        return None, 1, None
    try:
        with warnings.catch_warnings():  # the size is checked against our own limit
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(path)
        with im:
            size = im.size
            try:
                orientation = _exif_value(im)
            except Exception:  # noqa: BLE001 - unreadable EXIF: the pixels as stored
                orientation = 1
            return size, orientation, size[0] * size[1]
    except Image.DecompressionBombError as exc:
        # "Image size (N pixels) exceeds limit of M pixels, ...": Pillow read the header
        found = re.search(r"\((\d+) pixels\)", str(exc))
        return None, 1, int(found.group(1)) if found else None
    except Exception:  # noqa: BLE001 - not readable by Pillow: OpenCV decides below
        return None, 1, None


def _opencv_max_pixels():
    """The most pixels OpenCV's decoders accept (``OPENCV_IO_MAX_IMAGE_PIXELS``, default
    2^30): above it ``cv2.imdecode`` fails with an assertion instead of decoding."""
    try:
        return int(os.environ.get("OPENCV_IO_MAX_IMAGE_PIXELS", 1 << 30))
    except ValueError:
        return 1 << 30


def exif_orientation(path):
    """The EXIF orientation of an image file (1-8), 1 when it has none or cannot tell.

    Phone cameras store a photo as the sensor saw it and record in this tag how it must be
    turned to stand upright; a skyline searched in the stored pixels of a photo taken in
    portrait would be searched sideways.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    int
    """
    return _header(path)[1]


def upright(image, orientation):
    """``image`` turned upright for its EXIF ``orientation`` (1-8; 1 and unknown values:
    unchanged). Returns a new C-contiguous array unless nothing is to be done.

    Parameters
    ----------
    image : ndarray (H, W) or (H, W, C)
    orientation : int

    Returns
    -------
    ndarray
    """
    step = _UPRIGHT.get(int(orientation))
    return image if step is None else np.ascontiguousarray(step(image))


def load_image(path, max_pixels=None, orient=True):
    """Read an image file (grey, RGB, RGBA; 8 or 16 bit), turned upright by its EXIF
    orientation as a photo viewer shows it.

    Parameters
    ----------
    path : str or Path
    max_pixels : int, optional
        Refuse images with more pixels, checked from the file header before decoding (a
        decompression bomb is never decoded).
    orient : bool
        Apply the file's EXIF orientation (:func:`exif_orientation`, :func:`upright`), so
        that rows and columns are those of the photo as it is shown; False: the pixels
        as stored.

    Returns
    -------
    ndarray (H, W) or (H, W, C)
        Colour channels in RGB(A) order, the file's dtype.

    Raises
    ------
    BadInputError
        Naming the file when it is missing, a folder, empty, unreadable, truncated or too
        large.
    """
    path = Path(path)
    if path.is_dir():
        raise BadInputError(path, "is a folder, not an image file")
    if not path.is_file():
        raise BadInputError(path, "file does not exist")
    if path.stat().st_size == 0:
        raise BadInputError(path, "file is empty")
    # one header read for both the size check and the orientation: a size OpenCV would
    # refuse (a header declaring 100000 x 100000) is refused here, before any decoding
    size, orientation, pixels = _header(path)
    limit = _opencv_max_pixels() if max_pixels is None else min(max_pixels, _opencv_max_pixels())
    if pixels is not None and pixels > limit:
        shape = f" ({size[1]}x{size[0]})" if size is not None else ""
        raise BadInputError(
            path,
            f"image has {pixels} pixels{shape}, more than the maximum {limit}"
            + ("" if max_pixels is not None and limit == max_pixels else " OpenCV decodes"),
        )
    try:
        data = np.fromfile(path, dtype=np.uint8)
    except OSError as exc:
        raise BadInputError(path, f"cannot be read ({exc.strerror or exc})") from None
    try:
        image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
    except cv2.error as exc:  # a header Pillow cannot read that OpenCV's decoder refuses
        what = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
        raise BadInputError(path, f"not a readable image (OpenCV: {what})") from None
    if image is None or image.size == 0:
        raise BadInputError(path, "not a readable image (corrupt or unsupported format)")
    if _looks_truncated(path, data):
        raise BadInputError(path, "image data is truncated")
    if image.ndim == 3:
        if image.shape[2] == 4:
            image = cv2.cvtColor(image, cv2.COLOR_BGRA2RGBA)
        elif image.shape[2] == 3:
            image = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    # IMREAD_UNCHANGED keeps the bit depth and alpha but, unlike IMREAD_COLOR, ignores the
    # EXIF orientation: applied here, the same for every depth and channel layout
    if orient:
        image = upright(image, orientation)
    return image


def _looks_truncated(path, data):
    """OpenCV decodes truncated PNG/JPEG files partially without failing; check the end markers."""
    suffix = path.suffix.lower()
    if suffix == ".png":
        return bytes(data[-8:-4]) != b"IEND"
    if suffix in (".jpg", ".jpeg"):
        tail = bytes(data[-4:])
        return b"\xff\xd9" not in tail
    return False


def to_gray(image):
    """Convert any image to float64 grey levels in [0, 1].

    Integer images are scaled by their dtype's maximum (so 16-bit inputs work); RGB(A)
    uses the ITU-R BT.601 luma weights that MATLAB's ``rgb2gray`` uses (the thesis's
    implementation was in MATLAB); alpha is ignored. Float images are taken as grey
    levels already (not rescaled).

    Parameters
    ----------
    image : array_like (H, W) or (H, W, C)
        Grey, RGB or RGBA; any integer or float dtype.

    Returns
    -------
    ndarray of float64 (H, W)
        A new array, or for a C-contiguous float64 ``(H, W)`` image a read-only view of
        it (no copy: the stages of one detection share one conversion).
    """
    image = np.asarray(image)
    if image.dtype == np.float64 and image.ndim == 2 and image.flags.c_contiguous:
        # already grey: a read-only view instead of a copy, so that the stages of one
        # detection share one conversion (skyline.detection) and none can modify it
        view = image.view()
        view.flags.writeable = False
        return view
    if np.issubdtype(image.dtype, np.integer):
        scaled = image.astype(np.float64) / float(np.iinfo(image.dtype).max)
    else:
        scaled = image.astype(np.float64)
    if scaled.ndim == 3:
        if scaled.shape[2] == 1:
            scaled = scaled[..., 0]
        else:
            scaled = scaled[..., :3] @ np.array([0.2989, 0.5870, 0.1140])
    elif scaled.ndim != 2:
        raise ValueError(f"expected an (H, W) or (H, W, C) image, got shape {image.shape}")
    return scaled


def clahe(gray, clip_limit=2.0, tiles=8):
    """Contrast-limited adaptive histogram equalization of a grey image (Zuiderveld 1994).

    The grey levels are quantized to 8 bits and equalized in ``tiles`` x ``tiles`` tiles
    of the image, each tile's histogram clipped at ``clip_limit`` times its mean bin before
    its mapping is built, the mappings blended bilinearly between tile centres (OpenCV's
    ``createCLAHE``). A faint far ridge whose grey differs from the sky by a few levels
    gets the contrast of a near one, while a tile of flat sky stays flat (the clip).
    Ours: the context method's patch CNN sees the equalized grey (docs/context-detector.md).

    Parameters
    ----------
    gray : array_like (H, W)
        Grey levels in [0, 1] (:func:`to_gray`).
    clip_limit : float
        Histogram clip, in multiples of the mean bin count (> 0).
    tiles : int
        Tiles per side.

    Returns
    -------
    ndarray of float64 (H, W)
        Equalized grey levels in [0, 1] (multiples of 1/255); a new array.
    """
    if not float(clip_limit) > 0:
        raise ValueError(f"clip_limit must be > 0, got {clip_limit}")
    if int(tiles) < 1:
        raise ValueError(f"tiles must be >= 1, got {tiles}")
    g = np.asarray(gray, dtype=np.float64)
    if g.ndim != 2:
        raise ValueError(f"expected a grey (H, W) image, got shape {g.shape}")
    g8 = np.clip(g * 255.0 + 0.5, 0, 255).astype(np.uint8)  # rounded to the nearest level
    out = cv2.createCLAHE(clipLimit=float(clip_limit), tileGridSize=(int(tiles), int(tiles))).apply(
        g8
    )
    return out.astype(np.float64) / 255.0


def to_rgb8(image):
    """Convert any image to uint8 RGB (for overlays and colour features).

    Parameters
    ----------
    image : array_like (H, W) or (H, W, C)
        Grey, RGB or RGBA; uint8, other integers (scaled by their maximum) or float in
        [0, 1].

    Returns
    -------
    ndarray of uint8 (H, W, 3)
    """
    image = np.asarray(image)
    if np.issubdtype(image.dtype, np.integer) and image.dtype != np.uint8:
        image = (
            (image.astype(np.float64) / np.iinfo(image.dtype).max * 255.0).round().astype(np.uint8)
        )
    elif np.issubdtype(image.dtype, np.floating):
        image = (np.clip(image, 0.0, 1.0) * 255.0).round().astype(np.uint8)
    if image.ndim == 2:
        return np.repeat(image[..., None], 3, axis=2)
    if image.shape[2] == 1:
        return np.repeat(image, 3, axis=2)
    return np.ascontiguousarray(image[..., :3])
