"""A synthetic capture session, the input of ``relume prepare`` with its ground truth.

The coin of ``synth`` lies on the left of a wider frame; beside it sit one
or two mirror spheres (a glossy ball that reflects a dim room and, sharply,
the lamp) and optionally a matte white target. Each photograph may be
shaken (a random sub-pixel shift and a small rotation of the whole frame)
and lit a little brighter or dimmer than the others, as a hand-held light
is. The photographs carry no light file: ``truth/`` holds the true lights,
shakes, intensities and target positions.
"""

from dataclasses import dataclass
import json
import math
import os

import cv2
import numpy as np

from .lights import read_lp, write_lp
from .synth import light_directions, make_coin, render_coin, write_image

LAMP_SIGMA = math.radians(2.5)  # angular spread of the lamp's reflection
ROOM = 0.12  # what the ball reflects away from the lamp
BALL_DIFFUSE = 0.03
WHITE_ALBEDO = 0.8


@dataclass(frozen=True)
class CaptureOptions:
    size: int = 384  # the coin's square; the frame is 1.45 times as wide
    lights: int = 36
    light_set: str = "dome"
    spheres: int = 1
    white_target: bool = True
    shake: float = 0.0  # standard deviation of the shift (px); rotation 0.1 deg per px
    intensity_jitter: float = 0.0  # standard deviation of each lamp's relative brightness
    bits: int = 8
    format: str = "jpg"
    noise: float = 0.002
    seed: int = 1


def layout(size, spheres):
    """Frame size (w, h), sphere circles [(cx, cy, r)] and the white target box (x, y, w, h), in px."""
    width = int(round(size * 1.45))
    r = 0.12 * size
    cx = size * 1.22
    circles = [(cx, size * 0.2, r), (cx, size * 0.5, r)][:spheres]
    box = (int(size * 1.10), int(size * 0.72), int(size * 0.24), int(size * 0.2))
    return (width, size), circles, box


def render_frame(coin, size, circles, box, light, white_target):
    """(H, W, 3) float32 linear photograph of the whole scene under one light."""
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
    if white_target:
        x, y, w, h = box
        frame[y : y + h, x : x + w] = WHITE_ALBEDO * light[2]
    return frame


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


def synth_capture(out, options=CaptureOptions(), progress=lambda it, total: it):
    """Write the photographs into ``out`` and the ground truth into ``out/truth``."""
    rng = np.random.default_rng(options.seed)
    coin = make_coin(options.size, seed=options.seed)
    frame_size, circles, box = layout(options.size, options.spheres)
    lights = light_directions(options.lights, options.light_set, options.seed)
    os.makedirs(os.path.join(out, "truth"), exist_ok=True)
    names, shakes, gains = [], [], []
    for i, light in progress(list(enumerate(lights)), len(lights)):
        shake = (rng.normal(0, options.shake, 2).tolist() + [float(rng.normal(0, 0.1 * options.shake))]
                 if options.shake and i else [0.0, 0.0, 0.0])  # the first photograph is the reference
        gain = float(1 + rng.normal(0, options.intensity_jitter)) if options.intensity_jitter else 1.0
        frame = render_frame(coin, options.size, circles, box, light, options.white_target) * gain
        frame = shaken(frame, *shake) if any(shake) else frame
        frame = frame + rng.normal(0, options.noise, frame.shape).astype(np.float32)
        names.append(f"photo{i + 1:03d}.{options.format}")
        write_image(os.path.join(out, names[-1]), frame, options.bits, encode=True)
        shakes.append(shake)
        gains.append(gain)
    truth = os.path.join(out, "truth")
    write_lp(os.path.join(truth, "lights.lp"), names, lights)
    with open(os.path.join(truth, "capture.json"), "w") as f:
        json.dump({"frame": frame_size, "coin": [0, 0, options.size, options.size], "spheres": circles,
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
