"""What a face's tiles cost: their format, JPEG quality and chroma, and the
relit error that quantising and compressing the planes adds (predicted from
the planes' own error carried through the basis weights)."""

from concurrent.futures import ThreadPoolExecutor
import math

import numpy as np

from ..core.bases import TableBasis
from ..core.imageio import jpeg_round_trip, opencv_order
from ..face.deepzoom import present
from ..face.manifest import band_part
from ..face.quantise import dequantise, quantise
from ..fit.autobasis import BUILD_MARGIN_DB

AUTO_QUALITIES = (95, 90, 85, 80, 75)  # JPEG qualities 'auto' tries below the given one, finest first
CHROMA = ("auto", "4:4:4", "4:2:0")
# An RGB basis' relight tiles take halved chroma only where the relit error
# predicted for it passes (auto_quality tries it before full chroma at each
# quality): it loses colour that changes from pixel to pixel, which a coin's
# relief and patina have and SynthRTI's materials do not. Measured (hsh3, loss
# at held-out lights against the float fit, bench.accuracy.accuracy_row(STACK,
# STACK/Test, 'hsh3', 'auto', WORK) as tests/test_shared_data.py calls it):
# `relume synth C --size 192 --lights 36 --test-lights 8`, 8 and 16 bit, lost
# 0.39 dB with 98 and 4:2:0 (the old fixed choice), 0.11 with 98 and 4:4:4, which
# it now takes for 1.44x the bytes; `--size 512 --lights 49` takes 95 and 4:4:4
# (0.11 dB, 0.90x the bytes of 98 and 4:2:0: 0.10 dB); SynthRTI materials 1, 5
# and 6 keep 75 and 4:2:0 (0.00-0.02 dB). Halving cost RGB bases at most 0.07 dB
# on the coin before its portrait and patina. An LRGB face keeps full chroma
# (its channels are different terms: halving them cost up to 0.86 dB). Starting
# from 95 would save more but took a 256 px synthetic coin past the 0.3 dB bar.
TILE_QUALITY = 98
# The data-driven bases' components start from quality 95 with full chroma:
# against 98 it cost 0.00-0.01 dB on SynthRTI material5 and 6 and 0.14-0.23
# dB on a 512 px synthetic coin, for 0.60-0.66x the relight bytes, where
# keeping within 0.1 dB of the fit would have taken 98 at 1.6x the bytes;
# halved chroma cost that coin 1.3-2.3 dB.
TABLE_QUALITY = 95
# Normals and albedo are layers that only their modes fetch, and their error
# is not the relit image's: at 90 a 512 px synthetic coin's normals are 0.16
# deg further from the truth than at 98 (1.36 against 1.20; 8-bit alone 1.02)
# in 0.38x the bytes, and SynthRTI's no further to 0.01 deg.
DERIVED_QUALITY = 90
# With a relative target, 'auto' lowers the JPEG quality while the relit
# error it predicts stays within this of the fit's own (the leave-one-out
# error, 3.2 dB above the held-out lights' on the synthetic coins, where a
# predicted 0.07-0.08 dB came to 0.11 dB at held-out lights).
QUALITY_SLACK_DB = 0.1


def tile_quality(basis, requested=None):
    """The JPEG quality: the one asked for, else TABLE_QUALITY for the
    data-driven bases and TILE_QUALITY for the polynomials."""
    return requested or (TABLE_QUALITY if isinstance(basis, TableBasis) else TILE_QUALITY)


def tile_chromas(basis, requested="auto"):
    """The relight tiles' JPEG chromas a build chooses from (``auto_quality``), full last: the one
    asked for; else halved or full for RGB bases (a tile's three channels are one term's colour),
    full for LRGB and the data-driven bases (three terms, or three components). A build that does
    not predict its error (a quality given, fitted input) takes the last."""
    if requested != "auto":
        return (requested,)
    return ("4:2:0", "4:4:4") if basis.colorspace == "rgb" else ("4:4:4",)


