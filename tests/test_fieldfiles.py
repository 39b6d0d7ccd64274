"""The field's files: .rti (HSH) and .ptm (PTM 1.2) read, written, built and rendered.

The readers are checked against files put together here byte by byte from
the formats' descriptions (not with our writers), the writers by round trips.
"""

import json
import math
import os
import struct

import cv2
import numpy as np
import pytest

from conftest import assert_refused, relume, relume_here
from relume.core.bases import get_basis
from relume.formats import open_coefficients
from relume.face.render import relight, render_coefficients
from relume.core.imageio import read_image


def ptm_header(fmt, width, height, scale, bias, extra=""):
    return (f"PTM_1.2\n{fmt}\n{width}\n{height}\n" + " ".join(map(str, scale)) + "\n"
            + " ".join(map(str, bias)) + "\n" + extra).encode()


def relit(path, light):
    """(H, W, 3) float relit value of a file at a light, before clamping."""
    c = open_coefficients(str(path))
    return relight(c.planes(0, c.height), c.basis, np.asarray(light, float), c.theta_max)


def ptm_value(a, u, v):
    """PTM's polynomial, written out from the format description."""
    return a[0] * u * u + a[1] * v * v + a[2] * u * v + a[3] * u + a[4] * v + a[5]


def test_ptm_rgb_by_hand_is_read_bottom_up(tmp_path):
    # 2x2 pixels; byte b of coefficient i means (b - bias_i) * scale_i on 0-255
    width, height = 2, 2
    scale, bias = [0.5, 0.5, 0.25, 1.0, 1.0, 2.0], [10, 10, 0, 100, 100, 0]
    rng = np.random.default_rng(3)
    file_bytes = rng.integers(0, 256, (3, height, width, 6), dtype=np.uint8)  # colour, file row, x, coefficient
    path = tmp_path / "rgb.ptm"
    path.write_bytes(ptm_header("PTM_FORMAT_RGB", width, height, scale, bias) + file_bytes.tobytes())
    u, v = 0.3, -0.4
    out = relit(path, (u, v, math.sqrt(1 - u * u - v * v)))
    for y in range(height):
        for x in range(width):
            for c in range(3):
                a = [(int(file_bytes[c, height - 1 - y, x, i]) - bias[i]) * scale[i] for i in range(6)]
                assert out[y, x, c] == pytest.approx(ptm_value(a, u, v) / 255, abs=1e-5)


def test_ptm_lrgb_by_hand_multiplies_luminance_by_colour(tmp_path):
    width, height = 3, 2
    scale, bias = [0.2, 0.2, 0.1, 0.8, 0.8, 1.5], [128, 128, 128, 128, 128, 0]
    rng = np.random.default_rng(4)
    lum = rng.integers(0, 256, (height, width, 6), dtype=np.uint8)
    rgb = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
    rgb[0, 0] = 0  # a black pixel (bottom-left) must stay black, not divide by zero
    path = tmp_path / "lrgb.ptm"
    path.write_bytes(ptm_header("PTM_FORMAT_LRGB", width, height, scale, bias) + lum.tobytes() + rgb.tobytes())
    u, v = -0.2, 0.5
    out = relit(path, (u, v, math.sqrt(1 - u * u - v * v)))
    for y in range(height):
        for x in range(width):
            fy = height - 1 - y
            a = [(int(lum[fy, x, i]) - bias[i]) * scale[i] for i in range(6)]
            expected = ptm_value(a, u, v) / 255 * rgb[fy, x] / 255
            np.testing.assert_allclose(out[y, x], expected, atol=1e-5)
    assert np.all(out[height - 1, 0] == 0)


def gray_jpeg(plane):
    ok, data = cv2.imencode(".jpg", plane, [cv2.IMWRITE_JPEG_QUALITY, 100])
    assert ok
    return data.tobytes()


