"""Analysis maps of a stack, for conservators: where the surface is not Lambertian (the outlier maps of
the multispectral RTI literature), images of the stack's statistics, a basis' terms one by one, and
16-bit normals; computed in one pass over bands of rows, each map a full-resolution array.

- ``lo``: the Lambertian-outlier map, the sum over lights of (captured - Lambertian)^2, in linear
  luminance on a 0-1 scale; the Lambertian value is albedo * max(n.l, 0) from the trimmed photometric
  stereo that builds a face's normals (``fit.derive``). ``lo-fit``: the same against the basis' fit.
- ``od``: the outlier-direction map, how many lights deviate from the Lambertian value by more than
  ``threshold`` times the pixel's albedo; ``od-bright`` counts those above it (highlights,
  inter-reflections), ``od-dark`` those below (cast shadows).
- ``median``, ``mean``, ``percentile:P``: per channel over the lights, in the stack's encoding.
- ``coefficient:K``: term K of the basis fitted to the luminance (the luminance of the term's colour);
  of a data-driven basis (rbf, bln), the pixel's K-th principal component, as a face stores it.
- ``normals``: unit normals, x right, y up, z toward the camera.
"""

from dataclasses import dataclass
import os

import numpy as np

from ..core.atomic import folder_beside
from ..core.bases import BASES, TABLE_FAMILIES, get_basis
from ..core.encoding import to_linear
from ..core.imageio import decoded_type, write_image
from .derive import band_surface
from .pca import PLANES, data_basis, project_band
from .solve import LUMA, fit_band, solver
from .stack import bands

OUTLIER_MAPS = ("lo", "lo-fit", "od", "od-bright", "od-dark")  # also a face's layers (relume build --layers)
MAPS = (*OUTLIER_MAPS, "median", "mean", "normals")
PARAMETERISED = ("percentile", "coefficient")  # percentile:P, coefficient:K
# Measured on relume synth coins (512 px; 49 lights 8-bit, 81 16-bit, 49 JPEG) against their true
# counts, relume bench --only outliers: od's rank correlation is 0.72-0.80 from 0.05 to 0.2 of the
# pixel's albedo and falls either side (0.58-0.68 at 0.02, 0.54-0.60 at 0.5); od-dark's is best at
# 0.05-0.1 (0.83-0.90). 0.1, not 0.05, leaves room for the noise of real photographs.
OD_THRESHOLD = 0.1
ALBEDO_FLOOR = 0.02  # a black pixel's tolerance is this share of full scale, not zero


@dataclass(frozen=True)
class Map:
    """One requested map: its name as asked (``percentile:90``), kind and parameter."""

    name: str
    kind: str
    value: float = None

    @property
    def file_stem(self):
        """The file name without its suffix: ``percentile-90``."""
        return self.name.replace(":", "-")


def parse_maps(names, basis="hsh3"):
    """[Map] of comma-separated map names; ValueError saying what is wrong with one."""
    maps = []
    for name in (n.strip() for n in names.split(",") if n.strip()):
        kind, _, value = name.partition(":")
        if kind in MAPS and not value:
            maps.append(Map(name, kind))
        elif kind in PARAMETERISED and value:
            maps.append(Map(name, kind, _parameter(kind, value, basis)))
        else:
            known = ", ".join(MAPS + ("percentile:P", "coefficient:K"))
            raise ValueError(f"unknown map {name!r} (known: {known})")
    if not maps:
        raise ValueError("no map named")
    return maps


def _parameter(kind, value, basis):
    try:
        number = float(value)
    except ValueError:
        raise ValueError(f"{kind}:{value}: {value!r} is not a number") from None
    if kind == "percentile" and not 0 <= number <= 100:
        raise ValueError(f"{kind}:{value}: a percentile is from 0 to 100")
    if kind == "coefficient":  # a data-driven basis' count is its fit's: checked once fitted (analyse)
        terms = max(PLANES) if basis in TABLE_FAMILIES else analysis_basis(basis).terms
        if not (number.is_integer() and 0 <= number < terms):
            raise ValueError(f"{kind}:{value}: {basis} has terms 0 to {terms - 1}")
    return number


def analysis_basis(name):
    """The polynomial basis ``lo-fit`` and ``coefficient:K`` are fitted in; ValueError for another."""
    if name not in BASES:
        raise ValueError(f"--basis {name}: the maps fit a polynomial basis ({', '.join(BASES)})")
    return get_basis(name)


def analyse(stack, maps, threshold=OD_THRESHOLD, basis="hsh3"):
    """{map name: (H, W) float32 or (H, W, C) array} of an open stack (``fit.stack.open_stack``).
    ValueError for lo-fit of a data-driven basis, or a component it did not keep."""
    fit = _TermFit(stack, basis, maps)
    peak = decoded_type(stack.bits)[1]
    rows = []
    for _, _, band in bands(stack):
        rows.append(_band_maps(band, peak, stack, maps, threshold, fit))
    return {m.name: np.concatenate([r[m.name] for r in rows]) for m in maps}


class _TermFit:
    """The basis lo-fit and coefficient:K are taken from: a polynomial fitted per pixel, or a data-driven
    basis' principal components (``fit.pca``), found in a pass over the stack first."""

    def __init__(self, stack, name, maps):
        self.projection = self.basis = None
        if name in TABLE_FAMILIES:
            if any(m.kind == "lo-fit" for m in maps):
                raise ValueError(f"lo-fit fits a polynomial basis ({', '.join(BASES)}), not {name}")
            if any(m.kind == "coefficient" for m in maps):
                self.projection = data_basis(stack, name)[1]
                count = len(self.projection.offset)
                beyond = [m.name for m in maps if m.kind == "coefficient" and m.value >= count]
                if beyond:
                    raise ValueError(f"{beyond[0]}: {name} kept {count} components here (0 to {count - 1})")
            return
        self.basis = analysis_basis(name)
        self.solve = solver(self.basis.weights(stack.lights), self.basis.name)

    def planes(self, band, peak):
        """(h, W, P) the basis' planes of a band."""
        if self.projection is not None:
            return project_band(band, peak, self.projection, len(self.projection.offset))[0]
        return fit_band(band, peak, self.basis, self.solve)[0]

    def term(self, planes, k):
        """(h, W) term k: a component as it is, a polynomial term's luminance."""
        return planes[..., k] if self.projection is not None else _term(planes, self.basis, k)


