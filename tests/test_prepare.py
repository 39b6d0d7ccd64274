"""``relume prepare`` against the ground truth of ``relume synth --spheres``:
lights from mirror spheres, alignment, intensity, and every refusal."""

import json
import math
import os
import shutil

import cv2
import numpy as np
import pytest

from conftest import assert_refused, relume
from relume.core.lights import read_lp
from relume.capture.prepare import PrepareOptions, prepare
from relume.capture.spheres import light_from_highlight
from relume.synth.capture import CaptureOptions, capture_errors, layout, synth_capture

SIZE = 192


@pytest.fixture(scope="module")
def captures(tmp_path_factory):
    """Capture sessions by (light set, shake px, spheres)."""
    root = tmp_path_factory.mktemp("captures")
    made = {}

    def get(light_set="dome", shake=0.0, spheres=1, jitter=0.0):
        key = (light_set, shake, spheres, jitter)
        if key not in made:
            folder = root / "-".join(map(str, key))
            synth_capture(str(folder), CaptureOptions(size=SIZE, lights=20, light_set=light_set, spheres=spheres,
                                                      shake=shake, intensity_jitter=jitter, seed=7))
            made[key] = folder
        return made[key]

    return get


def prepared(capture, tmp_path, **options):
    out = tmp_path / "stack"
    records, _ = prepare(str(capture), str(out), PrepareOptions(**options))
    truth = json.loads((capture / "truth" / "capture.json").read_text())
    return out, records, truth


def light_errors(records, capture):
    return capture_errors(str(capture), [r.light for r in records], [r.warp for r in records])[0]


def alignment_errors(records, capture):
    return capture_errors(str(capture), [r.light for r in records], [r.warp for r in records])[1]


@pytest.mark.parametrize("light_set", ["dome", "free"])
def test_lights_from_a_steady_sphere(captures, tmp_path, light_set):
    capture = captures(light_set)
    out, records, _ = prepared(capture, tmp_path)
    errors = light_errors(records, capture)
    assert errors.mean() < 1.0 and errors.max() < 2.0, errors
    stack = read_lp(str(out / "stack.lp"))
    assert list(stack.names) == [r.name.replace(".jpg", ".tif") for r in records]
    np.testing.assert_allclose(stack.directions, [r.light for r in records], atol=1e-5)


def test_two_spheres_align_a_shaken_camera_and_agree(captures, tmp_path):
    capture = captures("free", 1.5, 2)
    _, records, _ = prepared(capture, tmp_path)
    assert alignment_errors(records, capture).max() < 0.5
    assert light_errors(records, capture).mean() < 1.2
    assert max(r.disagreement for r in records) < 1.5


def test_one_sphere_recovers_the_shift(captures, tmp_path):
    """One sphere sees the shift but not the turn (0.15 deg here)."""
    _, records, truth = prepared(captures("dome", 1.5, 1), tmp_path)
    shifts = np.array(truth["shake"]["dx dy degrees"])[:, :2]
    estimated = np.array([r.warp[:, 2] for r in records])
    moved = np.hypot(*shifts.T).mean()
    assert np.hypot(*(estimated - shifts).T).mean() < 0.35 * moved


def test_ecc_alignment_also_registers(captures, tmp_path):
    capture = captures("dome", 1.5, 1)
    _, records, _ = prepared(capture, tmp_path, align="ecc")
    steady = capture_errors(str(capture), [r.light for r in records], [np.eye(2, 3)] * len(records))[1]
    assert alignment_errors(records, capture).mean() < steady.mean()


def test_white_target_evens_out_the_lamps(captures, tmp_path):
    capture = captures("dome", 0.0, 1, 0.1)
    (x, y, w, h) = layout(SIZE, 1)[2]
    _, records, truth = prepared(capture, tmp_path, white=(x + 4, y + 4, w - 8, h - 8))
    seen = np.array(truth["intensity"]) * [r.gain for r in records]
    assert np.std(seen) / np.mean(seen) < 0.35 * np.std(truth["intensity"])


def test_perspective_reflects_the_ray_toward_the_camera():
    """A highlight at the centre of a sphere: the light is the view ray
    mirrored about the axis, straight up when orthographic; seen from a
    camera down-left of the sphere (x right, y up), it comes from up-right."""
    circle = (300.0, 100.0, 40.0)
    np.testing.assert_allclose(light_from_highlight((300, 100), circle), [0, 0, 1], atol=1e-12)
    light = light_from_highlight((300, 100), circle, focal=1000.0, centre=(200.0, 150.0))
    np.testing.assert_allclose(light, np.array([100, 50, 1000]) / np.linalg.norm([100, 50, 1000]), atol=1e-12)
    edge = light_from_highlight((300 + 40 * math.sin(math.radians(30)), 100), circle)  # normal 30 deg off axis
    assert math.degrees(math.acos(edge[2])) == pytest.approx(60, abs=1e-9)


