"""The collection file as the editor holds it: its bytes as text (decoded as
XML reads them), a draft's text written back the same way (the byte-order
mark, the encoding its declaration names, the line ends), and a save that
replaces only the bytes the curator loaded.

A document whose text would not give back its own bytes (bytes that are not
its encoding) opens but is never saved from the editor: that would change
what the curator did not touch.
"""

import codecs
from dataclasses import dataclass
import hashlib
import os
import re
import tempfile

from ..core.atomic import locked
from ..core.errors import ContentErrors, InputError, OutputError, ReportedError
from .content import Problem, parse, read_bytes, source_text

# The marks source_text knows, in the order it tries them (UTF-32 LE starts like UTF-16 LE),
# and the codec that writes the text after each without a second mark.
BOMS = ((codecs.BOM_UTF32_LE, "utf-32-le"), (codecs.BOM_UTF32_BE, "utf-32-be"), (codecs.BOM_UTF8, "utf-8"),
        (codecs.BOM_UTF16_LE, "utf-16-le"), (codecs.BOM_UTF16_BE, "utf-16-be"))
DECLARED = re.compile(r"""<\?xml[^>]*?\bencoding\s*=\s*["']([A-Za-z0-9._-]*)["']""")
# Markup in which a character reference would not mean the character: comments, CDATA, processing
# instructions, and tags outside their quoted attribute values.
MARKUP = re.compile(r"<!--.*?(?:-->|\Z)|<!\[CDATA\[.*?(?:\]\]>|\Z)|<\?.*?(?:\?>|\Z)|<(?:[^>\"']|\"[^\"]*\"|'[^']*')*>?",
                    re.S)
QUOTED = re.compile(r"\"[^\"]*\"|'[^']*'")


class Changed(ReportedError):
    """The file on disk is no longer the one the curator loaded (another editor, another program)."""


class Unsavable(ReportedError):
    """A file the editor opens but must not write: its text would not give back its bytes."""


@dataclass(frozen=True)
class Document:
    path: str  # as the curator named it: messages say this
    data: bytes
    encoding: str  # as XML reads the bytes: 'UTF-8', 'UTF-16', 'ISO-8859-1', ...
    text: str  # without the byte-order mark
    bom: bytes = b""
    crlf: bool = False  # every line ends in CR LF: a draft's bare LF are written so too
    cannot_save: str = None  # why the editor may not write it (after the file's name), or None

    @property
    def digest(self):
        return digest(self.data)


def digest(data):
    """The hex SHA-256 of bytes: what the editor compares to tell whether a file changed."""
    return hashlib.sha256(data).hexdigest()


def read_document(path):
    """The Document at ``path``; InputError when it cannot be read."""
    data = read_bytes(path)
    encoding, text = source_text(data)
    bom = next((mark for mark, _ in BOMS if data.startswith(mark)), b"")
    document = Document(path, data, encoding, text, bom, "\r\n" in text and text.count("\n") == text.count("\r\n"))
    try:
        same = encode(document, text) == data
    except ContentErrors:
        same = False
    if same:
        return document
    why = (f"holds bytes that are not {encoding}, the encoding it is read in, so the editor cannot save it "
           "without changing them; fix them in a text editor (or name the file's encoding in its first line, "
           "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>), then reload")
    return Document(path, data, encoding, text, bom, document.crlf, why)


def encode(document, text, lenient=False):
    """The bytes of a draft's ``text`` as ``document``'s file would hold them: its byte-order mark
    (else the encoding the draft declares, else UTF-8) and its line ends. A character the encoding
    lacks becomes a character reference in text and attribute values; elsewhere it is a
    ContentErrors, or (``lenient``, for a preview) a reference all the same."""
    if document.bom and text.startswith("\ufeff"):
        text = text[1:]  # the mark is written once, from the file
    if document.crlf:
        text = re.sub(r"\r?\n", "\r\n", text)
    codec, name = _codec(document, text)
    try:
        return document.bom + text.encode(codec)
    except UnicodeEncodeError:
        if lenient:
            return document.bom + text.encode(codec, "xmlcharrefreplace")
    return document.bom + b"".join(_encoded_pieces(document.path, text, codec, name))


