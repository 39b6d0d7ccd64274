"""HP's Polynomial Texture Map files (``.ptm``, version 1.2), read and written.

Header (text, whitespace-separated): ``PTM_1.2``, the format name, width,
height, six float scales and six integer biases, one per coefficient
a0..a5 of L = a0 lu^2 + a1 lv^2 + a2 lu lv + a3 lu + a4 lv + a5; a
coefficient is (byte - bias) * scale on a 0-255 scale. Rows run bottom to top.

- PTM_FORMAT_RGB: three blocks (red, green, blue), each the six coefficient
  bytes of every pixel.
- PTM_FORMAT_LRGB: one block of six luminance coefficients per pixel, then
  one of R, G, B bytes per pixel; colour = L / 255 * RGB.
- PTM_FORMAT_JPEG_RGB / _JPEG_LRGB: the same planes (18 or 9) each as a
  greyscale JPEG stream. After the biases the header holds the JPEG quality
  and, per plane, a transform (1: the reference is inverted), motion
  vectors x and y, the decoding order, a reference plane (-1 for none), the
  stream's size and the size of its side information. A plane with a
  reference holds (plane - reference + 128) mod 256; side information is
  5-byte records (big-endian offset, byte) that overwrite single samples.
  Motion compensation is not supported (no tool in use writes it).
"""

import numpy as np

from ..core.atomic import write_file
from ..core.bases import get_basis
from ..core.errors import InputError
from ..core.imageio import decoded_grey, image_bytes
from ..face.coefficients import Coefficients, absolute_colour, byte_ranges
from .fileheader import Header, check_size, mapped, read_head

FORMATS = {"PTM_FORMAT_RGB": ("ptm", False), "PTM_FORMAT_LRGB": ("lptm", False),
           "PTM_FORMAT_JPEG_RGB": ("ptm", True), "PTM_FORMAT_JPEG_LRGB": ("lptm", True)}
VERSIONS = ("PTM_1.2", "PTM_1.1")
JPEG_QUALITY = 90
NAME = "a .ptm file"
FITTED, TILED = True, False  # coefficients, at one resolution


def claims(path):
    return path.lower().endswith(".ptm")


def read_ptm(path):
    """The Coefficients of a ``.ptm`` file."""
    head, size = read_head(path)
    h = Header(path, head)
    version = h.token("the version")
    if version not in VERSIONS:
        raise InputError(path, f"not a PTM file (first line {version[:20]!r}, expected PTM_1.2)", 1)
    name = h.token("the format name")
    if name not in FORMATS:
        raise InputError(path, f"format {name} is not supported (Relume reads {', '.join(FORMATS)})", h.line)
    basis_name, compressed = FORMATS[name]
    width, height = h.numbers(2, int, "width and height")
    if width <= 0 or height <= 0:
        raise InputError(path, f"size {width}x{height} has no pixels", h.line)
    scale = np.array(h.numbers(6, float, "six scales"), np.float64)
    bias = np.array(h.numbers(6, int, "six integer biases"), np.float64)
    if not np.all(np.isfinite(scale)):
        raise InputError(path, "scales are not finite numbers", h.line)
    lrgb = basis_name == "lptm"
    if compressed:
        blocks = _jpeg_blocks(path, h, width, height, lrgb, size)
    else:
        blocks = _raw_blocks(path, h.data_offset(), width, height, lrgb, size)
    return _coefficients(path, name, get_basis(basis_name), width, height, blocks, scale, bias)


read = read_ptm


def _raw_blocks(path, offset, width, height, lrgb, size):
    """The file's blocks as memory maps, rows bottom to top."""
    if lrgb:
        lum = mapped(path, offset, (height, width, 6), size)
        return lum, mapped(path, offset + lum.size, (height, width, 3), size)
    return (mapped(path, offset, (3, height, width, 6), size),)


