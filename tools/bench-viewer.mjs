// Viewer benchmark: bytes and requests to draw a 1920x1080 view of a face
// (fit to screen, then zoomed 4x at a corner), and the time per frame of the
// relight pass against a plain textured quad, in headless Chromium.
//
//   node tools/bench-viewer.mjs FACE        (a built face; 4096x4096 for the documented run)
//
// Prints Markdown. Frame times are medians over many frames, each finished
// with gl.finish() and a one-pixel read, measured in one page and one run.

import { launch, serve } from '../tests/browser/harness.mjs';

const FRAMES = 60;
const face = process.argv[2];
if (!face) {
  console.error('usage: node tools/bench-viewer.mjs FACE');
  process.exit(2);
}

const server = await serve(face);
const browser = await launch();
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

const timing = await page.evaluate((frames) => {
  const viewer = window.viewer;
  const gl = viewer.renderer.gl;
  const pixel = new Uint8Array(4);
  const time = (draw) => {
    const samples = [];
    for (let i = 0; i < frames; i++) {
      const t0 = performance.now();
      draw();
      gl.finish();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      samples.push(performance.now() - t0);
    }
    samples.sort((a, b) => a - b);
    return samples[Math.floor(samples.length / 2)];
  };
  const relight = time(() => viewer.frame());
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
  gl.linkProgram(program);
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.bindAttribLocation(program, 0, 'p');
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
  return { relight, quad, renderer: gl.getParameter(gl.RENDERER) };
}, FRAMES);

const info = await page.evaluate(() => ({ ...window.viewer.face, levels: window.viewer.face.levels.length }));
console.log(`node tools/bench-viewer.mjs (${new Date().toISOString().slice(0, 10)}), face ${info.width}x${info.height} `
  + `${info.basis}, ${info.format} tiles of ${info.tileSize} px, viewport 1920x1080 at devicePixelRatio 1\n`);
console.log('| view | tile requests | tile bytes |\n|---|---|---|');
console.log(`| fit to screen | ${fit.requests} | ${fit.bytes.toLocaleString('en')} |`);
console.log(`| then zoom 4x at the top-left corner (new requests) | ${zoomed.requests} | ${zoomed.bytes.toLocaleString('en')} |`);
console.log(`\nFrame time, median of ${FRAMES} (${timing.renderer}): relight pass ${timing.relight.toFixed(1)} ms, `
  + `plain textured quad ${timing.quad.toFixed(1)} ms, ratio ${(timing.relight / timing.quad).toFixed(2)}`);

await browser.close();
server.stop();

function summarise(list) {
  const urls = new Set(list.map((t) => t.url));
  if (urls.size !== list.length) throw new Error('a tile was fetched twice');
  return { requests: list.length, bytes: list.reduce((s, t) => s + t.bytes, 0) };
}
