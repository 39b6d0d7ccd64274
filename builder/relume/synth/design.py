"""The designs of ``relume synth`` coins, their patina and their wear: plain
functions over (size, size) arrays.

Shapes are drawn in coin units (the coin's radius is 1, its centre 0; x to
the right, y down, as image rows) and rasterised by ``to_px``; a relief is
float32 in units of its own height (about 0-1.3), rounded from a silhouette
by a distance transform so that it rises from the field as a struck relief.
Angles of the rim are degrees clockwise from 12 o'clock.
"""

from dataclasses import dataclass
import math

import cv2
import numpy as np

RADIUS = 0.44  # the coin's radius, a share of the frame
FIELD = 0.70  # the designs stay inside this radius; the legend starts at 0.72
DESIGNS = ("portrait", "wreath")
SUB = 16  # subpixel factor of cv2 drawing (shift 4)

# The head's outline, facing right: crown, forehead, brow, nose, lips, chin, jaw, throat, neck and its
# truncation, nape, back of the head. (N, 2) coin units.
PROFILE = np.array([
    (-0.02, -0.60), (0.14, -0.55), (0.24, -0.45), (0.28, -0.34), (0.30, -0.25), (0.28, -0.20), (0.33, -0.13),
    (0.39, -0.05), (0.36, -0.02), (0.33, 0.00), (0.345, 0.03), (0.325, 0.055), (0.34, 0.08), (0.31, 0.12),
    (0.325, 0.18), (0.30, 0.24), (0.24, 0.27), (0.16, 0.27), (0.14, 0.33), (0.15, 0.45), (0.20, 0.56),
    (0.10, 0.585), (-0.06, 0.59), (-0.24, 0.55), (-0.22, 0.42), (-0.22, 0.26), (-0.31, 0.12), (-0.38, -0.05),
    (-0.38, -0.25), (-0.32, -0.42), (-0.19, -0.55),
], np.float32)
# Where the hair is (the head's mask cuts it): above the brow, behind the ear, down to the nape.
HAIR = np.array([(0.27, -0.36), (0.16, -0.30), (0.06, -0.22), (-0.03, -0.21), (-0.12, -0.12), (-0.13, 0.04),
                 (-0.10, 0.14), (-0.14, 0.26), (-0.40, 0.30), (-0.45, -0.70), (0.30, -0.70)], np.float32)
EYE, EAR = (0.245, -0.175), (-0.04, -0.04)
# The wreath on the head: a quadratic Bezier from above the forehead over the crown to the knot at the back.
CROWN = ((0.22, -0.43), (-0.06, -0.66), (-0.33, -0.16))


def to_px(points, size):
    """(N, 2) coin units -> (N, 2) int32 pixel coordinates in cv2's shift-4 fixed point."""
    c, r = (size - 1) / 2, RADIUS * size
    return np.rint((np.asarray(points, np.float32) * r + c) * SUB).astype(np.int32)


def grid(size):
    """(x, y): (size, size) float32 coin units of each pixel."""
    c, r = (size - 1) / 2, RADIUS * size
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    return (xx - c) / r, (yy - c) / r


def rim_angle(size):
    """(size, size) float32 degrees clockwise from 12 o'clock of each pixel, 0-360."""
    x, y = grid(size)
    return np.degrees(np.arctan2(x, -y)) % 360


def smoothstep(a, b, v):
    t = np.clip((v - a) / (b - a), 0, 1)
    return t * t * (3 - 2 * t)


def rounded(mask, width):
    """(H, W) float32 0-1: a silhouette ``mask`` (bool or 0-1) rounded over ``width`` px (a scalar or a
    (H, W) map) from its edge inward, with a parabolic shoulder: steep at the edge, flat on top."""
    inside = (np.asarray(mask) > 0.5).astype(np.uint8)
    d = cv2.distanceTransform(inside, cv2.DIST_L2, 5)
    t = np.clip(d / np.maximum(width, 1e-3), 0, 1)
    return (1 - (1 - t) ** 2).astype(np.float32)


def canvas(size):
    return np.zeros((size, size), np.uint8)


def at(point, size):
    """A coin-unit point as cv2's shift-4 pixel point."""
    return tuple(int(v) for v in to_px([point], size)[0])


def polygon(size, points):
    """(size, size) uint8 0/255: a filled polygon of coin-unit ``points``."""
    out = canvas(size)
    cv2.fillPoly(out, [to_px(points, size)], 255, cv2.LINE_8, 4)
    return out


