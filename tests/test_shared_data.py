"""The real and benchmark stacks in ../shared/data."""

import json
import os

import numpy as np
import pytest

from conftest import assert_refused, relume, relume_here, shared
from relume.core.bases import get_basis
from relume.bench.accuracy import accuracy_row
from relume.bench.metrics import psnr
from relume.face.manifest import read_face
from relume.face.render import render
from relume.core.imageio import read_image, read_tile


def test_missing_shared_data_skips_here_and_fails_under_ci(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception):
        shared("no-such-stack")
    monkeypatch.setenv("CI", "1")
    with pytest.raises(pytest.fail.Exception, match="no-such-stack"):
        shared("no-such-stack")


def test_openlime_face_opens_with_its_own_levels_and_dequantisation():
    path = shared("openlime-hsh-sample")
    face = read_face(path)
    assert face.basis.name == "hsh3" and (face.width, face.height) == (1024, 1024)
    assert [(l.number, l.width) for l in face.levels] == [(0, 256), (1, 512), (2, 1024)]
    assert face.overlap == 0 and face.format == "jpg"
    # OpenLIME decodes (byte/255 - bias) * scale, per coefficient and channel.
    info = json.load(open(os.path.join(path, "info.json")))
    tile = read_tile(os.path.join(path, "plane_1_files", "0", "0_0.jpg")).astype(np.float64) / 255
    s = np.array(info["materials"][0]["scale"][3:6])
    b = np.array(info["materials"][0]["bias"][3:6])
    layer = face.layers["relight"]
    ours = tile * layer.scale[3:6] + layer.bias[3:6]
    np.testing.assert_allclose(ours, (tile - b) * s, atol=1e-9)


def test_openlime_face_renders_a_lit_coin():
    face = read_face(shared("openlime-hsh-sample"))
    top = render(face, (0, 0, 1), number=0)
    assert top.shape == (256, 256, 4) and (top[..., 3] == 255).all()
    coin = top[96:160, 96:160, :3].mean()
    assert coin > 100  # a gold coin lit from the front
    left = render(face, (-0.8, 0, 0.6), number=0)[..., :3].astype(float)
    right = render(face, (0.8, 0, 0.6), number=0)[..., :3].astype(float)
    assert np.abs(left - right).mean() > 8  # the light moves the shading


def test_info_and_render_commands_on_the_openlime_face(tmp_path):
    path = shared("openlime-hsh-sample")
    info = relume("info", path)
    assert info.returncode == 0 and "1024 x 1024" in info.stdout and "hsh3" in info.stdout
    result = relume("render", path, "--light", "0.3", "0.3", "0.9", "-o", tmp_path / "x.png", "--level", "1")
    assert result.returncode == 0, result.stderr
    assert_refused = relume("render", path, "--light", "0", "0", "1", "-o", tmp_path / "y.png", "--level", "5")
    assert assert_refused.returncode == 2 and "no level 5" in assert_refused.stderr


@pytest.mark.parametrize("material", ["material1", "material4", "material8"])
@pytest.mark.parametrize("basis", ["hsh3", "hsh4", "ptm"])
def test_synthrti_built_face_is_within_0_3_db_of_the_float_fit(tmp_path, material, basis):
    root = shared("synthrti-single-object1", material)
    row = accuracy_row(os.path.join(root, "Dome"), os.path.join(root, "Test"), basis, "auto", str(tmp_path))
    assert row.fitted > 20
    assert row.fitted - row.built <= 0.3
    assert 0.5 < row.ssim <= 1


@pytest.mark.parametrize("bits, basis", [(8, "hsh3"), (16, "hsh3"), (8, "hsh4"), (8, "lptm")])
def test_synthetic_built_face_is_within_0_3_db_of_the_float_fit(tmp_path, bits, basis):
    from relume.synth.stack import SynthOptions, synth
    stack = tmp_path / "s"
    synth(str(stack), SynthOptions(size=192, lights=36, test_lights=8, bits=bits))
    row = accuracy_row(str(stack), str(stack / "Test"), basis, "auto", str(tmp_path))
    assert row.fitted - row.built <= 0.3


