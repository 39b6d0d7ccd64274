"""``relume build``: a stack (or fitted input) in, a tiled relightable face out.

stack -> fit (+ normals, albedo) -> mask -> pyramid -> quantise -> tiles ->
manifest, streamed in bands of rows; fitted input (``.rti``, ``.ptm``, a
face folder) enters at the same place as the fit's output (``sources``). Everything is written into a hidden
temporary folder beside the destination and renamed into place at the end,
so a failed or interrupted build leaves the old face (or nothing) behind.
"""

from concurrent.futures import ThreadPoolExecutor
from contextlib import ExitStack
from dataclasses import dataclass, replace
import math
import os
import re
import shutil
import time

import numpy as np
from threadpoolctl import threadpool_limits

from ..core.atomic import folder_beside
from ..core.bases import BASES, TABLE_FAMILIES, GreyBasis, get_basis
from ..core.camera_raw import Development
from ..core.errors import InputError
from ..core.progress import bar, warn
from ..face.deepzoom import FORMATS, OVERLAP, TILE_SIZE, dzi_xml, present, revision
from ..face.manifest import MANIFEST, face_manifest, write_manifest
from ..face.pyramid import Planes, build_levels, mask_levels
from ..face.quantise import IDLE_STEPS, choose_ranges, dequantise, image_steps, quantise
from ..fit.analyse import OUTLIER_MAPS
from ..fit.autobasis import BUILD_MARGIN_DB, RBF_BELOW_DB, SLACK_DB, basis_loo_psnr, choose_basis
from ..fit.mask import auto_mask, file_mask
from ..fit.pca import data_basis
from ..fit.solve import LUMA, solver
from ..fit.stack import developed, open_stack
from ..formats import is_fitted, open_coefficients
from .layout import face_layers, layer_records, plane_count, stored_images
from .quality import (CHROMA, auto_quality, chooses_quality, relit_psnr, tile_chromas, tile_format,
                      tile_quality)
from .sources import FittedSource, StackSource
from .tiles import write_levels

# Measured (relume bench --only auto): on every stack of the benchmark auto is
# within 0.02 dB of hsh3 or better (up to +8 dB, choosing rbf) in 0.36-0.81x the bytes.
DEFAULT_BASIS = "auto"
SAMPLES = 2**14  # pixels sampled to choose the quantisation ranges


@dataclass(frozen=True)
class Options:
    basis: str = None  # None: hsh3 for a stack, the input's own for fitted input
    planes: int = None  # of a data-driven basis (rbf, bln); None: chosen from the stack (fit.pca)
    format: str = "auto"  # 'auto' (see tile_format), 'jpg', 'png' or 'webp'
    mask: str = None  # a mask image, 'auto', or 'none'
    tile_size: int = TILE_SIZE
    band_rows: int = None
    encoding: str = "auto"  # of the stack's values: 'auto', 'srgb' or 'linear'
    target_psnr: float = None  # dB at leave-one-out lights, for basis 'auto'; None: what the stack allows
    jpeg_quality: int = None  # None: chosen per face (quality.auto_quality), from TILE_QUALITY or TABLE_QUALITY
    jpeg_chroma: str = "auto"  # of the relight tiles: 'auto' (see tile_chromas), '4:4:4' or '4:2:0' (halved each way)
    non_finite: str = "error"  # NaN or infinite samples of a float stack: 'error' or 'zero'
    layers: tuple = ()  # analysis maps stored as layers of their own (fit.analyse.OUTLIER_MAPS)
    bands: tuple = ()  # (name, stack) pairs: spectral bands, each a grey stack with its own lights
    pixel_size: float = None  # mm a pixel on the object, for measurement (pixelSizeInMM in the manifest)
    development: Development = Development()  # of camera RAW photographs


