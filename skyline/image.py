"""Image loading and conversion for any bit depth and channel layout."""

from pathlib import Path

import cv2
import numpy as np

from .errors import BadInputError


def load_image(path):
    """Read an image file as stored (grey, RGB, RGBA; 8 or 16 bit).

    Returns an array of shape ``(H, W)`` or ``(H, W, C)`` with colour channels in RGB
    order. Raises :class:`BadInputError` naming the file when it is missing, empty,
    unreadable or truncated.
    """
    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "file does not exist")
    if path.stat().st_size == 0:
        raise BadInputError(path, "file is empty")
    data = np.fromfile(path, dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
    if image is None or image.size == 0:
        raise BadInputError(path, "not a readable image (corrupt or unsupported format)")
    if _looks_truncated(path, data):
        raise BadInputError(path, "image data is truncated")
    if image.ndim == 3:
        if image.shape[2] == 4:
            image = cv2.cvtColor(image, cv2.COLOR_BGRA2RGBA)
        elif image.shape[2] == 3:
            image = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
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
    implementation was in MATLAB); alpha is ignored.
    """
    image = np.asarray(image)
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


def to_rgb8(image):
    """Convert any image to uint8 RGB ``(H, W, 3)`` (for overlays and colour features)."""
    image = np.asarray(image)
    if np.issubdtype(image.dtype, np.integer) and image.dtype != np.uint8:
        image = (image.astype(np.float64) / np.iinfo(image.dtype).max * 255.0).round().astype(np.uint8)
    elif np.issubdtype(image.dtype, np.floating):
        image = (np.clip(image, 0.0, 1.0) * 255.0).round().astype(np.uint8)
    if image.ndim == 2:
        return np.repeat(image[..., None], 3, axis=2)
    if image.shape[2] == 1:
        return np.repeat(image, 3, axis=2)
    return np.ascontiguousarray(image[..., :3])
