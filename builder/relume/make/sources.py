"""Where a build's planes come from, band by band: a captured stack, fitted
here, or input fitted elsewhere (``.rti``, ``.ptm``, a face folder), read.

A source yields rows of every plane the face stores: the relight planes, the
normals and the albedo, and the mean colour over the lights (for the mask).
For fitted input the normals and albedo come from the same photometric
stereo as for a stack (``derive``), run on the face relit at a virtual dome
of lights: the file holds no photographs to run it on.
"""

from concurrent.futures import Future, ThreadPoolExecutor
import math
import os

import numpy as np

from ..core.bases import THETA_MAX
from ..core.encoding import from_linear
from ..core.imageio import decoded_type
from ..core.lights import VIRTUAL_LIGHTS, light_directions
from ..core.scratch import Scratch
from ..face.coefficients import BAND_ROWS
from ..fit.analyse import band_luminance, outlier_maps, relit_luminance
from ..fit.autobasis import joined_sample, sample_stride, sampled_rows
from ..fit.derive import band_surface, colour_albedo
from ..fit.pca import Projection, project_band
from ..fit.solve import LUMA, fit_band
from ..fit.stack import band_rows, bands


class StackSource:
    """A stack's planes, on both cores: while a child process decodes the next band
    (``fit.band_reader``), a worker thread fits this one (BLAS) and then runs the
    photometric stereo of its lower third, the calling thread that of the rest."""

    pixel_size = None  # a stack does not say; relume build --pixel-size does

    def __init__(self, stack, basis, solve, rows=None, maps=(), band_stacks=(), sample=False):
        self.stack, self.basis, self.solve, self.maps = stack, basis, solve, tuple(maps)
        self.band_stacks = list(band_stacks)  # [(name, Stack, GreyBasis, solve)]: spectral bands
        self.width, self.height, self.lights = stack.width, stack.height, stack.lights
        self.encoding, self.theta_max = stack.encoding, THETA_MAX
        self.rows = rows or band_rows(stack)
        self.peak = decoded_type(stack.bits)[1]
        self.scratch, self.worker_scratch = Scratch(), Scratch()  # the calling thread's, the worker's
        self.sample = None  # with ``sample``: (samples, stride), autobasis.sample_stack's, taken on the way
        self._sampling = sample

    @property
    def band_count(self):
        return math.ceil(self.height / self.rows)

    @property
    def grey_bands(self):
        return [(name, grey) for name, _, grey, _ in self.band_stacks]

    def bands(self):
        """Yield (y0, y1, rows (h, W, planes + 6 + 3 per map) float32, mean colour (h, W, 3)).

        The rows are a buffer reused by the next band: copy what you keep.
        """
        stride, sampled = sample_stride(self.stack), []
        with ThreadPoolExecutor(max_workers=1) as pool:
            spectral = [bands(stack, self.rows, shared=True) for _, stack, _, _ in self.band_stacks]
            for (y0, y1, band), *others in zip(bands(self.stack, self.rows, shared=True), *spectral):
                if self._sampling:
                    sampled.append(sampled_rows(band, y0, stride, self.peak))
                rows, colour = self._fit(pool, band)
                self._fit_spectral(rows, [b for _, _, b in others])
                yield y0, y1, rows, colour
        if self._sampling:
            self.sample = joined_sample(sampled), stride

    def _fit(self, pool, band):
        n, h, w, _ = band.shape
        first = 3 * self.basis.images
        spectral = sum(band_planes(grey, self.maps) for _, grey in self.grey_bands)
        rows = self.scratch.get("planes", (h, w, first + 6 + 3 * len(self.maps) + spectral), np.float32)
        # the worker fits, then derives the normals and albedo of the band's lower third; this thread those of
        # the rest, waiting for the fit's colour only at the end. Each thread fitting and solving half the band
        # instead measured 4 % faster at 49 lights and 8 % slower at 260 (2026-12-25)
        split, fitted = h - h // 3, Future()

        def derived(part, surface, colour):
            """The normals and colour albedo of rows ``part`` into ``rows``; returns their luminance albedo."""
            normal, albedo_y = surface
            rows[part, :, first : first + 3] = normal
            rows[part, :, first + 3 : first + 6] = colour_albedo(albedo_y, colour[part], self.encoding)
            return albedo_y

        def fit_then_lower_third():
            try:
                if isinstance(self.solve, Projection):
                    colour = project_band(band, self.peak, self.solve, first, out=rows)[1]
                else:
                    colour = fit_band(band, self.peak, self.basis, self.solve, out=rows)[1]
            except BaseException as error:
                fitted.set_exception(error)
                raise
            fitted.set_result(colour)
            lower = slice(split, h)
            return derived(lower, band_surface(band[:, lower], self.peak, self.encoding, self.lights,
                                               self.worker_scratch), colour) if split < h else None

        worker = pool.submit(fit_then_lower_third)
        upper = slice(0, split)
        surface = band_surface(band[:, upper], self.peak, self.encoding, self.lights, self.scratch)
        colour = fitted.result()
        albedo_y = [a for a in (derived(upper, surface, colour), worker.result()) if a is not None]
        self._put_maps(rows[..., first + 6 :], band, self.peak, self.stack, self.basis, rows[..., :first],
                       rows[..., first : first + 3], np.concatenate(albedo_y))
        return rows, colour

    def _fit_spectral(self, rows, samples):
        """Each spectral band's planes after the maps (``band_planes``): its terms (one plane a term, zeros
        to fill the last image; a colour band's luminance), its own normals and albedo by the same
        photometric stereo, and the maps the face carries."""
        start = 3 * self.basis.images + 6 + 3 * len(self.maps)
        for (_, stack, grey, solve), band in zip(self.band_stacks, samples):
            peak = decoded_type(stack.bits)[1]
            fitted = fit_band(band, peak, grey.basis, solve)[0]
            terms = fitted.reshape(*fitted.shape[:2], grey.terms, 3)
            planes = rows[..., start : start + band_planes(grey, self.maps)]
            planes[..., : 3 * grey.images] = 0
            planes[..., : grey.terms] = terms[..., 0] if stack.channels == 1 else terms @ LUMA
            normal, albedo_y = band_surface(band, peak, stack.encoding, stack.lights, self.scratch)
            first = 3 * grey.images
            planes[..., first : first + 3] = normal
            planes[..., first + 3 : first + 6] = from_linear(albedo_y, stack.encoding)[..., None]
            self._put_maps(planes[..., first + 6 :], band, peak, stack, grey, planes[..., :first], normal, albedo_y)
            start += band_planes(grey, self.maps)

    def _put_maps(self, out, band, peak, stack, basis, planes, normal, albedo_y):
        """The face's analysis maps of one band of ``stack`` (the visible one or a spectral band) into
        ``out`` (h, W, 3 per map), each grey: its value in three planes."""
        if not self.maps:
            return
        fit = relit_luminance(planes, basis, stack.lights, stack.encoding) if "lo-fit" in self.maps else None
        found = outlier_maps(band_luminance(band, peak, stack.encoding), stack.lights, normal, albedo_y, fit=fit)
        for k, name in enumerate(self.maps):
            out[..., 3 * k : 3 * k + 3] = found[name][..., None]

    def records(self):
        """(fit, stack) records for the manifest."""
        s, solve = self.stack, self.solve
        fit = {"lights": s.count, "warnings": list(solve.warnings)}
        if not isinstance(solve, Projection):
            fit.update(condition=_finite(solve.condition), regularisation=solve.regularisation)
        stack = {"images": s.count, "pixel_format": s.bits, "channels": s.channels, "encoding": s.encoding}
        if s.raw is not None:
            stack["camera_raw"] = s.raw.describe()
        return fit, stack


