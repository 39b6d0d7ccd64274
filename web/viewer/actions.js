// What a visitor's input does to a viewer: input.js turns pointers, the wheel
// and keys into these calls, in screen terms; the light is moved on screen,
// whatever way the coin is turned.

import { lightFromDisc, rotateLight } from './light.js';

const RADIANS = Math.PI / 180;

/** {light, lightBy, gesture, zoomAt, zoomBy, pan, rotateBy, reset} of `viewer`; reset brings back `homeLight()`. */
export function viewerActions(viewer, homeLight) {
  const screenLight = () => rotateLight(viewer.objectLight, -(viewer.camera?.view.rotation ?? 0) * RADIANS);
  const fromScreen = (light) => rotateLight(light, (viewer.camera?.view.rotation ?? 0) * RADIANS);
  const centre = () => [viewer.camera.viewport.width / 2, viewer.camera.viewport.height / 2];
  const withCamera = (f) => (...args) => { if (viewer.camera) f(...args); };
  return {
    light: ([dx, dy]) => viewer.setLight(...fromScreen(lightFromDisc(dx, dy))),
    lightBy: ([ddx, ddy]) => {
      const [x, y] = screenLight();
      viewer.setLight(...fromScreen(lightFromDisc(x + ddx, y + ddy)));
    },
    gesture: withCamera((g) => {
      const before = viewer.camera.view.rotation;
      viewer.camera.gesture(g);
      viewer.turnLight(viewer.camera.view.rotation - before);
      viewer.viewChanged();
    }),
    zoomAt: withCamera((factor, at) => { viewer.camera.zoomAt(factor, at); viewer.viewChanged(); }),
    zoomBy: withCamera((factor) => { viewer.camera.zoomAt(factor, centre()); viewer.viewChanged(); }),
    pan: withCamera(([dx, dy]) => {
      const c = centre();
      viewer.camera.set(viewer.camera.anchored(viewer.camera.view, viewer.camera.screenToImage(c), [c[0] + dx, c[1] + dy]));
      viewer.viewChanged();
    }),
    rotateBy: withCamera((degrees) => viewer.setView({ rotation: viewer.camera.view.rotation + degrees })),
    reset: withCamera(() => {
      viewer.setView(viewer.camera.home());
      viewer.setLight(...homeLight());
    }),
  };
}