def test_neuralrti_icon_builds_and_leave_one_out_is_close(tmp_path):
    """Fit without one image, relight at its light, compare with the photograph."""
    from relume.bench.common import float_fit
    from relume.core.lights import write_lp
    from relume.face.render import relight
    from relume.fit.stack import open_stack
    src = shared("neuralrti-icon")
    full = open_stack(src)
    held = 17
    stack = tmp_path / "s"
    stack.mkdir()
    names = [os.path.basename(p) for p in full.paths]
    for n in names:
        os.symlink(os.path.join(src, n), stack / n)
    keep = [i for i in range(full.count) if i != held]
    write_lp(str(stack / "dirs.lp"), [names[i] for i in keep], full.lights[keep])
    planes = float_fit(open_stack(str(stack)), get_basis("hsh3"))
    truth = read_image(full.paths[held])[..., :3]
    score = psnr(np.clip(relight(planes, get_basis("hsh3"), full.lights[held]), 0, 1), truth)
    assert score > 25
    assert relume("build", stack, "--out", tmp_path / "face").returncode == 0


def test_a_mode_the_openlime_face_has_no_layer_for_is_refused_in_one_line(tmp_path):
    face = shared("openlime-hsh-sample")
    out = tmp_path / "x.png"
    result = relume("render", face, "--light", 0, 0, 1, "-o", out, "--mode", "albedo")
    assert_refused(result, face, "no albedo layer", "--mode albedo")
    assert not out.exists()


def clipped_and_contrast(png, where=None):
    """(share of pixels with a channel at 255, variance of the luminance's
    Laplacian over its mean squared) over the pixels ``where`` (all by
    default); with ``where``, black pixels count as clipped too."""
    import cv2

    rgb = read_image(str(png))[..., :3]
    grey = cv2.cvtColor(rgb.astype(np.float32), cv2.COLOR_RGB2GRAY)
    laplacian = cv2.Laplacian(grey, cv2.CV_32F)
    if where is None:
        return (rgb >= 1).any(axis=-1).mean(), laplacian.var() / grey.mean() ** 2
    clipped = (rgb >= 1).any(axis=-1) | (rgb <= 0).all(axis=-1)
    return clipped[where].mean(), laplacian[where].var() / grey[where].mean() ** 2


def the_coin(face, tmp_path):
    """The OpenLIME sample's gold coin at level 1: bright when lit from above (the cloth is dark blue)."""
    import cv2

    out = tmp_path / "above.png"
    assert relume_here("render", face, "--light", 0, 0, 1, "-o", out, "--level", 1).returncode == 0
    grey = cv2.cvtColor(read_image(str(out))[..., :3].astype(np.float32), cv2.COLOR_RGB2GRAY)
    return cv2.erode((grey > 0.25).astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)


@pytest.mark.parametrize("light", [(0.3, 0.2, 0.93), (-0.7, 0.5, 0.5)])
def test_specular_on_the_openlime_face_sharpens_the_relief_without_glare(tmp_path, light):
    """The face stores no normals: they are derived from its relight layer, as a build would."""
    face = shared("openlime-hsh-sample")
    shown = {}
    for mode in ("relight", "specular", "shading"):
        out = tmp_path / f"{mode}.png"
        result = relume_here("render", face, "--light", *light, "-o", out, "--mode", mode, "--level", 1)
        assert result.returncode == 0, result.stderr
        shown[mode] = clipped_and_contrast(out)
    (plain_clip, plain_contrast), (clip, contrast) = shown["relight"], shown["specular"]
    # measured at level 1: clipped 0.0 % against 0.1 % plain, contrast 1.7-2.7x
    assert clip < 0.05 and clip < plain_clip + 0.01
    assert contrast > 1.3 * plain_contrast
    # RTIViewer's own ks (0.7) whitens the coin: the lobe is that strong on bright gold
    out = tmp_path / "glare.png"
    assert relume_here("render", face, "--light", *light, "-o", out, "--mode", "specular", "--param", "ks=0.7",
                  "--level", 1).returncode == 0
    assert clipped_and_contrast(out)[0] > plain_clip + 0.05


