"""A synthetic capture session, the input of ``relume prepare`` with its ground truth.

The coin of ``synth`` lies on the left of a wider frame; beside it sit one
or two mirror spheres and optionally a matte white target. The spheres come
in two styles: ``chrome`` (a glossy ball that reflects a dim room all over
and, sharply, the lamp) and ``black``, the usual dome setup: a black glass
ball on black velvet under a dark dome, which reflects a few per cent
(Fresnel), so its body is a faint dark disc that fades into the backdrop at
its rim, casts a shadow on the velvet, and shows one small saturated
highlight. Each photograph may be shaken (a random sub-pixel shift and a
small rotation of the whole frame) and lit a little brighter or dimmer than
the others, as a hand-held light is. The photographs carry no light file:
``truth/`` holds the true lights, shakes, intensities and target positions.
"""

from dataclasses import dataclass, replace
import json
import math
import os

import cv2
import numpy as np

from ..core.lights import read_lp, write_lp
from ..core.lights import light_directions
from .stack import make_coin, render_coin, write_frame

SPHERE_STYLES = ("chrome", "black")
LAMP_SIGMA = math.radians(2.5)  # chrome: angular spread of the lamp's reflection
ROOM = 0.12  # chrome: what the ball reflects away from the lamp
BALL_DIFFUSE = 0.03
WHITE_ALBEDO = 0.8

GLASS_F0 = 0.04  # black glass (n = 1.5) reflects 4 % head-on, all of it at grazing (Schlick)
GLASS_HAZE = 0.005  # the black ball's faint diffuse part
VELVET = 0.025  # albedo of the black backdrop
DOME = 0.003  # what the dome's matte black inside sends back, relative to a lit white
SHADE = 0.08  # what a shadow on the backdrop keeps (light bounced inside the dome)
LAMP_RADIUS = math.radians(0.6)  # the lamp's angular radius seen from the ball
PSF_SIGMA = 0.6  # px: the lens's blur
BLOOM = 0.04  # share of the light the lens spreads into a glare around bright spots ...
BLOOM_SIGMA = 4.0  # ... over this many px
FULL_WELL = 40000  # electrons a pixel holds at full scale: its shot noise (black style: a camera at base ISO) ...
READ_NOISE = 3  # ... and the electrons' read noise (the velvet is then 1-2 levels of 8 bits noisy, as in a dome)


@dataclass(frozen=True)
class CaptureOptions:
    size: int = 384  # the coin's square; the frame is 1.45 times as wide
    lights: int = 36
    light_set: str = "dome"
    spheres: int = 1
    sphere_style: str = "chrome"
    sphere_radius: float = None  # px; None: 0.12 of size
    white_target: bool = True
    shake: float = 0.0  # standard deviation of the shift (px); rotation 0.1 deg per px
    intensity_jitter: float = 0.0  # standard deviation of each lamp's relative brightness
    bits: int = 8
    format: str = "jpg"
    noise: float = 0.002  # standard deviation of the additive noise (chrome; black: the sensor's, see FULL_WELL)
    seed: int = 1


def layout(size, spheres, radius=None):
    """Frame size (w, h), sphere circles [(cx, cy, r)] and the white target box (x, y, w, h), in px."""
    width = int(round(size * 1.45))
    r = radius or 0.12 * size
    cx = size * 1.22
    circles = [(cx, size * 0.2, r), (cx, size * 0.5, r)][:spheres]
    box = (int(size * 1.10), int(size * 0.72), int(size * 0.24), int(size * 0.2))
    return (width, size), circles, box


def largest_radius(size):
    """The largest sphere radius (px) that ``layout`` fits beside a coin of
    ``size``: two spheres apart and in the frame."""
    return 0.14 * size


