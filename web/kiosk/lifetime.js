// What the app sets up on the page beyond its own elements, and undoes at its
// end: listeners on window and document, timers, intervals, animation frames.
// Each module adds them through here rather than directly, so that `end()`
// (the app's destroy) removes every one; once ended, nothing more is added.

export class Lifetime {
  /** host: where the timers and frames come from (globalThis; a fake one in tests). */
  constructor(host = globalThis) {
    this.host = host;
    this.ended = false;
    this.listeners = new Set(); // [target, type, handler, options]
    this.timeouts = new Set();
    this.intervals = new Set();
    this.frames = new Set();
  }

  /** target.addEventListener(type, handler, options) until end(); returns a function that removes it sooner. */
  listen(target, type, handler, options) {
    if (this.ended) return () => {};
    const entry = [target, type, handler, options];
    this.listeners.add(entry);
    target.addEventListener(type, handler, options);
    return () => {
      if (!this.listeners.delete(entry)) return;
      target.removeEventListener(type, handler, options);
    };
  }

  setTimeout(fn, ms) {
    if (this.ended) return null;
    const id = this.host.setTimeout(() => {
      this.timeouts.delete(id);
      fn();
    }, ms);
    this.timeouts.add(id);
    return id;
  }

  clearTimeout(id) {
    if (id === null || id === undefined) return;
    this.timeouts.delete(id);
    this.host.clearTimeout(id);
  }

  setInterval(fn, ms) {
    if (this.ended) return null;
    const id = this.host.setInterval(fn, ms);
    this.intervals.add(id);
    return id;
  }

  clearInterval(id) {
    if (id === null || id === undefined) return;
    this.intervals.delete(id);
    this.host.clearInterval(id);
  }

  requestAnimationFrame(fn) {
    if (this.ended) return null;
    const id = this.host.requestAnimationFrame((now) => {
      this.frames.delete(id);
      fn(now);
    });
    this.frames.add(id);
    return id;
  }

  cancelAnimationFrame(id) {
    if (id === null || id === undefined) return;
    this.frames.delete(id);
    this.host.cancelAnimationFrame(id);
  }

  /** Remove every listener, clear every timer, interval and frame still pending; add nothing after. */
  end() {
    this.ended = true;
    for (const [target, type, handler, options] of this.listeners) target.removeEventListener(type, handler, options);
    this.listeners.clear();
    for (const id of this.timeouts) this.host.clearTimeout(id);
    for (const id of this.intervals) this.host.clearInterval(id);
    for (const id of this.frames) this.host.cancelAnimationFrame(id);
    this.timeouts.clear();
    this.intervals.clear();
    this.frames.clear();
  }
}
