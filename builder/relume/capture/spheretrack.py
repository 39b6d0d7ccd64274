"""Following a mirror sphere through a session: where each photograph shows
it (its centre, to a few hundredths of a pixel) and its true radius.

A ball on a table casts a shadow, and under a high lamp a thin crescent of
it hugs the ball's far side, where it moves the outline outward: only the
outline on the lamp's side (rays within ``LAMP_SIDE`` of the highlight's
direction from the centre) is read, where nothing but the backdrop lies
beyond the ball. Along those rays each photograph is matched to the
session's mean profile (the template), which gives each ray's shift
whatever the outline's shape; the shifts give the centre, and a radius term
common to the whole session absorbs the template's own offset (one half of
a circle alone cannot tell a larger ball from a shifted one).

The outline is not where the ball ends: a black glass ball reflects what
lies beyond its rim more and more toward the rim (Fresnel), so its dark
body fades into the backdrop over the last few per cent of its radius, and
the usual edge estimates (midpoint, steepest slope) sit about 1 % of the
radius inside the true rim, whatever the resolution: lights half a degree
too steep on average, one or two at worst. ``limb_radius`` fits the template with the two physical outlines, a
step blurred by the lens (chrome) or that step with the Fresnel ramp of a
dielectric ball (black glass, acrylic: 4 % head-on), and keeps the better.

Units px; ``track_spheres`` works in the photographs' pixels, the rest in
those of the parts it cuts from them.
"""

from dataclasses import dataclass
import functools
import math
from typing import NamedTuple

import cv2
import numpy as np

from ..core.encoding import to_linear
from .spheres import highlight, rescaled

MIN_RAYS, MAX_RAYS = 256, 2048  # rays from the centre: about one per px of the outline
SAMPLE = 0.25  # px between samples along a ray
SPAN = (0.6, 1.4)  # radii, in the sphere's, that the ray profiles run between
INSIDE, OUTSIDE = (0.82, 0.92), (1.08, 1.25)  # where a profile's two levels are read ...
NEAR = (1.02, 1.07)  # ... and the backdrop next to the rim, where a shadow's crescent would lie
STEEPEST = (0.78, 1.3)  # radii where a ray's steepest step is looked for, to start from (the horizon ring: 0.71)
SEARCHES = (0.1, 0.0, 0.0)  # radii: how far each matching pass looks for a ray's outline ...
MOST_SHIFT = 3.0  # ... but at least this many px
MATCH = (0.88, 1.12)  # radii matched to the template (SEARCHES[0] inside SPAN on both sides)
LIMB = (0.9, 1.12)  # radii the outline models are fitted over (the ball's horizon ring lies inside 0.72)
LAMP_SIDE = math.radians(85)  # no shadow lies beyond the rim within 90 deg of the lamp's side
GLASS_F0 = 0.04  # what glass and acrylic, the usual black balls, reflect head-on
UNSURE = 5  # a photograph's start this many times the session's typical error is not followed
JOLT = 5  # a centre this many of its deviations (shake and error) from the median: the camera moved
AROUND = 1.8  # radii: the part of each photograph a sphere is followed in (SPAN, the first search, the shake)
PARTS_BUDGET = 256 * 2**20  # bytes of those parts (float32) held at once: beyond, followed at a lower resolution


@dataclass
class Track:
    """One sphere through a session."""

    centres: np.ndarray  # (N, 2) px: where each photograph shows it
    errors: np.ndarray  # (N,) px: the standard error of each centre
    radius: float  # px: the true radius (the outline model's)
    outline: str  # the model that fits the outline: "step" (chrome), "fresnel rim" (black glass), "none"
    shake: float  # px: the camera's movement between photographs, net of the measuring noise


