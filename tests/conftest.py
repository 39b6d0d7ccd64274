import contextlib
import io
import os
import signal
import subprocess
import sys
import tempfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.normpath(os.path.join(ROOT, "..", "shared", "data"))


def shared(*parts):
    """A path under ../shared/data, skipping the test where it is absent;
    under CI (``CI`` set) a missing path fails the test: a skip there would hide a regression."""
    path = os.path.join(DATA, *parts)
    if not os.path.exists(path):
        if os.environ.get("CI"):
            pytest.fail(f"shared test data not present: {path} (CI is set, so this fails rather than skips)")
        pytest.skip(f"shared test data not present: {path}")
    return path


def relume(*args, cwd=None):
    """Run the command line as a user does; returns CompletedProcess."""
    return subprocess.run([sys.executable, "-m", "relume", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def relume_here(*args):
    """The command line run in this process, as ``relume`` returns it: for tests that run a command
    many times for what it draws (a process start costs about half a second). Not for builds: their
    forked band reader must not fork pytest."""
    from relume.cli import main

    out, err = io.StringIO(), io.StringIO()
    handler = signal.getsignal(signal.SIGTERM)  # main() handles SIGTERM as an interrupt: not pytest's
    saved = os.dup(2)
    with tempfile.TemporaryFile("w+") as said:  # the command's messages go to file descriptor 2
        os.dup2(said.fileno(), 2)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    code = main([str(a) for a in args])
                except SystemExit as e:  # argparse's refusals
                    code = e.code
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            signal.signal(signal.SIGTERM, handler)
        said.seek(0)
        messages = err.getvalue() + said.read()
    return subprocess.CompletedProcess(["relume", *map(str, args)], code, out.getvalue(), messages)


def assert_refused(result, *words, tmp_path=None, before=None):
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for w in words:
        assert w in lines[0], lines[0]
    if tmp_path is not None:
        assert sorted(os.listdir(tmp_path)) == before


@pytest.fixture(scope="session")
def small_stack(tmp_path_factory):
    """A 96x96 synthetic coin, 25 dome lights, PNG, with ground truth."""
    from relume.synth.stack import SynthOptions, synth

    folder = tmp_path_factory.mktemp("stack") / "coin"
    synth(str(folder), SynthOptions(size=96, lights=25, test_lights=6, shadows=False))
    return folder


@pytest.fixture(scope="session")
def small_face(small_stack, tmp_path_factory):
    from relume.make.build import Options, build

    out = tmp_path_factory.mktemp("face") / "coin.face"
    build(str(small_stack), str(out), Options(basis="hsh3", tile_size=32, format="png"))
    return out


FIXTURE_COLLECTION = os.path.join(ROOT, "tests", "fixtures", "collection")
COLLECTION_STACKS = {"alpha-obverse": 1, "alpha-reverse": 2, "beta-obverse": 3}


def make_collection(folder):
    """The test collection (tests/fixtures/collection) with its 128 px stacks; returns its XML."""
    import shutil

    from relume.synth.stack import SynthOptions, synth

    shutil.copytree(FIXTURE_COLLECTION, folder, dirs_exist_ok=True)
    for name, seed in COLLECTION_STACKS.items():
        synth(os.path.join(folder, "stacks", name), SynthOptions(size=128, lights=16, test_lights=0, seed=seed))
    return os.path.join(folder, "collection.xml")


# A museum's look for the test collection: the demo's fonts and logo, its colours, a call in English and German.
THEME = """<theme>
      <colours ground="#0f1720" panel="#17222e" ink="#f2efe6" accent="#d9a441" line="#2c3b4c"/>
      <font role="display" src="theme/cinzel.woff2"/>
      <font role="text" src="theme/eb-garamond.woff2"/>
      <logo src="theme/logo.svg"/>
      <attract xml:lang="en">Touch to light a coin</attract>
      <attract xml:lang="de">Berühren Sie den Bildschirm</attract>
    </theme>"""


def add_theme(xml):
    """Give the collection at ``xml`` the test ``THEME``, its files copied beside it; returns ``xml``."""
    import shutil

    folder = os.path.join(os.path.dirname(xml), "theme")
    os.makedirs(folder, exist_ok=True)
    for name in ("cinzel.woff2", "eb-garamond.woff2", "logo.svg"):
        shutil.copy(os.path.join(ROOT, "kiosk-content", "demo", "theme", name), folder)
    with open(xml, encoding="utf-8") as f:
        text = f.read()
    with open(xml, "w", encoding="utf-8") as f:
        f.write(text.replace("</settings>", f"  {THEME}\n  </settings>", 1))
    return xml


def add_media(xml):
    """Give the collection at ``xml``, its first category and its first coin an image each; returns ``xml``."""
    media = '<media type="image" src="media/legend.svg"><caption xml:lang="en">{}</caption></media>'
    with open(xml, encoding="utf-8") as f:
        text = f.read()
    for before, caption in (("<settings>", "Of the cabinet"), ("</category>", "Of the room"),
                            ('<face side="obverse">', "Of the coin")):
        text = text.replace(before, media.format(caption) + before, 1)
    with open(xml, "w", encoding="utf-8") as f:
        f.write(text)
    return xml


@pytest.fixture(scope="session")
def collection_source(tmp_path_factory):
    """A pristine test collection; copy it before changing it."""
    return make_collection(str(tmp_path_factory.mktemp("collection") / "content"))


@pytest.fixture
def collection(collection_source, tmp_path):
    """A private copy of the test collection; returns its XML path."""
    import shutil

    folder = tmp_path / "content"
    shutil.copytree(os.path.dirname(collection_source), folder)
    return str(folder / "collection.xml")
