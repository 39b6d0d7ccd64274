"""The collection XML that curators write: safe parsing, the schema, and the
cross-checks a schema cannot make. ``relume validate`` prints every problem as
``FILE:LINE:COL: message``; ``relume site`` builds from what ``read_collection``
returns.

Parsing never resolves entities, loads a DTD or touches the network.
"""

import codecs
from dataclasses import dataclass, field
import json
import os
import re
import threading

from lxml import etree

from ..core.errors import ContentErrors, InputError
from ..core.paths import SCHEMA, UI_WORDS
from ..face.modes import get_mode, mode_params, parse_params
from .face_source import face_offers, face_size, face_source
from .theme import check_theme

XML_LANG = "{http://www.w3.org/XML/1998/namespace}lang"
# Elements whose children are text per language, and those children's names.
TEXTS = {
    "collection": ("title", "introduction"), "category": ("name", "description"),
    "coin": ("name", "date", "mint", "material", "description", "credits"),
    "hotspot": ("title", "story"), "media": ("caption", "transcript"), "theme": ("attract",),
}


@dataclass
class Problem:
    line: int
    column: int
    message: str


@dataclass
class Collection:
    path: str
    faces: list = field(default_factory=list)
    media: list = field(default_factory=list)  # paths relative to the XML's folder
    warnings: list = field(default_factory=list)  # Problems that do not stop a site: FILE:LINE:COL: warning: ...
    utf8: bytes = b""  # the document, as the site writes it (UTF-8, whatever the curator's encoding)

    def warning_lines(self):
        return [f"{self.path}:{w.line}:{w.column}: warning: {w.message}" for w in self.warnings]


def read_collection(path, data=None):
    """The validated collection at ``path`` (or ``data``, the document's bytes, read as if
    they were that file: relative paths resolve from its folder); ContentErrors lists every problem."""
    with _READING:  # the editor checks drafts while its face builds read the file
        return _read_collection(path, data)


# lxml keeps a schema's error log (and an XPath's context) on the shared object: one reader at a time.
_READING = threading.RLock()


def _read_collection(path, data):
    tree, problems, lines = parse(path, data)
    if tree is None:
        raise ContentErrors(path, problems)
    schema = _schema()
    if not schema.validate(tree):
        problems += [Problem(e.line, _schema_column(e, lines), _schema_message(e.message)) for e in schema.error_log]
        raise ContentErrors(path, problems)
    collection = Collection(os.path.abspath(path))
    problems += _cross_check(tree.getroot(), collection, lines)
    if problems:
        raise ContentErrors(path, sorted(problems, key=lambda p: (p.line, p.column)), collection.warnings)
    collection.utf8 = etree.tostring(tree, encoding="UTF-8", xml_declaration=True) + b"\n"
    return collection


def parse(path, data=None):
    """(tree or None, problems, source lines) of the file at ``path`` (or of ``data``, its
    bytes): well-formedness, with entities and DTDs refused."""
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False,
                             huge_tree=False)
    if data is None:
        data = read_bytes(path)
    encoding, text = source_text(data)
    lines = text.split("\n")
    try:
        tree = etree.fromstring(data, parser).getroottree()
    except etree.XMLSyntaxError as e:
        problems = [Problem(x.line, x.column or 1, _syntax_message(x.message, encoding)) for x in e.error_log] or \
            [Problem(e.position[0], e.position[1] or 1, _syntax_message(e.msg, encoding))]
        return None, problems[:1] if _over_limit(problems[0]) else problems, lines
    if tree.docinfo.doctype:
        line = next((n for n, text in enumerate(lines, 1) if "<!DOCTYPE" in text), 1)
        column = lines[line - 1].find("<!DOCTYPE") + 1 or 1
        return None, [Problem(line, column, "a DOCTYPE is not allowed (collections use no DTD or entities)")], lines
    return tree, [], lines


def read_bytes(path):
    """The bytes of the file at ``path``; InputError when it cannot be read."""
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise InputError(path, f"cannot read ({e.strerror})")