def track_spheres(work, circles, scale, luminance_of):
    """[Track] of the spheres ``circles`` ((cx, cy, r) px of the photographs)
    through the session, in the photographs' px: followed in each sphere's
    part of the working images ``work`` (sRGB-encoded luminance at
    ``scale``) where they are the photographs' size, else in its part of the
    photographs read again (``luminance_of(i)``: photograph i's (H, W) linear
    luminance) at full resolution or as near as ``PARTS_BUDGET`` allows:
    outlines measured there align large photographs to a fifth of a pixel."""
    boxes = [_box(c, len(work) * len(circles)) if scale < 1 else _box(c, 0) for c in circles]
    parts = [[] for _ in circles]
    for i, image in enumerate(work):
        luminance = luminance_of(i) if scale < 1 else None
        for (x0, y0, x1, y1, factor), kept in zip(boxes, parts):
            if luminance is None:
                kept.append(to_linear(image[y0:y1, x0:x1].astype(np.float32), "srgb"))
            else:
                part = luminance[y0:y1, x0:x1].astype(np.float32)
                kept.append(cv2.resize(part, None, fx=factor, fy=factor, interpolation=cv2.INTER_AREA)
                            if factor < 1 else part)
    tracks = []
    for (cx, cy, r), (x0, y0, _, _, factor), kept in zip(circles, boxes, parts):
        track = track_sphere(kept, rescaled((cx - x0, cy - y0, r), factor))
        centres = (track.centres + 0.5) / factor - 0.5 + (x0, y0)
        tracks.append(Track(centres, track.errors / factor, track.radius / factor, track.outline, track.shake / factor))
    return tracks


def _box(circle, parts):
    """(x0, y0, x1, y1, factor): the part of the photographs a sphere is
    followed in, and the factor it is reduced by to fit ``PARTS_BUDGET``
    among ``parts`` such parts (none: not reduced)."""
    cx, cy, r = circle
    side = 2 * AROUND * r
    factor = min(1.0, math.sqrt(PARTS_BUDGET / (parts * 4 * side * side))) if parts else 1.0
    x0, y0 = max(0, int(cx - AROUND * r)), max(0, int(cy - AROUND * r))
    return x0, y0, int(cx + AROUND * r) + 2, int(cy + AROUND * r) + 2, factor


def track_sphere(parts, circle):
    """A ``Track`` of sphere ``circle`` (cx, cy, r) through the photographs'
    ``parts`` around it (linear luminance, one (H, W) array each)."""
    cx, cy, r = circle
    angles = np.linspace(0, 2 * math.pi, int(np.clip(2 * math.pi * r, MIN_RAYS, MAX_RAYS)), endpoint=False)
    points = [highlight(part, circle)[0] for part in parts]
    centres = np.tile(np.array([cx, cy], np.float64), (len(parts), 1))
    errors = np.zeros(len(parts))
    look = functools.partial(_views, parts, points, angles)
    template = _template(look(centres, r), r)
    if template is None:  # no outline anywhere: the circle stays as given
        return Track(centres, errors, r, "none", 0.0)
    r = _midpoint(template, _radii(r), r)  # the matched part of the rays centred on the outline
    starts = [_steepest(view, r) for view in look(centres, r)]  # to within a pixel or so: each ray's last steep step
    _move(centres, errors, [(a, shifts - np.median(shifts) if len(shifts) else shifts) for a, shifts in starts],
          unsure=UNSURE)
    for search in SEARCHES:
        views = look(centres, r)
        template = _template(views, r)
        fits = [_shifts(view, r, template, max(MOST_SHIFT, search * r)) for view in views]
        measured = [_offset_fit(a, shifts)[2] for a, shifts in fits if len(shifts) >= 8]
        if not measured:
            break  # no outline to follow: the circle stays as given
        common = float(np.median(measured))
        _move(centres, errors, [(a, shifts - common) for a, shifts in fits])
        r = _midpoint(template, _radii(r), r) + common
    template = _template(look(centres, r), r)
    radius, outline = limb_radius(template, _radii(r), r)
    steady, shake = steadied(centres, errors)
    return Track(steady, errors, radius, outline, shake)


