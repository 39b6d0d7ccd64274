"""Camera RAW photographs, developed through LibRaw (rawpy): the one module that imports it.

A RAW file holds the sensor's linear values behind a colour filter array. Developing it here keeps
the radiometry that photometric stereo and relighting need: the black and white levels the file
states (no automatic brightening, no maximum adjustment), the white balance as shot or given as
camera-space multipliers (from a grey patch), the camera's colour matrix to linear sRGB, the
demosaic named, the orientation the camera recorded. Developed photographs are 16-bit sRGB-encoded
TIFFs (the values a screen shows, which the relighting fit works on, as for any photograph),
written into a scratch folder by as many threads as asked (LibRaw lets go of the GIL).
"""

from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
import functools
import os
import shutil
import tempfile

import numpy as np
import rawpy

from .encoding import srgb16
from .errors import InputError, OutputError
from .imageio import ImageInfo, image_info, write_image

RAW_SUFFIXES = (".cr2", ".cr3", ".nef", ".nrw", ".arw", ".dng", ".orf", ".rw2", ".raf", ".pef", ".srw", ".3fr",
                ".iiq", ".erf", ".mrw", ".x3f")
TIFF_SUFFIXES = (".tif", ".tiff")
RAW_PHOTOMETRIC = (32803, 34892)  # TIFF/EP and DNG: a colour filter array mosaic, linear raw
DNG_VERSION = 50706
DEMOSAICS = ("dht", "aahd", "ahd", "vng", "dcb", "ppg", "linear")  # LibRaw's, for Bayer sensors
DEFAULT_DEMOSAIC = "dht"
DEVELOPED_BYTES_PER_PX = 6  # 16-bit RGB
DEVELOPING_BYTES_PER_PX = 40  # measured 37 at 6 Mpx: LibRaw's mosaic and image, its output, the encoded copy


@dataclass(frozen=True)
class Development:
    """How RAW photographs are developed: ``demosaic`` (one of DEMOSAICS) and ``white_balance``
    ((R, G, B) camera-space multipliers, or None for the camera's as shot)."""

    demosaic: str = DEFAULT_DEMOSAIC
    white_balance: tuple = None

    def describe(self):
        wb = ("as shot" if self.white_balance is None
              else "from a grey patch (" + ", ".join(f"{m:.4g}" for m in self.white_balance) + ")")
        return {"demosaic": self.demosaic, "white_balance": wb, "colour": "camera matrix to linear sRGB"}


def is_raw(path):
    """Whether ``path`` is camera RAW: by its suffix, or a TIFF that is a DNG or holds a sensor's mosaic."""
    lower = path.lower()
    if lower.endswith(RAW_SUFFIXES):
        return True
    return lower.endswith(TIFF_SUFFIXES) and os.path.isfile(path) and _tiff_holds_raw(path)


def _tiff_holds_raw(path):
    """A DNG (its first image says so, whatever it shows: cameras put a preview there), or a TIFF/EP
    whose first image or one of its SubIFDs is a CFA mosaic or linear raw."""
    import tifffile  # here: 0.1 s of every command's start, for TIFF input only

    try:
        with tifffile.TiffFile(path) as tif:
            first = tif.pages[0]
            images = [first, *(first.pages or ())]
            return DNG_VERSION in first.tags or any(p.photometric in RAW_PHOTOMETRIC for p in images)
    except (tifffile.TiffFileError, OSError, ValueError, IndexError):
        return False


def raw_size(path):
    """(width, height) of a RAW photograph as it develops (turned as the camera recorded), read from its header."""
    with _opened(path) as raw:
        return _size(raw)


def raw_info(path):
    """The ImageInfo of a RAW photograph as it develops (oriented, 3 channels, 16-bit sRGB), its
    metadata the file's EXIF (where OpenImageIO reads the container) and LibRaw's camera facts."""
    with _opened(path) as raw:
        _check_colours(raw, path)
        (width, height), sizes, other = _size(raw), raw.sizes, raw.other
        metadata = _container_metadata(path)
        metadata.update({"raw:black": [int(b) for b in raw.black_level_per_channel], "raw:white": int(raw.white_level),
                         "raw:as_shot": [round(float(m), 4) for m in raw.camera_whitebalance[:3]],
                         "raw:orientation": int(sizes.flip), "raw:colours": raw.color_desc.decode()})
        if other.focal_length and "Exif:FocalLength" not in metadata:
            metadata["Exif:FocalLength"] = float(other.focal_length)
    return ImageInfo(width, height, 3, "uint16", "sRGB", metadata)


def linear16(path, development=Development()):
    """(H, W, 3) uint16 linear sRGB of a RAW photograph as LibRaw develops it, 65535 at the sensor's white level."""
    with _opened(path) as raw:
        _check_colours(raw, path)
        wb = development.white_balance
        return raw.postprocess(demosaic_algorithm=getattr(rawpy.DemosaicAlgorithm, development.demosaic.upper()),
                               gamma=(1, 1), no_auto_bright=True, adjust_maximum_thr=0.0, output_bps=16,
                               output_color=rawpy.ColorSpace.sRGB, use_camera_wb=wb is None,
                               user_wb=None if wb is None else [wb[0], wb[1], wb[2], wb[1]])


def linear_pixels(path, development=Development()):
    """(H, W, 3) float32 linear sRGB of a RAW photograph, 1.0 at the sensor's white level."""
    return linear16(path, development).astype(np.float32) / np.float32(65535)


