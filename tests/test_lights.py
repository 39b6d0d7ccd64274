import numpy as np
import pytest

from relume.core.errors import InputError
from relume.core.lights import basename, read_lp


def write(tmp_path, text):
    path = tmp_path / "dirs.lp"
    path.write_text(text)
    return path


def test_sloppy_capture_files_are_accepted(tmp_path):
    lp = read_lp(write(tmp_path, "3\n"
                       "C:\\Capture\\Coin 12\\img 01.jpg 0 0 2\n"
                       "/mnt/dome/img02.jpg 0.6 0 0.8\n\n"
                       "img03.jpg  -0.3   0.3  0.9  \n\n"))
    assert lp.names == ("img 01.jpg", "img02.jpg", "img03.jpg")
    np.testing.assert_allclose(np.linalg.norm(lp.directions, axis=1), 1.0)
    np.testing.assert_allclose(lp.directions[0], [0, 0, 1])
    assert lp.lines == (2, 3, 5)


def test_basename_handles_both_separators():
    assert basename("D:\\a/b\\c.tif") == "c.tif"


@pytest.mark.parametrize("text, line, words", [
    ("3\na.jpg 0 0 1\nb.jpg 0 0 1\n", 1, "says 3 lights but lists 2"),
    ("1\na.jpg 0 0 1\nb.jpg 0 0 1\n", 3, "says 1 lights but lists 2"),
    ("2\na.jpg 0 0 1\nb.jpg 0 0 0\n", 3, "zero vector"),
    ("2\na.jpg 0 0 1\nb.jpg 0.5 0.5 -0.1\n", 3, "below the horizon"),
    ("2\na.jpg 0 0 1\nb.jpg 1 0 0\n", 3, "on or below the horizon"),
    ("2\na.jpg 0 0 1\nb.jpg nan 0 1\n", 3, "not finite"),
    ("2\na.jpg 0 0 1\nb.jpg x 0 1\n", 3, "not three numbers"),
    ("2\na.jpg 0 0 1\nb.jpg 0 1\n", 3, "expected 'filename lx ly lz'"),
    ("two\na.jpg 0 0 1\n", 1, "number of lights"),
    ("2\na.jpg 0 0 1\na.jpg 0 0.1 1\n", 3, "listed twice"),
])
def test_wrong_light_files_name_the_line(tmp_path, text, line, words):
    path = write(tmp_path, text)
    with pytest.raises(InputError) as e:
        read_lp(path)
    assert e.value.line == line
    assert words in str(e.value)
    assert str(e.value).startswith(f"{path}:{line}: ")


def test_empty_light_file(tmp_path):
    with pytest.raises(InputError, match="empty"):
        read_lp(write(tmp_path, "\n\n"))


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig", "cp1252", "latin-1"])
def test_accented_names_read_in_the_encodings_capture_tools_write(tmp_path, encoding):
    path = tmp_path / "dirs.lp"
    path.write_bytes("2\nC:\\Prises\\Médaille Ø 01.jpg 0 0 1\nrevers à gauche.jpg 0.6 0 0.8\n".encode(encoding))
    assert read_lp(path).names == ("Médaille Ø 01.jpg", "revers à gauche.jpg")
