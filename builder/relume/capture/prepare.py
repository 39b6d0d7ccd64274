"""``relume prepare``: a folder of photographs in, a clean stack out.

photographs -> linear RGB -> mirror spheres (given, or found from their
highlights; ``spherefind``) -> each sphere followed through the session, and
its true radius (``spheretrack``) -> alignment to the first (on the spheres'
centres, or ECC; ``align``) -> the highlight in each image -> light
direction (the view ray reflected about the sphere's normal) -> white
balance, intensity normalisation, crop to the area common to all -> 16-bit
images and ``stack.lp`` (and ``prepare.json``, what was measured) written
atomically. Photographs are read twice (measure, then write), never held
all at once.
"""

from contextlib import contextmanager
from dataclasses import dataclass, field, replace
import functools
import json
import math
import os

import cv2
import numpy as np

from ..core.atomic import folder_beside, scratch_folder
from ..core.camera_raw import (DEFAULT_DEMOSAIC, RAW_SUFFIXES, Development, balance_from_grey, develop, is_raw,
                               raw_info, raw_size)
from ..core.encoding import detect, from_linear, srgb16, to_linear
from ..core.errors import InputError
from ..core.imageio import decoded_type, image_info, read_image, write_image
from ..core.lights import write_lp
from ..core.progress import bar, warn
from ..fit.solve import LUMA
from ..fit.stack import check_sizes
from .align import ALIGNERS, common_box, warped
from .spherefind import find_spheres
from .spheres import diffuse_slope, highlight, light_from_highlight, rescaled
from .spheretrack import track_spheres

PHOTO_SUFFIXES = (".jpg", ".jpeg", ".png", ".tif", ".tiff", ".exr")
WORK_PX = 1024  # alignment and sphere finding run on images at most this large
REPORT = "prepare.json"
MASK = "mask.png"  # for relume build --mask
MIN_IMAGES = 3
RECOMMENDED_DIAMETER = 200  # px: smaller spheres give less accurate lights (README, "Sphere size")


@dataclass(frozen=True)
class PrepareOptions:
    spheres: tuple = ()  # ((cx, cy, r), ...) px in the photographs; empty: find them
    grey: tuple = None  # (x, y, w, h): a neutral patch for white balance
    white: tuple = None  # (x, y, w, h): a matte white target for intensity normalisation
    normalise: str = "auto"  # 'white', 'sphere', 'none'; auto: 'white' when a white target is given
    crop: tuple = None  # (x, y, w, h) of the output, within the area common to all photographs
    mask: str = None  # an image the photographs' size, non-zero on the object: cropped into STACK/mask.png
    align: str = "spheres"  # 'spheres' (their centres), 'ecc' (gradients of the whole frame), 'none'
    focal_px: float = None  # focal length in px; None: from the metadata, 0: orthographic
    demosaic: str = DEFAULT_DEMOSAIC  # of camera RAW photographs (camera_raw.DEMOSAICS)


@dataclass
class Photo:
    """What prepare measured of one photograph."""

    name: str
    warp: np.ndarray = None  # (2, 3) reference px -> this photograph's px
    residual: float = 0.0  # px: what the alignment could not explain
    light: np.ndarray = None
    confidence: float = None
    disagreement: float = None
    gain: float = 1.0
    note: str = ""
    highlights: list = field(default_factory=list)
    spheres: list = field(default_factory=list)  # [(cx, cy, r)] px: where this photograph shows each sphere

    @property
    def kept(self):
        return self.light is not None

    @property
    def shift(self):
        return (float(self.warp[0, 2]), float(self.warp[1, 2]), math.degrees(math.atan2(self.warp[1, 0], self.warp[0, 0])))


def prepare(photos, out, options=PrepareOptions()):
    """Turn the photographs in folder ``photos`` into a stack in ``out``; returns (records, summary)."""
    paths = photo_paths(photos)
    _check_destination(out)
    first = _open(paths[0])
    width, height = first["width"], first["height"]
    for region, what in ((options.grey, "--grey"), (options.white, "--white"), (options.crop, "--crop")):
        _check_region(photos, region, what, width, height)
    mask = _mask(options.mask, width, height)
    if options.normalise == "white" and options.white is None:
        raise InputError(photos, "--normalise white needs the white target's region (--white X Y W H)")
    with _readable(paths, options) as (sources, development):
        return _prepare(photos, out, paths, sources, development, first, mask, options)


