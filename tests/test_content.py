"""The collection XML: schema, `relume validate` (every kind of error, with
its line), and `relume site` (what it writes, and reuse of unchanged faces)."""

import json
import os
import re

import pytest

from conftest import ROOT, relume

from relume.content import read_collection


def edit(path, old, new, count=1):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    assert old in text, old
    with open(path, "w", encoding="utf-8") as f:
        f.write(text.replace(old, new, count))


def line_of(path, needle):
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            if needle in line:
                return number
    raise AssertionError(needle)


def validate(path):
    result = relume("validate", path)
    lines = result.stderr.strip().splitlines()
    return result.returncode, lines


def test_the_test_collection_is_valid(collection):
    result = relume("validate", collection)
    assert result.returncode == 0, result.stderr
    c = read_collection(collection)
    assert [f.name for f in c.faces] == ["alpha-obverse", "alpha-reverse", "beta-obverse"]
    assert c.media == ["media/legend.svg"]


def test_the_demo_collection_is_valid_against_the_schema():
    from relume.content import _schema, parse

    tree, problems, _ = parse(os.path.join(ROOT, "kiosk-content", "demo", "collection.xml"))
    assert problems == [] and _schema().validate(tree), _schema().error_log


def test_malformed_xml_names_the_line_and_column(collection):
    edit(collection, "<name xml:lang=\"en\">Beta coin</name>", "<name xml:lang=\"en\">Beta coin</nam>")
    code, lines = validate(collection)
    line = line_of(collection, "Beta coin</nam>")
    assert code == 2 and lines and re.match(rf"{re.escape(collection)}:{line}:\d+: .*name", lines[0]), lines


@pytest.mark.parametrize("old, new, needle, message", [
    ('<weight unit="g">9</weight>', '<weight unit="g">heavy</weight>', "heavy", "weight"),
    ('<diameter unit="mm">25</diameter>', "", "<description xml:lang=\"en\"><p>The second", "diameter"),
    ('side="reverse"', 'side="edge"', 'side="edge"', "side"),
    ('categories="second">', 'categories="second third">', 'categories="second third"', "category 'third', which is not a category"),
    ('<featured coins="alpha"/>', '<featured coins="alpha alpha-rim"/>', "<featured", "featured 'alpha-rim' is not a coin"),
    ('<link coin="beta">', '<link coin="alpha-rim">', 'link coin="alpha-rim"', "link to coin 'alpha-rim', which is not a coin"),
    ('<title xml:lang="de">Die Mitte</title>', '<title xml:lang="fr">Die Mitte</title>', 'lang="fr">Die Mitte', "'fr', which is not among the languages"),
    ('<story xml:lang="en"><p>The rim.</p></story>', "", 'Der Rand.</p></story>', "has no text in the default language 'en'"),
    ('src="media/legend.svg"', 'src="media/missing.svg"', "missing.svg", "no such file"),
    ('src="media/legend.svg"', 'src="../../etc/passwd"', "etc/passwd", "outside the collection's folder"),
    ('<circle x="64" y="64" r="20"/>', '<circle x="120" y="64" r="20"/>', 'x="120"', "reaches outside its face (128x128 px)"),
    ('light="-0.6 0.3 0.742"', 'light="-0.6 0.3 -0.742"', "-0.742", "light must point toward the viewer"),
    ('stack="stacks/beta-obverse"', 'stack="stacks/gamma"', "stacks/gamma", "no such file or folder"),
    ('stack="stacks/beta-obverse"', 'fitted="stacks/beta-obverse"', 'fitted="stacks', "not a .rti or .ptm file"),
    ('stack="stacks/beta-obverse"', 'fitted="media/legend.svg" basis="ptm"', 'fitted="media', "basis= is for stacks"),
    ('<languages>en de</languages>', '<languages>de</languages>', "<languages>", "default language 'en' is not among"),
])
def test_each_kind_of_error_names_its_line(collection, old, new, needle, message):
    """Schema errors (the first three) and cross-checks alike."""
    edit(collection, old, new)
    code, lines = validate(collection)
    assert code == 2
    line = line_of(collection, needle)
    assert any(l.startswith(f"{collection}:{line}:") and message in l for l in lines), (line, lines)


def test_duplicate_ids_are_errors(collection):
    edit(collection, '<hotspot id="alpha-rim">', '<hotspot id="alpha-centre">')
    code, lines = validate(collection)
    with open(collection, encoding="utf-8") as f:
        second = [n for n, l in enumerate(f, 1) if '<hotspot id="alpha-centre">' in l][1]
    assert code == 2 and any(l.startswith(f"{collection}:{second}:") and "alpha-centre" in l for l in lines), lines


