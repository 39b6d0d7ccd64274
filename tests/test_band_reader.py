"""The forked decoder of a stack's bands: what it hands over is what OpenImageIO decodes, an image
that does not decode is the caller's error, and it is never forked in the middle of a pixel read."""

import threading

import numpy as np
import pytest

from conftest import relume

from relume.core import imageio
from relume.core.errors import InputError
from relume.fit.band_reader import BandReader
from relume.fit.stack import open_stack


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reader") / "coin"
    assert relume("synth", folder, "--size", "40", "--lights", "6", "--format", "jpg", "--test-lights", "1").returncode == 0
    return open_stack(str(folder))


@pytest.mark.parametrize("decoders", [1, 4])
def test_the_bands_are_the_images_rows(stack, decoders):
    spans = [(0, 16), (16, 32), (32, 40)]
    whole = np.stack([imageio.read_image(p, 3, np.uint8) for p in stack.paths])
    with BandReader(stack.paths, stack.width, 3, np.uint8, spans, decoders) as reader:
        assert len(reader.pids) == decoders
        for k, (y0, y1) in enumerate(spans):
            assert np.array_equal(reader.band(k), whole[:, y0:y1])


def test_an_image_that_does_not_decode_is_the_callers_error(stack, tmp_path):
    broken = tmp_path / "broken.jpg"
    with open(stack.paths[0], "rb") as f:
        broken.write_bytes(f.read()[:200])
    with BandReader([str(broken)], stack.width, 3, np.uint8, [(0, 40)]) as reader:
        with pytest.raises(InputError, match="broken.jpg"):
            reader.band(0)


def test_with_decoders_sharing_the_images_the_first_that_does_not_decode_is_named(stack, tmp_path):
    paths = list(stack.paths)
    for k in (3, 5):  # in the second and third decoders' shares of six images
        broken = tmp_path / f"broken{k}.jpg"
        with open(paths[k], "rb") as f:
            broken.write_bytes(f.read()[:200])
        paths[k] = str(broken)
    with BandReader(paths, stack.width, 3, np.uint8, [(0, 40)], decoders=3) as reader:
        with pytest.raises(InputError, match="broken3.jpg"):
            reader.band(0)


def test_a_fork_waits_for_a_pixel_read_under_way(stack):
    # a child forked in the middle of another thread's read copies OpenImageIO's pool lock held and hangs
    done = threading.Event()

    def read_a_band():
        with BandReader(stack.paths, stack.width, 3, np.uint8, [(0, 40)]) as reader:
            reader.band(0)
        done.set()

    with imageio._PIXELS:  # as a thread reading pixels holds it
        reader = threading.Thread(target=read_a_band)
        reader.start()
        assert not done.wait(0.5), "forked while pixels were being read"
    assert done.wait(60)
    reader.join()
