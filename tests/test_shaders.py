"""Shader parity: web/shaders rendered with moderngl (headless EGL) on the
tiles of built faces match ``relume render`` of the same light, level and mode."""

import os

import numpy as np
import pytest

from relume.core.imageio import read_tile
from relume.face.atnormal import grid_size, uniform_table
from relume.face.deepzoom import tile_box, tile_path
from relume.face.false_colour import STOPS
from relume.face.manifest import map_view, read_face
from relume.face.modes import MODES, mode_params
from relume.face.neighbourhood import detail_lights, taps
from relume.face.render import render
from relume.face.uniforms import shader_uniforms
from relume.make.build import Options, build

from conftest import ROOT, shared

moderngl = pytest.importorskip("moderngl", reason="moderngl is a test dependency (pip install -e .[test])")

SHADERS = os.path.join(ROOT, "web", "shaders")
MAX_IMAGES = 16
TABLE_UNIT, FIELD_UNIT, BLURRED_UNIT, SOURCE_UNIT = 2, 3, 4, 5  # after the layers' units, as the viewer's
LIGHTS = [(0, 0, 1), (0.6, 0.3, 0.74), (-0.5, -0.7, 0.5), (0.95, 0.05, 0.3), (-0.2, 0.9, 0.1)]


@pytest.fixture(scope="module")
def gl():
    ctx = moderngl.create_standalone_context(backend="egl")
    quad = ctx.buffer(np.array([0, 0, 1, 0, 0, 1, 1, 1], "f4").tobytes())
    out = {"ctx": ctx}
    with open(os.path.join(SHADERS, "tile.vert")) as v:
        vertex = v.read()
    for name in ("relight", "blur"):
        with open(os.path.join(SHADERS, f"{name}.frag")) as f:
            out[name] = ctx.program(vertex_shader=vertex, fragment_shader=f.read())
        out[f"{name}_vao"] = ctx.vertex_array(out[name], [(quad, "2f", "a_corner")])
    yield out
    ctx.release()


@pytest.fixture(scope="module", params=["hsh3", "hsh4", "ptm", "lptm", "hsh1", "rbf", "bln"])
def face(request, small_stack, tmp_path_factory):
    out = tmp_path_factory.mktemp("parity") / f"{request.param}.face"
    build(str(small_stack), str(out), Options(basis=request.param, tile_size=32, layers=("od",)))
    return read_face(str(out))


def shader_render(gl, face, light, number, mode, params=None):
    """(H, W, 4) uint8: what the viewer draws for one level, one texel per
    pixel: a neighbourhood mode's field into a float framebuffer, its blur in
    two passes, then the mode's pass, as web/viewer/renderer.js does."""
    ctx, program = gl["ctx"], gl["relight"]
    level = face.level(number)
    recipe = MODES[mode]
    set_shading(program, face, light, mode, params)
    table = table_texture(ctx, face, TABLE_UNIT) if recipe.at_normal else None
    size = (level.width, level.height)
    kept = []
    if recipe.field:
        radius = mode_params(recipe, params)["radius"]
        field, across, blurred = kept = [ctx.texture(size, 4, dtype="f2") for _ in range(3)]
        target = ctx.framebuffer(color_attachments=[field])
        lights = detail_lights(light, mode_params(recipe, params)["follow"]) if mode == "detail" else [light]
        for k, at in enumerate(lights):  # detail: each light into a channel of its own, the coverage with the first
            set_shading(program, face, at, mode, params)
            program["u_mode"].value = recipe.field[0]
            mask = (k == 0, k == 1, k == 2, k == 0) if len(lights) > 1 else (True,) * 4
            draw_tiles(gl, face, level, recipe, target, clear=k == 0, mask=mask)
        target.release()
        set_shading(program, face, light, mode, params)
        blur(gl, field, across, (1, 0), radius)
        blur(gl, across, blurred, (0, 1), radius)
        field.use(FIELD_UNIT)
        blurred.use(BLURRED_UNIT)
        program["u_mode"].value = recipe.shader
    program["u_scale"].write(STOPS.astype("f4").tobytes())
    fbo = ctx.simple_framebuffer(size, components=4)
    draw_tiles(gl, face, level, recipe, fbo)
    pixels = np.frombuffer(fbo.read(components=4), np.uint8).reshape(level.height, level.width, 4)[::-1]
    for texture in kept + ([table] if table else []):
        texture.release()
    fbo.release()
    return pixels


