"""Relight's data-driven faces (rbf and bilinear, mrgb and mycc), in its
tarzoom layout or in Deep Zoom, checked against OpenLIME's own evaluation.

The reference here is written out from OpenLIME's viewer (src/ShaderRTI.js,
src/LayoutTiles.js) on the tiles as they are decoded, without Relume's
readers: tile (level, x, y) of a tarzoom file is number (tiles of the levels
before) + y * columns + x, image j of tile i in an interleaved ``planes.tzb``
at offsets[i * stride + j]; the basis bytes are (p * nodes + l) * 3 + k, the
mean byte / 255 and plane p (byte - 127) / range[p - 1]; a texel is
(byte / 255 - bias) * scale; and the render rules are MRGB, MYCC (with its
toRgb) and, for the PTM sample, RGB. OpenLIME has no rule for Relight's ycc
faces (relight-cli -b yptm, yhsh): theirs is written out from Relight's own
renderer (src/rti.cpp, Rti::render): the luminance is each image's first
plane weighed by the light, the chroma image 0's other two, and the colour
Relight's YCbCrToRgb of them (Cb and Cr centred on one half).
"""

import json
import os
import shutil

import cv2
import numpy as np
import pytest

from conftest import assert_refused, relume, relume_here, shared
from relume.bench.metrics import psnr
from relume.core.imageio import read_image

LIGHTS = [(0.55, -0.15), (-0.2, 0.6)]  # (x, y); OpenLIME's z is sqrt(1 - x^2 - y^2)


def decode(data):
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR | cv2.IMREAD_IGNORE_ORIENTATION)[..., ::-1]