def build(source, out, options=Options(), timings=None):
    """Build the face of ``source`` into folder ``out``; returns its manifest.

    source: a stack (a ``.lp`` file or a folder holding one), or fitted
    input (a ``.rti`` or ``.ptm`` file, or a face folder), whose coefficients
    are tiled as they are.
    timings: a dict to receive the seconds spent in each stage (for ``bench``).
    """
    if options.format not in ("auto",) + FORMATS:
        raise InputError(out, f"unknown tile format {options.format!r} (known: auto, {', '.join(FORMATS)})")
    if options.jpeg_quality is not None and not 1 <= options.jpeg_quality <= 100:
        raise InputError(out, f"JPEG quality must be 1-100, not {options.jpeg_quality}")
    if options.jpeg_chroma not in CHROMA:
        raise InputError(out, f"unknown JPEG chroma {options.jpeg_chroma!r} (known: {', '.join(CHROMA)})")
    if options.pixel_size is not None and not 0 < options.pixel_size <= 100:
        raise InputError(out, f"--pixel-size is the size of a pixel in mm, above 0 and at most 100, not "
                              f"{options.pixel_size:g}")
    unknown = [name for name in options.layers if name not in OUTLIER_MAPS]
    if unknown:
        raise InputError(out, f"unknown layer {unknown[0]!r} (known: {', '.join(OUTLIER_MAPS)})")
    if is_fitted(source):
        if options.layers or options.bands:
            raise InputError(source, "--layers and --band need the photographs (a stack): fitted input holds "
                                     "coefficients only")
        return _build_fitted(source, out, options, timings)
    if options.basis not in ("auto", None):
        _basis(source, options.basis)  # an unknown name fails before any reading
    if options.planes is not None and options.basis not in TABLE_FAMILIES:
        raise InputError(source, f"--planes is for the data-driven bases ({', '.join(TABLE_FAMILIES)}), "
                                 f"not {options.basis or DEFAULT_BASIS}")
    stack = open_stack(source, options.encoding, options.non_finite, options.development)
    bands = _band_stacks(stack, options)  # checked before the visible stack is read
    given_mask = _given_mask(options.mask, stack)
    _check_destination(out)
    with ExitStack() as held:  # camera RAW developed once, for the whole build
        stack = held.enter_context(developed(stack))
        bands = [(name, held.enter_context(developed(band))) for name, band in bands]
        return _build_stack(stack, bands, given_mask, out, options, timings)


def _build_stack(stack, bands, given_mask, out, options, timings):
    basis, solve, choice = _fitted_rule(stack, given_mask, options)
    options = _resolved(options, basis)
    for note in solve.warnings:
        warn(f"{stack.lp_path}: {note}")
    source = StackSource(stack, basis, solve, options.band_rows, options.layers, _band_fits(bands, basis),
                         sample=_waits_for_sample(choice))
    return _build_with(source, out, given_mask, options, timings, choice)


def _build_fitted(path, out, options, timings):
    coefficients = open_coefficients(path)
    basis = coefficients.basis
    if options.basis not in (None, basis.name):
        raise InputError(path, f"holds {basis.name} coefficients, which a build keeps as they are; "
                               f"drop --basis (or pass --basis {basis.name})")
    given_mask = _given_mask(options.mask, coefficients)
    _check_destination(out)
    options = _resolved(options, basis)
    return _build_with(FittedSource(coefficients), out, given_mask, options, timings)


def _build_with(source, out, given_mask, options, timings, choice=None):
    # The build already keeps the cores busy with its own threads (reader,
    # fit, normals, tiles); BLAS threads on top of them halve the speed.
    with folder_beside(out) as tmp, threadpool_limits(limits=1, user_api="blas"):
        return _build_into(tmp, source, given_mask, options, _Clock(timings), choice)


