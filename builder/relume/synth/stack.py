"""``relume synth``: a synthetic coin stack with ground truth.

A coin is a height field (rim, a relief design: a laureate head or a wreath,
a legend around the rim; see ``design``) with spatially varying metal worn
where it is highest: a diffuse colour with patina and a specular
(Blinn-Phong) lobe, optional cast shadows, on a dark backdrop. It is lit
from a dome, a ring or free-form light set; the stack, held-out test images
and the true normals, albedo and mask are written as a capture tool would:
8- and 16-bit images sRGB-encoded, EXR linear; with them, per pixel, how many
of the stack's lights are not Lambertian there (highlights, cast shadows).
"""

from dataclasses import dataclass, replace
import math
import os

import cv2
import numpy as np

from ..core.encoding import from_linear
from ..core.imageio import write_image
from ..core.lights import light_directions, write_lp
from ..fit.solve import LUMA
from .camera_raw import write_dng
from .design import arc_weight, design as relief_of, flatten, grid, patina, worn_arc



@dataclass(frozen=True)
class SynthOptions:
    size: int = 512
    lights: int = 49
    light_set: str = "dome"
    test_lights: int = 12
    bits: int = 8
    format: str = "png"
    shadows: bool = True
    noise: float = 0.002
    legend: str = "RELVME - MONETA - AVG"
    seed: int = 1
    design: str = "portrait"  # the relief: "portrait" (a laureate head) or "wreath" (a wreath around S C)
    wear: float = None  # centre of the arc of worn legend, degrees clockwise from 12 o'clock; None: from the seed
    metal: str = "bronze"  # design.METALS: bronze, silver or electrum, each with its own patina
    bands: tuple = ()  # spectral bands, each a grey stack of its own lights in BAND/; the first shows the pattern


@dataclass
class Coin:
    """The scene: height (px), unit normals, albedo, specular strength, mask."""

    height: np.ndarray
    normals: np.ndarray
    albedo: np.ndarray
    specular: np.ndarray
    shininess: float
    mask: np.ndarray


def make_coin(size, legend="RELVME", seed=1, design="portrait", wear=None, metal="bronze"):
    """A coin filling most of a size x size frame: a raised rim, a relief ``design`` (``design.DESIGNS``:
    a laureate head or a wreath around S C), flattened and polished where it is highest, the ``legend``
    around the rim worn away over an arc centred ``wear`` degrees clockwise from 12 o'clock (default
    ``design.worn_arc(seed)``), struck in ``metal`` (``design.METALS``) under a patina, mottled by the seed,
    that collects in the recesses."""
    rng = np.random.default_rng(seed)
    x, y = grid(size)
    r = np.hypot(x, y)
    mask = r <= 1.0
    s = size / 512.0
    relief, worn = flatten(relief_of(size, design))
    arc = arc_weight(size, worn_arc(seed) if wear is None else wear) * mask
    rim = np.clip((r - 0.88) / 0.04, 0, 1) * mask
    height = np.where(mask, 6 * s, 0).astype(np.float32)
    height += 5 * s * rim * (1 - 0.15 * arc) + 12 * s * relief
    letters = _legend(size, legend)  # worn: faint, rounded lumps that low light brings back
    letters = letters * (1 - arc) + 0.25 * arc * cv2.GaussianBlur(letters, (0, 0), 2.5 * s)
    height += letters * 3 * s * mask
    height = cv2.GaussianBlur(height.astype(np.float32), (0, 0), 1.2 * s)
    noise = cv2.GaussianBlur(rng.standard_normal((size, size)).astype(np.float32), (0, 0), 12 * s)
    noise = noise / (np.abs(noise).max() + 1e-6)
    worn = np.maximum(worn, (0.5 + 0.4 * arc) * np.clip((r - 0.91) / 0.03, 0, 1))  # the rim's top, handled
    albedo, specular = patina(height, worn, noise, size, metal)
    backdrop = 0.05 + 0.01 * rng.standard_normal((size, size, 1)).astype(np.float32)
    albedo = np.where(mask[..., None], albedo, backdrop)
    specular = np.where(mask, specular, 0.0).astype(np.float32)
    return Coin(height, _normals(height), albedo.astype(np.float32), specular, 40.0, mask)


