"""``relume prepare`` on the usual dome setup (black glass spheres on black
velvet, ``relume synth --spheres N --sphere-style black``) against its
ground truth: found without help, lights within a degree, the Fresnel rim's
bias gone; and the sphere-size warning."""

import json
import math
import os

import cv2
import numpy as np
import pytest

from conftest import assert_refused, relume
from relume.capture.prepare import prepare
from relume.capture.spheretrack import limb_radius, steadied
from relume.synth.stack import SynthOptions, synth
from relume.synth.capture import CaptureOptions, capture_errors, synth_capture

SIZE, RADIUS = 441, 41.5  # a 639 px wide frame, the sphere 83 px across: the sessions


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    """Dark sessions by kind: a steady dome, and a hand-held lamp (shake, brightness varying)."""
    root = tmp_path_factory.mktemp("dark")
    made = {}

    def get(kind):
        if kind not in made:
            hand = kind == "hand-held"
            folder = root / kind
            synth_capture(str(folder), CaptureOptions(
                size=SIZE, lights=14, light_set="free" if hand else "dome", sphere_style="black",
                sphere_radius=RADIUS, white_target=False, shake=1.5 if hand else 0.0,
                intensity_jitter=0.1 if hand else 0.0, seed=5))
            made[kind] = folder
        return made[kind]

    return get


def light_errors(records, folder):
    return capture_errors(str(folder), [r.light for r in records], [r.warp for r in records])[0]


@pytest.mark.parametrize("kind", ["dome", "hand-held"])
def test_a_dark_session_is_prepared_without_help(sessions, tmp_path, kind):
    folder = sessions(kind)
    records, summary = prepare(str(folder), str(tmp_path / "stack"))
    errors = light_errors(records, folder)
    assert all(r.kept for r in records), summary
    assert errors.mean() < 1.0 and errors.max() < 2.0, errors
    truth = json.loads((folder / "truth" / "capture.json").read_text())["spheres"][0]
    report = json.loads((tmp_path / "stack" / "prepare.json").read_text())
    (cx, cy, r), = report["spheres"]  # in the first photograph, which is never shaken
    assert math.hypot(cx - truth[0], cy - truth[1]) < 0.3 and abs(r - RADIUS) < 0.2, (report["spheres"], truth)
    assert report["sphere_outlines"] == ["fresnel rim"]


def test_the_true_radius_not_the_rims_midpoint(sessions, tmp_path):
    """A black ball's rim fades into the backdrop (Fresnel): its radius comes
    out within a few hundredths of a pixel, where the outline's midpoint
    lies about 1 % inside; a chrome ball's outline is a step."""
    records, _ = prepare(str(sessions("dome")), str(tmp_path / "stack"))
    assert abs(records[0].spheres[0][2] - RADIUS) < 0.1
    radii = np.arange(0.6 * RADIUS, 1.4 * RADIUS, 0.25)
    u = np.arange(-20, 20, 0.01)
    c = np.sqrt(np.clip(1 - ((RADIUS + np.minimum(u, 0)) / RADIUS) ** 2, 0, 1))
    rim = np.where(u >= 0, 1.0, 0.04 + 0.96 * (1 - c) ** 5)
    blur = np.exp(-0.5 * (np.arange(-3, 3, 0.01) / 0.7) ** 2)
    profile = np.interp(radii - RADIUS, u, np.convolve(rim, blur / blur.sum(), mode="same"))
    midpoint = radii[np.flatnonzero(profile > (profile[radii < 0.9 * RADIUS].mean() + 1) / 2)[0]]
    assert RADIUS - midpoint > 0.005 * RADIUS
    radius, outline = limb_radius(profile, radii, midpoint)
    assert outline == "fresnel rim" and abs(radius - RADIUS) < 0.05
    step = np.interp(radii - RADIUS, u, np.convolve((u >= 0).astype(float), blur / blur.sum(), mode="same"))
    radius, outline = limb_radius(step, radii, RADIUS - 0.3)
    assert outline == "step" and abs(radius - RADIUS) < 0.05