def test_ptm_jpeg_lrgb_by_hand_with_prediction_inversion_and_side_information(tmp_path):
    """Nine greyscale JPEG streams; plane 5 (a5) is predicted from plane 6
    (red), inverted, and decoded after it; side information fixes one sample."""
    width, height = 16, 8
    planes = [np.full((height, width), 40 + 20 * k, np.uint8) for k in range(9)]
    # plane 5 holds (a5 - (255 - red) + 128) mod 256; red = 160, a5 = 200
    stored = [p.copy() for p in planes]
    stored[5][:] = (200 - (255 - 160) + 128) % 256
    streams = [gray_jpeg(p) for p in stored]
    sides = [b""] * 9
    sides[5] = struct.pack(">IB", 3 * width + 2, 17)  # file row 3, x 2 of plane 5 becomes 17
    order = [0, 1, 2, 3, 4, 8, 5, 6, 7]  # plane 5 decodes last, after its reference
    extra = "\n".join(["95", "0 0 0 0 0 1 0 0 0", " ".join(["0"] * 9), " ".join(["0"] * 9), " ".join(map(str, order)),
                       "-1 -1 -1 -1 -1 6 -1 -1 -1", " ".join(str(len(s)) for s in streams),
                       " ".join(str(len(s)) for s in sides)]) + "\n"
    scale, bias = [1.0] * 6, [0] * 6
    path = tmp_path / "jpeg.ptm"
    body = b"".join(s + side for s, side in zip(streams, sides))
    path.write_bytes(ptm_header("PTM_FORMAT_JPEG_LRGB", width, height, scale, bias, extra) + body)
    c = open_coefficients(str(path))
    assert c.basis.name == "lptm" and (c.width, c.height) == (width, height)
    out = relit(path, (0, 0, 1))  # u = v = 0: only a5 counts
    colour = np.array([160, 180, 200]) / 255
    np.testing.assert_allclose(out[0, 0], 200 / 255 * colour, atol=1e-5)
    np.testing.assert_allclose(out[height - 1 - 3, 2], 17 / 255 * colour, atol=1e-5)


def rti_bytes(width, height, terms, scale, bias, pixels):
    head = f"#HSH1.2\n# written by hand\n3\n{width} {height} 3\n{terms} 2 1\n".encode()
    return head + struct.pack(f"<{terms}f", *scale) + struct.pack(f"<{terms}f", *bias) + pixels.tobytes()


def test_rti_by_hand_is_read_top_down(tmp_path):
    width, height, terms = 3, 2, 4
    scale, bias = [1.0, 0.5, 0.5, 0.25], [0.0, -0.25, -0.25, -0.1]
    rng = np.random.default_rng(5)
    pixels = rng.integers(0, 256, (height, width, 3, terms), dtype=np.uint8)  # row, x, colour, term
    path = tmp_path / "hand.rti"
    path.write_bytes(rti_bytes(width, height, terms, scale, bias, pixels))
    light = np.array([0.4, 0.1, 0.9]) / np.linalg.norm([0.4, 0.1, 0.9])
    out = relit(path, light)
    w = get_basis("hsh2").weights(light[None])[0]
    for y in range(height):
        for x in range(width):
            for c in range(3):
                value = sum((pixels[y, x, c, j] / 255 * scale[j] + bias[j]) * w[j] for j in range(terms))
                assert out[y, x, c] == pytest.approx(value, abs=1e-5)


@pytest.fixture(scope="module")
def faces(tmp_path_factory, small_stack):
    """Faces of the small stack in hsh3, ptm and lptm."""
    from relume.make.build import Options, build

    folder = tmp_path_factory.mktemp("faces")
    for basis in ("hsh3", "ptm", "lptm"):
        build(str(small_stack), str(folder / basis), Options(basis=basis, tile_size=32, format="png"))
    return folder


def psnr(a, b):
    mse = np.mean((a.astype(float) - b.astype(float)) ** 2)
    return 10 * math.log10(255**2 / mse) if mse else math.inf


LIGHTS = [(0, 0, 1), (0.5, -0.3, 0.6), (-0.7, 0.2, 0.3)]


@pytest.mark.parametrize("basis, name, args, floor", [
    ("hsh3", "face.rti", [], 45), ("ptm", "face.ptm", [], 45), ("lptm", "face.ptm", [], 45),
    ("ptm", "face.ptm", ["--jpeg", "--quality", "95"], 35), ("lptm", "face.ptm", ["--jpeg"], 33)])
def test_export_read_back_relights_the_same(tmp_path, faces, basis, name, args, floor):
    out = tmp_path / name
    result = relume("export", faces / basis, "-o", out, *args)
    assert result.returncode == 0, result.stderr
    for light in LIGHTS:
        assert relume_here("render", faces / basis, "--light", *light, "-o", tmp_path / "face.png").returncode == 0
        result = relume_here("render", out, "--light", *light, "-o", tmp_path / "file.png")
        assert result.returncode == 0, result.stderr
        face, file = (cv2.imread(str(tmp_path / f), cv2.IMREAD_UNCHANGED) for f in ("face.png", "file.png"))
        covered = face[..., 3] > 0
        assert psnr(face[covered][:, :3], file[covered][:, :3]) > floor