def _legend(size, text):
    """Raised letters around the rim: text drawn on a straight strip (x is the
    angle, y runs inward from the frame's edge), then wrapped by warpPolar."""
    radius, turns = size // 2, size * 3
    strip = np.zeros((radius, turns), np.uint8)
    scale = size / 260
    thick = max(1, int(size / 160))
    (tw, th), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_DUPLEX, scale, thick)
    baseline = int(radius - 0.72 * 0.44 * size)
    cv2.putText(strip, text, (int(max(0, turns * 0.75 - tw / 2)), baseline), cv2.FONT_HERSHEY_DUPLEX, scale, 255,
                thick, cv2.LINE_AA)
    polar = np.ascontiguousarray(strip[::-1].T)  # rows: angle, cols: radius from the centre
    flags = cv2.WARP_POLAR_LINEAR + cv2.WARP_INVERSE_MAP + cv2.INTER_LINEAR
    letters = cv2.warpPolar(polar, (size, size), ((size - 1) / 2, (size - 1) / 2), radius, flags)
    return letters.astype(np.float32) / 255


def _normals(height):
    """Unit normals of a height field: x right, y up (rows grow down)."""
    gy, gx = np.gradient(height)
    n = np.stack([-gx, gy, np.ones_like(height)], axis=2)
    return (n / np.linalg.norm(n, axis=2, keepdims=True)).astype(np.float32)


def render_coin(coin, light, shadows=True):
    """(H, W, 3) float32 image of the coin under a unit light direction."""
    return _image(coin, *_shading(coin, light, shadows))


def _image(coin, ndotl, spec, lit):
    return (coin.albedo * (ndotl * lit)[..., None] + (spec * lit)[..., None]).astype(np.float32)


def _shading(coin, light, shadows):
    """(H, W) cosine n.l (0 facing away), specular lobe and the share of the light that reaches the pixel."""
    light = np.asarray(light, np.float32)
    n = coin.normals
    ndotl = np.clip(n @ light, 0, None)
    half = light + np.array([0, 0, 1], np.float32)
    half /= np.linalg.norm(half)
    spec = coin.specular * np.clip(n @ half, 0, None) ** coin.shininess * (ndotl > 0)
    lit = _shadow(coin.height, light) if shadows else np.ones_like(ndotl)
    return ndotl, spec, lit


# A light is not Lambertian at a pixel where the image departs from albedo * max(n.l, 0) by more than
# this share of the pixel's albedo (luminance): a highlight above it, a cast shadow below it.
OUTLIER_SHARE = 0.05


class OutlierCounts:
    """Per pixel, how many lights so far were not Lambertian there: (H, W) uint16 ``bright``, ``dark``."""

    def __init__(self, coin):
        self.albedo = coin.albedo @ LUMA
        self.bright, self.dark = (np.zeros(self.albedo.shape, np.uint16) for _ in range(2))

    def add(self, ndotl, spec, lit):
        departure = spec * lit - self.albedo * ndotl * (1 - lit)
        self.bright += departure > OUTLIER_SHARE * self.albedo
        self.dark += departure < -OUTLIER_SHARE * self.albedo


def _shadow(height, light, steps=24):
    """1 where the light reaches the surface, 0 in cast shadow (height-field march)."""
    horizontal = math.hypot(light[0], light[1])
    if horizontal < 1e-6:
        return np.ones_like(height)
    slope = light[2] / horizontal  # height gained per pixel toward the light
    reach = min(height.max() / max(slope, 1e-3), height.shape[0] / 4)
    dx, dy = light[0] / horizontal, -light[1] / horizontal  # image rows grow down
    blocked = np.zeros_like(height, bool)
    for t in np.linspace(1, max(reach, 1), steps):
        # the height t pixels toward the light: a shift, which warpAffine makes without maps of coordinates
        shift = np.float32([[1, 0, dx * t], [0, 1, dy * t]])
        ahead = cv2.warpAffine(height, shift, height.shape[::-1], flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                               borderMode=cv2.BORDER_REPLICATE)
        blocked |= ahead > height + slope * t + 0.05
    lit = 1 - blocked.astype(np.float32)
    return cv2.GaussianBlur(lit, (0, 0), 0.7)


