"""Every image the package reads or writes, in one place.

Reading goes through OpenImageIO: JPEG, PNG, TIFF and WebP at 8 or 16 bits,
OpenEXR float (camera RAW is developed by ``camera_raw``). Integer images can stay integers (``native``), which the fit
converts once, by table; everything else is float32 on OpenImageIO's 0-1 scale.

Writing encodes in memory with OpenCV and writes the bytes from Python:
OpenImageIO's writers do not survive a full disk (its JPEG writer ends the
process with libjpeg's "out of disk space?", PNG leaves a truncated file and
reports success, WebP spins forever). The pixels decode exactly as
OpenImageIO's files did (JPEG at the same quality, lossless WebP, PNG at
level 6). Only float OpenEXR, which OpenCV leaves out by default, is written
by OpenImageIO, every call checked. A write that fails is an ``OutputError``
naming the file.
"""

from dataclasses import dataclass, field
import os
import tempfile
import threading

import cv2
import numpy as np
import OpenImageIO as oiio

from .atomic import file_beside, write_file
from .errors import InputError, OutputError

JPEG_QUALITY = 98
ENCODED = ("jpg", "jpeg", "png", "webp", "tif", "tiff")  # written by OpenCV
# Integer pixel formats read as integers, with their numpy type and full scale.
INTEGER_TYPES = {"uint8": (np.uint8, 255.0), "uint16": (np.uint16, 65535.0)}
_OIIO_TYPES = {np.dtype(np.uint8): oiio.UINT8, np.dtype(np.uint16): oiio.UINT16, np.dtype(np.float32): oiio.FLOAT}

# Decoding threads inside OpenImageIO fight the build's reader thread for two cores.
oiio.attribute("threads", 1)

# Held by every pixel read and write, and by every fork: a child forked while another thread reads
# pixels copies OpenImageIO's thread-pool lock held, and its first read spins on it for ever (seen 1 in
# 200-4000 forks). The binding holds the GIL while it reads, so the lock serialises nothing that ran at once.
_PIXELS = threading.Lock()
os.register_at_fork(before=_PIXELS.acquire, after_in_parent=_PIXELS.release, after_in_child=_PIXELS.release)


@dataclass(frozen=True)
class ImageInfo:
    """What an image's header says: pixels, channels, the pixel format
    (``bits``: 'uint8', 'uint16', 'half', 'float' ...), the colour space
    it names ('' when it names none) and its other metadata (EXIF ...) by name."""

    width: int
    height: int
    channels: int
    bits: str
    colorspace: str
    metadata: dict = field(default_factory=dict, compare=False)


def decoded_type(bits):
    """(numpy dtype, full scale) in which images of pixel format ``bits``
    are decoded natively: 8- and 16-bit stay integers, the rest is float32."""
    return INTEGER_TYPES.get(bits, (np.float32, 1.0))


def image_info(path):
    """The ImageInfo of an image file; InputError if it does not decode or has no pixels."""
    inp = _open(path)
    spec = inp.spec()
    inp.close()
    if spec.width <= 0 or spec.height <= 0:
        raise InputError(path, "image has no pixels")
    return ImageInfo(spec.width, spec.height, spec.nchannels, str(spec.format),
                     spec.getattribute("oiio:ColorSpace") or "", {a.name: a.value for a in spec.extra_attribs})


def read_image(path, channels=None, dtype=np.float32):
    """One whole image, (H, W, C).

    channels: how many to read (default all). dtype: np.float32 (0-1 for
    integer files), np.uint8, np.uint16, or None for the file's own integer
    type (``decoded_type``).
    """
    inp = _open(path)
    spec = inp.spec()
    count = spec.nchannels if channels is None else min(channels, spec.nchannels)
    dtype = decoded_type(str(spec.format))[0] if dtype is None else dtype
    try:
        with _PIXELS:
            pixels = inp.read_image(0, 0, 0, count, _OIIO_TYPES[np.dtype(dtype)])
        failed = pixels is None or pixels.size == 0 or inp.has_error
        message = decode_error(inp.geterror(), path) if inp.has_error else "corrupt data"
    finally:
        inp.close()
    if failed:
        raise InputError(path, f"cannot decode image ({message})")
    return pixels.reshape(spec.height, spec.width, -1)