def test_build_from_rti_keeps_the_relighting_and_derives_normals(tmp_path, faces):
    assert relume("export", faces / "hsh3", "-o", tmp_path / "coin.rti").returncode == 0
    info = relume("info", tmp_path / "coin.rti")
    assert info.returncode == 0 and "hsh3" in info.stdout and "96 x 96" in info.stdout, info.stdout
    result = relume("build", tmp_path / "coin.rti")
    assert result.returncode == 0, result.stderr
    rebuilt = tmp_path / "coin.face"
    info = json.loads((rebuilt / "info.json").read_text())
    assert info["relume"]["basis"] == "hsh3" and "virtual dome" in info["relume"]["fit"]["lights"]
    for mode in ("relight", "normals"):
        for face, png in ((faces / "hsh3", "a.png"), (rebuilt, "b.png")):
            assert relume_here("render", face, "--light", 0.3, 0.4, 0.8, "--mode", mode, "-o", tmp_path / png).returncode == 0
        a, b = read_image(str(tmp_path / "a.png")), read_image(str(tmp_path / "b.png"))
        covered = (a[..., 3] > 0) & (b[..., 3] > 0)
        if mode == "relight":
            # two generations of JPEG tiles with halved chroma (built, exported, built again): 39.9 dB measured
            # (43 on the coin before its patina and detailed relief: halved chroma costs coloured detail)
            assert psnr(a[covered][:, :3] * 255, b[covered][:, :3] * 255) > 37
        else:
            na, nb = a[covered][:, :3] * 2 - 1, b[covered][:, :3] * 2 - 1
            cos = np.sum(na * nb, axis=1) / np.linalg.norm(na, axis=1) / np.linalg.norm(nb, axis=1)
            assert np.degrees(np.arccos(np.clip(cos, -1, 1))).mean() < 4