def ellipse(size, centre, axes, angle=0.0, arc=(0, 360), width=0.0, out=None, line=cv2.LINE_AA):
    """(size, size) uint8 0/255, or drawn into ``out``: an ellipse of coin-unit ``centre`` and half-``axes``
    turned ``angle`` degrees, filled, or its ``arc`` (degrees) as a line ``width`` coin units thick."""
    r = RADIUS * size
    out = canvas(size) if out is None else out
    thick = max(1, int(round(width * r))) if width else -1
    cv2.ellipse(out, at(centre, size), tuple(max(1, int(a * r * SUB)) for a in axes), angle, *arc, 255, thick,
                line, 4)
    return out


def stroke(size, points, width):
    """(size, size) uint8 0/255: a polyline of coin-unit ``points``, ``width`` coin units thick."""
    out = canvas(size)
    cv2.polylines(out, [to_px(points, size)], False, 255, max(1, int(round(width * RADIUS * size))),
                  cv2.LINE_AA, 4)
    return out


def soft(mask, sigma):
    """(H, W) float32 0-1: a uint8 0/255 ``mask`` blurred by ``sigma`` px."""
    return cv2.GaussianBlur(mask.astype(np.float32) / 255, (0, 0), max(0.6, sigma))


def bezier(p0, p1, p2, n=48):
    """(n, 2) points of a quadratic Bezier curve."""
    t = np.linspace(0, 1, n)[:, None]
    p0, p1, p2 = (np.asarray(p, np.float32) for p in (p0, p1, p2))
    return (1 - t) ** 2 * p0 + 2 * (1 - t) * t * p1 + t * t * p2


def laurel(size, path, leaves, length=0.085, width=0.034, spread=32.0):
    """(size, size) float32 0-1: laurel leaves (ellipses) in pairs along a ``path`` ((N, 2) coin units, in
    the order the branch grows), each pair splayed ``spread`` degrees either side of the stem."""
    path = np.asarray(path, np.float32)
    along = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
    out = canvas(size)
    for s in np.linspace(0.03, 0.97, leaves) * along[-1]:
        p = np.array([np.interp(s, along, path[:, 0]), np.interp(s, along, path[:, 1])])
        k = min(np.searchsorted(along, s), len(path) - 1)
        tangent = path[k] - path[max(k - 1, 0)]
        heading = math.degrees(math.atan2(tangent[1], tangent[0]))
        normal = np.array([-tangent[1], tangent[0]]) / (np.hypot(*tangent) + 1e-9)
        for side in (-1, 1):
            a = math.radians(heading + side * spread)
            tip = np.array([math.cos(a), math.sin(a)]) * length / 2
            ellipse(size, p + tip + side * normal * width * 0.35, (length / 2, width / 2), heading + side * spread,
                    out=out, line=cv2.LINE_8)
    return rounded(out, 0.012 * RADIUS * size)