def test_a_steady_camera_gets_one_place_and_a_jolt_is_kept():
    rng = np.random.default_rng(3)
    centres = 100 + rng.normal(0, 0.05, (30, 2))
    centres[7] += (2.0, -1.0)  # the camera knocked once
    steady, shake = steadied(centres, np.full(30, 0.05))
    assert shake < 0.05
    others = np.delete(steady, 7, axis=0)
    assert np.abs(others - np.median(centres, axis=0)).max() < 0.02
    np.testing.assert_allclose(steady[7], centres[7])
    shaken = 100 + rng.normal(0, 1.5, (30, 2))
    moved, shake = steadied(shaken, np.full(30, 0.05))
    assert shake > 1 and np.abs(moved - shaken).max() < 0.01


def test_a_sphere_smaller_than_recommended_warns_in_one_line(sessions, tmp_path):
    result = relume("prepare", sessions("dome"), "--out", tmp_path / "stack")
    assert result.returncode == 0, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "warning" in lines[0] and "83 px across" in lines[0] and "200 px" in lines[0], lines
    assert "14 of 14 photographs" in result.stdout


def test_a_sphere_of_the_recommended_size_warns_nothing(tmp_path):
    """200 px across and more: no warning; a frame larger than the working
    scale, the sphere followed at full resolution (one sphere: the shift,
    not the turn)."""
    folder = tmp_path / "large"
    synth_capture(str(folder), CaptureOptions(size=780, lights=5, sphere_style="black", sphere_radius=105,
                                              white_target=False, shake=1.0, seed=2))
    result = relume("prepare", folder, "--out", tmp_path / "stack")
    assert result.returncode == 0 and result.stderr == "", result.stderr
    report = json.loads((tmp_path / "stack" / "prepare.json").read_text())
    photos = report["photographs"]
    lights, warps = [np.array(p["light"]) for p in photos], [np.array(p["warp"]) for p in photos]
    angles = capture_errors(str(folder), lights, warps)[0]
    assert angles.mean() < 0.5, angles


def test_photographs_without_a_sphere_are_refused_in_one_line(tmp_path):
    """A coin with its glints and no sphere: nothing is taken for one."""
    synth(str(tmp_path / "coin"), SynthOptions(size=128, lights=8, test_lights=1))
    os.remove(tmp_path / "coin" / "stack.lp")
    before = sorted(os.listdir(tmp_path))
    assert_refused(relume("prepare", tmp_path / "coin", "--out", tmp_path / "stack"), "found no mirror sphere",
                   "--sphere X Y R", tmp_path=tmp_path, before=before)


def test_synth_renders_the_dome_setup(tmp_path):
    result = relume("synth", tmp_path / "photos", "--spheres", "1", "--sphere-style", "black", "--size", "200",
                    "--sphere-radius", "20", "--lights", "2", "--no-white-target")
    assert result.returncode == 0 and "black mirror sphere" in result.stdout, result.stderr
    truth = json.loads((tmp_path / "photos" / "truth" / "capture.json").read_text())
    (cx, cy, r), = truth["spheres"]
    assert truth["sphere_style"] == "black" and r == 20
    image = cv2.imread(str(tmp_path / "photos" / f"photo001.{CaptureOptions.format}"), cv2.IMREAD_GRAYSCALE)
    image = image.astype(float)
    yy, xx = np.mgrid[: image.shape[0], : image.shape[1]]
    distance = np.hypot(xx - cx, yy - cy)
    body, backdrop = image[distance < 0.6 * r], image[(distance > 1.2 * r) & (distance < 1.6 * r)]
    assert np.median(body) < 0.5 * np.median(backdrop)  # a faint dark disc on the velvet
    assert (body >= 250).sum() <= 0.02 * body.size and body.max() >= 250  # one small saturated highlight
    refused = relume("synth", tmp_path / "big", "--spheres", "1", "--size", "200", "--sphere-radius", "40")
    assert_refused(refused, "--sphere-radius", "28 px")


def test_a_given_circle_is_refined_like_a_found_one(sessions, tmp_path):
    """A circle given by hand, a pixel or two off, ends where the found one does."""
    folder = sessions("hand-held")
    truth = json.loads((folder / "truth" / "capture.json").read_text())["spheres"][0]
    rough = (truth[0] + 1.5, truth[1] - 1.0, truth[2] + 2.0)
    from relume.capture.prepare import PrepareOptions

    records, _ = prepare(str(folder), str(tmp_path / "stack"), PrepareOptions(spheres=(rough,)))
    errors = light_errors(records, folder)
    assert errors.mean() < 1.0, errors
    assert math.isclose(records[0].spheres[0][2], RADIUS, abs_tol=0.2)
