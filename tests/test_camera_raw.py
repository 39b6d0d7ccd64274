"""Camera RAW: DNGs synthesised with their tags (``synth.camera_raw``) developed, built and prepared
as a camera's photographs are; each step of the development shown by a case that a reader without it
gets wrong."""

from dataclasses import replace
import json
import os
import shutil

import cv2
import numpy as np
import pytest
import rawpy

from conftest import assert_refused, relume
from relume.bench.common import held_out, truth_mask
from relume.bench.metrics import held_out_psnr
from relume.capture.prepare import PrepareOptions, focal_length_px, prepare
from relume.core.camera_raw import Development, balance_from_grey, develop, is_raw, linear_pixels, raw_info
from relume.core.encoding import to_linear
from relume.core.errors import InputError
from relume.core.imageio import read_image
from relume.face.manifest import read_face
from relume.face.render import render_float
from relume.synth.camera_raw import CAMERA, PHOTOMETRIC_CFA, mosaic, write_dng
from relume.synth.capture import CaptureOptions, capture_errors, layout, synth_capture

FRAME = (48, 80)  # not square: a turn shows


def smooth_frame(height=FRAME[0], width=FRAME[1]):
    """(H, W, 3) linear sRGB: slow colour ramps and a grey square (x 28-52, y 12-36) that demosaic exactly."""
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    frame = np.stack([0.15 + 0.5 * xx / width, 0.2 + 0.4 * yy / height, 0.5 - 0.3 * xx / width], axis=-1)
    frame[12:36, 28:52] = 0.45
    return frame


def developed(path, **changes):
    """Linear sRGB of ``path`` as LibRaw gives it with Relume's settings, some changed (a reader without one)."""
    params = dict(gamma=(1, 1), no_auto_bright=True, adjust_maximum_thr=0.0, output_bps=16, use_camera_wb=True,
                  output_color=rawpy.ColorSpace.sRGB, demosaic_algorithm=rawpy.DemosaicAlgorithm.DHT)
    with rawpy.imread(str(path)) as raw:
        return raw.postprocess(**{**params, **changes}).astype(np.float32) / 65535


def inner(image):
    """The pixels a demosaic gets right: 4 px or more from the frame's and the square's edges."""
    keep = np.zeros(image.shape[:2], bool)
    keep[4:-4, 4:-4] = True
    keep[8:40, 24:56] = False  # 4 px either side of the square's edges (x 28-52, y 12-36)
    keep[16:32, 32:48] = True  # its inside
    return image[keep]


def test_black_level_subtracted_from_the_file(tmp_path):
    path, frame = tmp_path / "a.dng", smooth_frame()
    write_dng(path, frame, replace(CAMERA, black=512))
    assert np.abs(inner(linear_pixels(str(path))) - inner(frame)).max() < 0.004
    # the case is one a reader that kept the black level would get wrong
    assert np.abs(inner(developed(path, user_black=0)) - inner(frame)).mean() > 0.05


@pytest.mark.parametrize("orientation", range(1, 9))
def test_orientation_as_the_camera_recorded_it(tmp_path, orientation):
    path, frame = tmp_path / "a.dng", smooth_frame()
    write_dng(path, frame, orientation=orientation)
    info = raw_info(str(path))
    assert (info.width, info.height) == (FRAME[1], FRAME[0])
    assert np.abs(inner(linear_pixels(str(path))) - inner(frame)).max() < 0.004
    if orientation > 1:  # the sensor holds it turned or mirrored
        unturned = developed(path, user_flip=0)
        assert unturned.shape != frame.shape or np.abs(unturned - frame).mean() > 0.05


def test_white_balance_as_shot_and_the_camera_matrix(tmp_path):
    path, frame = tmp_path / "a.dng", smooth_frame()
    write_dng(path, frame)
    grey = linear_pixels(str(path))[14:34, 30:50].reshape(-1, 3).mean(axis=0)
    assert np.allclose(grey, 0.45, atol=0.002)
    assert np.abs(inner(linear_pixels(str(path))) - inner(frame)).max() < 0.004
    unbalanced = developed(path, use_camera_wb=False, user_wb=[1, 1, 1, 1])[14:34, 30:50].reshape(-1, 3).mean(axis=0)
    assert unbalanced[1] / unbalanced[0] > 1.3  # the sensor's own colours are green


def test_white_balance_from_a_grey_patch_in_the_cameras_colours(tmp_path):
    path, frame = tmp_path / "a.dng", smooth_frame()
    write_dng(path, frame, replace(CAMERA, as_shot=(0.4, 1.0, 1.0)))  # set for another lamp
    as_shot = linear_pixels(str(path))[14:34, 30:50].reshape(-1, 3).mean(axis=0)
    assert as_shot[0] / as_shot[1] > 1.3
    balance = balance_from_grey(str(path), (30, 14, 20, 20))
    balanced = linear_pixels(str(path), Development(white_balance=balance))
    assert np.allclose(balanced[14:34, 30:50].reshape(-1, 3).mean(axis=0), 0.45, atol=0.003)
    assert np.abs(inner(balanced) - inner(frame)).max() < 0.006  # the other colours too: balanced before the matrix