def curls(size, region, spacing=0.075):
    """(size, size) float32 0-1: hair locks, small open rings round a dot, on a staggered grid over
    ``region`` (uint8 mask); a fixed layout, as one die strikes every coin."""
    out = canvas(size)
    rng = np.random.default_rng(7)
    for row, y in enumerate(np.arange(-0.7, 0.35, spacing * 0.87)):
        for x in np.arange(-0.5, 0.35, spacing) + (spacing / 2) * (row % 2):
            centre = (x + rng.uniform(-0.012, 0.012), y + rng.uniform(-0.012, 0.012))
            px = np.clip(to_px([centre], size)[0] // SUB, 0, size - 1)
            if region[px[1], px[0]] == 0:
                continue
            ellipse(size, centre, (0.026, 0.022), rng.uniform(0, 360), (0, 290), 0.014, out=out)
            ellipse(size, centre, (0.008, 0.008), out=out)
    return soft(np.minimum(out, region), 0.006 * RADIUS * size)


def head_mask(size):
    """(size, size) bool: the head's silhouette, neck and truncation included."""
    return polygon(size, PROFILE) > 127


def portrait(size):
    """(size, size) float32: a laureate head in profile facing right, in units of its height (the cheek
    and the top of the hair near 1, the wreath's leaves up to about 1.3)."""
    r = RADIUS * size
    x, y = grid(size)
    head = polygon(size, PROFILE)
    # Crisp at the face's profile, broad at the back of the head; the cheek and the skull modelled.
    width = (0.16 - 0.10 * smoothstep(0.0, 0.28, x)) * r
    base = cv2.GaussianBlur(rounded(head, width), (0, 0), 0.008 * r)
    model = 0.62 + 0.26 * np.exp(-((x - 0.13) ** 2 + (y + 0.04) ** 2) / (2 * 0.11 ** 2)) \
        + 0.22 * np.exp(-((x + 0.12) ** 2 + (y + 0.30) ** 2) / (2 * 0.2 ** 2))
    relief = base * model * (1 - 0.3 * smoothstep(0.25, 0.58, y))
    hair = np.minimum(polygon(size, HAIR), head)
    relief += 0.10 * cv2.GaussianBlur(rounded(hair, 0.05 * r), (0, 0), 0.01 * r) + 0.16 * curls(size, hair)
    (ex, ey), (ax, ay) = EYE, EAR
    eye = ellipse(size, EYE, (0.05, 0.024), -5)
    lid = stroke(size, bezier((ex - 0.05, ey + 0.005), (ex, ey - 0.045), (ex + 0.05, ey), 12), 0.014)
    brow = stroke(size, bezier((ex - 0.06, ey - 0.04), (ex, ey - 0.075), (0.29, -0.215), 12), 0.02)
    pupil = ellipse(size, (ex + 0.018, ey), (0.012, 0.012))
    relief += 0.08 * rounded(eye, 0.012 * r) + 0.08 * rounded(lid, 0.006 * r) + 0.07 * rounded(brow, 0.01 * r)
    relief -= 0.07 * pupil / 255 + 0.10 * soft(stroke(size, [(0.29, 0.055), (0.325, 0.057)], 0.012), 0.004 * r)
    relief += 0.05 * soft(stroke(size, bezier((0.0, 0.10), (0.12, 0.24), (0.27, 0.24), 16), 0.03), 0.012 * r)
    ear, hollow = ellipse(size, EAR, (0.045, 0.075), 12), ellipse(size, (ax + 0.012, ay - 0.005), (0.022, 0.045), 12)
    relief += 0.14 * rounded(ear, 0.018 * r) - 0.08 * soft(hollow, 0.008 * r)
    crown = bezier(*CROWN)[::-1]  # the leaves grow from the knot at the back toward the forehead
    relief = np.maximum(relief, 0) + 0.30 * laurel(size, crown, 11)
    knot = ellipse(size, CROWN[2], (0.035, 0.035))
    ties = np.maximum(stroke(size, bezier(CROWN[2], (-0.47, -0.06), (-0.45, 0.16), 16), 0.03),
                      stroke(size, bezier(CROWN[2], (-0.38, 0.02), (-0.33, 0.22), 16), 0.028))
    relief = np.maximum(relief, 0.75 * rounded(np.maximum(ties, knot), 0.015 * r) + 0.35 * (knot > 127) * relief)
    return (relief * (np.hypot(x, y) < FIELD)).astype(np.float32)


def wreath(size):
    """(size, size) float32: a reverse, a laurel wreath tied at the bottom around the letters S C, in units
    of the letters' height (the leaves near 1)."""
    r = RADIUS * size
    out = np.zeros((size, size), np.float32)
    bow = canvas(size)
    for side in (-1, 1):  # two branches from the bow at the bottom up either side, open at the top
        a = np.radians(np.linspace(172, 20, 40))  # from 6 o'clock toward the top, clockwise angles
        branch = np.stack([side * 0.56 * np.sin(a), -0.56 * np.cos(a)], axis=1)
        out = np.maximum(out, 0.7 * laurel(size, branch, 14, length=0.10, width=0.04))
        out = np.maximum(out, 0.4 * rounded(stroke(size, branch, 0.018), 0.008 * r))
        ellipse(size, (side * 0.045, 0.555), (0.045, 0.022), width=0.016, out=bow)  # a loop and a hanging end
        bow = np.maximum(bow, stroke(size, bezier((0.0, 0.56), (side * 0.03, 0.62), (side * 0.09, 0.66), 10), 0.026))
    out = np.maximum(out, 0.8 * rounded(bow, 0.01 * r))
    letters = canvas(size)
    scale, thick = 0.015 * r, max(2, int(round(0.045 * r)))
    c = (size - 1) / 2
    for letter, x in (("S", -0.25), ("C", 0.25)):  # each centred on its own point, a wide gap between
        (tw, th), _ = cv2.getTextSize(letter, cv2.FONT_HERSHEY_TRIPLEX, scale, thick)
        cv2.putText(letters, letter, (int(c + x * r - tw / 2), int(c + th / 2)), cv2.FONT_HERSHEY_TRIPLEX, scale,
                    255, thick, cv2.LINE_AA)
    out = np.maximum(out, rounded(letters, 0.02 * r))
    return out * (np.hypot(*grid(size)) < FIELD)


def design(size, name):
    """(size, size) float32 relief of design ``name`` (one of DESIGNS)."""
    if name not in DESIGNS:
        raise ValueError(f"design must be one of {', '.join(DESIGNS)}, not {name!r}")
    return portrait(size) if name == "portrait" else wreath(size)


def worn_arc(seed):
    """The default centre of the arc of the rim where the legend is worn away, in degrees clockwise from
    12 o'clock: the seed's golden-ratio share of a turn (``make_coin``'s ``wear`` sets it instead)."""
    return 360 * ((seed * 0.6180339887) % 1.0)


def arc_weight(size, centre, width=60.0, taper=15.0):
    """(size, size) float32 0-1: 1 over ``width`` degrees of the rim around ``centre``, falling smoothly
    to 0 over ``taper`` degrees either side."""
    off = np.abs((rim_angle(size) - centre + 180) % 360 - 180)
    return (1 - smoothstep(width / 2, width / 2 + taper, off)).astype(np.float32)


def flatten(relief, knee=0.85, keep=0.5, soft=0.15):
    """(relief, worn): a relief (units of its height) worn down where it stands above ``knee`` (the cheek,
    the top of the hair and its wreath, the letters S C), its slope there kept at ``keep`` past a soft
    knee ``soft`` wide; ``worn`` 0-1 is how far into the worn tops each pixel is."""
    e = np.maximum(relief - knee, 0)
    cut = np.where(e < soft, (1 - keep) * e * e / (2 * soft), (1 - keep) * (e - soft / 2))
    return (relief - cut).astype(np.float32), smoothstep(0, soft, e).astype(np.float32)


def recess(height, size):
    """(size, size) float32 0-1: how far below its neighbourhood the surface lies (blurred height minus
    height), where dirt and corrosion collect: the base of raised edges, hollows, between letters."""
    s = size / 512
    low = cv2.GaussianBlur(height, (0, 0), 8 * s) - height
    return np.clip(low / (3 * s), 0, 1).astype(np.float32)


@dataclass(frozen=True)
class Metal:
    """A coin's metal and what ages it, in linear RGB: ``base`` as struck, ``polished`` where handled,
    ``patina`` where it collects (the recesses), ``toned`` of it on the flat field, ``mottle`` how
    much the seed's noise moves it; ``gloss`` the specular strength where clean (``gloss_patina`` under it)."""

    base: tuple
    polished: tuple
    patina: tuple
    toned: float
    mottle: float
    gloss: float
    gloss_patina: float


METALS = {
    "bronze": Metal((0.50, 0.29, 0.14), (0.72, 0.48, 0.26), (0.12, 0.28, 0.18), 0.30, 0.6, 0.35, 0.05),  # green
    "silver": Metal((0.40, 0.40, 0.39), (0.76, 0.76, 0.74), (0.08, 0.075, 0.07), 0.15, 0.4, 0.40, 0.08),  # tarnish
    "electrum": Metal((0.56, 0.34, 0.07), (0.85, 0.60, 0.20), (0.15, 0.08, 0.03), 0.05, 0.3, 0.40, 0.08),  # dirt
}


def patina(height, worn, noise, size, metal="bronze"):
    """(albedo (H, W, 3), specular (H, W)) of a ``metal`` (one of METALS) under a relief-following
    patina: dark in the recesses (green on bronze, tarnish on silver, dirt on electrum), the metal on the
    raised parts, polished (lighter, glossier) where ``worn`` (0-1); ``noise`` (H, W, about -1..1)
    mottles it."""
    if metal not in METALS:
        raise ValueError(f"metal must be one of {', '.join(METALS)}, not {metal!r}")
    m = METALS[metal]
    hollow, high = recess(height, size), recess(-height, size)  # below and above the neighbourhood
    s = size / 512
    mix = np.clip(m.toned + 0.9 * hollow - 0.45 * high + m.mottle * noise, 0, 1) * (1 - 0.9 * worn)
    mix = cv2.GaussianBlur(mix, (0, 0), 3 * s)
    worn = cv2.GaussianBlur(worn, (0, 0), 3 * s)
    base, polished, aged = (np.array(c, np.float32) for c in (m.base, m.polished, m.patina))
    clean = base + (polished - base) * worn[..., None]
    albedo = clean * (1 - mix[..., None]) + aged * mix[..., None]
    albedo *= 1 - 0.45 * (hollow ** 2)[..., None]
    specular = m.gloss_patina + (m.gloss - m.gloss_patina) * (1 - mix) + 0.25 * worn
    return albedo.astype(np.float32), specular.astype(np.float32)