def _jpeg_blocks(path, h, width, height, lrgb, size):
    count = 9 if lrgb else 18
    h.numbers(1, int, "the JPEG quality")
    fields = {what: np.array(h.numbers(count, int, f"{count} {what}"))
              for what in ("transforms", "motion vectors x", "motion vectors y", "orders", "reference planes",
                           "stream sizes", "side information sizes")}
    offset = h.data_offset()
    planes = _decode_streams(path, offset, fields, width, height, size)
    if lrgb:
        return np.stack(planes[:6], axis=-1), np.stack(planes[6:], axis=-1)
    return (np.stack([np.stack(planes[6 * c : 6 * c + 6], axis=-1) for c in range(3)]),)


def _decode_streams(path, offset, f, width, height, size):
    """Each plane (H, W) uint8 after prediction and side information."""
    count = len(f["orders"])
    if np.any(f["motion vectors x"]) or np.any(f["motion vectors y"]) or np.any(f["transforms"] & ~1):
        raise InputError(path, "uses motion-compensated prediction, which Relume does not read")
    if sorted(f["orders"]) != list(range(count)):
        raise InputError(path, f"decoding orders are not a permutation of 0-{count - 1}")
    sizes, sides = f["stream sizes"], f["side information sizes"]
    if np.any(sizes <= 0) or np.any(sides < 0) or np.any(sides % 5):
        raise InputError(path, "stream or side information sizes are invalid")
    starts = offset + np.concatenate([[0], np.cumsum(sizes + sides)[:-1]])
    check_size(path, size, int(starts[-1] + sizes[-1] + sides[-1]), f"{count} JPEG streams")
    with open(path, "rb") as file:
        def read(at, n):
            file.seek(int(at))
            return file.read(int(n))

        planes = [None] * count
        for plane in np.argsort(f["orders"]):
            data = _decode_jpeg(path, read(starts[plane], sizes[plane]), plane, width, height)
            ref = f["reference planes"][plane]
            if ref != -1:
                if not 0 <= ref < count or planes[ref] is None:
                    raise InputError(path, f"plane {plane} is predicted from plane {ref}, which is not decoded before it")
                reference = 255 - planes[ref] if f["transforms"][plane] & 1 else planes[ref]
                data = (data.astype(np.int16) + reference - 128).astype(np.uint8)  # wraps mod 256
            _apply_side_information(path, data, read(starts[plane] + sizes[plane], sides[plane]), plane)
            planes[plane] = data
    return planes


def _decode_jpeg(path, stream, plane, width, height):
    data = decoded_grey(stream)
    if data is None:
        raise InputError(path, f"JPEG stream of plane {plane} does not decode")
    if data.shape != (height, width):
        raise InputError(path, f"JPEG stream of plane {plane} is {data.shape[1]}x{data.shape[0]}, expected {width}x{height}")
    return data


def _apply_side_information(path, data, side, plane):
    if not side:
        return
    records = np.frombuffer(side, np.uint8).reshape(-1, 5)
    offsets = records[:, :4].astype(np.int64) @ np.array([1 << 24, 1 << 16, 1 << 8, 1])
    if np.any(offsets >= data.size):
        raise InputError(path, f"side information of plane {plane} points outside the image")
    data.reshape(-1)[offsets] = records[:, 4]


def _coefficients(path, name, basis, width, height, blocks, scale, bias):
    """Coefficients over the file's blocks (bottom-up) in Relume's plane order and units."""
    storage = list(basis.storage)

    def rows(block, y0, y1):  # image rows y0..y1 from the top, of a bottom-up block
        return block[..., height - y1 : height - y0, :, :][..., ::-1, :, :]

    # value / 255 = (byte - bias) * scale / 255 = byte / 255 * scale - bias * scale / 255
    s, b = scale[storage], -bias[storage] * scale[storage] / 255
    if basis.colorspace == "lrgb":
        lum, colour = blocks

        def read_bytes(y0, y1):
            return np.concatenate([rows(colour, y0, y1), rows(lum, y0, y1)[..., storage]], axis=-1)

        planes_scale, planes_bias = np.concatenate([[1.0] * 3, s]), np.concatenate([[0.0] * 3, b])
        return Coefficients(path, f".ptm {name}", basis, width, height, read_bytes, planes_scale, planes_bias,
                            colour="absolute")
    (rgb,) = blocks

    def read_bytes(y0, y1):
        return rows(rgb, y0, y1)[..., storage].transpose(1, 2, 3, 0).reshape(y1 - y0, width, 18)

    return Coefficients(path, f".ptm {name}", basis, width, height, read_bytes, np.repeat(s, 3), np.repeat(b, 3))