@contextmanager
def _readable(paths, options):
    """(the photographs as they are read, the Development of RAW or None): themselves, or camera RAW
    developed (16-bit sRGB TIFFs in a scratch folder, in parallel; white balance from the grey patch in
    the camera's own colours, or as shot)."""
    if not is_raw(paths[0]):
        yield paths, None
        return
    sizes = [raw_size(p) for p in paths]
    check_sizes(paths, sizes)
    balance = balance_from_grey(paths[0], options.grey) if options.grey else None
    development = Development(options.demosaic, balance)
    with scratch_folder("relume-raw-") as folder:
        developed = develop(paths, folder, sizes[0], development,
                            progress=lambda items, total: bar(items, total, "develop"))
        yield developed, development


def _prepare(photos, out, paths, sources, development, first, mask, options):
    width, height = first["width"], first["height"]
    scale = min(1.0, WORK_PX / max(width, height))
    records = [Photo(os.path.basename(p)) for p in paths]
    work = [_work_image(_read_linear(p, width, height), scale) for p in bar(sources, desc="measure")]
    circles = ([tuple(map(float, c)) for c in options.spheres]
               or [rescaled(c, 1 / scale) for c in find_spheres(photos, work)])
    for cx, cy, r in circles:
        if not (r > 2 and r <= cx <= width - r and r <= cy <= height - r):
            raise InputError(photos, f"sphere {cx:g},{cy:g} radius {r:g} does not lie inside the "
                                     f"{width}x{height} photographs")
    tracks = track_spheres(work, circles, scale, lambda i: _read_linear(sources[i], width, height) @ LUMA)
    for i, record in enumerate(records):
        record.spheres = [(*t.centres[i], t.radius) for t in tracks]
    ALIGNERS[options.align](work, records, scale)
    focal = focal_length_px(options.focal_px, first["info"].metadata, width, height)
    if focal is None and options.focal_px is None and first["info"].metadata.get("Exif:FocalLength"):
        warn(f"{paths[0]}: the focal length ({first['info'].metadata['Exif:FocalLength']:g} mm) is recorded but not "
             "the sensor's size, so the view is taken as orthographic: give --focal-px for a perspective one")
    box = common_box(records, width, height, options.crop)
    mode = options.normalise if options.normalise != "auto" else ("white" if options.white else "none")
    with folder_beside(out) as tmp:
        balanced = replace(options, grey=None) if development else options  # RAW: balanced as it developed
        _write_stack(tmp, sources, records, focal, box, mode, balanced, (width, height))
        if mask is not None:
            x0, y0, x1, y1 = box
            write_image(os.path.join(tmp, MASK), mask[y0:y1, x0:x1, None].astype(np.uint8) * np.uint8(255))
        kept = [r for r in records if r.kept]
        if len(kept) < MIN_IMAGES:
            raise InputError(photos, f"only {len(kept)} of {len(records)} photographs have a usable highlight; "
                                     "nothing written")
        summary = _report(tmp, records, tracks, focal, box, mode, options.align, development)
    _warn_if_small(photos, [t.radius for t in tracks])
    return records, summary


def _warn_if_small(photos, radii):
    """One warning line where a sphere is smaller than the field recommends."""
    smallest = 2 * min(radii)
    if smallest < RECOMMENDED_DIAMETER:
        warn(f"{photos}: a mirror sphere is {smallest:.0f} px across, under the {RECOMMENDED_DIAMETER} px "
             "the field recommends: its lights are less accurate (see the README's sphere sizes)")


def photo_paths(folder):
    """The photographs of ``folder`` in name order (of a RAW+JPEG session, the RAW files)."""
    if not os.path.isdir(folder):
        raise InputError(folder, "no such folder")
    names = sorted(n for n in os.listdir(folder) if n.lower().endswith(PHOTO_SUFFIXES + RAW_SUFFIXES))
    if not names:
        raise InputError(folder, f"holds no photographs ({', '.join(PHOTO_SUFFIXES + RAW_SUFFIXES[:3])}, ...)")
    paths = [os.path.join(folder, n) for n in names]
    raw = [is_raw(p) for p in paths]
    if all(raw) or not any(raw):
        return paths
    stems = {os.path.splitext(p)[0] for p, r in zip(paths, raw) if r}
    lone = [p for p, r in zip(paths, raw) if not r and os.path.splitext(p)[0] not in stems]
    if not lone:  # a camera's RAW+JPEG: the RAW is what it recorded
        return [p for p, r in zip(paths, raw) if r]
    first_raw = os.path.basename(next(p for p, r in zip(paths, raw) if r))
    raise InputError(lone[0], f"is not camera RAW, unlike {first_raw}: a session is all RAW (with or without the "
                              "camera's JPEGs) or none")