def test_a_relight_face_of_plane_images_builds(tmp_path):
    """Relight's own layout: info.json and plane_K.png, coefficient = (byte/255 - bias) * scale."""
    width, height = 24, 16
    rng = np.random.default_rng(6)
    images = [rng.integers(60, 200, (height, width, 3), dtype=np.uint8) for _ in range(3)]  # lptm: 9 planes
    scale = [1.2, 1.2, 1.2, 0.9, 0.4, 0.4, 0.3, 0.2, 0.3]
    bias = [0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5, 0.5]
    folder = tmp_path / "relight"
    folder.mkdir()
    for k, image in enumerate(images):
        cv2.imwrite(str(folder / f"plane_{k}.png"), image[..., ::-1])
    lights = [0, 0, 1, 0.6, 0, 0.8, 0, 0.6, 0.8, -0.6, 0, 0.8, 0, -0.6, 0.8, 0.42, 0.42, 0.8]
    (folder / "info.json").write_text(json.dumps({
        "type": "ptm", "colorspace": "lrgb", "nplanes": 9, "width": width, "height": height, "format": "png",
        "lights": lights, "materials": [{"scale": scale, "bias": bias}]}))
    c = open_coefficients(str(folder))
    assert c.basis.name == "lptm" and c.lights.shape == (6, 3)
    u, v = 0.3, 0.2
    out = render_coefficients(c, np.array([u, v, math.sqrt(1 - u * u - v * v)]))
    value = [(images[k // 3][..., k % 3] / 255 - bias[k]) * scale[k] for k in range(9)]
    # OpenLIME's order: colour, then [1, lu, lv, lu^2, lu lv, lv^2]
    lum = value[3] + value[4] * u + value[5] * v + value[6] * u * u + value[7] * u * v + value[8] * v * v
    colour = np.stack(value[:3], axis=-1)
    assert np.abs(out[..., :3].astype(float) - np.clip(colour * lum[..., None], 0, 1) * 255).max() <= 1.01
    result = relume("build", folder, "--out", tmp_path / "face")
    assert result.returncode == 0, result.stderr
    info = relume("info", folder)
    assert info.returncode == 0 and "lptm" in info.stdout and "24 x 16" in info.stdout, info.stdout + info.stderr
    result = relume("render", folder, "--light", u, v, math.sqrt(1 - u * u - v * v), "-o", tmp_path / "r.png")
    assert result.returncode == 0, result.stderr
    assert np.abs(cv2.imread(str(tmp_path / "r.png"))[..., ::-1].astype(int) - out[..., :3]).max() <= 1


def truncated_ptm(tmp_path):
    path = tmp_path / "short.ptm"
    path.write_bytes(ptm_header("PTM_FORMAT_RGB", 8, 8, [1] * 6, [0] * 6) + b"\0" * 100)
    return path, ["short.ptm", "truncated"]


def lum_ptm(tmp_path):
    path = tmp_path / "lum.ptm"
    path.write_bytes(ptm_header("PTM_FORMAT_LUM", 2, 2, [1] * 6, [0] * 6) + b"\0" * 32)
    return path, ["lum.ptm:2", "PTM_FORMAT_LUM", "not supported"]


def bad_number_ptm(tmp_path):
    path = tmp_path / "bad.ptm"
    path.write_bytes(b"PTM_1.2\nPTM_FORMAT_RGB\n8\nwide\n")
    return path, ["bad.ptm:4", "width and height", "wide"]


def ptm_rti(tmp_path):
    path = tmp_path / "ptm.rti"
    path.write_bytes(b"#HSH1.2\n1\n2 2 3\n6 1 1\n" + b"\0" * 200)
    return path, ["ptm.rti:2", "RTI type 1 is not HSH"]


def terms_rti(tmp_path):
    path = tmp_path / "terms.rti"
    path.write_bytes(rti_bytes(2, 2, 5, [1] * 5, [0] * 5, np.zeros((2, 2, 3, 5), np.uint8)))
    return path, ["terms.rti", "5 HSH terms"]


def truncated_rti(tmp_path):
    path = tmp_path / "cut.rti"
    path.write_bytes(rti_bytes(4, 4, 9, [1] * 9, [0] * 9, np.zeros((4, 4, 3, 9), np.uint8))[:-10])
    return path, ["cut.rti", "truncated"]


@pytest.mark.parametrize("make", [truncated_ptm, lum_ptm, bad_number_ptm, ptm_rti, terms_rti, truncated_rti])
@pytest.mark.parametrize("command", ["build", "render", "export"])
def test_bad_field_files_are_refused_in_one_line(tmp_path, make, command):
    path, words = make(tmp_path)
    before = sorted(os.listdir(tmp_path))
    args = {"build": ["--out", tmp_path / "face"], "render": ["-o", tmp_path / "x.png"],
            "export": ["-o", tmp_path / "x.rti"]}[command]
    assert_refused(relume(command, path, *args), *words, tmp_path=tmp_path, before=before)


@pytest.mark.parametrize("args, words", [
    (["export", "{hsh3}", "-o", "{tmp}/x.ptm"], ["x.ptm", "holds hsh3 (HSH)", ".rti"]),
    (["export", "{ptm}", "-o", "{tmp}/x.rti"], ["x.rti", "holds ptm (PTM)", ".ptm"]),
    (["export", "{hsh3}", "-o", "{tmp}/x.png"], ["x.png", "suffix picks the format"]),
    (["export", "{hsh3}", "-o", "{tmp}/x.rti", "--jpeg"], ["x.rti", "--jpeg"]),
    (["build", "{hsh3}", "--basis", "ptm", "--out", "{tmp}/f"], ["holds hsh3 coefficients", "--basis"]),
])
def test_impossible_conversions_say_why(tmp_path, faces, args, words):
    args = [a.format(tmp=tmp_path, hsh3=faces / "hsh3", ptm=faces / "ptm") for a in args]
    before = sorted(os.listdir(tmp_path))
    assert_refused(relume(*args), *words, tmp_path=tmp_path, before=before)


def test_render_of_a_file_refuses_levels_and_derived_modes(tmp_path, faces):
    assert relume("export", faces / "ptm", "-o", tmp_path / "c.ptm").returncode == 0
    assert_refused(relume("render", tmp_path / "c.ptm", "--level", 3, "-o", tmp_path / "x.png"), "one level")
    assert_refused(relume("render", tmp_path / "c.ptm", "--mode", "normals", "-o", tmp_path / "x.png"),
                   "derived layers")


def test_a_stack_folder_with_an_info_json_is_still_a_stack(tmp_path, small_stack):
    import shutil

    stack = tmp_path / "stack"
    shutil.copytree(small_stack, stack)
    (stack / "info.json").write_text("{}")  # a capture tool's notes, not a face
    result = relume("build", stack, "--out", tmp_path / "face", "--tile-size", 32)
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "face" / "info.json").read_text())["relume"]["stack"]["images"] == 25
