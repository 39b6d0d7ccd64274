// Kiosk mode: a fixed screen (no page zoom, selection or context menu); after
// the idle timeout a countdown that any touch cancels, then everything reset
// into the attract loop (attract.js), which a touch ends.
//
// Its listeners and timers go through the app's lifetime (lifetime.js): the
// app's destroy removes them all.

import { AttractLoop } from './attract.js';
import { h } from './dom.js';
import { IdleWatch } from './idle.js';
import { say } from './strings.js';

const LOCKED_VIEWPORT = 'width=device-width, initial-scale=1, maximum-scale=1, user-scalable=no';
const SWALLOW_MS = 600; // the click of the touch that wakes the kiosk comes within this

export class KioskMode {
  /** app: the App; idle: {timeout, countdown} in seconds. */
  constructor(app, idle) {
    this.app = app;
    const { lifetime } = app;
    const stop = (e) => e.preventDefault();
    for (const name of ['contextmenu', 'selectstart', 'dragstart', 'gesturestart', 'gesturechange']) lifetime.listen(document, name, stop);
    lifetime.listen(document, 'wheel', (e) => { if (e.ctrlKey) e.preventDefault(); }, { passive: false });
    lifetime.listen(document, 'keydown', (e) => { if (e.ctrlKey && ['+', '-', '=', '0'].includes(e.key)) e.preventDefault(); });
    this.viewport = document.querySelector('meta[name=viewport]');
    this.viewportBefore = this.viewport?.getAttribute('content');
    this.viewport?.setAttribute('content', LOCKED_VIEWPORT);
    this.attract = new AttractLoop(app);
    this.idle = new IdleWatch({
      ...idle,
      timers: lifetime,
      onWarn: (left) => this.warn(left),
      onTick: (left) => this.warn(left),
      onCancel: () => { this.app.el.idle.hidden = true; },
      onReset: () => this.reset(),
    });
    for (const name of ['pointerdown', 'keydown', 'wheel']) {
      lifetime.listen(document, name, () => this.touched(), { capture: true, passive: true });
    }
    this.idle.restart();
  }

  touched() {
    if (this.attract.running) {
      this.attract.stop();
      this.app.go({ screen: 'home' }, { replace: true });
      // The touch that wakes the kiosk must not also press what the home screen puts under it.
      const swallow = (e) => { e.stopPropagation(); e.preventDefault(); };
      const unlisten = this.app.lifetime.listen(document, 'click', swallow, { capture: true, once: true });
      this.app.lifetime.setTimeout(unlisten, SWALLOW_MS);
    }
    this.idle.activity();
  }

  warn(left) {
    const { lang } = this.app;
    const box = this.app.el.idle;
    box.hidden = false;
    box.replaceChildren(h('h2', say(lang, 'idleTitle')), h('p', `${say(lang, 'idleBody')} ${left} ${say(lang, 'seconds')}`, 'countdown'));
  }

  /** Back to the start: every state reset, then the attract loop. */
  reset() {
    const { app } = this;
    app.el.idle.hidden = true;
    app.story.stopShowMe();
    app.lang = app.model.defaultLanguage;
    if (app.viewer.camera) app.viewer.setView(app.viewer.camera.home());
    app.viewer.setLight(...app.viewer.options.light); // the light it started with
    app.go({ screen: 'home' }, { replace: true });
    this.attract.start();
  }

  /** The app ends: the idle watch and the attract loop stop, the page may zoom again. */
  destroy() {
    this.idle.stop();
    this.attract.stop();
    if (this.viewportBefore === null || this.viewportBefore === undefined) this.viewport?.removeAttribute('content');
    else this.viewport.setAttribute('content', this.viewportBefore);
  }
}
