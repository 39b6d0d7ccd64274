// The renderer: WebGL2 state, tile textures, and one draw per frame of the
// tiles the scheduler lists, all through web/shaders (the one copy). It knows
// no mode or layer by name: a frame brings its recipe's shader branch and each
// tile's textures in the recipe's binding order (texture unit = position).
// A neighbourhood mode's frame draws its field into a float framebuffer
// first, blurs it (blur.frag, rows then columns), then draws the tiles again
// reading both (builder/relume/face/neighbourhood.py).

import { STOPS } from './false-colour.js';

const SCALE = new Float32Array(STOPS.flat()); // the map mode's colour scale (u_scale)
// Texture units past the layers' (two at most): each sampler type on units of its own.
const TABLE_UNIT = 2;
const FIELD_UNIT = 3;
const BLURRED_UNIT = 4;
const SOURCE_UNIT = 5;

export class Renderer {
  /** canvas: an HTMLCanvasElement; shaders: {vertex, fragment, blur} GLSL ES 3.00 sources. */
  constructor(canvas, shaders) {
    const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true, premultipliedAlpha: false });
    if (!gl) throw Object.assign(new Error('This viewer needs WebGL2, which this browser does not provide.'), { noWebgl: true });
    this.gl = gl;
    this.program = link(gl, shaders.vertex, shaders.fragment);
    this.uniforms = locations(gl, this.program);
    this.quad = unitQuad(gl, gl.getAttribLocation(this.program, 'a_corner'));
    this.blurProgram = link(gl, shaders.vertex, shaders.blur);
    this.blurUniforms = locations(gl, this.blurProgram);
    this.blurQuad = unitQuad(gl, gl.getAttribLocation(this.blurProgram, 'a_corner'));
    // float framebuffers, which neighbourhood modes draw their fields into
    this.floatTargets = Boolean(gl.getExtension('EXT_color_buffer_float'));
    this.targets = null;
  }

  /**
   * An array texture of `count` layers holding one tile's images (ImageBitmaps
   * of one size) at layers `slots`; the others stay zero (their planes are
   * constants). Returns {texture, bytes}.
   */
  upload(bitmaps, slots = bitmaps.map((_, i) => i), count = bitmaps.length) {
    const gl = this.gl;
    const { width, height } = bitmaps[0];
    const texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, texture);
    gl.texStorage3D(gl.TEXTURE_2D_ARRAY, 1, gl.RGBA8, width, height, count);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
    bitmaps.forEach((bitmap, k) => {
      gl.texSubImage3D(gl.TEXTURE_2D_ARRAY, 0, 0, 0, slots[k], width, height, 1, gl.RGBA, gl.UNSIGNED_BYTE, bitmap);
    });
    for (const [key, value] of [[gl.TEXTURE_MIN_FILTER, gl.LINEAR], [gl.TEXTURE_MAG_FILTER, gl.LINEAR],
      [gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE], [gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE]]) {
      gl.texParameteri(gl.TEXTURE_2D_ARRAY, key, value);
    }
    return { texture, bytes: width * height * 4 * count };
  }

  release(texture) {
    this.gl.deleteTexture(texture);
  }

  /**
   * A float texture of a table's texels ({data: Float32Array RGBA, width,
   * height} from make(), read with texelFetch), kept while the same `key` asks.
   */
  tableTexture(key, make) {
    if (this.table?.key === key) return this.table.texture;
    const gl = this.gl;
    if (this.table) gl.deleteTexture(this.table.texture);
    const { data, width, height } = make();
    const texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, width, height);
    gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, width, height, gl.RGBA, gl.FLOAT, data);
    // float textures filter only with an extension; NEAREST keeps the texture complete without one
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    this.table = { key, texture };
    return texture;
  }

  /**
   * Draw a frame. frame: {width, height (device px), clip (mat3), shader (the
   * mode's MODE_* branch), shading (uniform values from the viewer), table
   * ({texture, grid} for a mode that relights at the normal, else null),
   * field ({shader: its FIELD_* branch, radius, taps, shadings: the
   * uniforms of each light it draws, one a channel, where not the frame's}
   * for a neighbourhood mode, else null), passes ([{shading}]: a composite's,
   * one a channel, pass k binding each tile's k-th texture; else null),
   * items: [{textures: [one per layer of the mode, in binding order], rect, uv}]}.
   */
  draw(frame) {
    const gl = this.gl;
    if (frame.passes) { // a composite: each pass its own layer (the tile's k-th texture) into its own channel
      frame.passes.forEach(({ shading }, k) => {
        const items = frame.items.map((item) => ({ ...item, textures: [item.textures[k]] }));
        this.drawTiles({ ...frame, items }, frame.shader, null, shading, k === 0, [k === 0, k === 1, k === 2, k === 0]);
      });
      return;
    }
    if (frame.field && frame.items.length) {
      const t = this.fieldTargets(frame.width, frame.height);
      for (const unit of [FIELD_UNIT, BLURRED_UNIT]) bindTexture(gl, unit, null); // no feedback into the field
      const shadings = frame.field.shadings ?? [frame.shading];
      shadings.forEach((shading, k) => {
        // several lights (detail): each into a channel of its own, the coverage with the first
        const only = shadings.length > 1 ? [k === 0, k === 1, k === 2, k === 0] : null;
        this.drawTiles(frame, frame.field.shader, t.field.framebuffer, shading, k === 0, only);
      });
      this.blur(t.field.texture, t.across.framebuffer, [1, 0], frame.field);
      this.blur(t.across.texture, t.blurred.framebuffer, [0, 1], frame.field);
      bindTexture(gl, FIELD_UNIT, t.field.texture);
      bindTexture(gl, BLURRED_UNIT, t.blurred.texture);
    }
    this.drawTiles(frame, frame.shader, null);
  }

  /** The frame's tiles through `shader` into `framebuffer` (null: the canvas), cleared first or not, into the `only` channels given. */
  drawTiles(frame, shader, framebuffer, shading = frame.shading, clear = true, only = null) {
    const gl = this.gl;
    const u = this.uniforms;
    gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
    gl.viewport(0, 0, frame.width, frame.height);
    gl.clearColor(0, 0, 0, 0);
    if (clear) gl.clear(gl.COLOR_BUFFER_BIT); // every channel: the mask is set after
    if (!frame.items.length) return;
    if (only) gl.colorMask(...only);
    gl.useProgram(this.program);
    gl.bindVertexArray(this.quad);
    gl.uniformMatrix3fv(u.u_clip, false, frame.clip);
    gl.uniform1i(u.u_mode, shader);
    gl.uniform3fv(u['u_scale[0]'], SCALE);
    for (let unit = 0; u[`u_layer${unit}`]; unit++) gl.uniform1i(u[`u_layer${unit}`], unit);
    // WebGL refuses to draw with samplers of two types on one unit, even one the branch never reads
    gl.uniform1i(u.u_table, TABLE_UNIT);
    gl.uniform1i(u.u_field, FIELD_UNIT);
    gl.uniform1i(u.u_blurred, BLURRED_UNIT);
    setShading(gl, u, shading);
    if (frame.table) {
      bindTexture(gl, TABLE_UNIT, frame.table.texture);
      gl.uniform1i(u.u_grid, frame.table.grid);
    }
    for (const item of frame.items) {
      item.textures.forEach((texture, unit) => {
        gl.activeTexture(gl.TEXTURE0 + unit);
        gl.bindTexture(gl.TEXTURE_2D_ARRAY, texture);
      });
      gl.uniform4fv(u.u_rect, item.rect);
      gl.uniform4fv(u.u_uv, item.uv);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
    }
    gl.colorMask(true, true, true, true);
  }

  /** One pass of blur.frag: `source` blurred along `step` into `framebuffer`. field: {radius, taps}. */
  blur(source, framebuffer, step, field) {
    const gl = this.gl;
    const u = this.blurUniforms;
    const { width, height } = this.targets;
    gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
    gl.viewport(0, 0, width, height);
    gl.useProgram(this.blurProgram);
    gl.bindVertexArray(this.blurQuad);
    gl.uniformMatrix3fv(u.u_clip, false, [2 / width, 0, 0, 0, 2 / height, 0, -1, -1, 1]);
    gl.uniform4fv(u.u_rect, [0, 0, width, height]);
    gl.uniform2i(u.u_step, ...step);
    gl.uniform1f(u.u_radius, field.radius);
    gl.uniform1i(u.u_taps, field.taps);
    gl.uniform1i(u.u_source, SOURCE_UNIT);
    bindTexture(gl, SOURCE_UNIT, source);
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
  }

  /** The field's three float16 framebuffers at the canvas' size: {field, across, blurred} of {texture, framebuffer}. */
  fieldTargets(width, height) {
    if (this.targets?.width === width && this.targets?.height === height) return this.targets;
    const gl = this.gl;
    for (const t of ['field', 'across', 'blurred']) {
      if (!this.targets) break;
      gl.deleteTexture(this.targets[t].texture);
      gl.deleteFramebuffer(this.targets[t].framebuffer);
    }
    const target = () => {
      const texture = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA16F, width, height);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      const framebuffer = gl.createFramebuffer();
      gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
      return { texture, framebuffer };
    };
    this.targets = { width, height, field: target(), across: target(), blurred: target() };
    return this.targets;
  }
}

