"""Relighting bases: the one reference for how a light becomes plane weights.

A basis turns light directions into one weight per term; a face stores, per
pixel, one coefficient per term (and per colour channel, or a luminance term
set plus a colour for LRGB). The viewer, ``relume render`` and the shader
parity tests all take their weights from here (``reference_vectors``, written
by ``relume.face.vectors`` into tests/vectors and checked by tests/test_bases.py).

Conventions (shared/design.md): lights are unit vectors, x right, y up, z
toward the camera. HSH uses theta = acos(lz) clamped to THETA_MAX and
phi = atan2(ly, lx) wrapped to [0, 2 pi). PTM is the ``.ptm`` file order
L = a0 lu^2 + a1 lv^2 + a2 lu lv + a3 lu + a4 lv + a5.

Every basis also answers ``plane_weights`` and ``plane_offsets``: the light
as a (3, planes) matrix over the stored planes and a constant colour, which
is all the shader and ``render`` take. A data-driven basis (``TableBasis``:
``rbf``, ``bln``) is such a rule read from a table in the manifest.
"""

from dataclasses import dataclass
import math

import numpy as np

# The one zenith clamp, used by the fitter, the renderer and the shader, and
# written in every manifest. Lights lower than this are evaluated as if at it.
THETA_MAX = math.pi / 2 - 0.01


@dataclass(frozen=True)
class Basis:
    """A relighting basis.

    name: 'hsh1'..'hsh4', 'ptm', 'lptm'; read only: 'yhsh1'..'yhsh4', 'yptm'.
    family: 'hsh' or 'ptm' (the Relight/OpenLIME ``type``).
    colorspace: 'rgb' (terms per colour channel), 'lrgb' (luminance terms
        times a per-pixel colour) or 'ycc' (Relight's: luminance terms plus
        a per-pixel chroma, ``YCC_CHROMA``).
    terms: number of weights per light.
    storage: term indices in the order their planes are stored, chosen so
        that Relight/OpenLIME read the same face.
    """

    name: str
    family: str
    colorspace: str
    terms: int
    storage: tuple

    def weights(self, lights, theta_max=THETA_MAX):
        """(N, terms) float64 weights for (N, 3) light directions."""
        lights = np.atleast_2d(np.asarray(lights, np.float64))
        if self.family == "hsh":
            return hsh_weights(lights, int(math.isqrt(self.terms)), theta_max)
        return ptm_weights(lights)

    @property
    def images(self):
        """How many RGB images (three planes each) one level of the face takes."""
        return self.terms // 3 + 1 if self.colorspace == "lrgb" else self.terms

    def plane_weights(self, lights, theta_max=THETA_MAX):
        """(N, 3, planes) weights over the stored planes: output channel c =
        sum_p W[c, p] * plane_p. For 'lrgb' the luminance weights sit in every
        row over planes 3.. and the colour planes 0-2 get zero: the caller
        multiplies by the colour."""
        w = self.weights(lights, theta_max)[:, list(self.storage)]
        n = len(w)
        if self.colorspace == "lrgb":
            out = np.zeros((n, 3, 3 + self.terms))
            out[:, :, 3:] = w[:, None]
            return out
        out = np.zeros((n, 3, 3 * self.terms))
        if self.colorspace == "ycc":
            out[:, :, 0::3] = w[:, None]  # image k's first channel: luminance term k, in every output
            out[:, :, 1:3] = YCC_CHROMA  # image 0's other two: Cb and Cr; the rest hold nothing
            return out
        for c in range(3):
            out[:, c, c::3] = w
        return out

    def plane_offsets(self, lights):
        """(N, 3) constant colour added to the weighted planes: a ycc face's
        chroma is centred on one half; none for the other polynomials."""
        offset = -0.5 * YCC_CHROMA.sum(axis=1) if self.colorspace == "ycc" else np.zeros(3)
        return np.tile(offset, (len(np.atleast_2d(lights)), 1))


def _ptm_storage():
    # OpenLIME evaluates PTM as [1, lu, lv, lu^2, lu lv, lv^2].
    return (5, 3, 4, 0, 2, 1)


BASES = {
    **{f"hsh{k}": Basis(f"hsh{k}", "hsh", "rgb", k * k, tuple(range(k * k))) for k in (1, 2, 3, 4)},
    "ptm": Basis("ptm", "ptm", "rgb", 6, _ptm_storage()),
    "lptm": Basis("lptm", "ptm", "lrgb", 6, _ptm_storage()),
}
# Relight's YCbCr to RGB (full range, as JPEG's; Cb and Cr centred on one
# half): rows R, G, B, columns Cb, Cr. Its 'ycc' faces (relight-cli -b yhsh,
# yptm) store one luminance term per image and the pixel's chroma in image 0.
YCC_CHROMA = np.array([[0.0, 1.402], [-0.344136, -0.714136], [1.772, 0.0]])
# Read only: Relume fits none of them, so `relume build --basis` offers none.
YCC_BASES = {f"y{name}": Basis(f"y{name}", b.family, "ycc", b.terms, b.storage)
             for name, b in BASES.items() if b.colorspace == "rgb"}