def _band_stacks(stack, options):
    """[(name, band stack)] of the spectral bands, each a stack of the visible one's size."""
    out = []
    for name, path in options.bands:
        if not re.fullmatch(r"[a-z][a-z0-9]{0,15}", name) or name in [b[0] for b in out]:
            raise InputError(path, f"--band {name}=: a band's name is distinct, lower-case letters and digits")
        band = open_stack(path, options.encoding, options.non_finite, options.development)
        if (band.width, band.height) != (stack.width, stack.height):
            raise InputError(band.lp_path, f"band {name}'s images are {band.width}x{band.height}, the visible stack's "
                                           f"{stack.width}x{stack.height}: register them to it first (relume prepare)")
        out.append((name, band))
    return out


def _band_fits(bands, basis):
    """[(name, band stack, GreyBasis, its solve)]: each band fitted with the face's polynomial basis (hsh3
    where the face's is data-driven; ptm's terms for lptm) to its own lights."""
    polynomial = get_basis("ptm" if basis.name == "lptm" else basis.name if basis.name in BASES else "hsh3")
    out = []
    for name, band in bands:
        grey = GreyBasis(polynomial)
        solve = solver(grey.weights(band.lights), f"band {name}")
        for note in solve.warnings:
            warn(f"{band.lp_path}: {note}")
        out.append((name, band, grey, solve))
    return out


def _resolved(options, basis):
    """Options with the basis, tile format and (finest) JPEG quality decided; the chroma is decided
    with the quality, once the planes are fitted (``_build_into``)."""
    return replace(options, basis=basis.name, format=tile_format(basis, options.format),
                   jpeg_quality=tile_quality(basis, options.jpeg_quality))


def _basis(stack_path, name):
    if name in TABLE_FAMILIES:
        return name
    try:
        return get_basis(name)
    except KeyError as e:
        raise InputError(stack_path, e.args[0])


def _fitted_rule(stack, given_mask, options):
    """(basis, its solve: a Solver or a pca.Projection, how it was chosen or None):
    the named basis, or what 'auto' (the default) chose."""
    name, choice, sample = options.basis or DEFAULT_BASIS, None, None
    if name == "auto":
        name, choice, sample = _auto_choice(stack, given_mask, options)
    if name in TABLE_FAMILIES:
        try:
            basis, projection, record = data_basis(stack, name, options.planes, given_mask, sample)
        except ValueError as e:
            raise InputError(stack.lp_path, str(e))
        record["quality"] = "given" if options.jpeg_quality and options.basis != "auto" else "chosen"
        return basis, projection, {**(choice or {}), **record}
    basis = get_basis(name)
    if choice is None and options.jpeg_quality is None and tile_format(basis, options.format) == "jpg":
        # a named polynomial basis with no quality given: its leave-one-out error, from which the build
        # chooses the coarsest tiles that keep it, comes from a sample the fit's own pass takes (_loo_choice)
        choice = {"requested": basis.name}
    return basis, solver(basis.weights(stack.lights), basis.name), choice


def _waits_for_sample(choice):
    """Whether a named polynomial basis waits for the sample its leave-one-out error comes from."""
    return choice is not None and set(choice) == {"requested"}


def _loo_choice(choice, source, given_mask):
    """``choice`` with the basis' leave-one-out error, where a named polynomial basis waits for it."""
    if not _waits_for_sample(choice) or source.sample is None:
        return choice
    samples, stride = source.sample
    return {**choice, "loo_psnr": {source.basis.name: basis_loo_psnr(samples, stride, source.basis, source.lights,
                                                                      given_mask)}}


def _auto_choice(stack, given_mask, options):
    """(basis name, the choice's record, the sample it was judged on) for 'auto'."""
    target = options.target_psnr
    name, scores, sample = choose_basis(stack, target, given_mask)
    if target is None:
        return name, {"target": "relative", "slack_db": SLACK_DB, "rbf_below_db": RBF_BELOW_DB,
                      "loo_psnr": scores, "chosen": name}, sample
    met = scores[name] >= target + BUILD_MARGIN_DB
    if not met:
        warn(f"{stack.lp_path}: no basis reaches {target} dB (plus {BUILD_MARGIN_DB} dB for building) "
             f"at leave-one-out lights; using {name} ({scores[name]} dB)")
    return name, {"target_psnr": target, "margin_db": BUILD_MARGIN_DB, "loo_psnr": scores, "met": met,
                  "chosen": name}, sample