def _codec(document, text):
    """(Python codec, name for messages) that writes the draft."""
    if document.bom:
        return next(codec for mark, codec in BOMS if mark == document.bom), document.encoding
    declared = DECLARED.match(text)
    name = declared.group(1) if declared else "UTF-8"
    try:
        return codecs.lookup(name).name, name
    except LookupError:
        column = declared.start(1) + 1
        raise ContentErrors(document.path, [Problem(1, column, f"unknown encoding {name!r}: name UTF-8, "
                                                               "UTF-16 or ISO-8859-1")]) from None


def _encoded_pieces(path, text, codec, name):
    """The draft's bytes piece by piece: references where they mean the character, an error where they do not."""
    for start, piece, referable in _pieces(text):
        try:
            yield piece.encode(codec)
        except UnicodeEncodeError as e:
            if not referable:
                at = start + e.start
                line = text.count("\n", 0, at) + 1
                column = at - (text.rfind("\n", 0, at) + 1) + 1
                raise ContentErrors(path, [Problem(line, column, (
                    f"{text[at]!r} (U+{ord(text[at]):04X}) cannot be written in {name}, the encoding the file is "
                    "saved in, and here (in markup) no character reference can stand for it: leave it out, or save "
                    "the file as UTF-8 (encoding=\"UTF-8\" in its first line)"))]) from None
            yield piece.encode(codec, "xmlcharrefreplace")


def _pieces(text):
    """(start, piece, whether a character reference there means the character) covering ``text``."""
    at = 0
    for markup in MARKUP.finditer(text):
        yield at, text[at:markup.start()], True
        tag = markup.group()
        if tag.startswith(("<!--", "<![CDATA[", "<?")):
            yield markup.start(), tag, False
        else:
            inner = 0
            for quoted in QUOTED.finditer(tag):
                yield markup.start() + inner, tag[inner:quoted.start()], False
                yield markup.start() + quoted.start(), quoted.group(), True
                inner = quoted.end()
            yield markup.start() + inner, tag[inner:], False
        at = markup.end()
    yield at, text[at:], True


def save(path, text, loaded):
    """Write ``text`` over the file at ``path`` if it still holds the bytes whose digest is ``loaded``;
    the bytes it held go to ``NAME.bak`` beside it. Returns (new digest, backup's name).

    Changed when the file is not what was loaded; Unsavable when the editor may not save it;
    ContentErrors when the draft is not well-formed (nothing is written then)."""
    real = os.path.realpath(path)  # a link to the collection stays a link
    with locked(os.path.dirname(real)):  # another editor's save waits, then sees the new digest
        try:
            current = read_document(path)
        except InputError as e:
            raise Changed(path, f"{e.message}; it was open in the editor") from None
        if current.digest != loaded:
            raise Changed(path, "changed on disk since it was opened in the editor; reload to see those changes "
                                "(your edits are kept in the page)")
        if current.cannot_save:
            raise Unsavable(path, current.cannot_save)
        data = encode(current, text)
        tree, problems, _ = parse(path, data)
        if tree is None:
            raise ContentErrors(path, problems)
        mode = os.stat(real).st_mode & 0o7777
        backup = real + ".bak"
        try:
            write_atomically(backup, current.data, mode)
            write_atomically(real, data, mode)
        except OSError as e:
            raise OutputError(path, f"cannot write ({e.strerror}); the file is as it was") from None
    return digest(data), os.path.basename(backup)


def write_atomically(path, data, mode):
    """Write ``data`` to ``path`` through a hidden file beside it, on disk before it takes the name."""
    folder = os.path.dirname(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fchmod(f.fileno(), mode)
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    sync_folder(folder)


def sync_folder(folder):
    """The folder's entries on disk too: a rename is durable only once its folder is."""
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
