// Viewer benchmark: bytes and requests to draw a 1920x1080 view of a face
// (fit to screen, then zoomed 4x at a corner), the time per frame of the
// relight pass against a plain textured quad, and what a light move costs
// (the relight uniforms on the CPU, and from setLight() to its frame drawn),
// in headless Chromium. Several faces (e.g. an rbf and an hsh3 face of one
// stack) are measured side by side, in one browser, their runs interleaved.
//
//   node tools/bench-viewer.mjs FACE [FACE...]   (built faces; 4096x4096 for the documented run)
//
// Prints Markdown. Frame times are medians over many frames, each finished
// with gl.finish() and a one-pixel read; light changes are medians over many
// moves, each from setLight() to the end of the animation frame that draws it
// (so the wait for that frame counts), measured in one page per face and one run.

import { launch, serve } from '../tests/browser/harness.mjs';

const FRAMES = 20; // per round
const MOVES = 30; // light moves per round
const ROUNDS = 3;
const faces = process.argv.slice(2);
if (!faces.length) {
  console.error('usage: node tools/bench-viewer.mjs FACE [FACE...]');
  process.exit(2);
}

const browser = await launch();
const opened = [];
for (const face of faces) opened.push(await openFace(face));
const rounds = opened.map(() => []);
for (let round = 0; round < ROUNDS; round++) { // interleaved, so that every face sees the same noise
  for (const [k, { page }] of opened.entries()) rounds[k].push(await page.evaluate(timeFrames, { frames: FRAMES, moves: MOVES }));
}

console.log(`node tools/bench-viewer.mjs (${new Date().toISOString().slice(0, 10)}), viewport 1920x1080 at devicePixelRatio 1\n`);
console.log('| face | basis | size | tiles | view | tile requests | tile bytes |\n|---|---|---|---|---|---|---|');
for (const [k, { info, fit, zoomed }] of opened.entries()) {
  const about = `| ${faces[k]} | ${info.basis} | ${info.width}x${info.height} | ${info.format}, ${info.tileSize} px`;
  console.log(`${about} | fit to screen | ${fit.requests} | ${fit.bytes.toLocaleString('en')} |`);
  console.log(`${about} | then zoom 4x at the top-left corner (new requests) | ${zoomed.requests} | ${zoomed.bytes.toLocaleString('en')} |`);
}
const renderer = rounds[0][0].renderer;
console.log(`\nMedians of ${ROUNDS * FRAMES} frames and ${ROUNDS * MOVES} light moves per face, in ${ROUNDS} interleaved rounds `
  + `(${renderer}); uniforms: the CPU time of the relight uniforms at a new light; light change: setLight() to its frame `
  + 'drawn and finished\n');
console.log('| face | basis | relight pass ms | textured quad ms | ratio | uniforms µs | light change ms | light change / first face |');
console.log('|---|---|---|---|---|---|---|---|');
const medians = rounds.map((runs) => Object.fromEntries(['relight', 'quad', 'uniforms', 'change']
  .map((key) => [key, median(runs.flatMap((r) => r[key]))])));
for (const [k, m] of medians.entries()) {
  console.log(`| ${faces[k]} | ${opened[k].info.basis} | ${m.relight.toFixed(1)} | ${m.quad.toFixed(1)} | ${(m.relight / m.quad).toFixed(2)} `
    + `| ${m.uniforms.toFixed(1)} | ${m.change.toFixed(1)} | ${(m.change / medians[0].change).toFixed(2)} |`);
}

await browser.close();
for (const { server } of opened) server.stop();