def _check_destination(out):
    if os.path.exists(out) and not (os.path.isdir(out) and (not os.listdir(out) or
                                                            os.path.isfile(os.path.join(out, REPORT)))):
        raise InputError(out, "exists and is not a prepared stack; refusing to replace it")


def _check_region(photos, region, what, width, height):
    if region is None:
        return
    x, y, w, h = region
    if w <= 0 or h <= 0 or x < 0 or y < 0 or x + w > width or y + h > height:
        raise InputError(photos, f"{what} {x} {y} {w} {h} does not lie inside the {width}x{height} photographs")


def _mask(path, width, height):
    """(H, W) bool of a mask image, or None."""
    if path is None:
        return None
    pixels = read_image(path)
    if pixels.shape[:2] != (height, width):
        raise InputError(path, f"mask is {pixels.shape[1]}x{pixels.shape[0]}, the photographs {width}x{height}")
    return pixels.max(axis=2) > 0


def _open(path):
    info = raw_info(path) if is_raw(path) else image_info(path)
    return {"width": info.width, "height": info.height, "info": info}


def _read_linear(path, width, height):
    """(H, W, 3) float32 linear RGB of a photograph (camera RAW: of its developed TIFF)."""
    info = image_info(path)
    if (info.width, info.height) != (width, height):
        raise InputError(path, f"image is {info.width}x{info.height}, the first photograph {width}x{height}")
    pixels = read_image(path, 3, None)
    if pixels.shape[2] < 3:
        pixels = np.repeat(pixels[..., :1], 3, axis=2)
    dtype, peak = decoded_type(info.bits)
    encoding = detect(info.colorspace, dtype == np.float32)
    if dtype != np.float32:  # integers: one table look-up per sample
        return np.take(_linear_table(int(peak), encoding), pixels)
    return to_linear(np.nan_to_num(pixels, nan=0.0, posinf=0.0, neginf=0.0), encoding)


@functools.lru_cache(maxsize=4)
def _linear_table(peak, encoding):
    return to_linear(np.arange(peak + 1, dtype=np.float32) / np.float32(peak), encoding)


