// The face page (face.html): one face in a full-window viewer, the face that
// `relume serve FACE` serves, or the manifest named by `?face=URL`. The viewer
// says what failed in a visitor's words; the technical detail goes to the console.

import { Viewer } from './viewer/index.js';

const face = new URLSearchParams(location.search).get('face') ?? 'face/info.json';
const viewer = new Viewer(document.getElementById('viewer'));
window.viewer = viewer; // for the console and the browser tests
viewer.on('error', (e) => {
  if (e.tile) console.warn(`Relume: tile ${e.tile} failed, retrying: ${e.message}`);
  else console.error(`Relume: cannot open ${face}: ${e.message}`);
});
viewer.open(face).catch(() => {}); // reported through 'error' above
