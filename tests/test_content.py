"""The collection XML: schema, `relume validate` (every kind of error, with
its line), and `relume site` (what it writes, and reuse of unchanged faces)."""

import json
import os
import re

import pytest

from conftest import ROOT, relume

from relume.site.content import read_collection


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
    from relume.site.content import _schema, parse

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
    ('rotation="30"/>', 'rotation="30" mode="glow"/>', 'mode="glow"', "mode"),
    ('rotation="30"/>', 'rotation="30" mode="specular" params="ks=0.2 shine=3"/>', "shine=3", "no parameter shine"),
    ('rotation="30"/>', 'rotation="30" mode="shading" params="ks=0.2"/>', 'params="ks=0.2"', "mode shading has no parameter ks"),
    ('rotation="30"/>', 'rotation="30" params="ks=0.2"/>', 'params="ks=0.2"', "params need a mode"),
    ('rotation="30"/>', 'rotation="30" mode="unsharp-normals" params="amount=99"/>', "amount=99", "amount must be a number from 0 to 10"),
    ('stack="stacks/beta-obverse"', 'stack="stacks/gamma"', "stacks/gamma", "no such file or folder"),
    ('stack="stacks/beta-obverse"', 'fitted="stacks/beta-obverse"', 'fitted="stacks', "not a .rti or .ptm file"),
    ('stack="stacks/beta-obverse"', 'fitted="media/legend.svg" basis="ptm"', 'fitted="media', "basis= is for stacks"),
    ('<languages>en de it</languages>', '<languages>de it</languages>', "<languages>", "default language 'en' is not among"),
])
def test_each_kind_of_error_names_its_line(collection, old, new, needle, message):
    """Schema errors (the first three) and cross-checks alike."""
    edit(collection, old, new)
    assert_problem_at(collection, needle, message)


def assert_problem_at(path, needle, message):
    """relume validate fails, with ``message`` at the line of ``path`` that holds ``needle``."""
    code, lines = validate(path)
    assert code == 2, lines
    line = line_of(path, needle)
    assert any(l.startswith(f"{path}:{line}:") and message in l for l in lines), (line, lines)


@pytest.mark.parametrize("show", ['mode="specular" params="ks=0.2 exponent=40"', 'mode="diffuse-gain" params="gain=2.5"',
                                  'mode="unsharp-luminance" params="radius=2 amount=1"', 'mode="unsharp-normals"'])
def test_a_show_with_a_mode_and_its_parameters_is_valid(collection, show):
    edit(collection, 'rotation="30"/>', f'rotation="30" {show}/>')
    code, lines = validate(collection)
    assert code == 0, lines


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


def reencode(path, encoding, declared):
    """Save the collection in another encoding, with a declaration that says so."""
    with open(path, encoding="utf-8") as f:
        text = f.read().replace('encoding="UTF-8"', f'encoding="{declared}"')
    with open(path, "wb") as f:
        f.write(text.encode(encoding))


@pytest.mark.parametrize("encoding, declared", [("utf-16", "UTF-16"), ("latin-1", "ISO-8859-1"),
                                                ("cp1252", "windows-1252")])
def test_a_collection_in_any_encoding_is_published_as_utf8(collection, tmp_path, encoding, declared):
    edit(collection, "Testprägestätte", "Testprägestätte « Ø »", count=2)
    reencode(collection, encoding, declared)
    result = relume("site", collection, "--out", tmp_path / "site")
    assert result.returncode == 0, result.stderr
    published = (tmp_path / "site" / "content" / "collection.xml").read_bytes()
    assert published.startswith(b"<?xml version='1.0' encoding='UTF-8'?>")
    assert published.decode("utf-8").count("Testprägestätte « Ø »") == 2
    assert "Zwei Münzen, um den Kiosk zu prüfen." in published.decode("utf-8")


def test_errors_in_a_utf16_collection_point_at_their_line_and_column(collection):
    edit(collection, 'categories="second">', 'categories="nowhere">')
    line = line_of(collection, 'categories="nowhere"')
    reencode(collection, "utf-16", "UTF-16")
    code, lines = validate(collection)
    with open(collection, encoding="utf-16") as f:
        column = f.read().splitlines()[line - 1].index("categories=") + 1
    assert code == 2 and lines == [f"{collection}:{line}:{column}: coin 'beta' names category 'nowhere', "
                                   "which is not a category"], lines


def test_bytes_that_are_not_the_declared_encoding_name_their_line(collection):
    with open(collection, "rb") as f:
        data = f.read()
    with open(collection, "wb") as f:  # Latin-1 bytes under a UTF-8 declaration
        f.write(data.replace("Testprägestätte".encode("utf-8"), "Testprägestätte".encode("latin-1"), 1))
    code, lines = validate(collection)
    assert code == 2 and lines[0].startswith(f"{collection}:{line_of_bytes(data, 'Testprägestätte')}:"), lines
    assert "UTF-8" in lines[0]