def source_text(data):
    """(encoding, text) of the document as XML reads it (a byte-order mark,
    else the declaration's encoding, else UTF-8), for pointing at lines and columns."""
    for bom, codec in ((codecs.BOM_UTF32_LE, "UTF-32"), (codecs.BOM_UTF32_BE, "UTF-32"),
                       (codecs.BOM_UTF8, "UTF-8-sig"), (codecs.BOM_UTF16_LE, "UTF-16"), (codecs.BOM_UTF16_BE, "UTF-16")):
        if data.startswith(bom):
            return codec.replace("-sig", ""), data.decode(codec, errors="replace")
    declared = re.match(rb"""<\?xml[^>]*encoding\s*=\s*["']([A-Za-z0-9._-]+)["']""", data)
    encoding = declared.group(1).decode("ascii") if declared else "UTF-8"
    try:
        return encoding, data.decode(encoding, errors="replace")
    except LookupError:  # an encoding Python does not know: libxml2 says so at 1:1
        return encoding, data.decode("utf-8", errors="replace")


# libxml2's limits against hostile input, in a curator's words.
_LIMITS = {
    "Text node too long": "a text is longer than 10,000,000 characters, the most a collection may hold in one "
                          "place; shorten it, or give long material as a media file",
    "Huge input lookup": "a name or value is longer than the most a collection may hold; shorten it",
    "Buffer size limit exceeded": "the document holds more in one place than a collection may; shorten it",
}


def _syntax_message(message, encoding):
    message = message.strip()
    for words, ours in _LIMITS.items():
        if words in message:
            return ours
    if "Invalid bytes in character encoding" in message or "Input is not proper UTF-8" in message:
        return (f"these bytes are not {encoding}, the encoding the file is read in; save it as {encoding}, "
                "or name its encoding in the first line (<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>)")
    return message


def _over_limit(problem):
    return problem.message in _LIMITS.values()


_SCHEMA = None


def _schema():
    global _SCHEMA
    if _SCHEMA is None:
        parser = etree.XMLParser(no_network=True, resolve_entities=False)
        _SCHEMA = etree.XMLSchema(etree.parse(SCHEMA, parser))
    return _SCHEMA


def _schema_message(message):
    # lxml quotes the schema's own wording; keep it, dropping the namespace noise.
    return message.replace("{http://www.w3.org/XML/1998/namespace}", "xml:")


def _schema_column(error, lines):
    """libxml2 gives schema errors a line only: point at the element it names."""
    found = re.match(r"Element '(?:\{[^}]*\})?([\w:-]+)'", error.message)
    return _tag_column(lines, error.line, found.group(1)) if found else (error.column or 1)


def _tag_column(lines, line, tag):
    """1-based column of ``<tag`` on a source line (1 where it is not found)."""
    text = lines[line - 1] if 0 < line <= len(lines) else ""
    return text.find(f"<{tag}") + 1 or 1


def _at(element, lines, attribute=None):
    """(line, column) of an element's start tag, or of one of its attributes."""
    line = element.sourceline or 1
    text = lines[line - 1] if 0 < line <= len(lines) else ""
    column = _tag_column(lines, line, etree.QName(element).localname)
    if attribute:
        found = re.search(rf"\b{re.escape(attribute)}\s*=", text[column - 1:])
        if found:
            column += found.start()
    return line, column