def blur(gl, source, target, step, radius):
    """One pass of blur.frag: ``source`` blurred along ``step`` into ``target`` (float16 textures)."""
    ctx, program = gl["ctx"], gl["blur"]
    width, height = source.size
    program["u_clip"].write(np.array([2 / width, 0, 0, 0, 2 / height, 0, -1, -1, 1], "f4").tobytes())
    program["u_rect"].value = (0, 0, width, height)
    program["u_radius"].value = radius
    program["u_taps"].value = taps(radius)
    program["u_step"].value = step
    program["u_source"].value = SOURCE_UNIT
    source.use(SOURCE_UNIT)
    fbo = ctx.framebuffer(color_attachments=[target])
    fbo.use()
    gl["blur_vao"].render(moderngl.TRIANGLE_STRIP)
    fbo.release()


def draw_tiles(gl, face, level, recipe, fbo, clear=True, mask=(True,) * 4):
    """Every present tile of ``level`` through the relight program into ``fbo``
    (cleared first or not, into the channels of ``mask``), its layers bound by position."""
    ctx, program, vao = gl["ctx"], gl["relight"], gl["relight_vao"]
    f = 2 ** (face.levels[-1].number - level.number)
    fbo.color_mask = (True,) * 4
    fbo.use()
    if clear:
        fbo.clear(0, 0, 0, 0)
    fbo.color_mask = mask  # moderngl applies a framebuffer's mask when it is used
    fbo.use()
    # image pixels -> clip space, y up (column-major mat3)
    sx, sy = 2 / (f * level.width), -2 / (f * level.height)
    program["u_clip"].write(np.array([sx, 0, 0, 0, sy, 0, -1, 1, 1], "f4").tobytes())
    size = face.tile_size
    for row, col in zip(*np.nonzero(level.present)):
        x0, y0, x1, y1 = tile_box(col, row, level.width, level.height, size, face.overlap)
        cx0, cy0 = col * size, row * size
        cx1, cy1 = min(level.width, cx0 + size), min(level.height, cy0 + size)
        textures = []
        for unit, name in enumerate(recipe.layers):  # the mode's layers by position: u_layer<unit>
            images = [read_tile(tile_path(face.path, image, level.number, col, row, face.format))
                      for image in face.layers[name].images]
            rgba = np.concatenate([np.stack(images), np.full(images[0].shape[:2] + (1,), 255, np.uint8)[None]
                                   .repeat(len(images), 0)], axis=3)
            texture = ctx.texture_array((x1 - x0, y1 - y0, len(images)), 4, np.ascontiguousarray(rgba).tobytes())
            texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
            texture.repeat_x = texture.repeat_y = False
            texture.use(unit)
            textures.append(texture)
        program["u_rect"].value = (cx0 * f, cy0 * f, cx1 * f, cy1 * f)
        w, h = x1 - x0, y1 - y0
        program["u_uv"].value = ((cx0 - x0) / w, (cy0 - y0) / h, (cx1 - x0) / w, (cy1 - y0) / h)
        vao.render(moderngl.TRIANGLE_STRIP)
        for texture in textures:
            texture.release()
    fbo.color_mask = (True,) * 4


