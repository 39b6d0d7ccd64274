"""Reading a capture stack: a ``.lp`` light file and its images, in bands of rows.

Images are decoded through OpenImageIO (JPEG, PNG, TIFF at 8 or 16 bits,
OpenEXR float) and handed on as float32, normalised to [0, 1] for integer
formats and as stored for float formats. Camera RAW is developed first
(``developed``: 16-bit sRGB TIFFs in a scratch folder, ``core.camera_raw``).
The whole stack is never held at once: ``bands`` yields a few rows of every
image at a time, so memory depends on the band height, not on the number or
size of the images.
"""

from contextlib import contextmanager
from dataclasses import dataclass, field, replace
import os

import numpy as np
from ..core.atomic import scratch_folder
from ..core.camera_raw import Development, develop, is_raw, raw_size
from ..core.encoding import detect
from ..core.errors import InputError
from ..core.imageio import decoded_type, image_info, read_image
from ..core.lights import read_lp
from ..core.progress import bar, warn
from .band_reader import BandReader

BAND_BYTES = 48 * 2**20  # one band of the whole stack as float32: small enough to stay near the cache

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
    raw: Development = None  # camera RAW: how its photographs are developed (see ``developed``)
    sources: tuple = ()  # the RAW files, once ``paths`` are their developed TIFFs

    @property
    def count(self):
        return len(self.paths)


NAME = "a stack (a .lp light file, or a folder holding one)"
FITTED, TILED = False, False  # images to fit


def claims(path):
    """Whether ``path`` is a stack: a .lp file, or a folder holding one."""
    if os.path.isdir(path):
        return any(name.lower().endswith(".lp") for name in os.listdir(path))
    return path.lower().endswith(".lp")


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


def read(path):
    return open_stack(path)


def open_stack(stack, encoding="auto", non_finite="error", development=Development()):
    """Find, parse and check a stack without decoding its pixels.

    encoding: 'auto' (from the first image's metadata), 'srgb' or 'linear'.
    non_finite: what NaN or infinite samples of float images get: 'error'
    (the build stops, naming the image), or 'zero' (set to 0, with a warning
    per image). development: how camera RAW photographs are developed.
    """
    lp, paths = stack_files(stack)
    raw = [is_raw(p) for p in paths]
    if any(raw):
        return _raw_stack(lp, paths, raw, encoding, non_finite, development)
    specs = [image_info(p) for p in paths]
    first = specs[0]
    check_sizes(paths, [(s.width, s.height) for s in specs])
    for path, spec in zip(paths[1:], specs[1:]):
        if spec.channels != first.channels:
            raise InputError(path, f"image has {spec.channels} channels, but {os.path.basename(paths[0])} has {first.channels}")
    channels = 3 if first.channels >= 3 else 1
    if encoding == "auto":
        encoding = detect(first.colorspace, decoded_type(first.bits)[0] == np.float32)
    return Stack(lp.path, tuple(paths), lp.directions, first.width, first.height, channels, first.bits,
                 encoding, non_finite)


def _raw_stack(lp, paths, raw, encoding, non_finite, development):
    """A stack of camera RAW photographs (``raw``: which paths are), checked from their headers."""
    other = next((p for p, r in zip(paths, raw) if not r), None)
    if other:
        raise InputError(other, "is not camera RAW, unlike the stack's other images: a stack is all RAW or none")
    if encoding != "auto":
        raise InputError(lp.path, f"--encoding {encoding} does not apply to camera RAW (read linear from the sensor)")
    sizes = [raw_size(p) for p in paths]
    check_sizes(paths, sizes)
    return Stack(lp.path, tuple(paths), lp.directions, *sizes[0], 3, "uint16", "srgb", non_finite, raw=development)


def check_sizes(paths, sizes):
    """InputError naming the first image whose (width, height) in ``sizes`` is not the first's."""
    for path, (w, h) in zip(paths[1:], sizes[1:]):
        if (w, h) != sizes[0]:
            raise InputError(path, f"image is {w}x{h}, but {os.path.basename(paths[0])} is {sizes[0][0]}x{sizes[0][1]}")


@contextmanager
def developed(stack, jobs=None):
    """The stack as its pixels are read, for the block: itself, or for camera RAW its photographs
    developed into 16-bit sRGB TIFFs in a scratch folder (``jobs`` at a time; default the cores)."""
    if stack.raw is None or stack.sources:
        yield stack
        return
    with scratch_folder("relume-raw-") as folder:
        paths = develop(stack.paths, folder, (stack.width, stack.height), stack.raw, jobs,
                        lambda items, total: bar(items, total, "develop"))
        yield replace(stack, paths=tuple(paths), sources=stack.paths)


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


def band_rows(stack, budget=BAND_BYTES):
    """Rows per band so that one band of the whole stack fits the budget."""
    row = stack.count * stack.width * stack.channels * 4
    return int(max(1, min(stack.height, budget // row)))


def bands(stack, rows=None, shared=False, decoders=1):
    """Yield ``(y0, y1, band)`` over the stack, top to bottom.

    band: (N, y1 - y0, width, channels) in the stack's native type (see
    ``imageio.decoded_type``); float samples that are not finite stop the build or
    are set to 0 (``stack.non_finite``). A child process decodes the next
    band while the caller works on this one (``band_reader``; ``decoders``
    children share its images, for a caller that does little with each band).
    With ``shared`` the band is the reader's own buffer, valid until the next
    one is asked for (no copy); else the caller's to keep.
    """
    if stack.raw is not None and not stack.sources:
        raise RuntimeError("a camera RAW stack's pixels are read once it is developed (fit.stack.developed)")
    rows = rows or band_rows(stack)
    dtype = decoded_type(stack.bits)[0]
    spans = [(y0, min(stack.height, y0 + rows)) for y0 in range(0, stack.height, rows)]
    with BandReader(stack.paths, stack.width, stack.channels, dtype, spans, decoders) as reader:
        for k, (y0, y1) in enumerate(spans):
            band = reader.band(k)
            band = band if shared else band.copy()
            if band.dtype.kind == "f":
                for i, path in enumerate(stack.paths):
                    band[i] = _finite_rows(stack, path, band[i])
            yield y0, y1, band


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