def _camera_rgb(path, region):
    """(3,) mean camera RGB (black subtracted, no white balance, no colour matrix) of ``region``
    (x, y, w, h in the developed photograph's pixels): a grey patch's colour as the sensor saw it."""
    with _opened(path) as raw:
        params = dict(gamma=(1, 1), no_auto_bright=True, adjust_maximum_thr=0.0, output_bps=16,
                      output_color=rawpy.ColorSpace.raw, user_wb=[1.0, 1.0, 1.0, 1.0],
                      demosaic_algorithm=rawpy.DemosaicAlgorithm.LINEAR)
        pixels = raw.postprocess(**params)
    x, y, w, h = region
    return pixels[y : y + h, x : x + w, :3].reshape(-1, 3).mean(axis=0) / 65535


def balance_from_grey(path, region):
    """(R, G, B) camera-space multipliers that make the grey patch ``region`` of ``path`` neutral."""
    mean = _camera_rgb(path, region)
    if mean.min() <= 0:
        raise InputError(path, f"--grey {' '.join(map(str, region))}: the patch is black in a colour channel")
    return tuple(float(mean[1] / m) for m in mean)


def developed_image(path, development=Development()):
    """(H, W, 3) uint16 sRGB-encoded pixels of a RAW photograph (what a 16-bit TIFF of it holds)."""
    return np.take(_encoded16(), linear16(path, development))


def develop(paths, folder, size, development=Development(), jobs=None, progress=lambda it, total: it):
    """Develop RAW ``paths``, each ``size`` (width, height) by its header (the caller checked), into
    16-bit sRGB TIFFs in ``folder``, ``jobs`` at a time (default: as many as the cores and the free
    memory allow); returns their paths in order. InputError naming the first RAW file that does not
    develop, OutputError naming the scratch disk when it fills."""
    _check_space(size, len(paths))
    names = [os.path.join(folder, f"{k:05d}.tif") for k in range(len(paths))]

    def one(k):
        pixels = developed_image(paths[k], development)
        if pixels.shape[:2] != size[::-1]:  # pixels not square, a sensor LibRaw stretches
            raise InputError(paths[k], "develops to {}x{}, not the {}x{} its header says".format(
                pixels.shape[1], pixels.shape[0], *size))
        try:
            write_image(names[k], pixels)
        except OutputError as e:
            raise OutputError(tempfile.gettempdir(), f"cannot hold {os.path.basename(paths[k])} developed "
                                                     f"({e.message}; set TMPDIR to a larger disk)") from None
        return k

    with ThreadPoolExecutor(jobs or _jobs(size)) as pool:
        for _ in progress(pool.map(one, range(len(paths))), len(paths)):
            pass
    return names


@contextmanager
def _opened(path):
    """A RAW file opened by LibRaw; InputError naming it if LibRaw cannot read or develop it."""
    if not os.path.isfile(path):
        raise InputError(path, "no such file")
    try:
        with rawpy.imread(path) as raw:
            yield raw
    except (rawpy.LibRawError, rawpy.NotSupportedError) as e:
        raise InputError(path, f"cannot read as camera RAW ({_reason(e)})") from None


def _size(raw):
    """(width, height) as the photograph develops: LibRaw's flip bit 4 is a quarter turn."""
    sizes = raw.sizes
    return (sizes.height, sizes.width) if sizes.flip & 4 else (sizes.width, sizes.height)


@functools.lru_cache(maxsize=1)
def _encoded16():
    """The 16-bit sRGB code of each 16-bit linear value: one look-up per sample."""
    return srgb16(np.arange(65536, dtype=np.float32) / np.float32(65535))


def _check_colours(raw, path):
    """InputError where LibRaw knows no colour matrix for the file (none in it, its camera not in LibRaw's
    tables: a bare CFA TIFF), whose colours would come out as the sensor's own, silently wrong."""
    if not (np.any(raw.color_matrix) or np.any(raw.rgb_xyz_matrix)):
        raise InputError(path, "camera RAW with no colour matrix (none in the file, and LibRaw does not know the "
                               "camera): save it as DNG with its camera's tags (Adobe DNG Converter does)")


def _reason(error):
    """What LibRaw's error means, in words."""
    for kind, words in ((rawpy.LibRawFileUnsupportedError, "not a RAW file, or a camera LibRaw does not know"),
                        (rawpy.LibRawIOError, "the file ends early or cannot be read"),
                        (rawpy.LibRawDataError, "corrupt data")):
        if isinstance(error, kind):
            return words
    text = error.args[0] if error.args else type(error).__name__
    return (text.decode(errors="replace") if isinstance(text, bytes) else str(text)).lower()


def _container_metadata(path):
    """The EXIF OpenImageIO reads from a TIFF-based RAW container (DNG, CR2, NEF, ARW ...), else none."""
    try:
        return dict(image_info(path).metadata)
    except InputError:
        return {}


def _check_space(size, count):
    """OutputError before any developing when the scratch disk cannot hold ``count`` developed photographs."""
    need = count * size[0] * size[1] * DEVELOPED_BYTES_PER_PX
    scratch = tempfile.gettempdir()
    free = shutil.disk_usage(scratch).free
    if need > free:
        raise OutputError(scratch, f"developing {count} RAW photographs needs {need / 2**30:.1f} GiB of scratch "
                                   f"space, {free / 2**30:.1f} GiB is free (set TMPDIR to a larger disk)")


def _jobs(size):
    """Photographs developed at once: one per core, as many as half the free memory holds."""
    width, height = size
    try:
        with open("/proc/meminfo") as f:
            free = next(int(line.split()[1]) * 1024 for line in f if line.startswith("MemAvailable:"))
    except (OSError, StopIteration, ValueError):
        return os.cpu_count() or 1
    return max(1, min(os.cpu_count() or 1, int(free / 2 // (width * height * DEVELOPING_BYTES_PER_PX))))
