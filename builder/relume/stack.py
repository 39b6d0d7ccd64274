"""Reading a capture stack: a ``.lp`` light file and its images, in bands of rows.

Images are decoded through OpenImageIO (JPEG, PNG, TIFF at 8 or 16 bits,
OpenEXR float) and handed on as float32, normalised to [0, 1] for integer
formats and as stored for float formats. The whole stack is never held at
once: ``bands`` yields a few rows of every image at a time, so memory depends
on the band height, not on the number or size of the images.
"""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
import os

import numpy as np
import OpenImageIO as oiio

from .encoding import detect
from .errors import InputError
from .lights import read_lp
from .progress import warn

BAND_BYTES = 48 * 2**20  # one band of the whole stack as float32: small enough to stay near the cache

# Decoding threads inside OpenImageIO fight the reader thread for two cores.
oiio.attribute("threads", 1)


@dataclass(frozen=True)
class Stack:
    """A checked stack: every image exists, decodes, and has the same shape.

    paths: image paths in light-file order.
    lights: (N, 3) unit light directions.
    width, height: pixels; channels: 3 (colour) or 1 (grey) as fitted.
    """

    lp_path: str
    paths: tuple
    lights: np.ndarray
    width: int
    height: int
    channels: int
    bits: str
    encoding: str  # 'srgb' or 'linear' (see encoding.detect)
    non_finite: str = "error"  # NaN or infinite samples: 'error', or 'zero' (set to 0, reported)
    reported: set = field(default_factory=set, compare=False)  # images whose non-finite pixels were reported

    @property
    def count(self):
        return len(self.paths)


def find_lp(stack):
    """The ``.lp`` file of STACK: the file itself, or the one in a folder."""
    if os.path.isdir(stack):
        found = sorted(f for f in os.listdir(stack) if f.lower().endswith(".lp"))
        if not found:
            raise InputError(stack, "folder holds no .lp light file")
        if len(found) > 1:
            raise InputError(stack, f"folder holds {len(found)} .lp files ({', '.join(found)}); name one")
        return os.path.join(stack, found[0])
    if not os.path.exists(stack):
        raise InputError(stack, "no such file or folder")
    if not stack.lower().endswith(".lp"):
        raise InputError(stack, "expected a .lp light file or a folder holding one")
    return stack


def stack_files(stack):
    """(parsed .lp, image paths in its order) of a stack, without opening an image."""
    lp = read_lp(find_lp(stack))
    folder = os.path.dirname(os.path.abspath(lp.path))
    listing = _listing(folder)
    return lp, [_resolve(lp, folder, listing, name, line) for name, line in zip(lp.names, lp.lines)]


NON_FINITE = ("error", "zero")


def open_stack(stack, encoding="auto", non_finite="error"):
    """Find, parse and check a stack without decoding its pixels.

    encoding: 'auto' (from the first image's metadata), 'srgb' or 'linear'.
    non_finite: what NaN or infinite samples of float images get: 'error'
    (the build stops, naming the image), or 'zero' (set to 0, with a warning
    per image).
    """
    lp, paths = stack_files(stack)
    specs = [_spec(p) for p in paths]
    first = specs[0]
    for path, spec in zip(paths[1:], specs[1:]):
        if (spec.width, spec.height) != (first.width, first.height):
            raise InputError(path, f"image is {spec.width}x{spec.height}, but {os.path.basename(paths[0])} is {first.width}x{first.height}")
        if spec.nchannels != first.nchannels:
            raise InputError(path, f"image has {spec.nchannels} channels, but {os.path.basename(paths[0])} has {first.nchannels}")
    channels = 3 if first.nchannels >= 3 else 1
    if encoding == "auto":
        encoding = detect(first.getattribute("oiio:ColorSpace"), str(first.format) not in INTEGER_PEAKS)
    return Stack(lp.path, tuple(paths), lp.directions, first.width, first.height, channels, str(first.format),
                 encoding, non_finite)


def _listing(folder):
    try:
        return {name.lower(): name for name in os.listdir(folder)}
    except OSError as e:
        raise InputError(folder, f"cannot list folder ({e.strerror})")


def _resolve(lp, folder, listing, name, line):
    exact = os.path.join(folder, name)
    if os.path.isfile(exact):
        return exact
    other_case = listing.get(name.lower())
    if other_case:
        return os.path.join(folder, other_case)
    raise InputError(lp.path, f"image {name!r} not found in {folder}", line)


def _spec(path):
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise InputError(path, f"cannot decode image ({oiio_error(path=path)})")
    spec = inp.spec()
    inp.close()
    if spec.width <= 0 or spec.height <= 0:
        raise InputError(path, "image has no pixels")
    return spec