def _cross_check(root, collection, lines):
    problems = []

    def problem(element, message, attribute=None):
        problems.append(Problem(*_at(element, lines, attribute), message))

    default = root.get("default-language")
    languages = root.find("settings/languages").text.split()
    if default not in languages:
        problem(root.find("settings/languages"), f"the default language {default!r} is not among the languages offered")
    collection.warnings += [Problem(*_at(root.find("settings/languages"), lines), message)
                            for message in _untranslated(languages)]
    ids = {kind: {e.get("id"): e for e in root.iter(kind)} for kind in ("category", "coin", "hotspot")}
    for coin in root.iter("coin"):
        for ref in coin.get("categories").split():
            if ref not in ids["category"]:
                problem(coin, f"coin {coin.get('id')!r} names category {ref!r}, which is not a category", "categories")
    featured = root.find("settings/featured")
    for ref in featured.get("coins").split():
        if ref not in ids["coin"]:
            problem(featured, f"featured {ref!r} is not a coin", "coins")
    for link in root.iter("link"):
        target = [(k, link.get(k)) for k in ("coin", "hotspot") if link.get(k)]
        if len(target) != 1:
            problem(link, "a link names exactly one of coin= or hotspot=")
        for kind, ref in target:
            if ref not in ids[kind]:
                problem(link, f"link to {kind} {ref!r}, which is not a {kind}", kind)
    for parent, tags in ((e, TEXTS[e.tag]) for e in root.iter(*TEXTS)):
        for tag in tags:
            _check_languages(parent, tag, default, languages, problem)
    folder = os.path.dirname(os.path.abspath(collection.path))
    for media in root.iter("media"):
        for attribute in ("src", "captions"):
            if media.get(attribute) is not None:
                relative = _relative_file(media, attribute, folder, problem)
                if relative and relative.lower().endswith(".svg"):
                    _check_svg(media, attribute, os.path.join(folder, relative), problem)
                if relative:
                    collection.media.append(relative)

    def warn(element, message, attribute=None):
        collection.warnings.append(Problem(*_at(element, lines, attribute), message))

    collection.media += check_theme(root.find("settings/theme"), folder, _relative_file, _check_svg, problem, warn)
    for coin in root.iter("coin"):
        sides = [f.get("side") for f in coin.findall("face")]
        for side in set(sides):
            if sides.count(side) > 1:
                problem(coin, f"coin {coin.get('id')!r} has two {side} faces")
        for face in coin.findall("face"):
            source = face_source(coin, face, folder, problem)
            if source:
                collection.faces.append(source)
                size = face_size(source, face, problem)
                for hotspot in face.findall("hotspot"):
                    _check_hotspot(hotspot, size, face_offers(source), problem)
                _count_hotspots(face, collection, lines)
    return problems


def _untranslated(languages):
    """A warning for each offered language that lacks some of the kiosk's own words (buttons,
    labels: ``UI_WORDS``), which the kiosk then shows in English."""
    with open(UI_WORDS, encoding="utf-8") as f:
        words = json.load(f)
    for lang in languages:
        missing = [key for key in words["en"] if key not in words.get(lang, {})]
        if not missing:
            continue
        if lang not in words:
            what = f"the kiosk has no words in {lang!r}: its {len(missing)} buttons and labels will be in English"
        else:
            shown = ", ".join(missing[:5]) + (", ..." if len(missing) > 5 else "")
            what = f"{len(missing)} of the kiosk's words have no {lang!r} version and will be in English ({shown})"
        yield f"{what}; add them to web/kiosk/strings.json"


def _check_languages(parent, tag, default, languages, problem):
    texts = parent.findall(tag)
    if not texts:
        return
    seen = {}
    for text in texts:
        lang = text.get(XML_LANG)
        if lang in seen:
            problem(text, f"<{tag}> in {lang!r} is given twice")
        elif lang not in languages:
            problem(text, f"<{tag}> in {lang!r}, which is not among the languages offered ({' '.join(languages)})")
        seen[lang] = text
    if default not in seen:
        where = parent.get("id") or parent.tag
        problem(texts[0], f"<{tag}> of {where} has no text in the default language {default!r}")


def _relative_file(element, attribute, folder, problem):
    """The file an attribute names, relative to the collection's folder, or None."""
    value = element.get(attribute)
    full = os.path.realpath(os.path.join(folder, value))
    if not full.startswith(os.path.realpath(folder) + os.sep):
        problem(element, f"{attribute}={value!r} lies outside the collection's folder", attribute)
        return None
    if not os.path.isfile(full):
        problem(element, f"{attribute}={value!r}: no such file", attribute)
        return None
    return os.path.relpath(full, os.path.realpath(folder))


# Past this many, rings cover a coin and visitors no longer find the stories.
HOTSPOTS_PER_FACE = 100


def _count_hotspots(face, collection, lines):
    count = len(face.findall("hotspot"))
    if count > HOTSPOTS_PER_FACE:
        collection.warnings.append(Problem(*_at(face, lines), f"this face has {count:,} hotspots; more than "
                                           f"{HOTSPOTS_PER_FACE} crowd the coin: group them, or move some to the "
                                           "description"))


