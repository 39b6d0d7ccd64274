"""``relume prepare``: a folder of photographs in, a clean stack out.

photographs -> linear RGB -> alignment to the first (ECC on gradients,
translation and rotation) -> mirror spheres (given, or found) -> the
highlight in each image -> light direction (the view ray reflected about the
sphere's normal) -> white balance, intensity normalisation, crop to the area
common to all -> 16-bit images and ``stack.lp`` (and ``prepare.json``, what
was measured) written atomically. Photographs are read twice (measure, then
write), never held all at once.
"""

from dataclasses import dataclass, field
import json
import math
import os

import cv2
import numpy as np
import OpenImageIO as oiio

from .atomic import folder_beside
from .encoding import detect, from_linear, to_linear
from .errors import InputError
from .fit import LUMA
from .lights import write_lp
from .progress import bar

PHOTO_SUFFIXES = (".jpg", ".jpeg", ".png", ".tif", ".tiff", ".exr")
RAW_SUFFIXES = (".cr2", ".cr3", ".nef", ".arw", ".dng", ".orf", ".rw2", ".raf", ".pef", ".srw")
WORK_PX = 1024  # alignment and sphere finding run on images at most this large
REPORT = "prepare.json"
MASK = "mask.png"  # for relume build --mask
MIN_IMAGES = 3
MAX_BLOB = 0.02  # a highlight larger than this share of its sphere's disc is not a point lamp
RAW_MISSING = ("this OpenImageIO has no camera RAW reader (it was built without LibRaw): use one built with it "
               "(Debian's python3-openimageio is), or convert the RAW files to 16-bit linear TIFF first")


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
    scale = min(1.0, WORK_PX / max(width, height))
    records = [Photo(os.path.basename(p)) for p in paths]
    work = [_work_image(_read_linear(p, width, height), scale) for p in bar(paths, desc="measure")]
    circles = [tuple(map(float, c)) for c in options.spheres] or find_spheres(photos, work, scale)
    for cx, cy, r in circles:
        if not (r > 2 and r <= cx <= width - r and r <= cy <= height - r):
            raise InputError(photos, f"sphere {cx:g},{cy:g} radius {r:g} does not lie inside the "
                                     f"{width}x{height} photographs")
    ALIGNERS[options.align](work, records, scale, circles)
    focal = _focal(options.focal_px, first["spec"], width)
    box = _output_box(records, width, height, options.crop)
    mode = options.normalise if options.normalise != "auto" else ("white" if options.white else "none")
    with folder_beside(out) as tmp:
        _write_stack(tmp, paths, records, circles, focal, box, mode, options, (width, height))
        if mask is not None:
            x0, y0, x1, y1 = box
            _write_mask(os.path.join(tmp, MASK), mask[y0:y1, x0:x1])
        kept = [r for r in records if r.kept]
        if len(kept) < MIN_IMAGES:
            raise InputError(photos, f"only {len(kept)} of {len(records)} photographs have a usable highlight; "
                                     "nothing written")
        summary = _report(tmp, records, circles, focal, box, mode, options.align)
    return records, summary


def photo_paths(folder):
    """The photographs of ``folder`` in name order."""
    if not os.path.isdir(folder):
        raise InputError(folder, "no such folder")
    names = sorted(n for n in os.listdir(folder) if n.lower().endswith(PHOTO_SUFFIXES + RAW_SUFFIXES))
    if not names:
        raise InputError(folder, f"holds no photographs ({', '.join(PHOTO_SUFFIXES + RAW_SUFFIXES[:3])}, ...)")
    raw = [n for n in names if n.lower().endswith(RAW_SUFFIXES)]
    if raw and "raw" not in oiio.get_string_attribute("format_list").split(","):
        raise InputError(os.path.join(folder, raw[0]), RAW_MISSING)
    return [os.path.join(folder, n) for n in names]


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
    from .stack import read_image

    pixels = read_image(path)
    if pixels.shape[:2] != (height, width):
        raise InputError(path, f"mask is {pixels.shape[1]}x{pixels.shape[0]}, the photographs {width}x{height}")
    return pixels.max(axis=2) > 0