def oiio_error(text=None, path=None):
    """The last line of an OpenImageIO error, without the file name it repeats."""
    lines = (oiio.geterror() if text is None else text).strip().splitlines()
    line = lines[-1] if lines else "unknown format"
    if path:
        line = line.replace(f' ("{path}")', "").replace(f'"{path}" ', "").replace(path, "the file")
    return line


def band_rows(stack, budget=BAND_BYTES):
    """Rows per band so that one band of the whole stack fits the budget."""
    row = stack.count * stack.width * stack.channels * 4
    return int(max(1, min(stack.height, budget // row)))


# Pixel formats decoded as integers, with their full scale; all others as float.
INTEGER_PEAKS = {"uint8": 255.0, "uint16": 65535.0}


def native_type(stack):
    """(numpy dtype, OpenImageIO type, peak) in which the stack is decoded:
    8- and 16-bit images stay integers (divided by ``peak`` only when the fit
    converts them), anything else is decoded as float."""
    if stack.bits == "uint8":
        return np.uint8, oiio.UINT8, INTEGER_PEAKS["uint8"]
    if stack.bits == "uint16":
        return np.uint16, oiio.UINT16, INTEGER_PEAKS["uint16"]
    return np.float32, oiio.FLOAT, 1.0


def bands(stack, rows=None):
    """Yield ``(y0, y1, band)`` over the stack, top to bottom.

    band: (N, y1 - y0, width, channels) in the stack's native type (see
    ``native_type``); float samples that are not finite stop the build or
    are set to 0 (``stack.non_finite``). A reader thread decodes the next
    band while the caller works on this one.
    """
    rows = rows or band_rows(stack)
    dtype, oiio_type, _ = native_type(stack)
    spans = [(y0, min(stack.height, y0 + rows)) for y0 in range(0, stack.height, rows)]
    inputs = [oiio.ImageInput.open(p) for p in stack.paths]

    def read(span):
        y0, y1 = span
        band = np.empty((stack.count, y1 - y0, stack.width, stack.channels), dtype)
        for i, (inp, path) in enumerate(zip(inputs, stack.paths)):
            band[i] = _finite_rows(stack, path, _read_rows(inp, path, y0, y1, stack.channels, oiio_type))
        return band

    try:
        with ThreadPoolExecutor(max_workers=1) as reader:
            pending = reader.submit(read, spans[0])
            for k, (y0, y1) in enumerate(spans):
                band = pending.result()
                if k + 1 < len(spans):
                    pending = reader.submit(read, spans[k + 1])
                yield y0, y1, band
    finally:
        for inp in inputs:
            if inp is not None:
                inp.close()


def _read_rows(inp, path, y0, y1, channels, oiio_type):
    if inp is None:
        raise InputError(path, f"cannot decode image ({oiio_error(path=path)})")
    pixels = inp.read_scanlines(0, 0, y0, y1, 0, 0, channels, oiio_type)
    if pixels is None or pixels.size == 0 or inp.has_error:
        message = oiio_error(inp.geterror(), path) if inp.has_error else "corrupt data"
        raise InputError(path, f"cannot decode image rows {y0}-{y1} ({message})")
    return pixels.reshape(y1 - y0, -1, channels)


def _finite_rows(stack, path, pixels):
    """The rows, with any NaN or infinite sample refused or set to 0 (as ``stack.non_finite`` says)."""
    if pixels.dtype.kind != "f" or np.isfinite(pixels).all():
        return pixels
    if stack.non_finite == "error":
        raise InputError(path, f"{_non_finite_pixels(path)} not finite (NaN or infinite); "
                               "repair the image, or build with --non-finite zero to set them to 0")
    if path not in stack.reported:
        stack.reported.add(path)
        warn(f"{path}: {_non_finite_pixels(path)} not finite (NaN or infinite); set to 0")
    return np.nan_to_num(pixels, nan=0.0, posinf=0.0, neginf=0.0)


def _non_finite_pixels(path):
    """How many pixels of the image have a sample that is NaN or infinite, in words ("3 pixels are")."""
    count = int(np.count_nonzero(~np.isfinite(read_image(path)).all(axis=-1)))
    return f"{count:,} pixel is" if count == 1 else f"{count:,} pixels are"


def read_image(path):
    """One whole image as (H, W, C) float32 (for ground truth and tests)."""
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise InputError(path, f"cannot decode image ({oiio_error(path=path)})")
    spec = inp.spec()
    try:
        pixels = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
        failed = pixels is None or inp.has_error
        message = oiio_error(inp.geterror(), path) if inp.has_error else "corrupt data"
    finally:
        inp.close()
    if failed:
        raise InputError(path, f"cannot decode image ({message})")
    return pixels.reshape(spec.height, spec.width, -1)