def _move(centres, errors, fits, unsure=np.inf):
    """Move each photograph's centre as its rays' ``fits`` (angles, shifts)
    say, and keep the move's standard error; with ``unsure``, not where the
    rays disagree that many times more than the session's typical ones and
    the move is ``JOLT`` times further than the session's moves scatter (the
    steepest steps of a faint rim beside a bright reflection inside it, not
    a shaken camera)."""
    moves = [_centre_fit(a, shifts) if len(shifts) >= 8 else None for a, shifts in fits]
    found = [m for m in moves if m is not None]
    if not found:
        return
    typical = np.median([error for _, error in found])
    shifts = np.array([move for move, _ in found])
    away = np.hypot(*(shifts - np.median(shifts, axis=0)).T)
    scatter = max(1.4826 * float(np.median(away)), 0.1)
    for i, m in enumerate(moves):
        if m is None:
            continue
        wild = m[1] > unsure * typical and math.hypot(*(m[0] - np.median(shifts, axis=0))) > JOLT * scatter
        if not wild:
            centres[i] += m[0]
            errors[i] = m[1]


def _views(parts, points, angles, centres, r):
    radii = _radii(r)
    rays = (np.cos(angles)[:, None] * radii).astype(np.float32), (np.sin(angles)[:, None] * radii).astype(np.float32)
    return [_view(part, c, r, point, angles, rays) for part, c, point in zip(parts, centres, points)]


class View(NamedTuple):
    """One photograph's outline seen from a centre."""

    profiles: np.ndarray  # (rays, M) linear levels along the rays, at ``_radii(r)``
    angles: np.ndarray  # (rays,) radians
    clean: np.ndarray  # (rays,) bool: the rays to read (``_clean_rays``)
    polarity: float  # +1: the sphere darker than what lies beyond it


def _view(part, centre, r, point, angles, rays):
    """The ``View`` of one photograph's part from ``centre`` along ``rays``
    ((x, y) offsets, (rays, M) px each), the lamp's side toward its highlight
    ``point`` (all around when the lamp is overhead or no highlight shows)."""
    dx, dy = rays
    profiles = cv2.remap(part, dx + np.float32(centre[0]), dy + np.float32(centre[1]), cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)
    side = np.ones(len(angles), bool)
    if point is not None and math.hypot(point[0] - centre[0], point[1] - centre[1]) >= 1.0:
        towards = math.atan2(point[1] - centre[1], point[0] - centre[0])
        side = np.abs(np.angle(np.exp(1j * (angles - towards)))) <= LAMP_SIDE
    return View(profiles, angles, *_clean_rays(profiles, side, r))


def _radii(r):
    return np.arange(SPAN[0] * r, SPAN[1] * r, SAMPLE)


def _midpoint(template, radii, r):
    """px: where the template crosses half way, nearest ``r`` (the outline's place, as an edge estimate puts it)."""
    crossing = np.flatnonzero(np.diff(np.sign(template - 0.5)) != 0)
    if not len(crossing):
        return r
    j = crossing[np.argmin(np.abs(radii[crossing] - r))]
    a, b = template[j] - 0.5, template[j + 1] - 0.5
    return float(radii[j] + (radii[j + 1] - radii[j]) * a / (a - b))


def _levels(profiles, r):
    """(inside, outside) mean levels of each profile (rows)."""
    radii = _radii(r)
    inside = profiles[..., (radii > INSIDE[0] * r) & (radii < INSIDE[1] * r)].mean(axis=-1)
    outside = profiles[..., (radii > OUTSIDE[0] * r) & (radii < OUTSIDE[1] * r)].mean(axis=-1)
    return inside, outside


def _clean_rays(profiles, side, r):
    """(rays, polarity): the rays of the lamp's ``side`` whose outline has the
    contrast most of them have (not crossing the coin, another sphere or a
    shadow's edge), and the rays elsewhere that see the same backdrop as
    those, as flat next to the rim as further out (no shadow: a chrome ball
    held up, or lit from above); and the sign (+1: the sphere darker than
    what lies beyond it)."""
    inside, outside = _levels(profiles, r)
    contrast = outside - inside
    typical = np.median(contrast[side])
    radii = _radii(r)
    near = profiles[:, (radii > NEAR[0] * r) & (radii < NEAR[1] * r)].mean(axis=1)
    unshaded = ((np.abs(outside - np.median(outside[side])) < 0.15 * abs(typical))
                & (np.abs(near - outside) < 0.05 * abs(typical)))
    return (side | unshaded) & (contrast * np.sign(typical) > 0.3 * abs(typical)), np.sign(typical)