def _given_mask(option, stack):
    if option in (None, "auto"):
        return None
    if option == "none":
        return np.ones((stack.height, stack.width), bool)
    return file_mask(option, stack.width, stack.height)


def _check_destination(out):
    if os.path.exists(out) and not (os.path.isdir(out) and (not os.listdir(out) or
                                                            os.path.exists(os.path.join(out, MANIFEST)))):
        raise InputError(out, "exists and is not a face; refusing to replace it")


class _Clock:
    """Adds the seconds since the last lap to a named stage, when asked to."""

    def __init__(self, timings):
        self.timings, self.last = timings, time.perf_counter()

    def lap(self, stage):
        now = time.perf_counter()
        if self.timings is not None:
            self.timings[stage] = self.timings.get(stage, 0.0) + now - self.last
        self.last = now


def _build_into(folder, source, given_mask, options, clock, choice=None):
    work = os.path.join(folder, ".work")
    os.makedirs(work)
    basis = source.basis
    layers = face_layers(basis, maps=options.layers, bands=source.grey_bands)
    planes = Planes(os.path.join(work, "level.f32"), source.height, source.width, plane_count(layers))
    mean, sampled, stride = _fit_pass(source, planes)
    with ThreadPoolExecutor(max_workers=1) as pool:
        # the coarser levels need only the fit: a thread halves them while the mask, the ranges and the
        # JPEG quality are chosen (numpy lets go of the GIL)
        coarser = pool.submit(build_levels, planes, work)
        choice = _loo_choice(choice, source, given_mask)
        clock.lap("decode, fit, normals")
        mask = given_mask if given_mask is not None else auto_mask(mean)
        del mean
        normals = [layer["planes"] for key, layer in layers.items() if key.split(":")[-1] == "normals"]
        scale, bias, rms = _ranges(sampled, _stored_pixels(mask, options.tile_size), stride, normals)
        del sampled
        layers = face_layers(basis, _constant_images(basis, source.theta_max, scale, bias, rms), options.layers,
                         source.grey_bands)
        clock.lap("mask, quantisation ranges")
        if options.format == "jpg" and chooses_quality(basis, choice):
            quality, chroma = auto_quality(planes, mask, scale, bias, basis, source.lights, choice, options)
        else:
            quality, chroma = options.jpeg_quality, tile_chromas(basis, options.jpeg_chroma)[-1]
        options = replace(options, jpeg_quality=quality, jpeg_chroma=chroma)
        levels, masks = coarser.result(), mask_levels(mask)
    clock.lap("pyramid")
    level_info = write_levels(folder, levels, masks, layers, scale, bias, options)
    clock.lap("quantise, tiles")
    for level in levels:
        level.remove()
    shutil.rmtree(work)
    info = _manifest(source, mask, given_mask, layers, scale, bias, rms, level_info, options, choice)
    info["relume"]["revision"] = revision(folder)
    pixel_size = options.pixel_size or source.pixel_size
    if pixel_size:
        info["pixelSizeInMM"] = pixel_size  # Relight's and OpenLIME's field
    for _, name, _ in stored_images(layers):
        with open(os.path.join(folder, f"{name}.dzi"), "w") as f:
            f.write(dzi_xml(source.width, source.height, options.format, options.tile_size, OVERLAP))
    write_manifest(folder, info)
    clock.lap("manifest")
    return info