def test_every_problem_is_reported_at_once(collection):
    edit(collection, 'categories="second">', 'categories="nowhere">')
    edit(collection, 'src="media/legend.svg"', 'src="media/gone.svg"')
    edit(collection, '<rect x="40" y="4"', '<rect x="400" y="4"')
    code, lines = validate(collection)
    assert code == 2 and len(lines) == 3, lines
    numbers = [int(l.split(":")[1]) for l in lines]
    assert numbers == sorted(numbers)


def test_entities_and_doctypes_are_refused_and_nothing_is_fetched(collection, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP SECRET")
    edit(collection, '<?xml version="1.0" encoding="UTF-8"?>',
         f'<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE collection [<!ENTITY x SYSTEM "file://{secret}">]>')
    edit(collection, "Two coins to test the kiosk.", "&x;")
    code, lines = validate(collection)
    assert code == 2 and len(lines) == 1 and "DOCTYPE is not allowed" in lines[0]
    assert "TOP SECRET" not in "".join(lines)


def test_site_writes_the_app_content_faces_and_thumbnails(collection, tmp_path):
    out = tmp_path / "site"
    result = relume("site", collection, "--out", out)
    assert result.returncode == 0, result.stderr
    assert "3 faces (3 built, 0 reused)" in result.stdout
    for path in ("index.html", "kiosk/app.js", "viewer/index.js", "shaders/relight.frag", "content/collection.xml",
                 "content/media/legend.svg", "faces/alpha-obverse/info.json", "faces/beta-obverse/plane_0.dzi",
                 "thumbs/alpha-reverse.png"):
        assert (out / path).is_file(), path
    outside = re.compile(r"""(src|href)\s*=\s*["']?(https?:)?//|url\(\s*["']?(https?:)?//|from\s+["']https?:""")
    for folder, _, files in os.walk(out):
        for name in files:
            if name.endswith((".html", ".js", ".css")):
                with open(os.path.join(folder, name), encoding="utf-8") as f:
                    assert not outside.search(f.read()), f"{name} reaches outside the site"


def test_site_reuses_unchanged_faces_and_rebuilds_changed_ones(collection, tmp_path):
    out = tmp_path / "site"
    assert relume("site", collection, "--out", out).returncode == 0
    before = os.stat(out / "faces" / "beta-obverse" / "info.json").st_ino
    again = relume("site", collection, "--out", out)
    assert "3 faces (0 built, 3 reused)" in again.stdout, again.stdout
    assert os.stat(out / "faces" / "beta-obverse" / "info.json").st_ino == before  # linked, not rebuilt
    image = sorted((tmp_path / "content" / "stacks" / "alpha-obverse").glob("*.png"))[0]
    os.utime(image, ns=(os.stat(image).st_atime_ns, os.stat(image).st_mtime_ns + 10**9))
    edit(collection, '<source stack="stacks/beta-obverse"/>', '<source stack="stacks/beta-obverse" basis="ptm"/>')
    third = relume("site", collection, "--out", out)
    assert "3 faces (2 built, 1 reused)" in third.stdout, third.stdout


def test_a_face_fitted_by_another_tool_is_tiled_into_the_site(collection, tmp_path):
    """An RTIBuilder-style .rti named with fitted= keeps its basis; its size checks the hotspots."""
    stack = tmp_path / "content" / "stacks" / "beta-obverse"
    rti = tmp_path / "content" / "beta.rti"
    assert relume("build", stack, "--basis", "hsh2", "--out", tmp_path / "beta.face").returncode == 0
    assert relume("export", tmp_path / "beta.face", "-o", rti).returncode == 0
    edit(collection, '<source stack="stacks/beta-obverse"/>', '<source fitted="beta.rti"/>')
    result = relume("site", collection, "--out", tmp_path / "site")
    assert result.returncode == 0, result.stderr
    info = json.loads((tmp_path / "site" / "faces" / "beta-obverse" / "info.json").read_text())
    assert info["relume"]["basis"] == "hsh2" and info["relume"]["stack"]["format"].startswith(".rti")
    assert (tmp_path / "site" / "thumbs" / "beta-obverse.png").is_file()


def test_an_invalid_collection_writes_no_site(collection, tmp_path):
    edit(collection, 'categories="second">', 'categories="nowhere">')
    out = tmp_path / "site"
    result = relume("site", collection, "--out", out)
    assert result.returncode == 2 and "nowhere" in result.stderr
    assert not out.exists() and os.listdir(tmp_path) == ["content"]