def render_frame(coin, size, circles, box, light, white_target):
    """(H, W, 3) float32 linear photograph of the whole scene under one light: chrome spheres."""
    (width, height), _, _ = layout(size, len(circles))
    frame = np.empty((height, width, 3), np.float32)
    frame[:] = 0.05 * max(light[2], 0)
    frame[:, :size] = render_coin(coin, light, shadows=True)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    for cx, cy, r in circles:
        nx, ny = (xx - cx) / r, -(yy - cy) / r
        inside = nx * nx + ny * ny < 1
        nz = np.sqrt(np.clip(1 - nx * nx - ny * ny, 0, 1))
        reflected = np.stack([2 * nz * nx, 2 * nz * ny, 2 * nz * nz - 1], axis=-1)  # the view ray, mirrored
        angle = np.arccos(np.clip(reflected @ np.asarray(light, np.float32), -1, 1))
        ball = ROOM + 3.0 * np.exp(-0.5 * (angle / LAMP_SIGMA) ** 2)
        ball += BALL_DIFFUSE * np.clip(nx * light[0] + ny * light[1] + nz * light[2], 0, None)
        frame[inside] = ball[inside, None]
    _white_target(frame, box, light, white_target)
    return frame


def _white_target(frame, box, light, present):
    if present:
        x, y, w, h = box
        frame[y : y + h, x : x + w] = WHITE_ALBEDO * light[2]


def velvet(width, height, rng):
    """(H, W) albedo of black velvet: a little uneven, in patches and from pixel to pixel."""
    patches = cv2.GaussianBlur(rng.standard_normal((height, width)).astype(np.float32), (0, 0), 6.0)
    patches /= np.abs(patches).max() + 1e-6
    grain = rng.standard_normal((height, width)).astype(np.float32)
    return (VELVET * (1 + 0.2 * patches + 0.05 * grain)).astype(np.float32)


def on_velvet(coin, cloth):
    """The coin lying on the cloth (its square's backdrop replaced)."""
    size = coin.mask.shape[0]
    albedo = np.where(coin.mask[..., None], coin.albedo, cloth[:size, :size, None])
    return replace(coin, albedo=albedo.astype(np.float32))


def render_black_frame(coin, cloth, circles, box, light, white_target):
    """(H, W, 3) float32 linear photograph of the dome setup under one light:
    the coin and black glass spheres on black velvet (``cloth``, (H, W)
    albedo), the spheres' shadows, the lens's blur and glare, and each
    sphere's highlight; not yet clipped (the sensor does that)."""
    height, width = cloth.shape
    light = np.asarray(light, np.float64)
    size = coin.mask.shape[0]
    frame = np.repeat((cloth * max(light[2], 0))[..., None], 3, axis=2)
    frame[:, :size] = render_coin(coin, light, shadows=True)
    _white_target(frame, box, light, white_target)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    frame *= _lit(xx, -yy, circles, light)[..., None]
    table = frame.copy()  # what the balls reflect below their equator: velvet, shadows, the coin
    for circle in circles:
        _draw_black_ball(frame, table, circle, light)
    frame = ((1 - BLOOM) * cv2.GaussianBlur(frame, (0, 0), PSF_SIGMA)
             + BLOOM * cv2.GaussianBlur(frame, (0, 0), BLOOM_SIGMA))
    for circle in circles:
        _add_highlight(frame, circle, light)
    return frame


def _fresnel(cosine):
    return GLASS_F0 + (1 - GLASS_F0) * (1 - np.clip(cosine, 0, 1)) ** 5


def _lit(x, y, circles, light):
    """How much of the lamp reaches points (x, y up; px) of the table past
    the spheres resting on it: 1 in the open, ``SHADE`` in a shadow, soft
    over the penumbra that the lamp's size gives."""
    seen = np.ones(np.shape(x), np.float32)
    for cx, cy, r in circles:
        dx, dy, dz = x - cx, y + cy, -r  # from the sphere's centre
        along = dx * light[0] + dy * light[1] + dz * light[2]
        miss = np.sqrt(np.maximum(dx * dx + dy * dy + dz * dz - along * along, 0))
        penumbra = np.maximum(-along * LAMP_RADIUS, 0.5)
        visible = np.clip(0.5 + (miss - r) / (2 * penumbra), 0, 1)
        seen = np.minimum(seen, np.where(along < 0, visible, 1))
    return SHADE + (1 - SHADE) * seen


