"""`relume site` builds what a face's <source> asks for beyond its stack: the
analysis maps (layers=), the spectral bands (<band>) and the pixel size
(pixel-size=), rebuilding when they change; and `relume validate` points at
the line of each way they can be wrong."""

import json
import os

import pytest

from conftest import relume
from test_content import assert_problem_at, edit, validate

SOURCE = '<source stack="stacks/beta-obverse"/>'
BANDED = ('<source stack="session" layers="od,lo" pixel-size="0.04">\n'
          '          <band name="ir" stack="session/ir"/>\n        </source>')


@pytest.fixture
def banded(collection):
    """The test collection with beta's obverse a 128 px session with an infrared band."""
    folder = os.path.dirname(collection)
    assert relume("synth", os.path.join(folder, "session"), "--size", "128", "--lights", "16", "--test-lights", "0",
                  "--bands", "ir").returncode == 0
    edit(collection, SOURCE, BANDED)
    return collection


def test_the_site_builds_a_face_s_maps_bands_and_pixel_size(banded, tmp_path):
    out = tmp_path / "site"
    result = relume("site", banded, "--out", out)
    assert result.returncode == 0, result.stderr
    info = json.loads((out / "faces" / "beta-obverse" / "info.json").read_text())
    layers = info["relume"]["layers"]
    assert {"od", "lo", "band:ir", "band:ir:albedo", "band:ir:od"} <= set(layers)
    assert info["pixelSizeInMM"] == 0.04
    assert "(0 built, 3 reused)" in relume("site", banded, "--out", out).stdout
    edit(banded, 'layers="od,lo"', 'layers="od"')
    changed = relume("site", banded, "--out", out)
    assert "(1 built, 2 reused)" in changed.stdout, changed.stdout
    info = json.loads((out / "faces" / "beta-obverse" / "info.json").read_text())
    assert "lo" not in info["relume"]["layers"] and "od" in info["relume"]["layers"]


@pytest.mark.parametrize("old, new, needle, message", [
    ('layers="od,lo"', 'layers="od,shine"', 'layers="od,shine"', "layers= takes distinct names of lo, lo-fit, od"),
    ('layers="od,lo"', 'layers="od,od"', 'layers="od,od"', "layers= takes distinct names"),
    ('pixel-size="0.04"', 'pixel-size="-1"', 'pixel-size="-1"', "pixel-size"),
    ('pixel-size="0.04"', 'pixel-size="250"', 'pixel-size="250"', "a pixel's size in mm, at most 100"),
    ('<band name="ir" stack="session/ir"/>', '<band name="IR!" stack="session/ir"/>', 'name="IR!"', "a band's name is distinct"),
    ('<band name="ir" stack="session/ir"/>', '<band name="ir" stack="session/ir"/><band name="ir" stack="session/ir"/>',
     '<band name="ir"', "a band's name is distinct"),
    ('<band name="ir" stack="session/ir"/>', '<band name="ir" stack="session/uv"/>', 'stack="session/uv"', "no such file or folder"),
    ('<source stack="session" layers="od,lo" pixel-size="0.04">', '<source face="session" layers="od">', 'face="session"',
     "not a built face"),
])
def test_each_wrong_extra_names_its_line(banded, old, new, needle, message):
    edit(banded, old, new)
    assert_problem_at(banded, needle, message)


def test_a_band_of_another_size_is_named_at_its_line(banded):
    folder = os.path.dirname(banded)
    assert relume("synth", os.path.join(folder, "small"), "--size", "96", "--lights", "16", "--test-lights", "0").returncode == 0
    edit(banded, 'stack="session/ir"', 'stack="small"')
    assert_problem_at(banded, 'stack="small"', "band ir's images are 96x96, the face's 128x128")


def test_maps_and_bands_need_a_stack(banded, tmp_path):
    face = tmp_path / "beta.face"
    assert relume("build", os.path.join(os.path.dirname(banded), "session"), "--basis", "hsh2", "--out", face).returncode == 0
    edit(banded, '<source stack="session" layers="od,lo" pixel-size="0.04">', f'<source face="{face}" layers="od">')
    code, lines = validate(banded)
    assert code == 2 and any("layers= and <band> need the photographs (a stack): a built face keeps its own" in l
                             for l in lines), lines


SHOW = '<story xml:lang="de"><p>Zurück zur Mitte.</p></story>'


@pytest.mark.parametrize("show, message", [
    ('<show mode="map" layer="od" band="ir"/>', None),
    ('<show mode="map"/>', 'mode="map" needs layer='),
    ('<show layer="od"/>', 'layer= names the map that mode="map" draws'),
    ('<show mode="map" layer="od-dark"/>', "the face has no map 'od-dark' (maps: od, lo)"),
    ('<show band="uv"/>', "the face has no band 'uv' (bands: ir)"),
])
def test_a_show_asks_for_a_map_and_a_band_the_face_has(banded, show, message):
    edit(banded, SHOW, SHOW + show)
    if message is None:
        code, lines = validate(banded)
        assert code == 0, lines
    else:
        assert_problem_at(banded, show, message)


def test_a_built_face_offers_its_own_maps_to_a_show(banded, tmp_path):
    face = tmp_path / "beta.face"
    session = os.path.join(os.path.dirname(banded), "session")
    assert relume("build", session, "--basis", "hsh2", "--layers", "lo", "--out", face).returncode == 0
    edit(banded, BANDED, f'<source face="{face}"/>')
    edit(banded, SHOW, SHOW + '<show mode="map" layer="od"/>')
    code, lines = validate(banded)
    assert code == 2 and any("the face has no map 'od' (maps: lo)" in l for l in lines), lines