def test_prepare_as_a_user_then_build(captures, tmp_path):
    capture = captures()
    result = relume("prepare", capture, "--out", tmp_path / "stack", "--crop", 0, 0, SIZE, SIZE)
    assert result.returncode == 0, result.stderr
    assert "20 of 20 photographs" in result.stdout and "photo001.jpg" in result.stdout
    assert relume("build", tmp_path / "stack", "--out", tmp_path / "face").returncode == 0
    report = json.loads((tmp_path / "stack" / "prepare.json").read_text())
    assert report["crop"] == [0, 0, SIZE, SIZE] and report["spheres"]


def test_a_sphere_in_shadow_is_left_out_by_name(captures, tmp_path):
    capture = tmp_path / "photos"
    shutil.copytree(captures(), capture, ignore=shutil.ignore_patterns("truth"))
    cx, cy, r = layout(SIZE, 1)[1][0]
    image = cv2.imread(str(capture / "photo005.jpg"))
    cv2.circle(image, (int(cx), int(cy)), int(r + 2), (30, 30, 30), -1)
    cv2.imwrite(str(capture / "photo005.jpg"), image)
    result = relume("prepare", capture, "--out", tmp_path / "stack", "--sphere", cx, cy, r)
    assert result.returncode == 0, result.stderr
    assert "19 of 20" in result.stdout
    assert any("photo005.jpg" in line and "no highlight" in line for line in result.stdout.splitlines())
    assert "photo005.tif" not in (tmp_path / "stack" / "stack.lp").read_text()


def damage(capture, kind):
    if kind == "corrupt photo":
        (capture / "photo003.jpg").write_bytes(b"\xff\xd8\xff\xe0" + b"\0" * 50)
        return ["photo003.jpg", "cannot decode"]
    if kind == "sizes differ":
        cv2.imwrite(str(capture / "photo004.jpg"), np.zeros((50, 60, 3), np.uint8))
        return ["photo004.jpg", "60x50"]
    if kind == "raw among jpegs":
        (capture / "photo021.cr2").write_bytes(b"II*\0" + b"\0" * 64)
        return ["photo001.jpg", "is not camera RAW, unlike photo021.cr2"]
    if kind == "no photographs":
        for name in os.listdir(capture):
            os.remove(capture / name)
        return ["holds no photographs"]
    if kind == "too few highlights":
        for name in sorted(os.listdir(capture))[2:]:
            os.remove(capture / name)
        return ["only 2 of 2", "nothing written"]
    raise AssertionError(kind)


@pytest.mark.parametrize("kind", ["corrupt photo", "sizes differ", "raw among jpegs", "no photographs",
                                  "too few highlights"])
def test_bad_photographs_are_refused_in_one_line(captures, tmp_path, kind):
    capture = tmp_path / "photos"
    shutil.copytree(captures(), capture, ignore=shutil.ignore_patterns("truth"))
    words = damage(capture, kind)
    before = sorted(os.listdir(tmp_path))
    assert_refused(relume("prepare", capture, "--out", tmp_path / "stack"), *words, tmp_path=tmp_path, before=before)


@pytest.mark.parametrize("args, words", [
    (["--sphere", "5", "5", "40"], ["sphere 5,5 radius 40", "does not lie inside"]),
    (["--white", "250", "0", "100", "10"], ["--white 250 0 100 10", "does not lie inside"]),
    (["--normalise", "white"], ["needs the white target"]),
])
def test_bad_options_are_refused_in_one_line(captures, tmp_path, args, words):
    before = sorted(os.listdir(tmp_path))
    assert_refused(relume("prepare", captures(), "--out", tmp_path / "stack", *args), *words, tmp_path=tmp_path,
                   before=before)


def test_prepare_refuses_to_replace_a_folder_that_is_not_a_stack(captures, tmp_path):
    (tmp_path / "stack").mkdir()
    (tmp_path / "stack" / "notes.txt").write_text("mine")
    assert_refused(relume("prepare", captures(), "--out", tmp_path / "stack"), "not a prepared stack")
    assert (tmp_path / "stack" / "notes.txt").read_text() == "mine"


def test_synth_with_spheres_takes_its_defaults_from_the_capture_options(tmp_path):
    assert relume("synth", tmp_path / "photos", "--spheres", "1", "--lights", "1").returncode == 0
    image = cv2.imread(str(tmp_path / "photos" / f"photo001.{CaptureOptions.format}"))
    width, height = layout(CaptureOptions.size, 1)[0]
    assert image.shape[:2] == (height, width)


def test_synth_writes_a_capture_session_with_its_truth(tmp_path):
    result = relume("synth", tmp_path / "photos", "--spheres", "2", "--size", "96", "--lights", "4", "--shake", "1")
    assert result.returncode == 0, result.stderr
    names = sorted(os.listdir(tmp_path / "photos"))
    ext = CaptureOptions.format  # the command line's default is the options' own
    assert names == [f"photo00{k}.{ext}" for k in range(1, 5)] + ["truth"]
    truth = json.loads((tmp_path / "photos" / "truth" / "capture.json").read_text())
    assert len(truth["spheres"]) == 2 and truth["shake"]["dx dy degrees"][0] == [0.0, 0.0, 0.0]
    assert any(any(s) for s in truth["shake"]["dx dy degrees"][1:])
    assert truth["white_target"] is not None
    plain = relume("synth", tmp_path / "plain", "--spheres", "1", "--size", "96", "--lights", "2", "--no-white-target")
    assert plain.returncode == 0, plain.stderr
    assert json.loads((tmp_path / "plain" / "truth" / "capture.json").read_text())["white_target"] is None


