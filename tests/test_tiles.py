import cv2
import numpy as np

from relume.core.imageio import image_bytes, opencv_order
from relume.face.deepzoom import grid, present, tile_box


def test_tile_boxes_carry_the_overlap_inside_the_level():
    assert grid(600, 300, 256) == (3, 2)
    assert tile_box(0, 0, 600, 300, 256, 1) == (0, 0, 257, 257)
    assert tile_box(1, 1, 600, 300, 256, 1) == (255, 255, 513, 300)
    assert tile_box(2, 0, 600, 300, 256, 1) == (511, 0, 600, 257)


def test_tiles_wholly_outside_the_mask_are_absent():
    mask = np.zeros((512, 512), bool)
    mask[10:100, 10:100] = True
    have = present(mask, 128, 1)
    assert have.sum() == 1 and have[0, 0]
    mask[:, 128] = True  # touches column 0 only through its one-pixel overlap
    have = present(mask, 128, 1)
    assert have[:, 0].all() and have[:, 1].all() and not have[:, 2].any()


def test_jpeg_tiles_carry_huffman_tables_fitted_to_them():
    # Standard tables are half the bytes of a small tile; fitted ones change no pixel.
    rng = np.random.default_rng(3)
    tile = (np.linspace(0, 255, 64 * 64 * 3).reshape(64, 64, 3) + rng.normal(0, 8, (64, 64, 3))).clip(0, 255)
    tile = tile.astype(np.uint8)
    fitted = image_bytes(tile, "jpg", quality=90)
    ok, standard = cv2.imencode(".jpg", tile[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, 90,
                                                          cv2.IMWRITE_JPEG_SAMPLING_FACTOR,
                                                          cv2.IMWRITE_JPEG_SAMPLING_FACTOR_444])
    decode = lambda data: cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    assert len(fitted) < 0.9 * len(standard)
    assert np.array_equal(decode(fitted), decode(standard.tobytes()))


def test_a_tile_s_image_reaches_opencv_in_its_channel_order():
    tile = np.random.default_rng(4).integers(0, 256, (40, 30, 9), np.uint8)  # three images of three planes
    for first in (0, 3, 6):
        image = tile[..., first : first + 3]
        bgr = opencv_order(image)
        assert bgr.flags.c_contiguous and np.array_equal(bgr, image[..., ::-1])
    stored = np.ascontiguousarray(tile[..., 3:6][..., ::-1])
    assert np.shares_memory(opencv_order(stored[..., ::-1]), stored)  # already BGR bytes: not copied
