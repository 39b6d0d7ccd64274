"""Arrays reused from band to band.

On these machines a fresh array per band costs more in page faults than the
arithmetic done in it, so the hot loops ask a Scratch for their buffers.
"""

import numpy as np


class Scratch:
    """Named buffers, reallocated only when the shape or type changes.

    One Scratch per thread: a buffer is valid until the next ``get`` of the
    same name.
    """

    def __init__(self):
        self._arrays = {}

    def get(self, name, shape, dtype):
        array = self._arrays.get(name)
        if array is None or array.shape != shape or array.dtype != dtype:
            array = self._arrays[name] = np.empty(shape, dtype)
        return array