def test_focal_length_from_the_raw_files_exif(tmp_path):
    path = tmp_path / "a.dng"
    write_dng(path, smooth_frame(), orientation=6, focal_mm=50, focal_plane_px_per_mm=200)
    info = raw_info(str(path))
    assert info.metadata["Exif:FocalLength"] == 50
    assert focal_length_px(None, info.metadata, info.width, info.height) == pytest.approx(10000)
    # 36 mm is the long side, whichever way the camera was held
    assert focal_length_px(None, {"Exif:FocalLengthIn35mmFilm": 72}, 2000, 3000) == pytest.approx(6000)


def test_a_cfa_tiff_is_developed_never_read_grey(tmp_path):
    frame = smooth_frame()
    write_dng(tmp_path / "a.dng", frame)
    os.rename(tmp_path / "a.dng", tmp_path / "a.tif")
    assert is_raw(str(tmp_path / "a.tif"))
    assert np.abs(inner(linear_pixels(str(tmp_path / "a.tif"))) - inner(frame)).max() < 0.004


def test_developed_in_parallel_as_one_at_a_time(tmp_path):
    paths = []
    for k in range(4):
        paths.append(str(tmp_path / f"{k}.dng"))
        write_dng(paths[-1], smooth_frame() * (0.5 + k / 8))
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    size = (FRAME[1], FRAME[0])
    one = develop(paths, str(tmp_path / "one"), size, jobs=1)
    two = develop(paths, str(tmp_path / "two"), size, jobs=2)
    for a, b, k in zip(one, two, range(4)):
        assert np.array_equal(read_image(a, dtype=np.uint16), read_image(b, dtype=np.uint16))
    assert read_image(one[3]).mean() > read_image(one[0]).mean()  # in order


def relit_psnr(face, stack):
    lights, truth = held_out(os.path.join(stack, "Test"))
    opened = read_face(str(face))
    return held_out_psnr(lambda l: render_float(opened, l)[0], lights, truth, truth_mask(stack, opened))


@pytest.fixture(scope="module")
def twins(tmp_path_factory):
    """The same synthetic coin as 16-bit PNGs and as DNGs, each built (hsh3)."""
    root = tmp_path_factory.mktemp("twins")
    faces = {}
    for kind, args in (("png", ("--bits", "16")), ("dng", ("--format", "dng"))):
        stack = root / kind
        assert relume("synth", stack, "--size", "512", "--lights", "30", *args).returncode == 0
        result = relume("build", stack, "--out", root / f"{kind}.face", "--basis", "hsh3")
        assert result.returncode == 0, result.stderr
        faces[kind] = (root / f"{kind}.face", str(stack))
    return faces


def test_a_dng_stack_builds_within_half_a_db_of_its_png_twin(twins):
    png, dng = relit_psnr(*twins["png"]), relit_psnr(*twins["dng"])
    assert png > 28 and abs(dng - png) < 0.5, (dng, png)
    stack = json.loads((twins["dng"][0] / "info.json").read_text())["relume"]["stack"]
    assert stack["camera_raw"]["demosaic"] == "dht"


def test_the_demosaic_chosen_and_no_developed_photographs_left(twins, tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    result = relume("build", twins["dng"][1], "--out", tmp_path / "face", "--basis", "ptm", "--demosaic", "ppg")
    assert result.returncode == 0, result.stderr
    assert sorted(os.listdir(tmp_path)) == ["face"]
    stack = json.loads((tmp_path / "face" / "info.json").read_text())["relume"]["stack"]
    assert stack["camera_raw"]["demosaic"] == "ppg"


def test_info_says_how_a_raw_file_develops(twins):
    out = relume("info", os.path.join(twins["dng"][1], "image001.dng")).stdout
    assert "512 x 512 px as developed" in out and "black 256/256/256/256, white 4095" in out
    assert "white balance as shot 1.562 1 1.25" in out.replace("1.5625", "1.562")
    assert "demosaic dht" in out
    assert "source    camera RAW: demosaic dht" in relume("info", twins["dng"][0]).stdout


def broken_stack(twins, tmp_path, how):
    stack = tmp_path / "stack"
    stack.mkdir()
    source = twins["dng"][1]
    for name in os.listdir(source):
        if name.endswith((".dng", ".lp")):
            (stack / name).write_bytes(open(os.path.join(source, name), "rb").read())
    target = stack / "image007.dng"
    if how == "truncated":
        target.write_bytes(target.read_bytes()[:-200_000])
        return stack, ["image007.dng", "ends early"]
    if how == "not raw":
        target.write_bytes(b"II*\0" + b"\0" * 200)
        return stack, ["image007.dng", "cannot read as camera RAW"]
    if how == "cfa tiff without dng tags":
        import tifffile

        os.remove(target)
        tifffile.imwrite(stack / "image007.tif", mosaic(smooth_frame(512, 512)), photometric=PHOTOMETRIC_CFA)
        lp = (stack / "stack.lp").read_text().replace("image007.dng", "image007.tif")
        (stack / "stack.lp").write_text(lp)
        return stack, ["image007.tif", "no colour matrix"]
    if how == "mixed":
        (stack / "image007.png").write_bytes(open(os.path.join(twins["png"][1], "image007.png"), "rb").read())
        lp = (stack / "stack.lp").read_text().replace("image007.dng", "image007.png")
        (stack / "stack.lp").write_text(lp)
        return stack, ["image007.png", "is not camera RAW"]
    raise AssertionError(how)


@pytest.mark.parametrize("how", ["truncated", "not raw", "cfa tiff without dng tags", "mixed"])
def test_a_raw_file_that_does_not_read_is_one_line(twins, tmp_path, monkeypatch, how):
    stack, words = broken_stack(twins, tmp_path, how)
    (tmp_path / "scratch").mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp_path / "scratch"))
    before = sorted(os.listdir(tmp_path))
    assert_refused(relume("build", stack, "--out", tmp_path / "face", "--basis", "ptm"), *words,
                   tmp_path=tmp_path, before=before)
    assert os.listdir(tmp_path / "scratch") == []