def hidden_pattern(size):
    """(size, size) float32 0-1: a cross and a ring drawn under the coin's surface, which only the first
    spectral band of ``relume synth --bands`` shows (as an underdrawing shows in infrared)."""
    pattern = np.zeros((size, size), np.uint8)
    c, r = size // 2, int(0.2 * size)
    cv2.circle(pattern, (c, c), r, 255, max(2, size // 48))
    cv2.line(pattern, (c - r // 2, c - r // 2), (c + r // 2, c + r // 2), 255, max(2, size // 48))
    cv2.line(pattern, (c - r // 2, c + r // 2), (c + r // 2, c - r // 2), 255, max(2, size // 48))
    return cv2.GaussianBlur(pattern.astype(np.float32) / 255, (0, 0), max(1.0, size / 256))


def _write_band(out, k, coin, options, rng):
    """Spectral band ``k`` of ``options.bands``: a grey stack of the coin lit from its own free-hand lights,
    into ``out/NAME``; its albedo (and for the first band the pattern it shows) into truth/."""
    band, grey = options.bands[k], coin.albedo @ LUMA
    options = _developed_format(options)  # a band's camera is monochrome: no mosaic to develop
    if k == 0:
        shown = hidden_pattern(options.size) * coin.mask
        grey = grey * (1 - 0.75 * shown)  # dark enough to stand out of the patina's uneven albedo
        write_frame(os.path.join(out, "truth", "pattern.png"), shown[..., None], 8)
    scene = Coin(coin.height, coin.normals, np.repeat(grey[..., None], 3, axis=-1), coin.specular * 0.5,
                 coin.shininess, coin.mask)
    lights = light_directions(options.lights, "free", options.seed + 7 * (1 + k))
    names = [f"{band}{i + 1:03d}.{options.format}" for i in range(len(lights))]
    _write_stack(os.path.join(out, band), "stack.lp", names, lights, scene, options, rng, channels=1)
    write_frame(os.path.join(out, "truth", f"{band}-albedo.png"), grey[..., None], 8, encode=True)


def _write_stack(folder, lp, names, lights, scene, options, rng, channels=3, counts=None,
                 progress=lambda it, total: it):
    """``scene`` under each light written into ``folder`` as a camera writes it (noise, encoding, bit
    depth; ``channels`` of them), and its light file ``lp``; ``counts`` (OutlierCounts) adds each light."""
    os.makedirs(folder, exist_ok=True)
    for name, light in progress(list(zip(names, lights)), len(names)):
        shading = _shading(scene, light, options.shadows)
        if counts is not None:
            counts.add(*shading)
        image = _image(scene, *shading)[..., :channels]
        if options.noise:
            image = image + rng.normal(0, options.noise, image.shape).astype(np.float32)
        write_frame(os.path.join(folder, name), image, options.bits, encode=True)
    write_lp(os.path.join(folder, lp), names, lights)


def _developed_format(options):
    """Options for images written as a camera develops them: 16-bit PNG in place of DNG."""
    return replace(options, format="png", bits=16) if options.format == "dng" else options


def write_frame(path, pixels, bits, encode=False):
    """Write (H, W, C) float pixels as an 8- or 16-bit image (float for .exr).

    encode: sRGB-encode linear pixels first, as a camera does for integer
    files (EXR stays linear). JPEG at quality 95 with halved chroma, as cameras write it.
    DNG: the linear pixels as the synthetic camera records them raw (``camera_raw``)."""
    if path.endswith(".dng"):
        write_dng(path, pixels)
        return
    if path.endswith(".exr"):
        write_image(path, pixels)
        return
    if encode:
        pixels = from_linear(pixels, "srgb")
    peak = 255 if bits == 8 else 65535
    data = np.rint(np.clip(pixels, 0, 1) * peak).astype(np.uint8 if bits == 8 else np.uint16)
    write_image(path, data, quality=95, full_chroma=False, fast=True)


def synth(out, options=SynthOptions(), progress=lambda it, total: it):
    """Write a stack, held-out test images and ground truth into ``out``."""
    if options.format == "jpg" and options.bits != 8:
        raise ValueError("JPEG holds 8 bits only")
    rng = np.random.default_rng(options.seed)
    coin = make_coin(options.size, options.legend, options.seed, options.design, options.wear, options.metal)
    os.makedirs(os.path.join(out, "truth"), exist_ok=True)
    lights = light_directions(options.lights, options.light_set, options.seed)
    test = light_directions(options.test_lights, "free", options.seed + 100, min_elevation=20)
    outliers = OutlierCounts(coin)
    # held-out images as a camera develops them: a RAW stack is scored against 16-bit PNGs
    held_out = _developed_format(options)
    sets = ((out, "stack.lp", lights, outliers, options), (os.path.join(out, "Test"), "dirs.lp", test, None, held_out))
    for folder, lp, dirs, counts, written in sets:
        names = [f"image{i + 1:03d}.{written.format}" for i in range(len(dirs))]
        _write_stack(folder, lp, names, dirs, coin, written, rng, counts=counts, progress=progress)
    truth = os.path.join(out, "truth")
    write_frame(os.path.join(truth, "normals.exr"), coin.normals, 32)
    write_frame(os.path.join(truth, "normals.png"), coin.normals * 0.5 + 0.5, 8)
    write_frame(os.path.join(truth, "albedo.png"), coin.albedo, 8, encode=True)
    write_frame(os.path.join(truth, "mask.png"), coin.mask[..., None].astype(np.float32), 8)
    for k in range(len(options.bands)):
        _write_band(out, k, coin, options, rng)
    bright, dark = outliers.bright, outliers.dark
    for name, count in (("outliers", bright + dark), ("outliers-bright", bright), ("outliers-dark", dark)):
        write_image(os.path.join(truth, f"{name}.png"), count[..., None])
    return out