def read_tile(path):
    """(h, w, 3) uint8 pixels of one tile; InputError if missing or corrupt."""
    if not os.path.exists(path):
        raise InputError(path, "tile is missing")
    try:
        return read_image(path, 3, np.uint8)[..., :3]
    except InputError as e:
        raise InputError(path, e.message.replace("image", "tile", 1)) from None  # "cannot decode tile (why)"


def decode_tile(data, where, fmt):
    """(h, w, 3) uint8 pixels of one tile held in memory (a tile of a tarzoom
    file), decoded by the same reader as ``read_tile`` (through a scratch
    file: OpenImageIO's Python binding reads files only); InputError naming ``where``."""
    with tempfile.NamedTemporaryFile(suffix=f".{fmt}") as f:
        f.write(data)
        f.flush()
        try:
            return read_image(f.name, 3, np.uint8)[..., :3]
        except InputError as e:
            raise InputError(where, e.message.replace("image", "tile", 1)) from None


class RowReader:
    """An image held open to read bands of rows from, top to bottom."""

    def __init__(self, path):
        self.path = path
        self.input = oiio.ImageInput.open(path)

    def rows(self, y0, y1, channels, dtype):
        """(y1 - y0, W, channels) of rows y0..y1 as ``dtype``; InputError if they do not decode."""
        inp = self.input
        if inp is None:
            raise InputError(self.path, f"cannot decode image ({decode_error(path=self.path)})")
        with _PIXELS:
            pixels = inp.read_scanlines(0, 0, y0, y1, 0, 0, channels, _OIIO_TYPES[np.dtype(dtype)])
        if pixels is None or pixels.size == 0 or inp.has_error:
            message = decode_error(inp.geterror(), self.path) if inp.has_error else "corrupt data"
            raise InputError(self.path, f"cannot decode image rows {y0}-{y1} ({message})")
        return pixels.reshape(y1 - y0, -1, channels)

    def close(self):
        if self.input is not None:
            self.input.close()
            self.input = None


def decode_error(text=None, path=None):
    """The last line of an OpenImageIO error, without the file name it repeats."""
    lines = (oiio.geterror() if text is None else text).strip().splitlines()
    line = lines[-1] if lines else "unknown format"
    if path:
        line = line.replace(f' ("{path}")', "").replace(f'"{path}" ', "").replace(path, "the file")
    return line


def _open(path):
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise InputError(path, f"cannot decode image ({decode_error(path=path)})")
    return inp


def image_bytes(pixels, ext, quality=JPEG_QUALITY, full_chroma=True, fast=False):
    """(H, W, C) uint8 or uint16 pixels (C = 1, 3 or 4; RGB order) as the
    bytes of a ``ext`` file: JPEG at ``quality`` (full-resolution chroma
    unless ``full_chroma`` is False: tiles' chroma holds coefficients, not
    colour), lossless WebP, PNG (packed quickly rather than tightly when
    ``fast``), uncompressed TIFF. ValueError for other suffixes."""
    ext = ext.lower().lstrip(".")
    if ext not in ENCODED:
        raise ValueError(f"cannot write .{ext} images (known: {', '.join(ENCODED)}, exr)")
    if ext in ("jpg", "jpeg") and pixels.ndim == 3 and pixels.shape[2] == 4:
        pixels = pixels[..., :3]  # JPEG has no alpha
    ok, data = cv2.imencode(f".{ext}", opencv_order(pixels), _parameters(ext, quality, full_chroma, fast))
    if not ok:
        raise ValueError(f"OpenCV could not encode a {pixels.shape} {pixels.dtype} image as .{ext}")
    return data.tobytes()


def decoded_grey(data):
    """(H, W) uint8 of a greyscale image held in memory (a .ptm file's JPEG
    stream), or None if it does not decode."""
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_GRAYSCALE)