def _band_maps(band, peak, stack, maps, threshold, fit):
    """{name: rows of the map} of one band (N, h, W, C) in its native type."""
    kinds = {m.kind for m in maps}
    out = {}
    if kinds & {"median", "mean", "percentile"}:
        values = band.astype(np.float32) / np.float32(peak)
        out.update({m.name: _statistic(values, m) for m in maps if m.kind in ("median", "mean", "percentile")})
    planes = fit.planes(band, peak) if kinds & {"lo-fit", "coefficient"} else None
    if kinds & {*OUTLIER_MAPS, "normals"}:
        normals, albedo = band_surface(band, peak, stack.encoding, stack.lights)
        relit = relit_luminance(planes, fit.basis, stack.lights, stack.encoding) if "lo-fit" in kinds else None
        found = {**outlier_maps(band_luminance(band, peak, stack.encoding), stack.lights, normals, albedo,
                                threshold, relit), "normals": normals}
        out.update({m.name: found[m.kind] for m in maps if m.kind in found})
    out.update({m.name: fit.term(planes, int(m.value)) for m in maps if m.kind == "coefficient"})
    return {name: np.asarray(v, np.float32) for name, v in out.items()}


def band_luminance(band, peak, encoding):
    """(N, h, W) float32 linear luminance (0-1) of a band (N, h, W, C) in its native type, an image at a time."""
    out = np.empty(band.shape[:3], np.float32)
    for i, image in enumerate(band):
        out[i] = (image[..., 0] if image.shape[-1] == 1 else image @ LUMA) / np.float32(peak)
    return to_linear(out, encoding)


def relit_luminance(planes, basis, lights, encoding):
    """(N, h, W) linear luminance of a basis' fit (planes (h, W, P) in storage order) at the lights."""
    return to_linear(_luminance(np.clip(_relit(planes, basis, lights), 0, 1)), encoding)


def outlier_maps(luminance, lights, normals, albedo, threshold=OD_THRESHOLD, fit=None):
    """{lo, od, od-bright, od-dark, and lo-fit with ``fit``}: (h, W) maps of one band from its linear
    luminance (N, h, W), the trimmed photometric stereo's normals (h, W, 3) and luminance albedo (h, W),
    and the fit's linear luminance at the same lights (N, h, W)."""
    lambertian = np.einsum("hwc,nc->nhw", normals * albedo[..., None], np.asarray(lights, np.float32))
    residual = luminance - np.maximum(lambertian, 0)
    tolerance = threshold * np.maximum(albedo, ALBEDO_FLOOR)
    bright, dark = (residual > tolerance).sum(0), (residual < -tolerance).sum(0)
    maps = {"lo": (residual**2).sum(0), "od": bright + dark, "od-bright": bright, "od-dark": dark}
    if fit is not None:
        maps["lo-fit"] = ((luminance - fit) ** 2).sum(0)
    return {name: v.astype(np.float32) for name, v in maps.items()}


def _statistic(values, m):
    if m.kind == "mean":
        return values.mean(axis=0)
    return np.percentile(values, 50 if m.kind == "median" else m.value, axis=0)


def _luminance(values):
    """(..., h, W) luminance of (..., h, W, C) values."""
    return values[..., 0] if values.shape[-1] == 1 else values @ LUMA


def _term(planes, basis, k):
    """(h, W) luminance of term k's stored planes."""
    j = list(basis.storage).index(k)
    if basis.colorspace == "lrgb":
        return planes[..., 3 + j]
    return planes[..., 3 * j : 3 * j + 3] @ LUMA


def _relit(planes, basis, lights):
    """(N, h, W, 3) the basis' fit at the captured lights (the stack's encoding)."""
    weights = basis.plane_weights(lights).astype(np.float32)  # (N, 3, planes)
    relit = np.einsum("hwq,ncq->nhwc", planes, weights)
    if basis.colorspace == "lrgb":
        relit *= planes[None, ..., :3]
    return relit + basis.plane_offsets(lights).astype(np.float32)[:, None, None]


def write_maps(out, found, maps):
    """Write each map into folder ``out`` (swapped in whole): NAME.tif (float32) for lo, lo-fit and
    coefficient:K, NAME.png (16-bit) for the others; [file names]."""
    written = []
    with folder_beside(out) as tmp:
        for m in maps:
            name, pixels = _encoded(m, found[m.name])
            write_image(os.path.join(tmp, name), pixels)
            written.append(name)
    return written


def _encoded(m, values):
    """(file name, pixels as written) of one map."""
    if m.kind in ("lo", "lo-fit", "coefficient"):
        return f"{m.file_stem}.tif", values[..., None].astype(np.float32)
    if m.kind.startswith("od"):
        return f"{m.file_stem}.png", np.minimum(values, 65535).astype(np.uint16)[..., None]
    if m.kind == "normals":
        values = values * 0.5 + 0.5  # the usual normal map: (n + 1) / 2, y up
    return f"{m.file_stem}.png", np.rint(np.clip(values, 0, 1) * 65535).astype(np.uint16)