def tarzoom_level(folder, j, level):
    """(H, W, 3) uint8 of plane image j at ``level``, assembled from its tarzoom tiles."""
    interleaved = not os.path.exists(os.path.join(folder, f"plane_{j}.tzi"))
    name = "planes" if interleaved else f"plane_{j}"
    index = json.load(open(os.path.join(folder, f"{name}.tzi")))
    data = open(os.path.join(folder, f"{name}.tzb"), "rb").read()
    stride, first = (index["stride"], j) if interleaved else (1, 0)
    size, n = index["tilesize"], index["nlevels"]
    grids = [(-(-(index["width"] >> (n - 1 - l)) // size), -(-(index["height"] >> (n - 1 - l)) // size))
             for l in range(n)]
    w, h = index["width"] >> (n - 1 - level), index["height"] >> (n - 1 - level)
    out = np.zeros((h, w, 3), np.uint8)
    start = sum(c * r for c, r in grids[:level])
    cols, rows = grids[level]
    for y in range(rows):
        for x in range(cols):
            i = (start + y * cols + x) * stride + first
            tile = decode(data[index["offsets"][i] : index["offsets"][i + 1]])
            out[y * size : y * size + tile.shape[0], x * size : x * size + tile.shape[1]] = tile
    return out


def planes_of(folder, info, level):
    """(H, W, njpegs * 3) float64 dequantised planes r = (texel / 255 - bias) * scale."""
    njpegs = -(-nplanes(info) // 3)
    if os.path.exists(os.path.join(folder, "plane_0.jpg")):
        texels = [cv2.imread(os.path.join(folder, f"plane_{j}.jpg"))[..., ::-1] for j in range(njpegs)]
    else:
        texels = [tarzoom_level(folder, j, level) for j in range(njpegs)]
    texels = np.concatenate(texels, axis=-1).astype(np.float64) / 255
    m = info["materials"][0]
    scale, bias = np.zeros(3 * njpegs), np.zeros(3 * njpegs)
    scale[: nplanes(info)], bias[: nplanes(info)] = m["scale"][: nplanes(info)], m["bias"][: nplanes(info)]
    return (texels - bias) * scale


def nplanes(info):
    return sum(info["yccplanes"]) if info["colorspace"] == "mycc" else info["nplanes"]


def load_basis(info):
    """OpenLIME's loadBasis: (nplanes + 1, ndimensions, 3) floats."""
    n = nplanes(info)
    dims = len(info["lights"]) // 3 if info["type"] == "rbf" else info["resolution"] ** 2
    raw = np.array(info["basis"], np.float64).reshape(n + 1, dims, 3)
    rng = np.array(info["materials"][0]["range"][:n])
    return np.concatenate([raw[:1] / 255, (raw[1:] - 127) / rng[:, None, None]])


def light_weights(info, x, y):
    """OpenLIME's lightWeights for (x, y): base, (nplanes + 1, 3) for rbf and
    bln (the table interpolated), (6, 3) for ptm."""
    z = np.sqrt(max(0.0, 1 - x * x - y * y))
    if info["type"] == "ptm":
        return np.repeat(np.array([1, x, y, x * x, x * y, y * y])[:, None], 3, axis=1)
    basis = load_basis(info)
    if info["type"] == "rbf":
        lights = np.array(info["lights"]).reshape(-1, 3)
        w = np.exp(-((lights - [x, y, z]) ** 2).sum(1) / info["sigma"] ** 2)
        w /= w.sum()
        w = np.where(w > 0.001, w, 0)
        return np.einsum("l,plk->pk", w / w.sum(), basis)
    res = info["resolution"]
    s = abs(x) + abs(y) + abs(z)
    u, v = ((x + y) / s + 1) / 2 * (res - 1), ((y - x) / s + 1) / 2 * (res - 1)
    sx, sy = min(res - 2, max(0, int(np.floor(u)))), min(res - 2, max(0, int(np.floor(v))))
    dx, dy = u - sx, v - sy
    node = lambda a, b: basis[:, a + b * res]  # noqa: E731
    return ((1 - dx) * (1 - dy) * node(sx, sy) + dx * (1 - dy) * node(sx + 1, sy)
            + (1 - dx) * dy * node(sx, sy + 1) + dx * dy * node(sx + 1, sy + 1))


def openlime_render(info, r, base, split=None):
    """OpenLIME's render(base) over the dequantised planes r (H, W, 3 * njpegs), clamped to [0, 1]."""
    njpegs = r.shape[-1] // 3
    if info["colorspace"] == "rgb":  # RGB: one weight per image, channel by channel
        rgb = sum(base[j] * r[..., 3 * j : 3 * j + 3] for j in range(njpegs))
    elif info["colorspace"] == "ycc":  # Relight's: luminance terms, then YCbCrToRgb with image 0's chroma
        y = sum(base[j][0] * r[..., 3 * j] for j in range(njpegs))
        cb, cr = r[..., 1] - 0.5, r[..., 2] - 0.5
        rgb = np.stack([y + 1.402 * cr, y - 0.344136 * cb - 0.714136 * cr, y + 1.772 * cb], axis=-1)
    elif info["colorspace"] == "mrgb":
        rgb = base[0] + sum(base[3 * j + 1 + c] * r[..., 3 * j + c, None] for j in range(njpegs) for c in range(3))
    else:  # mycc: OpenLIME passes yccplanes[0] as the split and compares the image index with it
        split = info["yccplanes"][0] if split is None else split
        ycc = np.broadcast_to(base[0], r.shape[:2] + (3,)).copy()
        for j in range(njpegs):
            for c in range(3):
                k = c if j < split else 0
                ycc[..., k] += base[3 * j + 1 + c][k] * r[..., 3 * j + c]
        g = ycc[..., 0] + ycc[..., 2] / 2
        b = ycc[..., 0] - ycc[..., 2] / 2 - ycc[..., 1] / 2
        rgb = np.stack([b + ycc[..., 1], g, b], axis=-1)
    return np.clip(rgb, 0, 1)


def relume_relit(tmp_path, face, x, y, level):
    out = tmp_path / f"relit_{x}_{y}.png"
    args = ["--level", level] if level is not None else []
    result = relume_here("render", face, "--light", x, y, np.sqrt(1 - x * x - y * y), "-o", out, *args)
    assert result.returncode == 0, result.stderr
    return read_image(str(out))[..., :3].astype(np.float64)


SAMPLES = {"openlime-bln-sample": 1, "openlime-ybln-sample": 1, "openlime-ptm-sample": None}


@pytest.mark.parametrize("sample", SAMPLES)
def test_the_openlime_samples_relight_as_openlime_evaluates_them(tmp_path, sample):
    path, level = shared(sample), SAMPLES[sample]
    info = json.load(open(os.path.join(path, "info.json")))
    r = planes_of(path, info, level)
    for x, y in LIGHTS:
        relit = relume_relit(tmp_path, path, x, y, level)
        expected = openlime_render(info, r, light_weights(info, x, y))
        assert psnr(relit, expected) >= 40, (x, y)
        # the test can fail: the light's x and y swapped, or (mycc) Relight's own split, lose far more
        assert psnr(relit, openlime_render(info, r, light_weights(info, y, x))) < 32
        if info["colorspace"] == "mycc":
            assert psnr(relit, openlime_render(info, r, light_weights(info, x, y), info["yccplanes"][1])) < 32


def deep_zoom_copy(source, target):
    """The bln sample's tiles in Relight's Deep Zoom layout (levels numbered from the one-tile level)."""
    target.mkdir()
    for j in range(6):
        index = json.load(open(os.path.join(source, f"plane_{j}.tzi")))
        data = open(os.path.join(source, f"plane_{j}.tzb"), "rb").read()
        i = 0
        for level in range(index["nlevels"]):
            side = 2**level
            (target / f"plane_{j}_files" / str(level)).mkdir(parents=True)
            for y in range(side):
                for x in range(side):
                    tile = data[index["offsets"][i] : index["offsets"][i + 1]]
                    (target / f"plane_{j}_files" / str(level) / f"{x}_{y}.jpg").write_bytes(tile)
                    i += 1
        (target / f"plane_{j}.dzi").write_text('<?xml version="1.0" encoding="UTF-8"?>\n<Image xmlns='
                                               '"http://schemas.microsoft.com/deepzoom/2008" Format="jpg" '
                                               'Overlap="0" TileSize="256"><Size Width="1024" Height="1024"/></Image>\n')


def rbf_face(source, target):
    """A Relight-style rbf face in Deep Zoom at ``target`` (a new folder) from
    the bln sample at ``source``: its planes, and for table the bilinear table
    evaluated at its capture lights. Returns its manifest (the browser tests make it too)."""
    info = json.load(open(os.path.join(source, "info.json")))
    lights = np.array(info["lights"]).reshape(-1, 3)
    table = np.stack([light_weights(info, lx, ly) for lx, ly, _ in lights], axis=1)  # (19, lights, 3)
    rng = np.array(info["materials"][0]["range"])
    data = np.concatenate([table[:1] * 255, table[1:] * rng[:, None, None] + 127])
    rbf = {**info, "type": "rbf", "sigma": 0.25, "basis": np.clip(np.rint(data), 0, 255).astype(int).ravel().tolist()}
    del rbf["resolution"]
    deep_zoom_copy(source, target)
    (target / "info.json").write_text(json.dumps(rbf))
    return rbf


LUMA = np.array([0.299, 0.587, 0.114])
CHROMA = np.array([[-0.16874, -0.33126, 0.5], [0.5, -0.41869, -0.08131]])  # Relight's RgbToYCbCr, Cb and Cr


def ycc_face(source, target):
    """A Relight ycc face at ``target`` (a new folder) from the RGB PTM or HSH
    face at ``source``, untiled or in Deep Zoom: image j holds term j's
    luminance (the luma of its RGB coefficients) and image 0 also the chroma
    of the pixel's constant term. Returns its manifest (the browser tests make it too)."""
    info = json.load(open(os.path.join(source, "info.json")))
    njpegs, m = info["nplanes"] // 3, info["materials"][0]
    scale, bias = np.array(m["scale"], np.float64), np.array(m["bias"], np.float64)
    lows, highs = -bias * scale, (1 - bias) * scale  # each plane's dequantised range, as bounds
    low, high = np.minimum(lows, highs).reshape(-1, 3), np.maximum(lows, highs).reshape(-1, 3)
    constant = 1 / np.sqrt(2 * np.pi) if info["type"] == "hsh" else 1.0  # term 0's weight at every light

    def bounds(row, k):  # of row @ (term k's RGB)
        return (np.where(row > 0, row * low[k], row * high[k]).sum(), np.where(row > 0, row * high[k], row * low[k]).sum())

    ranges = [bounds(LUMA, j) for j in range(njpegs)] + [(0.0, 1.0), (0.0, 1.0)]
    new_scale = np.ones(3 * njpegs)
    new_bias = np.zeros(3 * njpegs)
    for p, (lo, hi) in zip([3 * j for j in range(njpegs)] + [1, 2], ranges):
        new_scale[p], new_bias[p] = hi - lo, -lo / (hi - lo)
    files = [os.path.relpath(os.path.join(d, f), os.path.join(source, "plane_0_files"))
             for d, _, names in os.walk(os.path.join(source, "plane_0_files")) for f in names]
    slots = [(f"plane_{{}}_files/{f}") for f in files] or ["plane_{}.jpg"]
    for slot in slots:
        rgb = np.stack([cv2.imread(os.path.join(source, slot.format(j)))[..., ::-1] for j in range(njpegs)])
        coefficients = (rgb / 255 - bias.reshape(-1, 3)[:, None, None]) * scale.reshape(-1, 3)[:, None, None]
        out = np.zeros(rgb.shape)
        out[..., 0] = coefficients @ LUMA
        out[0, ..., 1:] = np.clip(0.5 + constant * coefficients[0] @ CHROMA.T, 0, 1)
        for j in range(njpegs):
            texel = out[j] / new_scale.reshape(-1, 3)[j] + new_bias.reshape(-1, 3)[j]
            path = target / slot.format(j)
            path.parent.mkdir(parents=True, exist_ok=True)
            cv2.imwrite(str(path), np.clip(np.rint(texel * 255), 0, 255).astype(np.uint8)[..., ::-1],
                        [cv2.IMWRITE_JPEG_QUALITY, 95])
    for j in range(njpegs):
        dzi = os.path.join(source, f"plane_{j}.dzi")
        if os.path.exists(dzi):
            shutil.copy(dzi, target / f"plane_{j}.dzi")
    ycc = {**info, "colorspace": "ycc", "materials": [{"scale": new_scale.tolist(), "bias": new_bias.tolist()}]}
    (target / "info.json").write_text(json.dumps(ycc))
    return ycc


def test_a_relight_ycc_face_relights_as_relight_renders_it(tmp_path):
    """No sample holds a ycc face: this one is made from the PTM sample (``ycc_face``)."""
    face = tmp_path / "ycc"
    ycc = ycc_face(shared("openlime-ptm-sample"), face)
    r = planes_of(face, ycc, None)
    relit = {(x, y): relume_relit(tmp_path, face, x, y, None) for x, y in LIGHTS}
    for (x, y), image in relit.items():
        assert psnr(image, openlime_render(ycc, r, light_weights(ycc, x, y))) >= 45, (x, y)  # measured 59.1-59.2
        swapped = r[..., [0, 2, 1, *range(3, r.shape[-1])]]  # Cb and Cr the other way round
        assert psnr(image, openlime_render(ycc, swapped, light_weights(ycc, x, y))) < 35  # measured 10.2
    shown = relume("info", face)
    assert shown.returncode == 0 and "yptm (ptm, ycc, 6 terms)" in shown.stdout
    # re-tiled into a Relume face, it keeps the rule and relights the same
    assert relume("build", face, "--out", tmp_path / "built").returncode == 0
    built = json.loads((tmp_path / "built" / "info.json").read_text())
    assert built["relume"]["basis"] == "yptm" and built["colorspace"] == "ycc"
    for (x, y), image in relit.items():
        assert psnr(relume_relit(tmp_path, tmp_path / "built", x, y, None), image) >= 40
    assert_refused(relume("export", face, "-o", tmp_path / "coin.ptm"), "ycc", "neither a .rti nor a .ptm")
    assert not (tmp_path / "coin.ptm").exists()


def test_an_rbf_face_in_deep_zoom_relights_as_openlime_evaluates_it(tmp_path):
    """No sample holds an rbf face: this one takes the bln sample's planes, and
    for table the bilinear table evaluated at its capture lights (``rbf_face``)."""
    source = shared("openlime-bln-sample")
    info = json.load(open(os.path.join(source, "info.json")))
    face = tmp_path / "rbf"
    rbf = rbf_face(source, face)
    r = planes_of(source, info, 2)
    for x, y in LIGHTS:
        relit = relume_relit(tmp_path, face, x, y, 2)
        assert psnr(relit, openlime_render(rbf, r, light_weights(rbf, x, y))) >= 40
        assert psnr(relit, openlime_render(rbf, r, light_weights(rbf, y, x))) < 32
    shown = relume("info", face)
    assert shown.returncode == 0 and "rbf (rbf, mrgb, 18 terms)" in shown.stdout and "deepzoom" in shown.stdout
    # built into a Relume face, OpenLIME's rbf nodes (the top level's lights) stay the rule's own
    assert relume("build", face, "--out", tmp_path / "built").returncode == 0
    built = json.loads((tmp_path / "built" / "info.json").read_text())
    assert built["type"] == "rbf" and built["sigma"] == 0.25
    np.testing.assert_allclose(built["lights"], rbf["lights"], atol=1e-6)


@pytest.mark.parametrize("sample", ["openlime-bln-sample", "openlime-ybln-sample"])
def test_a_relight_data_driven_face_builds_into_a_relume_face_that_relights_the_same(tmp_path, sample):
    path = shared(sample)
    face = tmp_path / "built.face"
    result = relume("build", path, "--out", face)
    assert result.returncode == 0, result.stderr
    with open(face / "info.json") as f:
        built = json.load(f)
    assert built["type"] == "bilinear" and built["colorspace"] == "mrgb" and built["relume"]["basis"] == "bln"
    for x, y in LIGHTS:
        sample_png, face_png = tmp_path / "sample.png", tmp_path / "face.png"
        light = (x, y, np.sqrt(1 - x * x - y * y))
        assert relume_here("render", path, "--light", *light, "-o", sample_png).returncode == 0
        assert relume_here("render", face, "--light", *light, "-o", face_png).returncode == 0
        a, b = read_image(str(sample_png))[..., :3], read_image(str(face_png))[..., :3]
        assert psnr(a, b) >= 40, (x, y)


@pytest.mark.parametrize("sample, words", [("openlime-bln-sample", ["bln (bilinear, mrgb", "tarzoom, 256 px"]),
                                           ("openlime-ybln-sample", ["mrgb from the file's mycc", "tarzoom, interleaved"]),
                                           ("openlime-ptm-sample", ["ptm (ptm, rgb, 6 terms)"])])
def test_info_on_the_openlime_samples(sample, words):
    result = relume("info", shared(sample))
    assert result.returncode == 0, result.stderr
    for w in words:
        assert w in result.stdout, result.stdout
    as_json = relume("info", shared(sample), "--json")
    assert as_json.returncode == 0 and json.loads(as_json.stdout)["width"] == 1024


@pytest.fixture
def bln(tmp_path):
    face = tmp_path / "bln"
    shutil.copytree(shared("openlime-bln-sample"), face)
    for f in face.iterdir():
        f.chmod(0o644)
    return face


def edit_index(face, name, change):
    path = face / f"{name}.tzi"
    index = json.loads(path.read_text())
    change(index)
    path.write_text(json.dumps(index))


def render_refused(face, tmp_path, *words):
    out = tmp_path / "x.png"
    assert_refused(relume("render", face, "--light", 0, 0, 1, "-o", out), *words)
    assert not out.exists()


def test_an_index_past_the_end_of_its_data_is_refused_in_one_line(tmp_path, bln):
    edit_index(bln, "plane_2", lambda index: index["offsets"].__setitem__(-1, index["offsets"][-1] + 100))
    for command in (["info", bln], ["build", bln, "--out", tmp_path / "f"]):
        assert_refused(relume(*command), "plane_2.tzb", "indexes tiles up to byte")
    render_refused(bln, tmp_path, "plane_2.tzb", "indexes tiles up to byte")
    assert not (tmp_path / "f").exists()


def test_a_truncated_tile_is_named_with_its_level_and_place(tmp_path, bln):
    index = json.loads((bln / "plane_1.tzi").read_text())
    data = (bln / "plane_1.tzb").read_bytes()
    o = index["offsets"]
    cut = (o[6] - o[5]) // 2  # tile 5: level 2's first tile, (0, 0)
    (bln / "plane_1.tzb").write_bytes(data[: o[5] + cut] + data[o[6] :])
    edit_index(bln, "plane_1", lambda index: index.__setitem__("offsets", o[:6] + [v - (o[6] - o[5] - cut) for v in o[6:]]))
    render_refused(bln, tmp_path, "plane_1.tzb (level 2, tile 0_0)", "cannot decode tile (")
    assert relume("render", bln, "--light", 0, 0, 1, "-o", tmp_path / "y.png", "--level", 1).returncode == 0


@pytest.mark.parametrize("text, words", [("{\n \"nlevels\": 3,\n", ["plane_0.tzi:3:", "malformed JSON"]),
                                         ('{"nlevels": 3}', ["plane_0.tzi", "missing or has a wrong field", "width"]),
                                         (None, ["plane_0.tzi", "offsets lists 21 values", "need 22"])])
def test_a_malformed_index_is_refused_in_one_line(tmp_path, bln, text, words):
    if text is None:
        edit_index(bln, "plane_0", lambda index: index["offsets"].pop())
    else:
        (bln / "plane_0.tzi").write_text(text)
    assert_refused(relume("info", bln), *words)
    render_refused(bln, tmp_path, *words)


def test_missing_tile_data_is_named(tmp_path, bln):
    (bln / "plane_4.tzb").unlink()
    render_refused(bln, tmp_path, "plane_4.tzb", "tile data is missing")


def test_what_is_still_unsupported_says_so_in_one_line(tmp_path, bln):
    info = json.loads((bln / "info.json").read_text())
    (bln / "info.json").write_text(json.dumps({**info, "colorspace": "ycc"}))
    assert_refused(relume("info", bln), "info.json", "type 'bilinear' with colorspace 'ycc' is not supported yet")
    (bln / "info.json").write_text(json.dumps({**info, "basis": info["basis"][:-3]}))
    assert_refused(relume("info", bln), "info.json", "basis holds 3645 numbers")
    out = tmp_path / "x.ptm"
    assert_refused(relume("export", shared("openlime-ybln-sample"), "-o", out), "data-driven bln (bilinear) basis")
    assert not out.exists()