def table_texture(ctx, face, unit):
    """The relight layer's uniforms at the grid's nodes as the viewer uploads them (atnormal.js), bound to ``unit``."""
    relight = face.layers["relight"]
    table = uniform_table(relight.basis, relight.scale, relight.bias, face.theta_max)
    rgba = np.zeros(table.shape[:2] + (4,), "f4")
    rgba[..., :3] = table
    texture = ctx.texture((table.shape[1], table.shape[0]), 4, rgba.tobytes(), dtype="f4")
    texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    texture.use(unit)
    return texture


def set_shading(program, face, light, mode, params=None):
    relight = face.layers["relight"]
    matrices, bias = shader_uniforms(face.basis, relight.scale, relight.bias, light, face.theta_max)
    padded = np.zeros((MAX_IMAGES, 3, 3), "f4")
    padded[: len(matrices)] = matrices
    program["u_weights"].write(padded.tobytes())
    program["u_bias"].value = tuple(bias)
    program["u_images"].value = len(relight.images)
    program["u_lrgb"].value = face.basis.colorspace == "lrgb"
    program["u_colour_scale"].value = tuple(relight.scale[:3])
    program["u_colour_bias"].value = tuple(relight.bias[:3])
    recipe = MODES[mode]
    plain = [face.layers[name] for name in recipe.layers if face.layers[name].basis is None]  # no weight rule
    program["u_layer_scale"].value = tuple(plain[0].scale[:3]) if plain else (1, 1, 1)
    program["u_layer_bias"].value = tuple(plain[0].bias[:3]) if plain else (0, 0, 0)
    program["u_light"].value = tuple(light)
    program["u_params"].value = recipe.uniforms(mode_params(recipe, params), face.basis.family)
    program["u_mode"].value = recipe.shader
    program["u_scale"].write(STOPS.astype("f4").tobytes())
    # every sampler on a unit of its own, as the viewer binds them: samplers of two types on one unit draw nothing
    program["u_table"].value = TABLE_UNIT
    program["u_field"].value = FIELD_UNIT
    program["u_blurred"].value = BLURRED_UNIT
    if MODES[mode].at_normal:
        program["u_grid"].value = grid_size(face.layers["relight"].basis)
    for unit in range(len(recipe.layers)):
        program[f"u_layer{unit}"].value = unit


def assert_parity(gl, face, light, number, mode, params=None):
    light = np.asarray(light, np.float64) / np.linalg.norm(light)
    face = map_view(face, "od") if mode == "map" else face
    expected = render(face, light, number, mode, params)
    got = shader_render(gl, face, light, number, mode, params)
    covered = expected[..., 3] == 255
    assert covered.any()
    diff = np.abs(got[covered].astype(int) - expected[covered].astype(int))[:, :3]
    assert diff.max() <= 1, f"{face.basis.name} {mode} level {number} light {light}: max diff {diff.max()}"
    assert (got[~covered] == 0).all()  # nothing drawn where the face stores no tile


@pytest.mark.parametrize("mode", MODES)
def test_every_mode_matches_the_numpy_renderer_for_a_spread_of_lights(gl, face, mode):
    # a neighbourhood mode's four passes take the longest: three of the lights, the grazing one kept
    for light in (LIGHTS if not MODES[mode].field else [LIGHTS[0], LIGHTS[2], LIGHTS[4]]):
        assert_parity(gl, face, light, None, mode)


@pytest.mark.parametrize("mode", [name for name, m in MODES.items() if m.params])
def test_every_mode_matches_at_other_parameters(gl, face, mode):
    # every parameter moved away from its default, each its own way
    params = {k: v * (0.5 + 0.4 * i) for i, (k, v) in enumerate(MODES[mode].params.items())}
    for light in LIGHTS[:3]:
        assert_parity(gl, face, light, None, mode, params)


def test_coarser_levels_match_too(gl, face):
    for level in face.levels[-3:-1]:
        assert_parity(gl, face, LIGHTS[1], level.number, "relight")


def test_the_openlime_sample_matches(gl):
    face = read_face(shared("openlime-hsh-sample"))
    for light in LIGHTS[:3]:
        assert_parity(gl, face, light, face.levels[-2].number, "relight")
