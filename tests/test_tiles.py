import numpy as np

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