def _template(views, r):
    """(M,) the session's mean outline profile, 0 inside and 1 outside: each
    photograph's mean over its clean rays, weighted by its contrast squared
    (None where no photograph shows an outline)."""
    total, weight = 0.0, 0.0
    for view in views:
        if not view.clean.any():
            continue
        mean = view.profiles[view.clean].mean(axis=0)
        inside, outside = _levels(mean, r)
        if outside == inside:
            continue
        total = total + (mean - inside) / (outside - inside) * (outside - inside) ** 2
        weight += (outside - inside) ** 2
    return total / weight if weight else None


def _shifts(view, r, template, most):
    """(angles, shifts px) of the clean rays whose profile matches the
    template shifted by less than ``most`` px (least squares with a gain and
    an offset per ray; sub-sample by a parabola)."""
    profiles, angles, clean, polarity = view
    rays = np.flatnonzero(clean)
    radii = _radii(r)
    window = np.flatnonzero((radii > MATCH[0] * r) & (radii < MATCH[1] * r))
    most = int(most / SAMPLE)
    window = window[(window - most >= 0) & (window + most < len(radii))]
    offsets = np.arange(-most, most + 1)
    moved = template[window[None, :] - offsets[:, None]]
    moved = moved - moved.mean(axis=1, keepdims=True)
    seen = profiles[rays][:, window] * polarity  # the template rises outward
    seen = seen - seen.mean(axis=1, keepdims=True)
    fit = seen @ moved.T
    residual = (seen**2).sum(axis=1)[:, None] - np.where(fit > 0, fit**2, 0) / (moved**2).sum(axis=1)
    best = np.argmin(residual, axis=1)
    inner = (best > 0) & (best < len(offsets) - 1)
    rows, best = np.flatnonzero(inner), best[inner]
    a, b, c = residual[rows, best - 1], residual[rows, best], residual[rows, best + 1]
    curve = a - 2 * b + c
    step = np.where(curve > 0, 0.5 * (a - c) / np.where(curve > 0, curve, 1), 0)
    return angles[rays[rows]], (offsets[best] + step) * SAMPLE


def _steepest(view, r):
    """(angles, shifts px) of the clean rays: where each last steps steeply
    (by half its steepest step or more) the way the outline steps, less
    ``r`` (the rim is the outermost step: inside lie the ball's horizon ring
    and whatever it reflects)."""
    profiles, angles, rays, polarity = view
    radii = _radii(r)
    look = np.flatnonzero((radii > STEEPEST[0] * r) & (radii < STEEPEST[1] * r))
    slope = np.gradient(cv2.GaussianBlur(profiles[rays], (0, 0), sigmaX=1 / SAMPLE, sigmaY=1e-3), axis=1)[:, look]
    slope *= polarity
    peak = (slope[:, 1:-1] >= slope[:, :-2]) & (slope[:, 1:-1] >= slope[:, 2:])
    steep = peak & (slope[:, 1:-1] >= 0.5 * slope.max(axis=1, keepdims=True))
    last = steep.shape[1] - 1 - np.argmax(steep[:, ::-1], axis=1)
    found = steep.any(axis=1)
    return angles[rays][found], radii[look[1:-1][last[found]]] - r


def _offset_fit(angles, shifts):
    """(dx, dy, dr): the centre's and the radius's change that the shifts say."""
    a = np.stack([np.cos(angles), np.sin(angles), np.ones_like(angles)], axis=1)
    return np.linalg.lstsq(a, shifts, rcond=None)[0]


