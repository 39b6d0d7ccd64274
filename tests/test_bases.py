import json
import math
import os

import numpy as np
import pytest

from relume.core.bases import BASES, THETA_MAX, get_basis, hsh_angles
from relume.face.vectors import vectors

VECTORS = os.path.join(os.path.dirname(__file__), "vectors", "bases.json")


def design_hsh9(lx, ly, lz, theta_max=THETA_MAX):
    """The 9 terms exactly as written in shared/design.md."""
    theta = min(math.acos(lz), theta_max)
    phi = math.atan2(ly, lx) % (2 * math.pi)
    c = math.cos(theta)
    s = math.sqrt(c - c * c)
    pi = math.pi
    return [1 / math.sqrt(2 * pi), math.sqrt(6 / pi) * math.cos(phi) * s, math.sqrt(3 / (2 * pi)) * (2 * c - 1),
            math.sqrt(6 / pi) * math.sin(phi) * s, math.sqrt(30 / pi) * math.cos(2 * phi) * (c * c - c),
            math.sqrt(30 / pi) * math.cos(phi) * (2 * c - 1) * s, math.sqrt(5 / (2 * pi)) * (6 * c * c - 6 * c + 1),
            math.sqrt(30 / pi) * math.sin(phi) * (2 * c - 1) * s, math.sqrt(30 / pi) * math.sin(2 * phi) * (c * c - c)]


def random_lights(n, seed=0):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3))
    v[:, 2] = np.abs(v[:, 2]) + 1e-3
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_hsh3_matches_the_design_formulas():
    lights = random_lights(200)
    got = get_basis("hsh3").weights(lights)
    want = np.array([design_hsh9(*l) for l in lights])
    np.testing.assert_allclose(got, want, atol=1e-12)


def test_lower_orders_are_prefixes():
    lights = random_lights(50)
    full = get_basis("hsh4").weights(lights)
    for k in (1, 2, 3):
        np.testing.assert_allclose(get_basis(f"hsh{k}").weights(lights), full[:, : k * k])


def test_hsh4_is_orthonormal_on_the_hemisphere():
    # Midpoint rule over (theta, phi), with no clamp: integral of H_i H_j is delta_ij.
    nt, nphi = 400, 400
    theta = (np.arange(nt) + 0.5) * (math.pi / 2) / nt
    phi = (np.arange(nphi) + 0.5) * 2 * math.pi / nphi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    lights = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1).reshape(-1, 3)
    h = get_basis("hsh4").weights(lights, theta_max=math.pi / 2)
    area = (np.sin(t) * (math.pi / 2 / nt) * (2 * math.pi / nphi)).reshape(-1)
    gram = (h * area[:, None]).T @ h
    np.testing.assert_allclose(gram, np.eye(16), atol=2e-3)


def test_theta_is_clamped_and_phi_wrapped():
    lights = np.array([[1.0, -1e-9, 1e-6], [-1.0, -0.0001, 0.5]])
    theta, phi = hsh_angles(lights)
    assert theta[0] == pytest.approx(THETA_MAX)
    assert 0 <= phi.min() and phi.max() < 2 * math.pi
    below = get_basis("hsh3").weights([[1, 0, 1e-6]])
    at = get_basis("hsh3").weights([[math.sin(THETA_MAX), 0, math.cos(THETA_MAX)]])
    np.testing.assert_allclose(below, at, atol=1e-9)


def test_ptm_is_in_ptm_file_order():
    w = get_basis("ptm").weights([[0.3, -0.4, math.sqrt(1 - 0.25)]])[0]
    np.testing.assert_allclose(w, [0.09, 0.16, -0.12, 0.3, -0.4, 1.0])


def test_ptm_storage_order_is_what_openlime_evaluates():
    # OpenLIME's PTM weights are [1, lu, lv, lu^2, lu lv, lv^2].
    lu, lv = 0.2, 0.7
    w = get_basis("ptm").weights([[lu, lv, math.sqrt(1 - lu * lu - lv * lv)]])[0]
    np.testing.assert_allclose(w[list(get_basis("ptm").storage)], [1, lu, lv, lu * lu, lu * lv, lv * lv])


@pytest.mark.parametrize("name", sorted(vectors()))
def test_committed_vectors_are_current(name):
    """The JS and shader tests read these files (python -m relume.face.vectors tests/vectors)."""
    with open(os.path.join(os.path.dirname(VECTORS), name)) as f:
        committed = json.load(f)
    assert committed == json.loads(json.dumps(vectors()[name]))


def test_vectors_cover_every_basis():
    with open(VECTORS) as f:
        assert set(json.load(f)["bases"]) == set(BASES)


def test_unknown_basis_is_named():
    with pytest.raises(KeyError, match="hsh9"):
        get_basis("hsh9")