class FittedSource:
    """The planes of fitted input (``Coefficients``), with normals and albedo
    derived from the face relit at its capture lights, or at a virtual dome
    when the file records none."""

    encoding = "srgb"  # fitted values are what a viewer displays
    band_stacks = grey_bands = ()  # spectral bands need photographs
    sample = None  # its error is the file's: nothing to leave out

    def __init__(self, coefficients):
        self.coefficients = coefficients
        self.basis, self.pixel_size = coefficients.basis, coefficients.pixel_size
        self.width, self.height = coefficients.width, coefficients.height
        self.theta_max = coefficients.theta_max
        self.virtual = coefficients.lights is None
        self.lights = light_directions(VIRTUAL_LIGHTS) if self.virtual else coefficients.lights
        self.band_count = math.ceil(self.height / BAND_ROWS)
        self.scratch = Scratch()
        self._luminance, self._offsets, self._mean, self._mean_offset = _weights(self.basis, self.lights,
                                                                                 self.theta_max)

    def bands(self):
        for y0, y1, planes in self.coefficients.bands(BAND_ROWS):
            yield (y0, y1, *self._rows(planes))

    def _rows(self, planes):
        h, w, p = planes.shape
        if self.basis.colorspace == "lrgb":
            colour = planes[..., :3] * (planes[..., 3:] @ self._mean[0, 3:])[..., None]
        else:
            colour = planes @ self._mean.T + self._mean_offset
        luminance = np.maximum(planes @ self._luminance + self._offsets, 0).transpose(2, 0, 1)[..., None]  # (N, h, W, 1)
        normal, albedo_y = band_surface(np.ascontiguousarray(luminance), 1.0, self.encoding, self.lights,
                                        self.scratch)
        rows = np.concatenate([planes, normal, colour_albedo(albedo_y, colour, self.encoding)], axis=-1)
        return rows, colour.astype(np.float32)

    def records(self):
        c = self.coefficients
        lights = f"virtual dome of {len(self.lights)} (the file records none)" if self.virtual else len(self.lights)
        fit = {"source": c.kind, "lights": lights, "warnings": []}
        # the file's name only: a face is published, its builder's folders are not
        return fit, {"source": os.path.basename(c.path.rstrip(os.sep)), "format": c.kind, "encoding": self.encoding}


def band_planes(grey, maps):
    """How many planes a spectral band of ``GreyBasis`` ``grey`` takes: its terms' images, its normals,
    its albedo and one image per map."""
    return 3 * grey.images + 6 + 3 * len(maps)


def _weights(basis, lights, theta_max):
    """(planes, N) weights and (N,) offsets giving each light's luminance,
    and the (3, planes) weights and (3,) offset of the mean over the lights."""
    per_light = basis.plane_weights(lights, theta_max)  # (N, 3, P)
    offsets = basis.plane_offsets(lights)  # (N, 3)
    luma = LUMA.astype(np.float64)
    # the luma of Relume's LRGB colour is 1, so its luminance terms need no colour
    luminance = np.einsum("c,ncp->pn", luma, per_light)
    return (luminance.astype(np.float32), (offsets @ luma).astype(np.float32),
            per_light.mean(axis=0).astype(np.float32), offsets.mean(axis=0).astype(np.float32))


def _finite(value):
    return float(value) if math.isfinite(value) else None