def write_ptm(path, coefficients, compressed=False, quality=JPEG_QUALITY):
    """Write PTM Coefficients as a ``.ptm`` file (atomically): RGB or LRGB
    as the basis is, JPEG-compressed planes when ``compressed``."""
    basis = coefficients.basis
    if basis.family != "ptm":
        raise InputError(path, f"{coefficients.path} holds {basis.name} (HSH) coefficients and a .ptm file holds "
                               "PTM: export to .rti, or build the stack again with --basis ptm or lptm")
    lrgb = basis.colorspace == "lrgb"
    convert = absolute_colour if lrgb else (lambda planes: planes)
    lo, hi = byte_ranges(coefficients, convert)
    scale, bias, step, offset = _ranges(basis, lo, hi)
    width, height = coefficients.width, coefficients.height
    blocks = [np.empty((height, width, 6), np.uint8) for _ in range(1 if lrgb else 3)]
    colour = np.empty((height, width, 3), np.uint8) if lrgb else None
    inverse = np.argsort(basis.storage)  # file coefficient i is stored term inverse[i]
    for y0, y1, planes in coefficients.bands():
        q = np.clip(np.rint(convert(planes) * step + offset), 0, 255).astype(np.uint8)[::-1]
        rows = slice(height - y1, height - y0)
        if lrgb:
            colour[rows] = q[..., :3]
            blocks[0][rows] = q[..., 3:][..., inverse]
        else:
            for c in range(3):
                blocks[c][rows] = q[..., c::3][..., inverse]
    if lrgb:
        blocks.append(colour)
    name = f"PTM_FORMAT_{'JPEG_' if compressed else ''}{'LRGB' if lrgb else 'RGB'}"
    header = (f"PTM_1.2\n{name}\n{width}\n{height}\n" + " ".join(f"{v:.9g}" for v in scale) + "\n"
              + " ".join(str(int(v)) for v in bias) + "\n")
    if not compressed:
        write_file(path, [header.encode("ascii")] + [b.tobytes() for b in blocks])
        return
    streams = [image_bytes(np.ascontiguousarray(block[..., k]), "jpg", quality)
               for block in blocks for k in range(block.shape[-1])]
    n = len(streams)
    header += "\n".join([str(quality), *[" ".join(["0"] * n)] * 3, " ".join(map(str, range(n))),
                         " ".join(["-1"] * n), " ".join(str(len(s)) for s in streams), " ".join(["0"] * n)]) + "\n"
    write_file(path, [header.encode("ascii")] + streams)


def _ranges(basis, lo, hi):
    """PTM scales and integer biases (six, file order) covering [lo, hi] of
    the values to store, and the per-plane (step, offset) that quantise them:
    byte = value * step + offset."""
    lrgb = basis.colorspace == "lrgb"
    planes = len(lo)
    scale, bias = np.ones(6), np.zeros(6)
    step, offset = np.full(planes, 255.0), np.zeros(planes)
    for j, i in enumerate(basis.storage):
        idx = [3 + j] if lrgb else [3 * j, 3 * j + 1, 3 * j + 2]
        a, b = lo[idx].min() * 255, hi[idx].max() * 255
        # bias is an integer: one spare step keeps both ends inside 0-255 after rounding it up
        scale[i] = max(b - a, 1e-9) / 254
        bias[i] = np.ceil(-a / scale[i])
        step[idx], offset[idx] = 255 / scale[i], bias[i]
    return scale, bias, step.astype(np.float32), offset.astype(np.float32)
