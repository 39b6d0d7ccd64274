"""Relight's table of a data-driven basis, read and written: the ``basis``
bytes of a manifest whose ``type`` is ``rbf`` or ``bilinear`` and whose
``colorspace`` is ``mrgb`` or ``mycc``.

The bytes are plane (the mean first) by node by channel: offset
(p * nodes + l) * 3 + k, the mean as byte / 255 and plane p as
(byte - 127) / materials[0].range[p - 1] (OpenLIME's src/ShaderRTI.js,
``loadBasis``; Relight's src/rti.cpp reads them the same). The nodes are the
manifest's ``lights`` for rbf (interpolated with its ``sigma``) and a
``resolution`` x ``resolution`` octahedral grid for bilinear.

An 'mrgb' table holds RGB weights and becomes a ``TableBasis`` as it is. An
'mycc' table holds weights of luminance and two chroma channels, Y, C1, C2
(``yccplanes`` planes of each), which OpenLIME's shader (``MYCC.render``)
applies with channel masks before it converts to RGB: r = Y + C1/2 - C2/2,
g = Y + C2/2, b = Y - C1/2 - C2/2. Each step is linear, so the masked rows
converted to RGB make an RGB ``TableBasis`` that every consumer evaluates
like any other.
"""

import numpy as np

from ..core.bases import TableBasis

# Rows r, g, b over columns Y, C1, C2: OpenLIME's toRgb (Relight's Color3f::toRgb).
YCC_TO_RGB = np.array([[1.0, 0.5, -0.5], [1.0, 0.0, 0.5], [1.0, -0.5, -0.5]])


def relight_planes(info):
    """How many coefficient planes a Relight manifest holds: the sum of its
    ``yccplanes`` for 'mycc' (it may not state ``nplanes``), else ``nplanes``."""
    if info.get("colorspace") == "mycc":
        ycc = [int(v) for v in info["yccplanes"]]
        if len(ycc) != 3 or min(ycc) < 0:
            raise ValueError(f"yccplanes must be three counts, not {info['yccplanes']!r}")
        return sum(ycc)
    return int(info["nplanes"])


def table_basis(info):
    """The TableBasis (RGB) of a Relight manifest with a data-driven basis;
    ValueError naming the field that does not fit."""
    nplanes = relight_planes(info)
    if info["type"] == "rbf":
        lights = np.asarray(info["lights"], np.float64)
        if lights.ndim != 1 or lights.size == 0 or lights.size % 3:
            raise ValueError(f"lights holds {lights.size} numbers, not three per light")
        lights = lights.reshape(-1, 3)
        nodes = len(lights)
    else:
        resolution = int(info["resolution"])
        if resolution < 2:
            raise ValueError(f"resolution {resolution} is not a grid (at least 2)")
        nodes = resolution * resolution
    data = np.asarray(info["basis"], np.float64)
    if data.shape != ((nplanes + 1) * nodes * 3,):
        raise ValueError(f"basis holds {data.size} numbers, but {nplanes} planes + mean over {nodes} nodes "
                         f"need {(nplanes + 1) * nodes * 3}")
    ranges = np.asarray(info["materials"][0]["range"], np.float64)[:nplanes]
    if len(ranges) != nplanes or not np.all(ranges != 0):
        raise ValueError(f"materials[0].range must hold {nplanes} non-zero numbers")
    table = data.reshape(nplanes + 1, nodes, 3)
    table = np.concatenate([table[:1] / 255, (table[1:] - 127) / ranges[:, None, None]]).transpose(1, 0, 2)
    if info["colorspace"] == "mycc":
        table = ycc_table(table, mycc_split(info["yccplanes"]))
    if info["type"] == "rbf":
        sigma = float(info["sigma"])
        if not sigma > 0:
            raise ValueError(f"sigma must be positive, not {sigma}")
        return TableBasis("rbf", table, lights=lights, sigma=sigma)
    return TableBasis("bln", table, resolution=resolution)


def mycc_split(yccplanes):
    """The plane images, counted from the first, whose three planes weigh Y,
    C1 and C2 each; the later ones weigh luminance only.

    OpenLIME's shader passes yccplanes[0] and compares the image index with
    it, so for Relight's usual layout ([12, 3, 3]: three images of Y, C1, C2
    planes, then three of luminance) every image takes the first branch and
    the chroma weights of the luminance-only planes, which Relight writes as
    zero, drop those planes. Relight's own renderer (src/rti.cpp) splits at
    yccplanes[1] and adds them to the luminance. Relume shows what OpenLIME shows.
    """
    return int(yccplanes[0])


def ycc_table(table, split):
    """(nodes, planes + 1, 3) RGB table from an 'mycc' one: the mean row as it
    is, plane p (image j = p // 3, channel c = p % 3) masked to channel c when
    j < ``split`` and to Y otherwise, then every row converted to RGB."""
    planes = table.shape[1] - 1
    masks = np.zeros((planes + 1, 3))
    masks[0] = 1
    for p in range(planes):
        masks[p + 1, p % 3 if p // 3 < split else 0] = 1
    return np.einsum("rc,mpc->mpr", YCC_TO_RGB, table * masks)


def openlime_table(basis, material):
    """Relight's ``materials`` and, for a data-driven basis, its table:
    ``basis`` as bytes, plane (mean first) by node by channel, the mean as
    byte / 255 and plane p as (byte - 127) / materials[0].range[p];
    ``sigma`` (and the top level's ``lights``) for rbf, ``resolution`` for bilinear."""
    if not isinstance(basis, TableBasis):
        return {"materials": [material]}
    table = basis.table.transpose(1, 0, 2)  # (planes + 1, nodes, 3)
    peak = np.abs(table[1:]).max(axis=(1, 2))
    ranges = _four_digits_down(127 / np.where(peak > 0, peak, 1))
    data = np.concatenate([table[:1] * 255, 127 + table[1:] * ranges[:, None, None]])
    out = {"materials": [{**material, "range": ranges.tolist()}],
           "basis": np.clip(np.rint(data), 0, 255).astype(int).ravel().tolist()}
    if basis.name == "rbf":  # its nodes are the top level's lights: the rule's own, whatever the source's
        out.update(sigma=basis.sigma, lights=[round(float(v), 6) for v in basis.lights.ravel()])
    else:
        out["resolution"] = basis.resolution
    return out


def _four_digits_down(values):
    """Each value rounded down to four significant digits (a short number that still fits)."""
    step = 10.0 ** (np.floor(np.log10(values)) - 3)
    return np.floor(values / step) * step