def _write_mask(path, mask):
    spec = oiio.ImageSpec(mask.shape[1], mask.shape[0], 1, oiio.UINT8)
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec):
        raise OSError(f"{path}: cannot write ({oiio.geterror().strip()})")
    out.write_image(np.ascontiguousarray(mask[..., None], np.uint8) * np.uint8(255))
    out.close()


def _open(path):
    config = oiio.ImageSpec()
    config.attribute("raw:ColorSpace", "linear")  # RAW: linear, demosaiced
    inp = oiio.ImageInput.open(path, config)
    if inp is None:
        raise InputError(path, f"cannot decode image ({oiio.geterror().strip().splitlines()[-1:] or ['unknown']})")
    spec = inp.spec()
    inp.close()
    return {"width": spec.width, "height": spec.height, "spec": spec}


def _read_linear(path, width, height):
    """(H, W, 3) float32 linear RGB of a photograph."""
    config = oiio.ImageSpec()
    config.attribute("raw:ColorSpace", "linear")
    inp = oiio.ImageInput.open(path, config)
    if inp is None:
        raise InputError(path, "cannot decode image")
    spec = inp.spec()
    try:
        if (spec.width, spec.height) != (width, height):
            raise InputError(path, f"image is {spec.width}x{spec.height}, the first photograph {width}x{height}")
        pixels = inp.read_image(0, 0, 0, min(3, spec.nchannels), oiio.FLOAT)
        if pixels is None or inp.has_error:
            raise InputError(path, "cannot decode image (corrupt data)")
    finally:
        inp.close()
    pixels = pixels.reshape(height, width, -1)
    if pixels.shape[2] < 3:
        pixels = np.repeat(pixels[..., :1], 3, axis=2)
    raw = path.lower().endswith(RAW_SUFFIXES)
    encoding = "linear" if raw else detect(spec.getattribute("oiio:ColorSpace"), str(spec.format) == "float")
    return to_linear(np.nan_to_num(pixels, nan=0.0, posinf=0.0, neginf=0.0), encoding)