def layer_tiles(layer, quality, chroma):
    """(JPEG quality, full chroma) of a layer's tiles, given the relight
    tiles' ``quality`` and ``chroma``: normals and albedo at no more than
    DERIVED_QUALITY; normals with full chroma (x, y and z are not a colour),
    albedo halved like a photograph's (a colour image: 0.3-0.7 dB for 0.87x
    the bytes on a coin and the icon); a spectral band's like the relight tiles, with full chroma."""
    if layer == "relight":
        return quality, chroma == "4:4:4"
    band = band_part(layer)
    if band and band[1] is None:  # a spectral band's terms, three to an image: as the relight tiles, full chroma
        return quality, True
    return min(quality, DERIVED_QUALITY), layer.split(":")[-1] == "normals"


def tile_format(basis, requested="auto"):
    """The tile format: JPEG (``TILE_QUALITY``, ``tile_chroma``) keeps bases of up to 9 terms
    within 0.1-0.3 dB of the float fit; the 16-term HSH amplifies its error
    past 0.3 dB on noisy stacks (measured), so 'auto' gives it lossless WebP."""
    if requested != "auto":
        return requested
    return "webp" if basis.family == "hsh" and basis.terms >= 16 else "jpg"


def chooses_quality(basis, choice):
    """Whether a build chooses its JPEG quality from the error it predicts:
    it knows the fit's own error (a polynomial's leave-one-out error, a
    data-driven basis' ``fit_psnr``) and was not given a quality."""
    if not choice:
        return False
    return basis.name in choice.get("loo_psnr", {}) or choice.get("quality") == "chosen"


def auto_quality(level, mask, scale, bias, basis, lights, choice, options):
    """(JPEG quality, chroma): the coarsest quality, halved chroma before full at each
    (``tile_chromas``), at which the relit error (the fit's own plus the tiles') still meets the
    target, or with a relative target stays within QUALITY_SLACK_DB of the fit's; noted in
    ``choice``. The fit's own is a polynomial's leave-one-out error, or a data-driven basis' error at
    the captured lights (``pca.fit_psnr``); both are the object's, and so is the tiles' (``mask``):
    over whole tiles, the backdrop made the tiles' predicted error 1-3 dB too pessimistic on a 512 px
    synthetic coin and up to 0.8 dB too hopeful for halved chroma at 192 px; on the object it comes
    within 0.2 dB above to 1 dB below the error measured at held-out lights (against the float fit)."""
    nrelight = 3 * basis.images
    tiles = QuantisedTiles(*_sample_tiles(level, mask, options.tile_size), scale[:nrelight], bias[:nrelight])
    table = basis.name not in choice.get("loo_psnr", {})
    own = choice["fit_psnr"] if table else choice["loo_psnr"][basis.name]
    fit_mse = 10 ** (-own / 10)
    floor = own - QUALITY_SLACK_DB if options.target_psnr is None or table else options.target_psnr + BUILD_MARGIN_DB
    qualities = (options.jpeg_quality, *(q for q in AUTO_QUALITIES if q < options.jpeg_quality))[::-1]
    tried = [(q, c) for q in qualities for c in tile_chromas(basis, options.jpeg_chroma)]

    def predicted(tiles_choice):
        quality, chroma = tiles_choice
        error = tiles.jpeg_error(quality, chroma == "4:4:4")
        tiles_db = relit_psnr(basis, lights, error)
        return -10 * math.log10(fit_mse + (10 ** (-tiles_db / 10) if tiles_db else 0.0))

    (quality, chroma), psnr = _coarsest_passing(tried, predicted, floor)
    choice["jpeg_quality"], choice["jpeg_chroma"], choice["predicted_psnr"] = quality, chroma, round(psnr, 2)
    return quality, chroma