/** A face served and opened in its own page, fit then zoomed: {server, page, info, fit, zoomed}. */
async function openFace(face) {
  const server = await serve(face);
  const context = await browser.newContext({ viewport: { width: 1920, height: 1080 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const tiles = [];
  page.on('response', (response) => {
    if (!response.url().includes('_files/')) return;
    tiles.push({ url: response.url(), bytes: Number(response.headers()['content-length'] ?? 0) });
  });
  await page.goto(server.url);
  await page.waitForFunction(() => window.viewer?.face);
  await page.evaluate(() => window.viewer.whenIdle());
  const fit = summarise(tiles.splice(0));
  await page.evaluate(() => {
    const { width, height } = window.viewer.face;
    // Zoom 4 with the top-left corner of the face at the top-left of the screen.
    const scale = 4 * Math.min(1920 / width, 1080 / height);
    window.viewer.setView({ zoom: 4, center: [960 / scale, 540 / scale] });
    return window.viewer.whenIdle();
  });
  const zoomed = summarise(tiles.splice(0));
  const info = await page.evaluate(() => {
    const { basis, width, height, format, tileSize } = window.viewer.face;
    return { basis, width, height, format, tileSize };
  });
  return { server, page, info, fit, zoomed };
}

/** In the page: ms of each relight frame and plain quad, µs of the uniforms (a batch's mean), ms of each light change. */
async function timeFrames({ frames, moves }) {
  const viewer = window.viewer;
  const gl = viewer.renderer.gl;
  const pixel = new Uint8Array(4);
  const finish = () => {
    gl.finish();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  };
  // Nothing of an earlier frame (this page's or another's) still drawing when a measurement starts.
  const drained = async () => {
    finish();
    for (let k = 0; k < 2; k++) await new Promise((resolve) => requestAnimationFrame(resolve));
    finish();
  };
  const time = (draw) => {
    const samples = [];
    for (let i = 0; i < frames; i++) {
      const t0 = performance.now();
      draw();
      finish();
      samples.push(performance.now() - t0);
    }
    return samples;
  };
  // Lights over the upper hemisphere, each a move from the one before.
  const light = (i) => {
    const a = 2.39996 * i;
    const r = 0.15 + 0.8 * ((i * 0.618034) % 1);
    return [r * Math.cos(a), r * Math.sin(a)];
  };
  await drained();
  const relight = time(() => viewer.frame());
  // The uniforms alone, at a new light each time (the timer is too coarse for one: a batch).
  const batch = 1000;
  const before = viewer.objectLight;
  const t0 = performance.now();
  for (let i = 0; i < batch; i++) {
    const [x, y] = light(i);
    viewer.objectLight = [x, y, Math.sqrt(1 - x * x - y * y)];
    viewer.shading();
  }
  const uniforms = (1000 * (performance.now() - t0)) / batch;
  viewer.objectLight = before;
  await drained();
  const changes = [];
  for (let i = 0; i < moves; i++) {
    const start = performance.now();
    viewer.setLight(...light(i));
    // Called back after the viewer's own frame callback, in the same animation frame.
    await new Promise((resolve) => requestAnimationFrame(resolve));
    finish();
    changes.push(performance.now() - start);
  }
  await drained();
  // The floor: one 1920x1080 textured quad through the simplest shader.
  const vs = `#version 300 es
    in vec2 p; out vec2 uv; void main() { uv = p * 0.5 + 0.5; gl_Position = vec4(p, 0.0, 1.0); }`;
  const fs = `#version 300 es
    precision highp float; uniform sampler2D t; in vec2 uv; out vec4 c; void main() { c = texture(t, uv); }`;
  const program = gl.createProgram();
  for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    gl.attachShader(program, s);
  }
  gl.bindAttribLocation(program, 0, 'p');
  gl.linkProgram(program);
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
  const texture = gl.createTexture();
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, 1920, 1080);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  const quad = time(() => {
    gl.viewport(0, 0, 1920, 1080);
    gl.useProgram(program);
    gl.bindVertexArray(vao);
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
  });
  gl.deleteTexture(texture); // the next round makes its own; the viewer binds its state again each frame
  gl.deleteBuffer(buffer);
  gl.deleteVertexArray(vao);
  gl.deleteProgram(program);
  return { relight, quad, uniforms: [uniforms], change: changes, renderer: gl.getParameter(gl.RENDERER) };
}

function summarise(list) {
  const urls = new Set(list.map((t) => t.url));
  if (urls.size !== list.length) throw new Error('a tile was fetched twice');
  return { requests: list.length, bytes: list.reduce((s, t) => s + t.bytes, 0) };
}

function median(values) {
  return [...values].sort((a, b) => a - b)[Math.floor(values.length / 2)];
}