def write_image(path, pixels, quality=JPEG_QUALITY, full_chroma=True, fast=False):
    """Write pixels as the image file ``path`` names by its suffix, atomically:
    (H, W, C) uint8 or uint16 for JPEG, PNG, WebP and TIFF; float32 for
    OpenEXR. ``fast``: a PNG packed quickly, for files read once (synthetic
    frames). OutputError (naming ``path``) if it cannot be written."""
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext == "exr":
        _write_exr(path, np.ascontiguousarray(pixels, np.float32))
        return
    try:
        data = image_bytes(pixels, ext, quality, full_chroma, fast)
    except ValueError as e:
        raise OutputError(path, str(e)) from None
    write_file(path, [data])


def write_tile(path, pixels, fmt, quality=JPEG_QUALITY, full_chroma=True):
    """Write (h, w, 3) uint8 pixels as one tile inside a folder being built
    (the folder is swapped in whole: the tile itself needs no atomic rename)."""
    data = image_bytes(pixels, fmt, quality, full_chroma)
    with open(path, "wb") as f:
        f.write(data)


def jpeg_round_trip(pixels, quality, full_chroma=True):
    """(h, w, 3) uint8: the pixels that ``pixels`` decode to as a JPEG tile at
    ``quality``, coded in memory without the fitted Huffman tables (they change
    the bytes, not the pixels)."""
    parameters = _parameters("jpg", quality, full_chroma)[:-2]
    ok, data = cv2.imencode(".jpg", opencv_order(pixels), parameters)
    if not ok:
        raise OutputError("(memory)", "OpenCV could not encode a JPEG")
    return cv2.imdecode(data, cv2.IMREAD_COLOR)[..., ::-1]


def _write_exr(path, pixels):
    channels = pixels.shape[2] if pixels.ndim == 3 else 1
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], channels, oiio.FLOAT)
    with file_beside(path) as tmp:
        out = oiio.ImageOutput.create("exr")
        if out is None or not out.open(tmp, spec):
            raise OutputError(path, f"cannot write ({decode_error(path=tmp)})")
        with _PIXELS:
            written = out.write_image(pixels)
        closed = out.close()
        if not (written and closed):
            raise OutputError(path, f"cannot write ({out.geterror().strip() or 'OpenEXR writer failed'})")


def _parameters(ext, quality, full_chroma, fast=False):
    if ext in ("jpg", "jpeg"):
        sampling = cv2.IMWRITE_JPEG_SAMPLING_FACTOR_444 if full_chroma else cv2.IMWRITE_JPEG_SAMPLING_FACTOR_420
        # Huffman tables fitted to the image: the same pixels in 22-24 % fewer
        # bytes on SynthRTI's faces, where half of a small tile was its standard tables.
        return [cv2.IMWRITE_JPEG_QUALITY, int(quality), cv2.IMWRITE_JPEG_SAMPLING_FACTOR, sampling,
                cv2.IMWRITE_JPEG_OPTIMIZE, 1]
    if ext == "webp":
        return [cv2.IMWRITE_WEBP_QUALITY, 101]  # above 100: lossless
    if ext == "png":
        # zlib level 4 writes a 1 Mpx render or a 16-bit normal map 2-3x faster than 6,
        # in 3-7 % more bytes; level 1 a 512 px camera frame 3-4x faster, in 5-25 % more
        return [cv2.IMWRITE_PNG_COMPRESSION, 1 if fast else 4]
    return [cv2.IMWRITE_TIFF_COMPRESSION, 1]  # none: written in milliseconds


def opencv_order(pixels):
    """OpenCV's channel order, contiguous (one copy at most: OpenCV copies any other layout again)."""
    channels = pixels.shape[2] if pixels.ndim == 3 else 1
    if channels == 3:
        if pixels[..., ::-1].flags.c_contiguous:  # a view of BGR bytes already
            return pixels[..., ::-1]
        out = np.empty(pixels.shape, pixels.dtype)  # a channel at a time: 5x faster than copying the reversed view
        for c in range(3):
            out[..., c] = pixels[..., 2 - c]
        return out
    if channels == 4:
        return pixels[..., [2, 1, 0, 3]]
    return np.ascontiguousarray(pixels).reshape(pixels.shape[0], pixels.shape[1])