@dataclass(frozen=True)
class GreyBasis:
    """A polynomial basis fitted to a grey band (infrared, ultraviolet): one plane per term, in the
    basis' storage order, three to an image (the last padded); every output channel is the same value."""

    basis: Basis
    colorspace = "grey"

    def __getattr__(self, attr):  # name, family, terms, storage, weights: the basis' own
        if attr == "basis":
            raise AttributeError(attr)
        return getattr(self.basis, attr)

    @property
    def images(self):
        return math.ceil(self.terms / 3)

    def plane_weights(self, lights, theta_max=THETA_MAX):
        w = self.basis.weights(lights, theta_max)[:, list(self.storage)]
        out = np.zeros((len(w), 3, 3 * self.images))
        out[:, :, : self.terms] = w[:, None]
        return out

    def plane_offsets(self, lights):
        return np.zeros((len(np.atleast_2d(lights)), 3))


# OpenLIME drops the normalised RBF weights at or below this and renormalises the rest.
RBF_CUT = 0.001
TABLE_FAMILIES = {"rbf": "rbf", "bln": "bilinear"}
# Every name ``relume build --basis`` takes: the polynomials and the data-driven ones.
BASIS_NAMES = (*BASES, *TABLE_FAMILIES)


@dataclass(frozen=True, eq=False)
class TableBasis:
    """A data-driven weight rule (Relight's ``rbf`` and ``bilinear``, colour
    space 'mrgb'): a table of per-node plane weights, interpolated at the light.

    name: 'rbf': the nodes are ``lights`` (the captured ones), weighted
        exp(-|l - l_i|^2 / sigma^2) over 3D distance, normalised, those at or
        under RBF_CUT dropped and the rest renormalised (OpenLIME's rule).
        'bln': the nodes are a ``resolution`` x ``resolution`` grid over the
        hemisphere's octahedral map (node x + y * resolution), interpolated
        bilinearly.
    table: (M, planes + 1, 3) float64: per node, row 0 the constant colour
        and row 1 + p the RGB weight of plane p.
    """

    name: str
    table: np.ndarray
    lights: np.ndarray = None
    sigma: float = None
    resolution: int = None
    colorspace: str = "mrgb"

    @property
    def family(self):
        return TABLE_FAMILIES[self.name]

    @property
    def terms(self):
        return self.table.shape[1] - 1

    @property
    def storage(self):
        return tuple(range(self.terms))

    @property
    def images(self):
        return -(-self.terms // 3)

    def node_weights(self, lights):
        """(N, M) interpolation weights of the table's nodes at (N, 3) lights."""
        lights = np.atleast_2d(np.asarray(lights, np.float64))
        if self.name == "rbf":
            return rbf_node_weights(self.lights, lights, self.sigma)
        return bilinear_node_weights(lights, self.resolution)

    def at(self, lights):
        """(N, planes + 1, 3) the table interpolated at (N, 3) lights."""
        return np.einsum("nm,mpc->npc", self.node_weights(lights), self.table)

    def plane_weights(self, lights, theta_max=None):
        table = self.at(lights)[:, 1:]  # (N, planes, 3)
        out = np.zeros((len(table), 3, 3 * self.images))
        out[:, :, : self.terms] = table.transpose(0, 2, 1)
        return out

    def plane_offsets(self, lights):
        return self.at(lights)[:, 0]


def rbf_node_weights(nodes, lights, sigma):
    """(N, M) OpenLIME's RBF weights of (M, 3) ``nodes`` at (N, 3) lights.

    Distances are shifted by the nearest node's before the exponential, which
    leaves the normalised weights as they are and keeps a far light from
    underflowing to 0 / 0."""
    d2 = ((lights[:, None, :] - nodes[None]) ** 2).sum(-1)
    w = np.exp(-(d2 - d2.min(axis=1, keepdims=True)) / sigma**2)
    w /= w.sum(axis=1, keepdims=True)
    w = np.where(w > RBF_CUT, w, 0.0)
    return w / w.sum(axis=1, keepdims=True)


def octahedral(lights, resolution):
    """(N, 2) grid coordinates in [0, resolution - 1] of (N, 3) lights on the
    octahedral map rotated 45 degrees, as Relight resamples its bilinear basis."""
    s = np.abs(lights).sum(axis=1)
    x = (lights[:, 0] + lights[:, 1]) / s
    y = (lights[:, 1] - lights[:, 0]) / s
    return np.stack([(x + 1) / 2, (y + 1) / 2], axis=1) * (resolution - 1)


def octahedral_nodes(resolution):
    """(resolution^2, 3) unit light of every grid node (node x + y * resolution)."""
    g = np.arange(resolution) / (resolution - 1) * 2 - 1
    y, x = np.meshgrid(g, g, indexing="ij")
    lx, ly = ((x - y) / 2).ravel(), ((x + y) / 2).ravel()
    lights = np.stack([lx, ly, np.maximum(0.0, 1 - np.abs(lx) - np.abs(ly))], axis=1)
    return lights / np.linalg.norm(lights, axis=1, keepdims=True)


def bilinear_node_weights(lights, resolution):
    """(N, resolution^2) bilinear weights of the grid nodes around each light."""
    xy = octahedral(lights, resolution)
    cell = np.clip(np.floor(xy), 0, resolution - 2).astype(int)
    dx, dy = (xy - cell).T
    out = np.zeros((len(lights), resolution * resolution))
    rows = np.arange(len(lights))
    for ox, oy, w in ((0, 0, (1 - dx) * (1 - dy)), (1, 0, dx * (1 - dy)), (0, 1, (1 - dx) * dy), (1, 1, dx * dy)):
        np.add.at(out, (rows, cell[:, 0] + ox + (cell[:, 1] + oy) * resolution), w)
    return out


def get_basis(name):
    """The Basis called ``name``, Relight's ycc ones included (KeyError lists the known ones)."""
    try:
        return {**BASES, **YCC_BASES}[name]
    except KeyError:
        raise KeyError(f"unknown basis {name!r}; known: {', '.join([*BASES, *YCC_BASES])}") from None


def hsh_angles(lights, theta_max=THETA_MAX):
    """(theta, phi) of (N, 3) lights: zenith clamped to theta_max, phi in [0, 2 pi)."""
    z = np.clip(lights[:, 2] / np.linalg.norm(lights, axis=1), -1.0, 1.0)
    theta = np.minimum(np.arccos(z), theta_max)
    phi = np.mod(np.arctan2(lights[:, 1], lights[:, 0]), 2 * math.pi)
    return theta, phi


def hsh_weights(lights, order, theta_max=THETA_MAX):
    """Hemispherical harmonics of ``order`` (1..4): (N, order^2) weights.

    Term l(l+1)+m holds cos(|m| phi) for m < 0 and sin(m phi) for m > 0, the
    order of RTIBuilder's ``.rti`` files; the signs match the 9 terms written
    out in the design page (a factor (-1)^(|m|+1) on shifted associated
    Legendre functions without the Condon-Shortley phase).
    """
    theta, phi = hsh_angles(lights, theta_max)
    c = np.cos(theta)
    x = 2 * c - 1
    sin_x = 2 * np.sqrt(np.clip(c - c * c, 0, None))  # sqrt(1 - x^2)
    out = np.empty((len(lights), order * order))
    for l in range(order):
        for m in range(-l, l + 1):
            a = abs(m)
            norm = math.sqrt((2 * l + 1) / (2 * math.pi) * math.factorial(l - a) / math.factorial(l + a))
            value = norm * _legendre(l, a, x, sin_x)
            if a:
                trig = np.cos(a * phi) if m < 0 else np.sin(a * phi)
                value = value * math.sqrt(2) * trig * (-1) ** (a + 1)
            out[:, l * (l + 1) + m] = value
    return out


def _legendre(l, m, x, sin_x):
    """Associated Legendre P_l^m(x) without the Condon-Shortley phase."""
    pmm = np.full_like(x, float(np.prod(np.arange(1, 2 * m, 2)))) * sin_x**m
    if l == m:
        return pmm
    prev, cur = pmm, x * (2 * m + 1) * pmm
    for n in range(m + 2, l + 1):
        prev, cur = cur, ((2 * n - 1) * x * cur - (n + m - 1) * prev) / (n - m)
    return cur


def ptm_weights(lights):
    """PTM biquadratic in (lu, lv) = (lx, ly): (N, 6) in ``.ptm`` file order."""
    u, v = lights[:, 0], lights[:, 1]
    return np.stack([u * u, v * v, u * v, u, v, np.ones_like(u)], axis=1)


def vector_lights():
    """A spread of test lights: zenith, every octant, low, and below the clamp."""
    lights = [(0, 0, 1), (1, 0, 1), (0, 1, 1), (-1, 0, 1), (0, -1, 1), (1, 1, 1),
              (-1, -1, 0.3), (0.3, -0.8, 0.5), (-0.9, 0.2, 0.1), (0.6, 0.6, 0.001),
              (0.05, 0.02, 0.999), (-0.2, 0.7, 0.4)]
    lights = np.array(lights, np.float64)
    return lights / np.linalg.norm(lights, axis=1, keepdims=True)


def reference_vectors():
    """Lights -> weights for every basis, for the JS and shader tests."""
    lights = vector_lights()
    return {
        "theta_max": THETA_MAX,
        "lights": lights.round(12).tolist(),
        "bases": {
            name: {
                "terms": b.terms,
                "storage": list(b.storage),
                "weights": b.weights(lights).round(12).tolist(),
            }
            for name, b in BASES.items()
        },
    }