SESSION_PX = 384  # the sphere 92 px across: at 192 px the demosaic's error in its highlight shows (1.2 deg)


@pytest.fixture(scope="module")
def raw_session(tmp_path_factory):
    """A capture session with a mirror sphere and a white target, shot raw."""
    folder = tmp_path_factory.mktemp("session") / "photos"
    synth_capture(str(folder), CaptureOptions(size=SESSION_PX, lights=16, seed=7, format="dng"))
    return folder


def test_prepare_develops_a_raw_session(raw_session, tmp_path):
    records, _ = prepare(str(raw_session), str(tmp_path / "stack"))
    angles = capture_errors(str(raw_session), [r.light for r in records], [r.warp for r in records])[0]
    # measured 0.21 and 0.52 deg (its 16-bit PNG twin: 0.20, 0.39)
    assert angles.mean() < 0.3 and angles.max() < 0.8, angles
    assert [r.name for r in records][:2] == ["photo001.dng", "photo002.dng"]
    assert (tmp_path / "stack" / "photo001.tif").exists()
    assert json.loads((tmp_path / "stack" / "prepare.json").read_text())["camera_raw"]["demosaic"] == "dht"


def test_prepare_reads_the_raw_files_of_a_raw_and_jpeg_session(raw_session, tmp_path):
    folder = tmp_path / "photos"
    shutil.copytree(raw_session, folder, ignore=shutil.ignore_patterns("truth"))
    for path in list(folder.iterdir()):  # the camera's JPEGs beside: not what it recorded
        cv2.imwrite(str(path.with_suffix(".jpg")), np.zeros((8, 8, 3), np.uint8))
    records, _ = prepare(str(folder), str(tmp_path / "stack"))
    assert all(r.name.endswith(".dng") for r in records) and len(records) == 16
    os.remove(folder / "photo003.dng")
    with pytest.raises(InputError, match="photo003.jpg: is not camera RAW"):
        prepare(str(folder), str(tmp_path / "stack"))


def test_prepare_white_balances_raw_from_the_grey_patch(raw_session, tmp_path):
    import tifffile

    folder = tmp_path / "photos"
    shutil.copytree(raw_session, folder, ignore=shutil.ignore_patterns("truth"))
    for path in folder.iterdir():  # the camera set for another lamp
        with tifffile.TiffFile(path, mode="r+") as tif:
            tif.pages[0].tags["AsShotNeutral"].overwrite((1, 1, 1, 1, 4, 5))  # red taken for 1.6x what it is
    x, y, w, h = layout(SESSION_PX, 1)[2]
    patch = (x + 4, y + 4, w - 8, h - 8)
    colour = {}
    for grey, out in ((None, "as-shot"), (patch, "balanced")):
        prepare(str(folder), str(tmp_path / out), PrepareOptions(grey=grey))
        image = to_linear(read_image(str(tmp_path / out / "photo001.tif")), "srgb")
        colour[out] = image[patch[1] : patch[1] + patch[3], patch[0] : patch[0] + patch[2]].reshape(-1, 3).mean(axis=0)
    assert colour["as-shot"][1] / colour["as-shot"][0] > 1.3
    np.testing.assert_allclose(colour["balanced"] / colour["balanced"].mean(), 1, atol=0.01)


def test_a_site_builds_a_coin_shot_raw(tmp_path):
    from conftest import make_collection
    from relume.synth.stack import SynthOptions, synth

    xml = make_collection(tmp_path / "content")
    stack = tmp_path / "content" / "stacks" / "alpha-obverse"
    shutil.rmtree(stack)
    synth(str(stack), SynthOptions(size=128, lights=16, test_lights=0, seed=1, format="dng"))
    result = relume("site", xml, "--out", tmp_path / "site")
    assert result.returncode == 0, result.stderr
    built = [json.loads(p.read_text())["relume"]["stack"] for p in (tmp_path / "site" / "faces").glob("*/info.json")]
    assert sum("camera_raw" in s for s in built) == 1 and len(built) == 3