def _work_image(linear, scale):
    """The photograph's luminance, sRGB-encoded, at the working scale (float16)."""
    y = linear @ LUMA
    if scale < 1:
        y = cv2.resize(y, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return from_linear(y, "srgb").astype(np.float16)  # 2 bytes a pixel: hundreds of photographs fit


def focal_length_px(option, metadata, width, height):
    """Focal length in px: given, from EXIF (35 mm equivalent, or focal
    length and focal-plane resolution), or None (orthographic)."""
    if option is not None:
        return option or None
    f35 = metadata.get("Exif:FocalLengthIn35mmFilm")
    if f35:  # 36 mm is the long side, whichever way the camera was held
        return float(f35) / 36.0 * max(width, height)
    f, res, unit = (metadata.get(k) for k in ("Exif:FocalLength", "Exif:FocalPlaneXResolution",
                                                  "Exif:FocalPlaneResolutionUnit"))
    if f and res and unit in (2, 3):
        return float(f) * float(res) / (25.4 if unit == 2 else 10.0)
    return None


def _write_stack(folder, paths, records, focal, box, mode, options, size):
    x0, y0, x1, y1 = box
    centre = ((size[0] - 1) / 2, (size[1] - 1) / 2)
    gains, reference = None, None
    names, lights = [], []
    for path, record in bar(list(zip(paths, records)), desc="write"):
        if record.note:
            continue
        linear = _read_linear(path, *size)
        aligned = warped(linear, record.warp, linear.shape)
        luminance = aligned @ LUMA
        circles = [_in_reference(c, record.warp) for c in record.spheres]
        _measure_light(record, luminance, circles, focal, centre)
        if not record.kept:
            continue
        if gains is None:
            gains = _white_balance(aligned, options.grey)
        aligned *= gains
        level = _intensity(aligned @ LUMA, record, circles, mode, options.white)
        reference = reference or level
        record.gain = float(reference / level) if level > 0 else 1.0
        out = srgb16(aligned[y0:y1, x0:x1] * np.float32(record.gain))
        name = os.path.splitext(record.name)[0] + ".tif"
        # uncompressed: written in milliseconds, where PNG or deflate take a second per 6 MP
        write_image(os.path.join(folder, name), out)
        names.append(name)
        lights.append(record.light)
    if names:
        write_lp(os.path.join(folder, "stack.lp"), names, np.array(lights))


def _in_reference(circle, warp):
    """A circle of a photograph where its alignment ``warp`` puts it in the reference's pixels."""
    cx, cy, r = circle
    x, y = np.linalg.solve(warp[:, :2], np.array([cx, cy]) - warp[:, 2])
    return x, y, r


def _measure_light(record, luminance, circles, focal, centre):
    found = []
    for k, circle in enumerate(circles):
        point, confidence = highlight(luminance, circle)
        if point is None:
            record.note = f"sphere {k + 1}: {confidence}"
            continue
        found.append((light_from_highlight(point, circle, focal, centre), confidence))
        record.highlights.append([round(point[0], 3), round(point[1], 3)])
    if not found:
        return
    combined = np.sum([l for l, _ in found], axis=0)
    combined /= np.linalg.norm(combined)
    if combined[2] <= 0.01:
        record.note = "light at or below the horizon"
        return
    record.light = combined
    record.confidence = min(c for _, c in found)
    record.disagreement = max(math.degrees(math.acos(np.clip(l @ combined, -1, 1))) for l, _ in found)


def _white_balance(linear, grey):
    """(3,) gains that make the grey patch neutral at its own luminance (ones without a patch)."""
    if grey is None:
        return np.ones(3, np.float32)
    x, y, w, h = grey
    mean = linear[y : y + h, x : x + w].reshape(-1, 3).mean(axis=0)
    return (mean @ LUMA / np.maximum(mean, 1e-9)).astype(np.float32)


def _intensity(luminance, record, circles, mode, white):
    """How bright this photograph's lamp is, in units that compare across photographs."""
    if mode == "white":
        x, y, w, h = white
        return float(luminance[y : y + h, x : x + w].mean() / record.light[2])
    if mode == "sphere":
        return float(np.mean([diffuse_slope(luminance, c, record.light) for c in circles]))
    return 1.0


def _report(folder, records, tracks, focal, box, mode, align, development):
    """Write prepare.json; returns the summary line."""
    kept = [r for r in records if r.kept]
    residual = max(r.residual for r in records)
    disagreement = max((r.disagreement for r in kept), default=0.0)
    report = {
        "spheres": [[round(v, 3) for v in c] for c in records[0].spheres], "focal_px": focal,
        "sphere_outlines": [t.outline for t in tracks],
        "camera_shake_px": [round(t.shake, 3) for t in tracks],
        "view": "perspective" if focal else "orthographic", "crop": list(box), "normalise": mode,
        "align": align, "alignment_residual_px": round(residual, 3),
        "camera_raw": development.describe() if development else None,
        "photographs": [{"name": r.name, "kept": r.kept, "light": None if r.light is None else r.light.round(6).tolist(),
                         "confidence": r.confidence, "disagreement_deg": r.disagreement, "gain": r.gain,
                         "warp": r.warp.round(6).tolist(), "residual_px": round(r.residual, 3),
                         "spheres": [[round(v, 3) for v in c] for c in r.spheres],
                         "highlights": r.highlights, "note": r.note}
                        for r in records],
    }
    with open(os.path.join(folder, REPORT), "w") as f:
        json.dump(report, f, indent=1)
    x0, y0, x1, y1 = box
    return (f"{len(kept)} of {len(records)} photographs, {x1 - x0}x{y1 - y0} px, {len(tracks)} sphere(s)"
            + (", one sphere: the shift only, no residual to check" if align == "spheres" and len(tracks) == 1
               else f", largest alignment residual {residual:.2f} px")
            + (f", spheres disagree by up to {disagreement:.2f} deg" if len(tracks) > 1 else ""))


def table(records):
    """The per-photograph summary lines."""
    lines = [f"{'image':<24} {'light x y z':<26} {'conf':>5} {'shift dx dy (px)':>17} {'rot':>6}  note"]
    for r in records:
        light = " ".join(f"{v:+.3f}" for v in r.light) if r.kept else "-"
        conf = f"{r.confidence:.2f}" if r.confidence is not None else "-"
        dx, dy, rot = r.shift
        lines.append(f"{r.name:<24} {light:<26} {conf:>5} {dx:>8.2f} {dy:>8.2f} {rot:>6.2f}  {r.note}")
    return lines