def _draw_black_ball(frame, table, circle, light):
    """Paint a black glass ball over ``frame`` (antialiased at its rim): the
    dome above and the table below (``table``: the frame without balls) that
    it reflects, weighted by Fresnel, and its haze; the lamp's own reflection
    is added after the lens blur (``_add_highlight``)."""
    cx, cy, r = circle
    x0, y0 = int(max(0, cx - r - 2)), int(max(0, cy - r - 2))
    x1, y1 = int(min(frame.shape[1], cx + r + 3)), int(min(frame.shape[0], cy + r + 3))
    yy, xx = np.mgrid[y0:y1, x0:x1].astype(np.float32)
    distance = np.hypot(xx - cx, yy - cy)
    cover = np.clip(0.5 + r - distance, 0, 1)[..., None]  # share of each pixel the ball covers
    scale = np.minimum(1, (r - 1e-3) / np.maximum(distance, 1e-6))
    nx, ny = (xx - cx) * scale / r, -(yy - cy) * scale / r
    nz = np.sqrt(np.clip(1 - nx * nx - ny * ny, 0, 1))
    d = np.stack([2 * nz * nx, 2 * nz * ny, 2 * nz * nz - 1], axis=-1)  # the view ray, mirrored
    sx, sy, sz = cx + r * nx, -cy + r * ny, r + r * nz  # the surface point (y up, z above the table)
    t = np.where(d[..., 2] < 0, -sz / np.minimum(d[..., 2], -1e-6), 0)
    below = cv2.remap(table, sx + t * d[..., 0], -(sy + t * d[..., 1]), cv2.INTER_LINEAR,
                      borderMode=cv2.BORDER_REFLECT)
    seen = np.where(d[..., 2:] < 0, below, DOME * max(light[2], 0))
    shade = np.clip(nx * light[0] + ny * light[1] + nz * light[2], 0, None)
    fresnel = _fresnel(nz)[..., None]
    ball = fresnel * seen + (1 - fresnel) * GLASS_HAZE * shade[..., None]
    patch = frame[y0:y1, x0:x1]
    patch[:] = patch * (1 - cover) + ball * cover


def _add_highlight(frame, circle, light):
    """Add the lamp's reflection on a sphere, drawn analytically where the
    mirror law puts it (sub-pixel): its light is the lamp's, weighted by
    Fresnel, over the ball's cross-section spread evenly over the sphere of
    directions (pi r^2 / 4 lit-white pixels), its shape the lamp's image
    (squeezed toward the rim) blurred by the lens (core and glare) and the
    pixel's own area."""
    cx, cy, r = circle
    half = np.asarray(light, np.float64) + (0, 0, 1)
    half /= np.linalg.norm(half)
    if half[2] <= 0:
        return
    px, py = cx + r * half[0], cy - r * half[1]
    energy = float(_fresnel(half[2])) * math.pi * r * r / 4
    horizontal = math.hypot(half[0], half[1])
    radial = np.array([half[0], -half[1]]) / horizontal if horizontal > 1e-9 else np.array([1.0, 0.0])
    tangent = np.array([-radial[1], radial[0]])
    footprint = (r * half[2] * LAMP_RADIUS / 2) ** 2 * np.outer(radial, radial) \
        + (r * LAMP_RADIUS / (2 * half[2])) ** 2 * np.outer(tangent, tangent)
    reach = int(4 * BLOOM_SIGMA + 3)
    x0, y0 = max(0, int(px) - reach), max(0, int(py) - reach)
    x1, y1 = min(frame.shape[1], int(px) + reach + 1), min(frame.shape[0], int(py) + reach + 1)
    yy, xx = np.mgrid[y0:y1, x0:x1].astype(np.float64)
    offsets = np.stack([xx - px, yy - py], axis=-1)
    spot = np.zeros(xx.shape)
    for share, sigma in ((1 - BLOOM, PSF_SIGMA), (BLOOM, BLOOM_SIGMA)):
        cov = footprint + (sigma * sigma + 1 / 12) * np.eye(2)
        inv = np.linalg.inv(cov)
        q = np.einsum("...i,ij,...j->...", offsets, inv, offsets)
        spot += share * np.exp(-0.5 * q) / (2 * math.pi * math.sqrt(np.linalg.det(cov)))
    frame[y0:y1, x0:x1] += (energy * spot)[..., None].astype(np.float32)