# What would run in a browser that opens an SVG by itself.
_SVG_SCRIPT = etree.XPath("//*[local-name()='script' or local-name()='foreignObject' or local-name()='iframe' "
                          "or local-name()='embed' or local-name()='object' or local-name()='handler']"
                          " | //@*[starts-with(translate(local-name(), 'ON', 'on'), 'on')]"
                          " | //@*[contains(translate(., 'JAVSCRIPT', 'javscript'), 'javascript:')]")


def _check_svg(element, attribute, path, problem):
    """An SVG holding script (elements, event handlers or javascript: links) is refused: opened by itself, it runs."""
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)
    try:
        found = _SVG_SCRIPT(etree.parse(path, parser))
    except (etree.XMLSyntaxError, OSError) as e:
        problem(element, f"{attribute}={element.get(attribute)!r}: not a readable SVG ({e})", attribute)
        return
    if found:
        first = found[0]
        if isinstance(first, etree._ElementUnicodeResult):  # an attribute
            node, what = first.getparent(), f"{etree.QName(first.attrname).localname}="
        else:
            node, what = first, f"<{etree.QName(first).localname}>"
        problem(element, f"{attribute}={element.get(attribute)!r} holds script ({what} on line {node.sourceline}); "
                         "the kiosk shows no script: save the SVG without it", attribute)


def _check_hotspot(hotspot, size, offers, problem):
    region = hotspot[0]
    name = hotspot.get("id")
    if region.tag == "circle":
        x, y, r = (float(region.get(k)) for k in ("x", "y", "r"))
        corners = [(x - r, y - r), (x + r, y + r)]
    elif region.tag == "rect":
        x, y, w, h = (float(region.get(k)) for k in ("x", "y", "width", "height"))
        corners = [(x, y), (x + w, y + h)]
    else:
        corners = [tuple(float(v) for v in p.split(",")) for p in region.get("points").split()]
    if size and not all(0 <= px <= size[0] and 0 <= py <= size[1] for px, py in corners):
        problem(region, f"hotspot {name!r} reaches outside its face ({size[0]}x{size[1]} px)")
    show = hotspot.find("show")
    if show is None:
        return
    if show.get("light"):
        lx, ly, lz = (float(v) for v in show.get("light").split())
        if lz <= 0 or (lx * lx + ly * ly + lz * lz) < 1e-12:
            problem(show, f"hotspot {name!r}: the light must point toward the viewer (z > 0)", "light")
    if show.get("center") and size:
        cx, cy = (float(v) for v in show.get("center").split())
        if not (0 <= cx <= size[0] and 0 <= cy <= size[1]):
            problem(show, f"hotspot {name!r}: the view's center lies outside its face", "center")
    if show.get("params"):
        _check_show_params(show, name, problem)
    _check_show_layers(show, name, offers, problem)


def _check_show_layers(show, name, offers, problem):
    """A show's map and band are the face's ((maps, bands) it ``offers``); a map is drawn by mode="map"."""
    maps, bands = offers
    layer, band = show.get("layer"), show.get("band")
    if layer and show.get("mode") != "map":
        problem(show, f'hotspot {name!r}: layer= names the map that mode="map" draws', "layer")
    elif show.get("mode") == "map" and not layer:
        problem(show, f'hotspot {name!r}: mode="map" needs layer=, the map to draw', "mode")
    elif layer and layer not in maps:
        have = f"maps: {', '.join(maps)}" if maps else "no maps: layers= on its source"
        problem(show, f"hotspot {name!r}: the face has no map {layer!r} ({have})", "layer")
    if band and band not in bands:
        have = f"bands: {', '.join(bands)}" if bands else "no bands: a <band> in its source"
        problem(show, f"hotspot {name!r}: the face has no band {band!r} ({have})", "band")


def _check_show_params(show, name, problem):
    """A show's params belong to its mode: known names, numbers in range (``modes.mode_params``)."""
    if not show.get("mode"):
        problem(show, f"hotspot {name!r}: params need a mode to belong to", "params")
        return
    try:
        mode_params(get_mode(show.get("mode")), parse_params(show.get("params").split()))
    except (KeyError, ValueError) as e:
        problem(show, f"hotspot {name!r}: {e.args[0]}", "params")