def test_the_sphere_diffuse_shading_evens_out_the_lamps(captures, tmp_path):
    capture = captures("dome", 0.0, 1, 0.1)
    _, records, truth = prepared(capture, tmp_path, normalise="sphere")
    seen = np.array(truth["intensity"]) * [r.gain for r in records]
    assert np.std(seen) / np.mean(seen) < 0.2 * np.std(truth["intensity"])


def copy_photos(captures, tmp_path):
    folder = tmp_path / "photos"
    shutil.copytree(captures(), folder, ignore=shutil.ignore_patterns("truth"))
    return folder


def test_a_grey_patch_white_balances_a_colour_cast(captures, tmp_path):
    from relume.core.encoding import from_linear, to_linear
    from relume.core.imageio import read_image

    folder = copy_photos(captures, tmp_path)
    for path in folder.iterdir():  # a warm cast, as under tungsten light
        linear = to_linear(read_image(str(path)), "srgb") * np.float32([1.2, 1.0, 0.7])
        cv2.imwrite(str(path), np.rint(np.clip(from_linear(linear, "srgb"), 0, 1) * 255).astype(np.uint8)[..., ::-1])
    x, y, w, h = layout(SIZE, 1)[2]
    patch = (x + 4, y + 4, w - 8, h - 8)
    for grey, out in ((None, "cast"), (patch, "balanced")):
        records, _ = prepare(str(folder), str(tmp_path / out), PrepareOptions(grey=grey))
    colour = {}
    for out in ("cast", "balanced"):
        image = to_linear(read_image(str(tmp_path / out / "photo001.tif")), "srgb")
        colour[out] = image[patch[1] : patch[1] + patch[3], patch[0] : patch[0] + patch[2]].reshape(-1, 3).mean(axis=0)
    assert colour["cast"][0] / colour["cast"][2] > 1.5
    np.testing.assert_allclose(colour["balanced"] / colour["balanced"].mean(), 1, atol=0.02)


def test_the_focal_length_in_the_metadata_makes_the_view_perspective(captures, tmp_path):
    import OpenImageIO as oiio

    folder = copy_photos(captures, tmp_path)
    first = oiio.ImageBuf(str(folder / "photo001.jpg"))
    first.specmod().attribute("Exif:FocalLengthIn35mmFilm", 50)
    first.write(str(folder / "photo001.jpg"))
    prepare(str(folder), str(tmp_path / "stack"))
    report = json.loads((tmp_path / "stack" / "prepare.json").read_text())
    width = layout(SIZE, 1)[0][0]
    assert report["view"] == "perspective" and report["focal_px"] == pytest.approx(50 / 36 * width)
    prepare(str(folder), str(tmp_path / "ortho"), PrepareOptions(focal_px=0))
    assert json.loads((tmp_path / "ortho" / "prepare.json").read_text())["view"] == "orthographic"


def test_a_mask_is_cropped_with_the_stack(captures, tmp_path):
    (width, height), _, _ = layout(SIZE, 1)
    mask = np.zeros((height, width), np.uint8)
    cv2.circle(mask, (SIZE // 2, SIZE // 2), SIZE // 3, 255, -1)
    cv2.imwrite(str(tmp_path / "mask.png"), mask)
    result = relume("prepare", captures(), "--out", tmp_path / "stack", "--crop", 10, 0, SIZE - 10, SIZE,
                    "--mask", tmp_path / "mask.png")
    assert result.returncode == 0, result.stderr
    written = cv2.imread(str(tmp_path / "stack" / "mask.png"), cv2.IMREAD_GRAYSCALE)
    assert written.shape == (SIZE, SIZE - 10)
    np.testing.assert_array_equal(written > 0, mask[:, 10:SIZE] > 0)
    assert relume("build", tmp_path / "stack", "--mask", tmp_path / "stack" / "mask.png",
                  "--out", tmp_path / "face").returncode == 0


def test_a_frame_larger_than_the_working_scale_is_aligned_at_full_size(tmp_path):
    """Spheres are found and the camera registered on a reduced copy, then
    refined on the full photographs: no precision lost to the reduction."""
    folder = tmp_path / "large"
    synth_capture(str(folder), CaptureOptions(size=768, lights=6, spheres=2, shake=2.0, seed=3))
    records, summary = prepare(str(folder), str(tmp_path / "stack"))
    angles, moved = capture_errors(str(folder), [r.light for r in records], [r.warp for r in records])
    assert moved.max() < 0.35 and angles.mean() < 0.5, (moved, angles)
    assert "6 of 6" in summary