def _work_image(linear, scale):
    """The photograph's luminance, sRGB-encoded, at the working scale (float32)."""
    y = from_linear(linear @ LUMA, "srgb")
    if scale < 1:
        y = cv2.resize(y, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return y.astype(np.float32)


def _gradient(image):
    blurred = cv2.GaussianBlur(image, (0, 0), 1.5)
    return cv2.magnitude(cv2.Sobel(blurred, cv2.CV_32F, 1, 0), cv2.Sobel(blurred, cv2.CV_32F, 0, 1))


def _align_spheres(work, records, scale, circles):
    """Each photograph's warp from the first, from where it shows the spheres:
    their outlines do not move with the light, so neither does the estimate.
    One sphere gives the shift, two or more the shift and the turn."""
    reference = None
    for image, record in zip(work, records):
        centres = np.array([sphere_in(image, _scaled(c, scale))[:2] for c in circles])
        reference = centres if reference is None else reference
        warp = _rigid(reference, centres)
        moved = reference @ warp[:, :2].T + warp[:, 2]
        record.residual = float(np.hypot(*(moved - centres).T).max() / scale)
        record.warp = _full_scale(warp, scale)


def _scaled(circle, scale):
    cx, cy, r = circle
    return (cx + 0.5) * scale - 0.5, (cy + 0.5) * scale - 0.5, r * scale


def _rigid(a, b):
    """(2, 3) rotation and shift taking points a (K, 2) to b (K, 2) in least squares."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    angle = 0.0
    if len(a) > 1:
        da, db = a - ca, b - cb
        angle = math.atan2((da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0]).sum(), (da * db).sum())
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return np.hstack([rotation, (cb - rotation @ ca)[:, None]])


def _align_ecc(work, records, scale, circles):
    """Each photograph's warp from the first: ECC (Euclidean) on gradient
    magnitudes over the whole frame; phase correlation gives the starting
    shift. The moving light biases it (about a pixel on the synthetic coin):
    for frames without spheres that move with the camera."""
    reference = _gradient(work[0])
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 200, 1e-7)
    for image, record in zip(work, records):
        warp = np.eye(2, 3, dtype=np.float32)
        if record is not records[0]:
            moving = _gradient(image)
            (dx, dy), _ = cv2.phaseCorrelate(reference, moving)
            warp[:, 2] = (dx, dy)
            try:
                _, warp = cv2.findTransformECC(reference, moving, warp, cv2.MOTION_EUCLIDEAN, criteria, None, 5)
            except cv2.error:
                record.note = "cannot be aligned (ECC did not converge)"
                continue
            aligned = _gradient(_warped(image, warp, image.shape))
            (dx, dy), _ = cv2.phaseCorrelate(reference, aligned)  # what is left
            record.residual = math.hypot(dx, dy) / scale
        record.warp = _full_scale(warp.astype(np.float64), scale)


def _align_none(work, records, scale, circles):
    for record in records:
        record.warp = np.eye(2, 3)


ALIGNERS = {"spheres": _align_spheres, "ecc": _align_ecc, "none": _align_none}


def _full_scale(warp, scale):
    """A warp between working-scale images as one between full-size images
    (pixel centres: x_work = (x_full + 0.5) * scale - 0.5)."""
    a, t = warp[:, :2], warp[:, 2]
    offset = 0.5 / scale - 0.5
    full = np.empty((2, 3))
    full[:, :2] = a
    full[:, 2] = (t + 0.5) / scale - 0.5 - a @ np.full(2, offset) + offset
    return full


def find_spheres(photos, work, scale):
    """Mirror spheres as (cx, cy, r) px: circles of the median photograph
    (Hough) inside which nearly every photograph shows one small bright
    highlight, refined to the disc's area and centroid."""
    median = np.median(np.stack(work), axis=0)
    h, w = median.shape
    edges = np.clip(cv2.GaussianBlur(median, (0, 0), 1.0) * 255, 0, 255).astype(np.uint8)
    low = max(4, min(h, w) // 50)
    found = cv2.HoughCircles(edges, cv2.HOUGH_GRADIENT, dp=1, minDist=2 * low, param1=60, param2=20,
                             minRadius=low, maxRadius=min(h, w) // 4)
    spheres = []
    for cx, cy, r in ([] if found is None else found[0]):
        if any(math.hypot(cx - sx, cy - sy) < r + sr for sx, sy, sr in spheres):
            continue
        if _highlight_share(work, cx, cy, r) >= 0.6:
            spheres.append(_refined(median, cx, cy, r, 1.0))
    if not spheres:
        raise InputError(photos, "found no mirror sphere; give its circle with --sphere X Y R (px)")
    return [((cx + 0.5) / scale - 0.5, (cy + 0.5) / scale - 0.5, r / scale) for cx, cy, r in spheres]


def _work_warp(warp, scale):
    """Inverse of ``_full_scale``."""
    a, t = warp[:, :2], warp[:, 2]
    offset = 0.5 / scale - 0.5
    out = np.empty((2, 3))
    out[:, :2] = a
    out[:, 2] = (t - offset + a @ np.full(2, offset) + 0.5) * scale - 0.5
    return out


def _warped(image, warp, shape):
    """``image`` resampled onto the reference's pixels (``warp``: reference -> image)."""
    return cv2.warpAffine(image, warp, (shape[1], shape[0]), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                          borderMode=cv2.BORDER_REPLICATE)


def _highlight_share(images, cx, cy, r):
    """Share of the images whose disc (cx, cy, r) holds a highlight much brighter than the disc."""
    hits = 0
    for image in images:
        disc = _disc(image, cx, cy, 0.9 * r)
        if disc.size and disc.max() > 1.6 * np.median(disc) + 0.05:
            hits += 1
    return hits / len(images)


def _disc(image, cx, cy, r):
    yy, xx = np.ogrid[: image.shape[0], : image.shape[1]]
    return image[(xx - cx) ** 2 + (yy - cy) ** 2 < r * r]


def _refined(image, cx, cy, r, scale):
    """The disc's circle fitted to its outline, divided by ``scale``: along
    rays from the centre, where the level crosses midway between inside and
    outside (interpolated, so sub-pixel); rays that a highlight or a
    neighbour disturbs are dropped as outliers of a first fit."""
    angles = np.linspace(0, 2 * math.pi, 256, endpoint=False)
    radii = np.linspace(0.7 * r, 1.3 * r, max(16, int(1.2 * r)))
    xs = (cx + np.cos(angles)[:, None] * radii).astype(np.float32)
    ys = (cy + np.sin(angles)[:, None] * radii).astype(np.float32)
    profiles = cv2.remap(image.astype(np.float32), xs, ys, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    inside, outside = np.median(profiles[:, :4]), np.median(profiles[:, -4:])
    if abs(inside - outside) < 1e-3:
        return (cx + 0.5) / scale - 0.5, (cy + 0.5) / scale - 0.5, r / scale
    level = (inside + outside) / 2
    above = (profiles - level) * np.sign(inside - outside) > 0
    points = []
    for k in range(len(angles)):
        crossing = np.flatnonzero(above[k, :-1] & ~above[k, 1:])  # inside -> outside
        if len(crossing):
            j = crossing[-1]
            a, b = profiles[k, j] - level, profiles[k, j + 1] - level
            t = radii[j] + (radii[j + 1] - radii[j]) * a / (a - b)
            points.append((xs[k, 0] + (t - radii[0]) * math.cos(angles[k]), ys[k, 0] + (t - radii[0]) * math.sin(angles[k])))
    if len(points) < 16:
        return (cx + 0.5) / scale - 0.5, (cy + 0.5) / scale - 0.5, r / scale
    points = np.array(points, np.float64)
    x, y, radius = _circle_fit(points)
    residual = np.abs(np.hypot(points[:, 0] - x, points[:, 1] - y) - radius)
    x, y, radius = _circle_fit(points[residual <= max(3 * np.median(residual), 0.05)])
    return float((x + 0.5) / scale - 0.5), float((y + 0.5) / scale - 0.5), float(radius / scale)


def _circle_fit(points):
    """(cx, cy, r) of the least-squares circle through (K, 2) points (Kasa's linear fit)."""
    x, y = points[:, 0], points[:, 1]
    a = np.stack([x, y, np.ones_like(x)], axis=1)
    (d, e, f), *_ = np.linalg.lstsq(a, x * x + y * y, rcond=None)
    cx, cy = d / 2, e / 2
    return cx, cy, math.sqrt(max(f + cx * cx + cy * cy, 0.0))


def sphere_in(image, circle):
    """A sphere's circle (cx, cy, r) refined on one image (sRGB-encoded
    luminance) from its approximate place ``circle``."""
    cx, cy, r = circle
    x0, y0 = int(max(0, cx - 1.6 * r)), int(max(0, cy - 1.6 * r))
    patch = image[y0 : int(cy + 1.6 * r) + 1, x0 : int(cx + 1.6 * r) + 1]
    px, py, pr = _refined(patch, cx - x0, cy - y0, r, 1.0)
    if abs(pr - r) > 0.1 * r or np.hypot(px + x0 - cx, py + y0 - cy) > 0.2 * r:
        return circle  # not a clean disc here: keep the common one
    return px + x0, py + y0, pr


def _focal(option, spec, width):
    """Focal length in px: given, from EXIF (35 mm equivalent, or focal
    length and focal-plane resolution), or None (orthographic)."""
    if option is not None:
        return option or None
    f35 = spec.getattribute("Exif:FocalLengthIn35mmFilm")
    if f35:
        return float(f35) / 36.0 * width
    f, res, unit = (spec.getattribute(k) for k in ("Exif:FocalLength", "Exif:FocalPlaneXResolution",
                                                  "Exif:FocalPlaneResolutionUnit"))
    if f and res and unit in (2, 3):
        return float(f) * float(res) / (25.4 if unit == 2 else 10.0)
    return None


def _output_box(records, width, height, crop):
    """(x0, y0, x1, y1): the largest box whose pixels every aligned photograph covers, within ``crop``."""
    valid = np.ones((height, width), bool)
    ones = np.ones((height, width), np.uint8)
    for r in records:
        if not r.note:
            valid &= cv2.warpAffine(ones, r.warp, (width, height), flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
                                    borderValue=0) > 0
    x0, y0, x1, y1 = (crop[0], crop[1], crop[0] + crop[2], crop[1] + crop[3]) if crop else (0, 0, width, height)
    # The covered area is convex (shifted and turned rectangles overlap in a
    # convex region), so a box lies inside it when its edges do.
    while x1 - x0 > 1 and y1 - y0 > 1:
        sides = {"left": (~valid[y0:y1, x0]).sum(), "right": (~valid[y0:y1, x1 - 1]).sum(),
                 "top": (~valid[y0, x0:x1]).sum(), "bottom": (~valid[y1 - 1, x0:x1]).sum()}
        worst = max(sides, key=sides.get)
        if sides[worst] == 0:
            break
        x0, x1 = x0 + (worst == "left"), x1 - (worst == "right")
        y0, y1 = y0 + (worst == "top"), y1 - (worst == "bottom")
    return x0, y0, x1, y1


def highlight(luminance, circle):
    """((x, y) sub-pixel, confidence) of the lamp's highlight on a sphere, or (None, why)."""
    cx, cy, r = circle
    x0, y0 = int(max(0, cx - r)), int(max(0, cy - r))
    patch = luminance[y0 : int(cy + r) + 2, x0 : int(cx + r) + 2]
    yy, xx = np.mgrid[: patch.shape[0], : patch.shape[1]]
    disc = (xx + x0 - cx) ** 2 + (yy + y0 - cy) ** 2 < (0.97 * r) ** 2
    values = np.where(disc, patch, 0)
    peak, base = float(values.max()), float(np.median(patch[disc]))
    if peak < 3 * base + 0.02:
        return None, "no highlight on the sphere (in shadow?)"
    threshold = base + 0.5 * (peak - base)
    count, labels, stats, _ = cv2.connectedComponentsWithStats((values > threshold).astype(np.uint8))
    main = labels[np.unravel_index(np.argmax(values), values.shape)]
    if stats[main, cv2.CC_STAT_AREA] > MAX_BLOB * disc.sum():
        return None, f"highlight is a blob of {stats[main, cv2.CC_STAT_AREA]} px (saturated, or not a point lamp)"
    others = [values[labels == k].max() for k in range(1, count) if k != main]
    second = max(others, default=base)
    confidence = float(np.clip(1 - (second - base) / (peak - base), 0, 1))
    if confidence < 0.3:
        return None, "two highlights of similar brightness on the sphere"
    weights = np.where(labels == main, values - threshold, 0)
    total = weights.sum()
    return ((float((weights * xx).sum() / total + x0), float((weights * yy).sum() / total + y0)), confidence)


def light_from_highlight(point, circle, focal=None, centre=None):
    """Unit light direction (x right, y up, z to the camera) from a highlight
    at ``point`` on sphere ``circle``: the view ray reflected about the
    sphere's normal there. The view is orthographic, or with ``focal`` (px)
    the ray from the sphere to a camera over ``centre`` (the principal point)."""
    cx, cy, r = circle
    nx, ny = (point[0] - cx) / r, -(point[1] - cy) / r
    n = np.array([nx, ny, math.sqrt(max(0.0, 1 - nx * nx - ny * ny))])
    n /= np.linalg.norm(n)
    view = np.array([0.0, 0.0, 1.0])
    if focal:
        view = np.array([centre[0] - cx, -(centre[1] - cy), focal])
        view /= np.linalg.norm(view)
    light = 2 * (n @ view) * n - view
    return light / np.linalg.norm(light)


def _write_stack(folder, paths, records, circles, focal, box, mode, options, size):
    x0, y0, x1, y1 = box
    centre = ((size[0] - 1) / 2, (size[1] - 1) / 2)
    gains, reference = None, None
    names, lights = [], []
    for path, record in bar(list(zip(paths, records)), desc="write"):
        if record.note:
            continue
        linear = _read_linear(path, *size)
        aligned = _warped(linear, record.warp, linear.shape) if record.warp is not None else linear
        luminance = aligned @ LUMA
        _measure_light(record, luminance, circles, focal, centre)
        if not record.kept:
            continue
        if gains is None:
            gains = _white_balance(aligned, options.grey)
        aligned *= gains
        level = _intensity(aligned @ LUMA, record, circles, mode, options.white)
        reference = reference or level
        record.gain = float(reference / level) if level > 0 else 1.0
        out = from_linear(np.clip(aligned[y0:y1, x0:x1] * record.gain, 0, None), "srgb")
        name = os.path.splitext(record.name)[0] + ".png"
        _write_16bit(os.path.join(folder, name), out)
        names.append(name)
        lights.append(record.light)
    if names:
        write_lp(os.path.join(folder, "stack.lp"), names, np.array(lights))


def _measure_light(record, luminance, circles, focal, centre):
    found = []
    encoded = from_linear(luminance, "srgb")
    for k, circle in enumerate(circles):
        circle = sphere_in(encoded, circle)  # where this photograph shows it: alignment is not exact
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
        return float(np.mean([_sphere_diffuse(luminance, c, record.light) for c in circles]))
    return 1.0


def _sphere_diffuse(luminance, circle, light):
    """Slope of the sphere's luminance against n.l (the lamp's diffuse light
    on the ball; the intercept takes what the ball reflects of the room),
    away from the highlight."""
    cx, cy, r = circle
    yy, xx = np.mgrid[: luminance.shape[0], : luminance.shape[1]]
    nx, ny = (xx - cx) / r, -(yy - cy) / r
    inside = nx * nx + ny * ny < 0.9**2
    nz = np.sqrt(np.clip(1 - nx * nx - ny * ny, 0, 1))
    shade = np.clip(nx * light[0] + ny * light[1] + nz * light[2], 0, None)[inside]
    values = luminance[inside]
    keep = values < np.percentile(values, 98)  # not the highlight
    slope, _ = np.polyfit(shade[keep], values[keep], 1)
    return max(float(slope), 1e-9)


def _write_16bit(path, srgb):
    data = np.rint(np.clip(srgb, 0, 1) * 65535).astype(np.uint16)
    spec = oiio.ImageSpec(data.shape[1], data.shape[0], 3, oiio.UINT16)
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec):
        raise OSError(f"{path}: cannot write ({oiio.geterror().strip()})")
    out.write_image(np.ascontiguousarray(data))
    out.close()


def _report(folder, records, circles, focal, box, mode, align):
    """Write prepare.json; returns the summary line."""
    kept = [r for r in records if r.kept]
    residual = max(r.residual for r in records)
    disagreement = max((r.disagreement for r in kept), default=0.0)
    report = {
        "spheres": [[round(v, 3) for v in c] for c in circles], "focal_px": focal,
        "view": "perspective" if focal else "orthographic", "crop": list(box), "normalise": mode,
        "align": align, "alignment_residual_px": round(residual, 3),
        "photographs": [{"name": r.name, "kept": r.kept, "light": None if r.light is None else r.light.round(6).tolist(),
                         "confidence": r.confidence, "disagreement_deg": r.disagreement, "gain": r.gain,
                         "warp": r.warp.round(6).tolist(), "residual_px": round(r.residual, 3),
                         "highlights": r.highlights, "note": r.note}
                        for r in records],
    }
    with open(os.path.join(folder, REPORT), "w") as f:
        json.dump(report, f, indent=1)
    x0, y0, x1, y1 = box
    return (f"{len(kept)} of {len(records)} photographs, {x1 - x0}x{y1 - y0} px, {len(circles)} sphere(s), "
            f"largest alignment residual {residual:.2f} px"
            + (f", spheres disagree by up to {disagreement:.2f} deg" if len(circles) > 1 else ""))


def table(records):
    """The per-photograph summary lines."""
    lines = [f"{'image':<24} {'light x y z':<26} {'conf':>5} {'shift dx dy (px)':>17} {'rot':>6}  note"]
    for r in records:
        light = " ".join(f"{v:+.3f}" for v in r.light) if r.kept else "-"
        conf = f"{r.confidence:.2f}" if r.confidence is not None else "-"
        dx, dy, rot = r.shift
        lines.append(f"{r.name:<24} {light:<26} {conf:>5} {dx:>8.2f} {dy:>8.2f} {rot:>6.2f}  {r.note}")
    return lines