def _coarsest_passing(qualities, predicted, floor):
    """(quality, its predicted PSNR): the first of ``qualities`` (coarsest first; whatever
    ``predicted`` takes) whose prediction reaches ``floor``, else the finest. Most stacks take the
    first, so the search goes from there, not by bisection (the error is not monotone in the quality
    on flat planes, and the coarsest that passes is the fewest bytes); two qualities at a time, one a
    core (OpenCV and numpy let go of the GIL)."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        for k in range(0, len(qualities), 2):
            pair = qualities[k : k + 2]
            for quality, psnr in zip(pair, pool.map(predicted, pair)):
                if psnr >= floor:
                    return quality, psnr
    return quality, psnr


def _sample_tiles(level, mask, size, count=4):
    """([(h, w, planes) float32], [(h, w) bool]): up to ``count`` full-resolution tiles, those most
    covered by the object, and the object's pixels in each."""
    have = present(mask, size, 0)
    cover = [(mask[r * size:(r + 1) * size, c * size:(c + 1) * size].mean(), r, c) for r, c in zip(*np.nonzero(have))]
    tiles, masks = [], []
    for _, r, c in sorted(cover, reverse=True)[:count]:
        rows = level.read(r * size, min(level.height, (r + 1) * size))
        tiles.append(np.array(rows[:, c * size:(c + 1) * size]))
        masks.append(mask[r * size:(r + 1) * size, c * size:(c + 1) * size].astype(bool))
    return tiles, masks


class QuantisedTiles:
    """Tiles (a list of (h, w, >= planes) float32) quantised once, for the error that JPEG at each
    quality adds over the pixels of ``masks`` (a (h, w) bool per tile; default all): ``jpeg_error``."""

    def __init__(self, tiles, masks, scale, bias):
        self.scale = scale
        self.step = np.asarray(scale, np.float32) / np.float32(255)  # a byte of each plane, in its units
        # Per tile: its images in OpenCV's channel order; the object's pixels; their bytes and the
        # quantisation's own error there, (N, planes) each.
        self.tiles = []
        n = len(scale)
        for tile, mask in zip(tiles, masks or [None] * len(tiles)):
            data = quantise(tile[..., :n], scale, bias)
            images = [opencv_order(data[..., first : first + 3]) for first in range(0, n, 3)]
            pixels = np.flatnonzero(mask) if mask is not None else slice(None)
            flat = data.reshape(-1, n)[pixels]
            own = dequantise(flat, scale, bias) - tile.reshape(-1, tile.shape[-1])[pixels, :n]
            self.tiles.append((images, pixels, flat.astype(np.int16), own))

    def jpeg_error(self, quality, full_chroma=True):
        """(planes, planes) mean product of the planes' errors after 8-bit quantisation and JPEG at
        ``quality`` (with full chroma, or halved each way): its diagonal is each plane's squared RMS
        error; off it, how an image's three planes err together (JPEG codes them through one luma).
        The error is the JPEG's change of the bytes, in the planes' units, plus the quantisation's own."""
        planes = len(self.scale)
        squared, count = np.zeros((planes, planes)), 0
        for images, pixels, flat, own in self.tiles:
            back = np.concatenate([jpeg_round_trip(image[..., ::-1], quality, full_chroma) for image in images], axis=-1)
            error = (back.reshape(-1, planes)[pixels] - flat) * self.step + own
            squared += error.T @ error
            count += len(error)
        return squared / max(count, 1)


def relit_psnr(basis, lights, error):
    """Expected PSNR (dB, peak 1) at the captured lights of plane errors
    whose mean products are ``error`` (planes, planes; a diagonal when they
    are independent).

    The relit value is a weighted sum of planes, so its error's variance is
    w' E w for each light's weights w (LRGB: its luminance weights).
    """
    w = basis.plane_weights(lights)  # (N, 3, planes)
    if basis.colorspace == "lrgb":
        w, error = w[:, :1, 3:], error[3:, 3:]
    mse = float(np.einsum("ncp,pq,ncq->", w, error, w) / (w.shape[0] * w.shape[1]))
    return round(-10 * math.log10(mse), 2) if mse > 0 else None