def _centre_fit(angles, shifts):
    """((dx, dy), standard error px): the centre's change, rays that
    disagree (more than three robust deviations) left out."""
    a = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    keep = np.ones(len(shifts), bool)
    for _ in range(3):
        move = np.linalg.lstsq(a[keep], shifts[keep], rcond=None)[0]
        residual = np.abs(a @ move - shifts)
        keep = residual <= max(3 * 1.4826 * np.median(residual[keep]), 0.02)
    spread = np.sqrt(np.mean((a[keep] @ move - shifts[keep]) ** 2))
    error = spread * math.sqrt(np.trace(np.linalg.inv(a[keep].T @ a[keep])) / 2)
    return move, float(error)


def limb_radius(template, radii, r):
    """(radius px, outline name): the sphere's true radius from its mean
    outline profile ``template`` over ``radii``: the better least-squares
    fit (with a gain and an offset) of a step (chrome) and of a step with the
    Fresnel ramp of glass (black glass), each blurred by a Gaussian, over
    radii and blurs searched coarse (0.05, 0.1 px) then fine (0.005, 0.025)."""
    part = (radii > LIMB[0] * r) & (radii < LIMB[1] * r)
    u = np.arange(-0.3 * r - 12, 0.3 * r + 12, 0.01)  # px from the rim
    c = np.sqrt(np.clip(1 - ((r + np.minimum(u, 0)) / r) ** 2, 0, 1))
    shapes = {"step": (u >= 0).astype(np.float64),
              "fresnel rim": np.where(u >= 0, 1.0, GLASS_F0 + (1 - GLASS_F0) * (1 - c) ** 5)}
    best = (np.inf, r, "step")
    for name, shape in shapes.items():
        fit = functools.partial(_best_outline, template[part] - template[part].mean(), radii[part], u, shape)
        _, radius, sigma = fit(np.arange(0.3, 2.01, 0.1), np.arange(0.98 * r, 1.02 * r, 0.05))  # a Fresnel rim: ~1 % in
        error, radius, _ = fit(np.arange(max(0.3, sigma - 0.1), sigma + 0.11, 0.025),
                               np.arange(radius - 0.1, radius + 0.1, 0.005))
        best = min(best, (error, radius, name))
    return best[1], best[2]


def _best_outline(seen, radii, u, shape, sigmas, candidates):
    """(error, radius, blur) of the outline ``shape`` (over ``u``, px from the
    rim) blurred and placed to fit the centred profile ``seen`` over ``radii`` best."""
    offsets = radii[None, :] - candidates[:, None]
    best = (np.inf, None, None)
    for sigma in sigmas:
        blurred = cv2.GaussianBlur(shape[None, :], (0, 0), sigmaX=sigma / 0.01, sigmaY=0,
                                   borderType=cv2.BORDER_REPLICATE)[0]
        model = np.interp(offsets, u, blurred)
        model -= model.mean(axis=1, keepdims=True)
        fit = model @ seen
        error = seen @ seen - np.where(fit > 0, fit**2, 0) / np.maximum((model**2).sum(axis=1), 1e-12)
        k = int(np.argmin(error))
        best = min(best, (float(error[k]), float(candidates[k]), float(sigma)))
    return best


def steadied(centres, errors):
    """(centres, shake px): each photograph's centre drawn toward the
    session's median as far as its own measuring error explains its
    scatter (empirical Bayes: the camera's shake, the scatter less the
    error and less the scatter's own uncertainty, is the prior): a steady
    camera's photographs all get the one, well measured place; a shaken
    camera's keep their own; a jolt ``JOLT`` deviations out is kept as
    measured (the errors are fits' standard errors, which miss what the
    rays share: a half or a third of the true error)."""
    median = np.median(centres, axis=0)
    away = centres - median
    scatter = (1.4826 * np.median(np.abs(away), axis=0)) ** 2
    noise = errors[:, None] ** 2
    shake = np.maximum(scatter - np.median(noise) * (1 + 3 / math.sqrt(len(centres))), 0)
    gain = np.where(away**2 > JOLT**2 * (shake + noise), 1.0, shake / np.maximum(shake + noise, 1e-12))
    return median + gain * away, float(math.sqrt(shake.sum()))
