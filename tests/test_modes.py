"""The modes' arithmetic in the numpy reference (the shaders are held to it by
test_shaders.py): what each mode promises, checked on built faces."""

import numpy as np
import pytest

from relume.core.bases import BASES, THETA_MAX, YCC_BASES
from relume.core.lights import light_directions
from relume.face.manifest import Layer, read_face
from relume.face.neighbourhood import blurred, detail_lights, half, unsharp
from relume.face.render import made_up_layer, read_level, relight, relit_luminance, render_float, shade
from relume.fit.solve import LUMA
from relume.make.build import Options, build

LIGHT = np.array([0.5, -0.3, 0.81]) / np.linalg.norm([0.5, -0.3, 0.81])


@pytest.fixture(scope="module", params=["hsh3", "rbf", "ptm"])
def face(request, small_stack, tmp_path_factory):
    out = tmp_path_factory.mktemp("modes") / f"{request.param}.face"
    build(str(small_stack), str(out), Options(basis=request.param, tile_size=32))
    return read_face(str(out))


@pytest.mark.parametrize("mode", ["unsharp-image", "unsharp-luminance", "unsharp-coefficients", "unsharp-normals", "detail"])
def test_no_amount_is_natural_light(face, mode):
    plain, covered = render_float(face, LIGHT)
    sharpened, _ = render_float(face, LIGHT, mode=mode, params={"amount": 0})
    assert np.abs(np.clip(sharpened, 0, 1) - np.clip(plain, 0, 1))[covered].max() < 1e-3


def test_a_gain_of_one_is_natural_light(face):
    plain, covered = render_float(face, LIGHT)
    gained, _ = render_float(face, LIGHT, mode="diffuse-gain", params={"gain": 1})
    assert np.abs(gained - plain)[covered].max() < 1e-5


def test_sharpening_the_relit_value_is_sharpening_each_plane(face):
    """What unsharp-coefficients draws is the face's planes sharpened one by one,
    then relit: the blur is linear and normalised, and so is relighting."""
    data, covered = read_level(face, "relight")
    layer = face.layers["relight"]
    planes = data.astype(np.float32) / 255 * layer.scale.astype(np.float32) + layer.bias.astype(np.float32)
    sharp = np.concatenate([unsharp(planes[..., k : k + 3], blurred(planes[..., k : k + 3], covered, 2.0), 1.0)
                            for k in range(0, planes.shape[-1], 3)], axis=-1)
    expected = relight(sharp, face.basis, LIGHT, face.theta_max)
    got, _ = render_float(face, LIGHT, mode="unsharp-coefficients", params={"radius": 2, "amount": 1})
    # float16 framebuffers in both; the planes' ranges make the relit value's rounding larger
    assert np.abs(got - expected)[covered].max() < 4e-3


def test_the_blur_counts_no_background():
    """A constant coin on black stays constant to its rim: coverage normalises the blur."""
    yy, xx = np.mgrid[:64, :64]
    coin = (yy - 32) ** 2 + (xx - 32) ** 2 < 24**2
    field = np.full((64, 64, 3), 0.6, np.float32) * coin[..., None]
    blur = blurred(field, coin, 3.0)
    assert np.abs(blur[coin] - half(np.float32(0.6))).max() < 1e-3
    assert np.abs(unsharp(field, blur, 2.0)[coin] - 0.6).max() < 5e-3


def test_sharper_normals_leave_a_flat_field_alone_and_deepen_a_groove(face):
    plain, covered = render_float(face, LIGHT)
    sharpened, _ = render_float(face, LIGHT, mode="unsharp-normals", params={"amount": 3})
    change = np.abs(sharpened - plain).mean(axis=-1)[covered]
    assert change.max() > 0.05  # the relief moved
    assert np.median(change) < 0.5 * change.mean()  # most of the coin did not: detail only


def test_the_static_detail_is_the_same_under_every_light_and_the_dynamic_one_follows(face):
    """follow 0: three fixed raking lights, so the detail added does not move with the light; follow 1: it does."""
    added = {}
    for follow in (0, 1):
        for k, light in enumerate([LIGHT, np.array([-0.6, 0.2, 0.77]) / np.linalg.norm([-0.6, 0.2, 0.77])]):
            plain, covered = render_float(face, light)
            enhanced, _ = render_float(face, light, mode="detail", params={"follow": follow})
            added[follow, k] = (enhanced - plain)[covered]
    assert np.abs(added[0, 0] - added[0, 1]).max() < 1e-5
    assert np.abs(added[1, 0] - added[1, 1]).mean() > 10 * np.abs(added[0, 0] - added[0, 1]).mean() + 1e-3
    assert np.abs(added[0, 0]).max() > 0.02  # it adds something


def test_the_dynamic_detail_lights_are_centred_on_the_light():
    lights = detail_lights(LIGHT, 1.0)
    assert np.allclose(lights[1], LIGHT)
    assert np.allclose(lights[0] @ LIGHT, lights[2] @ LIGHT) and lights[0] @ LIGHT < 0.99
    assert np.allclose(np.linalg.norm(detail_lights(LIGHT, 0.5), axis=1), 1)


@pytest.mark.parametrize("basis", [*BASES.values(), *YCC_BASES.values()], ids=lambda b: b.name)
def test_the_luminance_at_many_lights_at_once_is_the_shader_s_at_each(basis):
    scale, bias = made_up_layer(basis)
    layer = Layer("relight", [f"plane_{j}" for j in range(basis.images)], scale, bias, basis=basis)
    texels = np.random.default_rng(3).random((4, 5, 3 * basis.images), dtype=np.float32)
    lights = light_directions(30)
    one_by_one = np.stack([shade(texels, scale, bias, basis, light, THETA_MAX) @ LUMA for light in lights], axis=-1)
    np.testing.assert_allclose(relit_luminance(layer, texels, lights, THETA_MAX), one_by_one, rtol=1e-4, atol=1e-4)