def shake_matrix(width, height, dx, dy, degrees):
    """(2, 3) affine map from the steady frame to the shaken one: a turn of
    ``degrees`` (counter-clockwise on screen) about the centre, then a shift."""
    m = cv2.getRotationMatrix2D(((width - 1) / 2, (height - 1) / 2), degrees, 1.0)
    m[:, 2] += (dx, dy)
    return m


def shaken(frame, dx, dy, degrees):
    """The frame as a shaken camera sees it."""
    h, w = frame.shape[:2]
    return cv2.warpAffine(frame, shake_matrix(w, h, dx, dy, degrees), (w, h), flags=cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_REPLICATE)


def _noise(frame, options, rng):
    """The sensor's noise on a linear frame: additive, or (black style) shot and read noise."""
    if options.sphere_style == "black":
        sigma = np.sqrt((READ_NOISE / FULL_WELL) ** 2 + np.clip(frame, 0, None) / FULL_WELL)
        return (rng.standard_normal(frame.shape) * sigma).astype(np.float32)
    return rng.normal(0, options.noise, frame.shape).astype(np.float32)


def synth_capture(out, options=CaptureOptions(), progress=lambda it, total: it):
    """Write the photographs into ``out`` and the ground truth into ``out/truth``."""
    rng = np.random.default_rng(options.seed)
    coin = make_coin(options.size, seed=options.seed)
    frame_size, circles, box = layout(options.size, options.spheres, options.sphere_radius)
    if options.sphere_style == "black":
        cloth = velvet(*frame_size, np.random.default_rng(options.seed + 1))
        coin = on_velvet(coin, cloth)
        render = lambda light: render_black_frame(coin, cloth, circles, box, light, options.white_target)
    else:
        render = lambda light: render_frame(coin, options.size, circles, box, light, options.white_target)
    lights = light_directions(options.lights, options.light_set, options.seed)
    os.makedirs(os.path.join(out, "truth"), exist_ok=True)
    names, shakes, gains = [], [], []
    for i, light in progress(list(enumerate(lights)), len(lights)):
        shake = (rng.normal(0, options.shake, 2).tolist() + [float(rng.normal(0, 0.1 * options.shake))]
                 if options.shake and i else [0.0, 0.0, 0.0])  # the first photograph is the reference
        gain = float(1 + rng.normal(0, options.intensity_jitter)) if options.intensity_jitter else 1.0
        frame = render(light) * gain
        frame = shaken(frame, *shake) if any(shake) else frame
        frame = frame + _noise(frame, options, rng)
        names.append(f"photo{i + 1:03d}.{options.format}")
        write_frame(os.path.join(out, names[-1]), frame, options.bits, encode=True)
        shakes.append(shake)
        gains.append(gain)
    truth = os.path.join(out, "truth")
    write_lp(os.path.join(truth, "lights.lp"), names, lights)
    with open(os.path.join(truth, "capture.json"), "w") as f:
        json.dump({"frame": frame_size, "coin": [0, 0, options.size, options.size], "spheres": circles,
                   "sphere_style": options.sphere_style,
                   "white_target": list(box) if options.white_target else None,
                   "shake": {"dx dy degrees": shakes, "about": "the frame's centre, after the first photograph"},
                   "intensity": gains}, f, indent=1)
    return out


def capture_errors(folder, lights, warps):
    """(light errors in degrees, alignment errors in px) of estimates against
    the truth of the session in ``folder``: per photograph, the angle to the
    true light, and the largest displacement over the frame's corners between
    the estimated and the true warp (reference px -> photograph px)."""
    truth = read_lp(os.path.join(folder, "truth", "lights.lp")).directions
    with open(os.path.join(folder, "truth", "capture.json")) as f:
        capture = json.load(f)
    w, h = capture["frame"]
    corners = np.array([[0, 0, 1], [w - 1, 0, 1], [0, h - 1, 1], [w - 1, h - 1, 1]], float).T
    angles = np.degrees(np.arccos(np.clip(np.sum(np.asarray(lights) * truth, axis=1), -1, 1)))
    moved = np.array([np.abs((np.asarray(warp) - shake_matrix(w, h, *s)) @ corners).max()
                      for warp, s in zip(warps, capture["shake"]["dx dy degrees"])])
    return angles, moved