def _fit_pass(source, planes):
    """Every band of ``source`` into ``planes``.

    Returns the mean luminance (H, W), for the mask, and a grid sample of
    the planes (every ``stride``-th pixel, with its row numbers), for the
    quantisation ranges.
    """
    mean = np.empty((source.height, source.width), np.float32)
    stride = max(1, math.ceil(math.sqrt(source.width * source.height / SAMPLES)))
    sampled = []
    for y0, y1, rows, colour in bar(source.bands(), total=source.band_count, desc="fit"):
        planes.append(rows)
        mean[y0:y1] = colour @ LUMA
        first = (-y0) % stride
        sampled.append((np.arange(y0 + first, y1, stride), rows[first::stride, ::stride].copy()))
    return mean, sampled, stride


def _stored_pixels(mask, size):
    """(H, W) bool: the pixels of the full-resolution tiles that are stored."""
    have = present(mask, size, OVERLAP)
    return np.repeat(np.repeat(have, size, axis=0), size, axis=1)[: mask.shape[0], : mask.shape[1]]


def _ranges(samples, mask, stride, normals):
    """Quantisation ranges from the sampled pixels that stored tiles hold
    (``mask``): the object and the backdrop around it. Ranges chosen on the
    object alone clip the backdrop's colour (the Relight sample on blue cloth:
    27 dB outside the coin, 48 dB with it, for 0.15 dB less on the coin)."""
    picked = []
    for ys, rows in samples:
        inside = mask[ys][:, ::stride][:, : rows.shape[1]]
        picked.append(rows[inside])
    values = np.concatenate(picked) if picked else np.zeros((1, samples[0][1].shape[-1]), np.float32)
    if len(values) == 0:
        values = np.concatenate([rows.reshape(-1, rows.shape[-1]) for _, rows in samples])
    scale, bias, rms = choose_ranges(values)
    # Normals keep a fixed encoding (-1..1) so that every viewer can decode them.
    for n in normals:
        scale[n], bias[n] = 2.0, -1.0
        rms[n] = np.sqrt(np.mean((dequantise(quantise(values[:, n], 2.0, -1.0), 2.0, -1.0) - values[:, n]) ** 2, axis=0))
    return scale, bias, rms


def _constant_images(basis, theta_max, scale, bias, rms):
    """Names of the relight images that carry nothing (``IDLE_STEPS`` at any
    light down to 5 degrees); their planes become constants, in place:
    scale 0 and bias mid-range, so any byte dequantises to the constant."""
    steps = image_steps(basis, scale[: 3 * basis.images], theta_max)
    idle = [j for j, s in enumerate(steps) if s < IDLE_STEPS and j != int(np.argmax(steps))]  # one is kept
    for j in idle:
        planes = slice(3 * j, 3 * j + 3)
        bias[planes] += scale[planes] / 2
        rms[planes] = scale[planes] / math.sqrt(12)
        scale[planes] = 0
    return [f"plane_{j}" for j in idle]


def _manifest(source, mask, given_mask, layers, scale, bias, rms, levels, options, choice):
    basis = source.basis
    nrelight = 3 * basis.images
    planes = layer_records(layers, scale, bias, source, options)
    fit, stack = source.records()
    measured = {
        "mask": {"source": "auto" if given_mask is None else os.path.basename(str(options.mask)),
                 "coverage": round(float(mask.mean()), 4)},
        "basis_choice": choice or {"requested": basis.name},
        "fit": fit,
        "quantisation": {"rms": [float(v) for v in rms],
                         "relit_psnr_estimate": relit_psnr(basis, source.lights, np.diag(rms[:nrelight] ** 2))},
        "stack": stack,
    }
    tiles = {"format": options.format, "size": options.tile_size, "overlap": OVERLAP,
             "quality": options.jpeg_quality if options.format == "jpg" else "lossless",
             "chroma": options.jpeg_chroma if options.format == "jpg" else None}
    return face_manifest(basis, source.width, source.height, source.lights, source.theta_max, planes, levels, tiles,
                         measured)
