"""``relume synth`` coins: a laureate head or a wreath in relief inside the field, a legend worn away over
an arc, a patina that follows the relief, polished highs; and the demo's hotspots on what they name."""

import os
import xml.etree.ElementTree as ET

import cv2
import numpy as np
import pytest

from conftest import relume
from relume.core.paths import DEMO
from relume.fit.solve import LUMA
from relume.site.demo import STACKS, WORN, stack_options
from relume.synth.design import FIELD, arc_weight, flatten, grid, head_mask, recess, rim_angle, worn_arc
from relume.synth.stack import make_coin

SIZE = 256
LEGEND = "RELVME - MONETA - SC"


@pytest.fixture(scope="module")
def obverse():
    return make_coin(SIZE, LEGEND, 21, "portrait", wear=0)


def rise(coin):
    """(H, W) height above the field (the flat ring between the designs and the legend)."""
    x, y = grid(coin.height.shape[0])
    r = np.hypot(x, y)
    return coin.height - np.median(coin.height[(r > FIELD) & (r < 0.71)])


@pytest.mark.parametrize("size", [256, 512])
def test_the_head_stands_in_relief_inside_the_field(size):
    coin = make_coin(size, LEGEND, 21)
    head = head_mask(size)
    x, y = grid(size)
    assert head.mean() > 0.08  # a head, not a dot
    assert np.hypot(x, y)[head].max() < FIELD
    up = rise(coin)
    rim = np.median(up[(np.hypot(x, y) > 0.93) & coin.mask])
    inside = cv2.erode(head.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    # the head rises well above the rim's step and everywhere above the field
    assert np.percentile(up[inside], 90) > 1.5 * rim
    assert np.percentile(up[inside], 5) > 0.1 * rim
    assert np.abs(up[(np.hypot(x, y) < FIELD) & ~cv2.dilate(head.astype(np.uint8), np.ones((25, 25))).astype(bool)
                     & (x > 0.45)]).max() < 0.1 * rim  # the field before the face stays flat


def test_the_head_faces_right():
    head = head_mask(SIZE)
    x, y = grid(SIZE)
    front = x[head].max()  # the nose
    row = np.nonzero(head & (x > front - 0.02))[0].mean()
    assert y[int(row), 0] < 0  # above the centre: the face, not the truncation of the neck
    assert front > 0.3 and x[head].min() < -0.3


def test_the_reverse_is_not_the_head(obverse):
    reverse = make_coin(SIZE, LEGEND, 21, "wreath", wear=0)
    x, y = grid(SIZE)
    inner = np.hypot(x, y) < FIELD
    a, b = rise(obverse)[inner], rise(reverse)[inner]
    assert np.corrcoef(a, b)[0, 1] < 0.3
    assert b.max() > 0.5 * a.max()  # a relief of its own, not an empty field
    # the wreath's branches run either side of the field, where the head has nothing
    r, angles = np.hypot(x, y), rim_angle(SIZE)
    sides = (r > 0.5) & (r < 0.62) & (np.abs(np.abs(angles - 180) - 90) < 30)
    assert rise(reverse)[sides].mean() > 5 * max(rise(obverse)[sides].mean(), 0.01)
    with pytest.raises(ValueError, match="design"):
        make_coin(32, design="bust")


def letter_relief(height, angles, centre, half=25):
    """The legend's letters' relief (spread of the fine detail) over +-``half`` degrees around ``centre``."""
    size = height.shape[0]
    x, y = grid(size)
    r = np.hypot(x, y)
    fine = height - cv2.GaussianBlur(height, (0, 0), 4 * size / 512)
    near = np.abs((angles - centre + 180) % 360 - 180) < half
    return fine[near & (r > 0.72) & (r < 0.87)].std()


def test_the_legend_is_worn_over_an_arc_and_reads_elsewhere():
    angles = rim_angle(SIZE)
    worn_top = make_coin(SIZE, LEGEND, 21, "portrait", wear=0).height
    worn_bottom = make_coin(SIZE, LEGEND, 21, "portrait", wear=180).height  # the legend has no letters there
    assert letter_relief(worn_top, angles, 0) < 0.4 * letter_relief(worn_bottom, angles, 0)
    for side in (-60, 60):  # outside the worn arc the letters keep their relief
        assert letter_relief(worn_top, angles, side, 10) > 0.9 * letter_relief(worn_bottom, angles, side, 10)


def test_the_worn_arc_comes_from_the_seed_by_default():
    a, b = make_coin(64, LEGEND, 21), make_coin(64, LEGEND, 21, wear=worn_arc(21))
    assert np.array_equal(a.height, b.height) and np.array_equal(a.albedo, b.albedo)
    assert worn_arc(21) != worn_arc(22)
    weight = arc_weight(SIZE, 90)
    x, y = grid(SIZE)
    assert weight[np.argmin(np.abs(y[:, 0])), -1] == 1 and weight[np.argmin(np.abs(y[:, 0])), 0] == 0


def test_the_patina_collects_in_the_recesses(obverse):
    hollow = recess(obverse.height, SIZE)
    high = obverse.height - cv2.GaussianBlur(obverse.height, (0, 0), 5 * SIZE / 512) > 0.5 * SIZE / 512
    inside = obverse.mask & (np.hypot(*grid(SIZE)) < 0.9)
    green = obverse.albedo[..., 1] / obverse.albedo[..., 0]
    assert green[(hollow > 0.5) & inside].mean() > 1.3 * green[high & inside].mean()
    assert (obverse.albedo @ LUMA)[(hollow > 0.5) & inside].mean() < (obverse.albedo @ LUMA)[high & inside].mean()


def test_the_patina_follows_the_seed():
    a, b, c = make_coin(64, LEGEND, 3), make_coin(64, LEGEND, 3), make_coin(64, LEGEND, 4, wear=worn_arc(3))
    assert np.array_equal(a.albedo, b.albedo)
    assert np.array_equal(a.height, c.height) and not np.allclose(a.albedo, c.albedo)


def chroma(albedo):
    """(H, W) how coloured each linear RGB albedo is: the spread of its channels over their mean."""
    return (albedo.max(axis=-1) - albedo.min(axis=-1)) / np.maximum(albedo.mean(axis=-1), 1e-6)


def test_each_metal_has_its_colour_and_patina(obverse):
    silver, electrum = (make_coin(SIZE, LEGEND, 21, "portrait", wear=0, metal=m) for m in ("silver", "electrum"))
    assert np.array_equal(silver.height, obverse.height)  # the same coin struck in another metal
    hollow = recess(obverse.height, SIZE)
    inside = obverse.mask & (np.hypot(*grid(SIZE)) < 0.9)
    deep, flat = (hollow > 0.5) & inside, (hollow < 0.05) & inside
    assert np.median(chroma(silver.albedo)[inside]) < 0.1 < np.median(chroma(obverse.albedo)[inside])  # grey
    assert (silver.albedo @ LUMA)[deep].mean() < 0.6 * (silver.albedo @ LUMA)[flat].mean()  # tarnished recesses
    green = silver.albedo[..., 1] / silver.albedo[..., 0]
    assert abs(green[deep].mean() - green[flat].mean()) < 0.1  # dark, not green
    r, g, b = np.median(electrum.albedo[flat], axis=0)
    assert r > 1.3 * g and g > 2 * b  # yellow
    assert (electrum.albedo @ LUMA)[flat].mean() > (obverse.albedo @ LUMA)[flat].mean()
    with pytest.raises(ValueError, match="metal"):
        make_coin(32, metal="tin")


def test_the_demo_coins_are_struck_in_the_metals_their_xml_names():
    root = ET.parse(os.path.join(DEMO, "collection.xml")).getroot()
    named = {coin.get("id"): coin.find("material[@{http://www.w3.org/XML/1998/namespace}lang='en']").text.lower()
             for coin in root.iter("coin")}
    assert {name: stack_options(name).metal for name in STACKS} == {
        name: named[name.split("-")[0]] for name in STACKS}


def test_the_highest_points_are_flattened_and_polished(obverse):
    values = np.linspace(0, 1.5, 301, dtype=np.float32)
    pressed, worn = flatten(values)
    assert np.all(np.diff(pressed) >= 0)  # the relief keeps its order
    assert np.array_equal(pressed[worn == 0], values[worn == 0]) and pressed.max() < values.max() - 0.1
    up = rise(obverse)
    inner = obverse.mask & (np.hypot(*grid(SIZE)) < FIELD)
    tops = inner & (up > np.percentile(up[inner], 99))
    field = inner & (np.abs(up) < 0.05 * up.max())
    assert obverse.specular[tops].mean() > 1.2 * obverse.specular[field].mean()
    assert (obverse.albedo @ LUMA)[tops].mean() > (obverse.albedo @ LUMA)[field].mean()


def test_the_command_line_draws_the_design(tmp_path):
    for name in ("portrait", "wreath"):
        result = relume("synth", tmp_path / name, "--size", 48, "--lights", 2, "--test-lights", 0, "--design", name)
        assert result.returncode == 0, result.stderr
    normals = [cv2.imread(str(tmp_path / n / "truth" / "normals.png")) for n in ("portrait", "wreath")]
    assert np.abs(normals[0].astype(int) - normals[1]).mean() > 1
    refused = relume("synth", tmp_path / "x", "--design", "bust")
    assert refused.returncode == 2 and "bust" in refused.stderr
    made = relume("synth", tmp_path / "silver", "--size", 48, "--lights", 2, "--test-lights", 0, "--metal", "silver")
    assert made.returncode == 0, made.stderr
    albedo = cv2.imread(str(tmp_path / "silver" / "truth" / "albedo.png"))[..., ::-1].astype(np.float32)
    mask = cv2.imread(str(tmp_path / "silver" / "truth" / "mask.png"), cv2.IMREAD_GRAYSCALE) > 0
    assert np.median(chroma(albedo)[mask]) < 0.1


def shapes():
    """{hotspot id: (stack name, (512, 512) bool of its shape)} of the demo's XML."""
    root = ET.parse(os.path.join(DEMO, "collection.xml")).getroot()
    out = {}
    for face in root.iter("face"):
        stack = os.path.basename(face.find("source").get("stack"))
        for spot in face.iter("hotspot"):
            canvas = np.zeros((512, 512), np.uint8)
            for shape in (s for s in spot if s.tag in ("circle", "rect", "polygon")):
                a = {k: float(v) for k, v in shape.attrib.items() if k != "points"}
                if shape.tag == "circle":
                    cv2.circle(canvas, (round(a["x"]), round(a["y"])), round(a["r"]), 1, -1)
                elif shape.tag == "rect":
                    cv2.rectangle(canvas, (round(a["x"]), round(a["y"])),
                                  (round(a["x"] + a["width"]), round(a["y"] + a["height"])), 1, -1)
                elif shape.tag == "polygon":
                    points = [[float(v) for v in p.split(",")] for p in shape.get("points").split()]
                    cv2.fillPoly(canvas, [np.rint(points).astype(np.int32)], 1)
            out[spot.get("id")] = (stack, canvas > 0)
    return out


def test_the_demo_reverses_are_wreaths_and_its_hotspots_point_at_their_subjects():
    assert {stack_options(n).design for n in STACKS if n.endswith("-reverse")} == {"wreath"}
    assert {stack_options(n).design for n in STACKS if n.endswith("-obverse")} == {"portrait"}
    spots = shapes()
    stack, portrait = spots["aurelia-portrait"]
    head = head_mask(512)
    assert stack == "aurelia-obverse"
    assert (portrait & head).sum() > 0.95 * head.sum() and (portrait & head).sum() > 0.8 * portrait.sum()
    stack, worn = spots["moneta-legend"]
    weight = arc_weight(512, WORN[stack])
    x, y = grid(512)
    legend = (np.hypot(x, y) > 0.72) & (np.hypot(x, y) < 0.88)
    assert weight[worn & legend].mean() > 0.8  # the hotspot "A worn legend" lies on the worn arc
    for name, (stack, area) in spots.items():
        if name != "moneta-legend":  # no other hotspot sits on a worn stretch of legend
            assert arc_weight(512, WORN[stack])[area & legend].max(initial=0) < 0.2, name
    stack, sc = spots["moneta-sc"]
    coin = make_coin(512, *STACKS[stack], stack_options(stack).design, WORN[stack])
    up = rise(coin)
    assert up[sc].mean() > 3 * up[(np.hypot(x, y) < 0.45) & ~sc].mean()  # the letters S C, not the field
    stack, field = spots["aurelia-reverse-field"]
    coin = make_coin(512, *STACKS[stack], stack_options(stack).design, WORN[stack])
    assert np.abs(rise(coin)[field]).max() < 0.15 * rise(coin).max()  # flat: nothing of the design in it