function bindTexture(gl, unit, texture) {
  gl.activeTexture(gl.TEXTURE0 + unit);
  gl.bindTexture(gl.TEXTURE_2D, texture);
}

function setShading(gl, u, s) {
  gl.uniform1i(u.u_images, s.images);
  if (s.matrices.length) gl.uniformMatrix3fv(u['u_weights[0]'], false, s.matrices);
  gl.uniform3fv(u.u_bias, s.bias);
  gl.uniform1i(u.u_lrgb, s.lrgb ? 1 : 0);
  gl.uniform3fv(u.u_colour_scale, s.colourScale);
  gl.uniform3fv(u.u_colour_bias, s.colourBias);
  gl.uniform3fv(u.u_layer_scale, s.layerScale);
  gl.uniform3fv(u.u_layer_bias, s.layerBias);
  gl.uniform3fv(u.u_light, s.light);
  gl.uniform4fv(u.u_params, s.params);
}

function link(gl, vertexSource, fragmentSource) {
  const program = gl.createProgram();
  for (const [type, source] of [[gl.VERTEX_SHADER, vertexSource], [gl.FRAGMENT_SHADER, fragmentSource]]) {
    const shader = gl.createShader(type);
    gl.shaderSource(shader, source);
    gl.compileShader(shader);
    if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
      throw new Error(`shader does not compile: ${gl.getShaderInfoLog(shader)}`);
    }
    gl.attachShader(program, shader);
  }
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    throw new Error(`shaders do not link: ${gl.getProgramInfoLog(program)}`);
  }
  return program;
}

function locations(gl, program) {
  const out = {};
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const { name } = gl.getActiveUniform(program, i);
    out[name] = gl.getUniformLocation(program, name);
  }
  return out;
}

function unitQuad(gl, attribute) {
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([0, 0, 1, 0, 0, 1, 1, 1]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(attribute);
  gl.vertexAttribPointer(attribute, 2, gl.FLOAT, false, 0, 0);
  gl.bindVertexArray(null);
  return vao;
}
