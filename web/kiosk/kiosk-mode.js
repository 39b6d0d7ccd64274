// Kiosk mode: a fixed screen (no page zoom, selection or context menu); after
// the idle timeout a countdown that any touch cancels, then everything reset
// into the attract loop, which sweeps the light over the featured coins.

import { h } from './dom.js';
import { IdleWatch } from './idle.js';
import { say } from './strings.js';

const ATTRACT_PERIOD_S = 14; // one sweep of the light around the coin
const ATTRACT_COIN_S = 28; // then the next featured coin

export class KioskMode {
  /** app: the App; idle: {timeout, countdown} in seconds. */
  constructor(app, idle) {
    this.app = app;
    const stop = (e) => e.preventDefault();
    document.addEventListener('contextmenu', stop);
    document.addEventListener('selectstart', stop);
    document.addEventListener('dragstart', stop);
    document.addEventListener('wheel', (e) => { if (e.ctrlKey) e.preventDefault(); }, { passive: false });
    document.addEventListener('keydown', (e) => { if (e.ctrlKey && ['+', '-', '=', '0'].includes(e.key)) e.preventDefault(); });
    for (const name of ['gesturestart', 'gesturechange']) document.addEventListener(name, stop);
    const meta = document.querySelector('meta[name=viewport]');
    meta?.setAttribute('content', 'width=device-width, initial-scale=1, maximum-scale=1, user-scalable=no');
    this.idle = new IdleWatch({
      ...idle,
      onWarn: (left) => this.warn(left),
      onTick: (left) => this.warn(left),
      onCancel: () => { this.app.el.idle.hidden = true; },
      onReset: () => this.reset(),
    });
    for (const name of ['pointerdown', 'keydown', 'wheel']) {
      document.addEventListener(name, () => this.touched(), { capture: true, passive: true });
    }
    this.idle.restart();
  }

  touched() {
    if (!this.app.el.attract.hidden) {
      this.stopAttract();
      this.app.go({ screen: 'home' }, { replace: true });
      // The touch that wakes the kiosk must not also press what the home screen puts under it.
      const swallow = (e) => { e.stopPropagation(); e.preventDefault(); };
      document.addEventListener('click', swallow, { capture: true, once: true });
      setTimeout(() => document.removeEventListener('click', swallow, { capture: true }), 600);
    }
    this.idle.activity();
  }

  warn(left) {
    const box = this.app.el.idle;
    box.hidden = false;
    box.replaceChildren(h('h2', say(this.app.lang, 'idleTitle')), h('p', `${say(this.app.lang, 'idleBody')} ${left} ${say(this.app.lang, 'seconds')}`, 'countdown'));
  }

  /** Back to the start: every state reset, then the attract loop. */
  reset() {
    this.app.el.idle.hidden = true;
    this.app.stopAnimation();
    this.app.lang = this.app.model.defaultLanguage;
    if (this.app.viewer.camera) this.app.viewer.setView(this.app.viewer.camera.home());
    this.app.viewer.setLight(...this.app.viewer.options.light); // the light it started with
    this.app.go({ screen: 'home' }, { replace: true });
    this.attract();
  }

  attract() {
    const featured = this.app.model.featured.filter((id) => this.app.model.coin.get(id));
    if (!featured.length) return;
    const box = this.app.el.attract;
    box.hidden = false;
    box.replaceChildren(h('p', say(this.app.lang, 'attract'), 'attract-call'));
    this.app.root.classList.add('attracting');
    const begin = performance.now();
    let shown = -1;
    const step = (now) => {
      const s = (now - begin) / 1000;
      const index = Math.floor(s / ATTRACT_COIN_S) % featured.length;
      if (index !== shown) {
        shown = index;
        this.app.render({ screen: 'coin', coin: featured[index], side: 'obverse' });
      }
      const a = (2 * Math.PI * s) / ATTRACT_PERIOD_S;
      this.app.viewer.setLight(0.75 * Math.cos(a), 0.75 * Math.sin(a));
      this.attracting = requestAnimationFrame(step);
    };
    this.attracting = requestAnimationFrame(step);
  }

  stopAttract() {
    cancelAnimationFrame(this.attracting);
    this.attracting = null;
    this.app.el.attract.hidden = true;
    this.app.root.classList.remove('attracting');
  }
}