def line_of_bytes(data, needle):
    return data[: data.index(needle.encode("utf-8"))].count(b"\n") + 1


def test_a_doctype_is_pointed_at_where_it_stands(collection):
    edit(collection, "<collection version", "<!DOCTYPE collection>\n<collection version")
    code, lines = validate(collection)
    assert code == 2 and lines == [f"{collection}:4:1: a DOCTYPE is not allowed (collections use no DTD or entities)"]


def test_a_huge_text_is_refused_in_a_curator_s_words(collection):
    edit(collection, "<p>The second coin.</p>", "<p>" + "x" * 11_000_000 + "</p>")
    code, lines = validate(collection)
    line = line_of(collection, "<description xml:lang=\"en\"><p>xxx")
    assert code == 2 and len(lines) == 1 and lines[0].startswith(f"{collection}:{line}:"), lines[0][:200]
    assert "longer than 10,000,000 characters" in lines[0] and "XML_PARSE_HUGE" not in lines[0]
    assert len(lines[0]) < 400


@pytest.mark.parametrize("svg, what", [
    ('<svg xmlns="http://www.w3.org/2000/svg">\n<script>alert(1)</script></svg>', "<script> on line 2"),
    ('<svg xmlns="http://www.w3.org/2000/svg"><rect width="9" height="9" onload="alert(1)"/></svg>', "onload="),
    ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:l="http://www.w3.org/1999/xlink"><a l:href=" JavaScript:alert(1)">'
     '<text>x</text></a></svg>', "href="),
    ('<svg xmlns="http://www.w3.org/2000/svg"><foreignObject><div xmlns="http://www.w3.org/1999/xhtml">x</div>'
     '</foreignObject></svg>', "<foreignObject>"),
])
def test_an_svg_that_holds_script_is_refused(collection, svg, what):
    with open(os.path.join(os.path.dirname(collection), "media", "legend.svg"), "w", encoding="utf-8") as f:
        f.write(svg)
    code, lines = validate(collection)
    line = line_of(collection, 'src="media/legend.svg"')
    assert code == 2 and len(lines) == 1 and lines[0].startswith(f"{collection}:{line}:"), lines
    assert "holds script" in lines[0] and what in lines[0], lines[0]


def test_a_face_with_very_many_hotspots_warns_but_validates(collection):
    spots = "".join(f'<hotspot id="many-{k}"><circle x="64" y="64" r="3"/><title xml:lang="en">Spot {k}</title>'
                    f'<story xml:lang="en"><p>Spot.</p></story></hotspot>\n' for k in range(150))
    edit(collection, '<source stack="stacks/alpha-reverse"/>', '<source stack="stacks/alpha-reverse"/>\n' + spots)
    result = relume("validate", collection)
    line = line_of(collection, '<face side="reverse">')
    assert result.returncode == 0, result.stderr
    assert result.stderr.strip().splitlines() == [
        f"{collection}:{line}:7: warning: this face has 150 hotspots; more than 100 crowd the coin: group them, or "
        "move some to the description"]


def test_the_published_site_names_no_folder_of_the_curator(collection, tmp_path):
    out = tmp_path / "site"
    assert relume("site", collection, "--out", out).returncode == 0
    for folder, _, files in os.walk(out):
        for name in files:
            if name.endswith((".json", ".xml", ".dzi", ".html", ".js")):
                with open(os.path.join(folder, name), encoding="utf-8", errors="replace") as f:
                    assert str(tmp_path) not in f.read(), os.path.join(folder, name)


def test_a_language_the_kiosk_lacks_words_for_warns_but_validates(collection, tmp_path, monkeypatch):
    from relume.site import content
    with open(content.UI_WORDS, encoding="utf-8") as f:
        words = json.load(f)
    edit(collection, "<languages>en de it</languages>", "<languages>en de it pt</languages>")
    result = relume("validate", collection)
    line = line_of(collection, "<languages>")
    assert result.returncode == 0, result.stderr
    assert result.stderr.strip().splitlines() == [
        f"{collection}:{line}:5: warning: the kiosk has no words in 'pt': its {len(words['en'])} buttons and labels "
        "will be in English; add them to web/kiosk/strings.json"], "Italian has every word; Portuguese none"

    del words["it"]["obverse"], words["it"]["reverse"]
    partial = tmp_path / "strings.json"
    partial.write_text(json.dumps(words), encoding="utf-8")
    monkeypatch.setattr(content, "UI_WORDS", str(partial))
    warned = [w.message for w in read_collection(collection).warnings]
    assert warned[0] == ("2 of the kiosk's words have no 'it' version and will be in English (obverse, reverse); "
                         "add them to web/kiosk/strings.json"), warned
