"""Numerical stress, as a user meets it: `relume build` on stacks with extreme
pixels and ill-conditioned light sets never writes NaN or Inf, warns once with
what it did, records it in the manifest, and relights within bounds."""

import json
import os

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from relume.core.bases import get_basis
from relume.core.lights import write_lp
from relume.face.manifest import read_face
from relume.face.render import read_level, relight, render_float
from relume.core.lights import light_directions
from relume.synth.stack import write_frame

from conftest import assert_refused, relume

SIZE = 32


def write_stack(folder, images, lights, ext="png", bits=8):
    """A stack of (N, H, W, 3) float images (0-1, or any float for .exr)."""
    os.makedirs(folder, exist_ok=True)
    names = [f"image {i:03d}.{ext}" for i in range(len(images))]
    for name, image in zip(names, images):
        write_frame(os.path.join(folder, name), image, bits)
    write_lp(os.path.join(folder, "stack.lp"), names, lights)
    return folder


def lambertian(lights, albedo=0.6):
    """Images of a tilted-plane-and-dome surface under ``lights``: (N, SIZE, SIZE, 3)."""
    yy, xx = np.mgrid[0:SIZE, 0:SIZE] / SIZE - 0.5
    n = np.stack([xx, -yy, np.full_like(xx, 0.8)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    shade = np.clip(np.einsum("hwc,nc->nhw", n, lights), 0, None)
    return np.repeat((albedo * shade)[..., None], 3, axis=-1)


def built_values(face_dir):
    """Dequantised relight planes of the full level, and the face."""
    face = read_face(str(face_dir))
    data, _ = read_level(face, "relight")
    layer = face.layers["relight"]
    return data / 255.0 * layer.scale + layer.bias, face


def assert_sane(face_dir, peak=1.0):
    values, face = built_values(face_dir)
    assert np.isfinite(values).all()
    for light in light_directions(9, "dome", min_elevation=5):
        rgb, _ = render_float(face, light)
        assert np.isfinite(rgb).all() and np.abs(rgb).max() < 50 * peak
    return face


def build(stack, out, *args):
    result = relume("build", stack, "--out", out, "--format", "png", "--tile-size", 16, *args)
    assert result.returncode == 0, result.stderr
    return result


def test_saturated_pixels_stay_finite_and_bounded(tmp_path):
    lights = light_directions(25, "dome")
    images = np.clip(lambertian(lights) * 3.0, 0, 1)  # most of the frame clips at 255
    build(write_stack(tmp_path / "s", images, lights), tmp_path / "s.face")
    assert_sane(tmp_path / "s.face")


def test_a_black_stack_builds_a_black_face(tmp_path):
    lights = light_directions(16, "dome")
    build(write_stack(tmp_path / "b", np.zeros((16, SIZE, SIZE, 3)), lights), tmp_path / "b.face")
    face = assert_sane(tmp_path / "b.face")
    assert np.abs(render_float(face, (0.3, 0.2, 0.93))[0]).max() < 1e-6


def hdr_stack(folder, lights, nan_images=slice(None)):
    """An EXR stack of large values with NaN, +Inf and -Inf pixels in some images."""
    images = lambertian(lights) * 1e5
    images[nan_images, 3, 4] = np.nan
    images[nan_images, 5, 6] = np.inf
    images[::3, 7, 8] = -np.inf
    return write_stack(folder, images.astype(np.float32), lights, ext="exr")


def test_non_finite_pixels_stop_the_build_naming_the_image_and_count(tmp_path):
    lights = light_directions(25, "dome")
    stack = hdr_stack(tmp_path / "h", lights)
    result = relume("build", stack, "--out", tmp_path / "h.face", "--format", "png", "--tile-size", 16)
    assert_refused(result, "image 000.exr: 3 pixels are not finite (NaN or infinite)", "--non-finite zero")
    assert not (tmp_path / "h.face").exists()


def test_an_all_nan_image_is_refused(tmp_path):
    lights = light_directions(9, "dome")
    images = lambertian(lights).astype(np.float32)
    images[4] = np.nan
    stack = write_stack(tmp_path / "n", images, lights, ext="exr")
    result = relume("build", stack, "--out", tmp_path / "n.face")
    assert_refused(result, f"image 004.exr: {SIZE * SIZE:,} pixels are not finite")


def test_non_finite_pixels_set_to_zero_when_asked_are_reported(tmp_path):
    lights = light_directions(25, "dome")
    stack = hdr_stack(tmp_path / "h", lights, nan_images=slice(0, 2))
    result = build(stack, tmp_path / "h.face", "--non-finite", "zero")
    warnings = [l for l in result.stderr.splitlines() if "not finite" in l]
    assert len(warnings) == 10, result.stderr  # images 0 and 1 (NaN, Inf, -Inf) and 3, 6, ... 24 (-Inf)
    assert any("image 000.exr: 3 pixels are" in l and "set to 0" in l for l in warnings)
    assert any("image 003.exr: 1 pixel is not finite" in l for l in warnings)
    face = assert_sane(tmp_path / "h.face", peak=1e5)
    # The large values survive quantisation (8-bit steps of the plane's range), not clipped at 1.
    rgb, _ = render_float(face, (0, 0, 1))
    assert rgb[SIZE // 2, SIZE // 2].mean() > 1e4


@pytest.mark.parametrize("lights, why", [
    (light_directions(20, "ring", elevation=40), "condition number"),  # one elevation
    (np.array([[0.2 + 0.05 * i, 0.3 + 0.04 * (i % 4), 0.9] for i in range(12)]), "condition number"),  # one quadrant
    (np.array([[np.cos(a), np.sin(a), 0.02] for a in np.linspace(0, 6, 16)]), "condition number"),  # the horizon
    (light_directions(6, "dome"), "6 lights for 9 terms"),
])
def test_ill_conditioned_light_sets_warn_once_and_are_recorded(tmp_path, lights, why):
    lights = lights / np.linalg.norm(lights, axis=1, keepdims=True)
    result = build(write_stack(tmp_path / "c", lambertian(lights), lights), tmp_path / "c.face", "--basis", "hsh3")
    warnings = [l for l in result.stderr.splitlines() if "ill-conditioned" in l]
    assert len(warnings) == 1 and why in warnings[0] and "Tikhonov" in warnings[0]
    with open(tmp_path / "c.face" / "info.json") as f:
        fit = json.load(f)["relume"]["fit"]
    assert fit["regularisation"] > 0 and len(fit["warnings"]) == 1 and warnings[0].endswith(fit["warnings"][0])
    assert_sane(tmp_path / "c.face")


@settings(max_examples=6, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from(["hsh2", "hsh3", "ptm"]))
def test_building_images_rendered_from_a_basis_recovers_its_coefficients(tmp_path_factory, seed, name):
    """To the precision of the 8-bit planes (half a step each) plus the 16-bit images."""
    basis = get_basis(name)
    rng = np.random.default_rng(seed)
    lights = light_directions(40, "dome")
    planes = rng.normal(0, 0.02, (SIZE, SIZE, 3 * basis.images))
    planes[..., :3] += 0.5 / basis.weights([[0, 0, 1]])[0, basis.storage[0]]  # a mid-grey constant term
    images = np.stack([relight(planes.astype(np.float32), basis, l) for l in lights])
    assert 0 <= images.min() and images.max() <= 1  # unclipped: the images are exactly of the basis
    folder = tmp_path_factory.mktemp("prop")
    build(write_stack(folder / "p", images, lights, bits=16), folder / "p.face", "--basis", name, "--mask", "none")
    values, face = built_values(folder / "p.face")
    step = face.layers["relight"].scale / 255
    # Half a step of each 8-bit plane, plus the 16-bit rounding of the images amplified by the solve.
    assert (np.abs(values - planes) <= step * 0.5 + 2e-4).mean() > 0.999