ENHANCEMENTS = ["diffuse-gain", "unsharp-image", "unsharp-luminance", "unsharp-coefficients", "unsharp-normals", "detail"]


# measured at defaults on the coin, against relight: contrast 1.6-2.3x (diffuse-gain), 1.8x (image,
# luminance, coefficients), 2.0-2.5x (normals), 1.7-2.2x (detail); clipping up 0.0-0.6 %
@pytest.mark.parametrize("light", [(0.3, 0.2, 0.93), (-0.7, 0.5, 0.5), (0.0, -0.87, 0.5)])
def test_each_enhancement_raises_the_relief_on_the_openlime_coin_and_clips_little_more(tmp_path, light):
    face = shared("openlime-hsh-sample")
    coin = the_coin(face, tmp_path)
    shown = {}
    for name in ["relight", *ENHANCEMENTS]:
        out = tmp_path / f"{name}.png"
        result = relume_here("render", face, "--light", *light, "-o", out, "--mode", name, "--level", 1)
        assert result.returncode == 0, result.stderr
        shown[name] = clipped_and_contrast(out, coin)
    plain_clip, plain_contrast = shown["relight"]
    for mode in ENHANCEMENTS:
        clip, contrast = shown[mode]
        assert contrast > 1.4 * plain_contrast, (mode, contrast / plain_contrast)
        assert clip < plain_clip + 0.01, (mode, clip, plain_clip)


def test_a_wrong_mode_parameter_is_refused_in_one_line(tmp_path):
    face = shared("openlime-hsh-sample")
    for params, words in ((["ks=0.2", "shine=3"], ["no parameter shine", "kd, ks, exponent"]),
                          (["ks"], ["KEY=VALUE", "'ks'"]), (["ks=bright"], ["ks must be a number", "'bright'"]),
                          (["ks=nan"], ["ks must be a number from 0 to 10"]),
                          (["exponent=0"], ["exponent must be a number from 1 to 1000"])):
        out = tmp_path / "x.png"
        args = [a for p in params for a in ("--param", p)]
        assert_refused(relume("render", face, "--light", 0, 0, 1, "-o", out, "--mode", "specular", *args), *words)
        assert not out.exists()


def test_the_openlime_ptm_sample_relights_as_openlime_evaluates_it(tmp_path):
    """OpenLIME's PTM rule, written out here from its viewer: colour = sum_j base_j * (texel_j - bias) * scale,
    base = [1, lu, lv, lu^2, lu lv, lv^2] over the plane images in file order."""
    import cv2

    path = shared("openlime-ptm-sample")
    with open(os.path.join(path, "info.json")) as f:
        material = json.load(f)["materials"][0]
    light = np.array([0.3, 0.4, np.sqrt(1 - 0.25)])
    out = tmp_path / "relit.png"
    assert relume("render", path, "--light", *light, "-o", out).returncode == 0
    lu, lv = light[:2]
    base = [1, lu, lv, lu * lu, lu * lv, lv * lv]
    scale, bias = np.array(material["scale"]), np.array(material["bias"])
    expected = 0
    for j, weight in enumerate(base):
        texel = cv2.imread(os.path.join(path, f"plane_{j}.jpg"))[..., ::-1].astype(np.float64) / 255
        expected = expected + weight * (texel - bias[3 * j : 3 * j + 3]) * scale[3 * j : 3 * j + 3]
    relit = cv2.imread(str(out))[..., ::-1].astype(np.float64) / 255
    assert psnr(relit, np.clip(expected, 0, 1)) > 45


def test_the_openlime_ptm_sample_builds_into_a_face_that_relights_the_same(tmp_path):
    path = shared("openlime-ptm-sample")
    assert relume("build", path, "--out", tmp_path / "ptm.face").returncode == 0
    light = (-0.4, 0.2, 0.89)
    for source, name in ((path, "file.png"), (tmp_path / "ptm.face", "face.png")):
        assert relume("render", source, "--light", *light, "-o", tmp_path / name).returncode == 0
    from relume.core.imageio import read_image
    a, b = read_image(str(tmp_path / "file.png"))[..., :3], read_image(str(tmp_path / "face.png"))[..., :3]
    assert psnr(a, b) > 40
