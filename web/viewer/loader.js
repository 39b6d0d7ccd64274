// The loader: fetches and decodes tile images, a bounded number at a time,
// cancels what the view no longer wants, and keeps retrying what fails.
//
// A job is {key, urls}: one tile of one layer. Its images are fetched one by
// one: an image that arrived is kept while a missing one is fetched again, and
// the job is handed over (onLoad) once every image is there. A failed image is
// retried after a capped, jittered exponential back-off for as long as the job
// is wanted: a kiosk whose server or Wi-Fi drops for a while fills in again by
// itself. `nudge()` brings the retries forward (the visitor moved the view or
// the light; the browser came back online; an image that had failed arrived).
//
// Progress: the loader is idle when every wanted job has loaded; it is
// stalled when it has been busy for `stallMs` without a single image arriving
// (onStall(true)), until it is idle again (onStall(false)).

import { rangeRequest } from './tarzoom.js';

export const BACKOFF = { firstMs: 500, capMs: 8000 };
export const STALL_MS = 4000;
export const REQUEST_TIMEOUT_MS = 20000; // a connection that hangs frees its slot

export class TileLoader {
  /**
   * options: fetchImage(url, signal, retry) -> Promise of what the renderer uploads,
   * onLoad(key, results), onError(key, error) (once per job, at its first
   * failure), onStall(stalled), maxInFlight (images), backoff {firstMs, capMs},
   * stallMs, clock {now, setTimeout, clearTimeout}, random () -> [0, 1).
   */
  constructor(options = {}) {
    this.fetchImage = options.fetchImage ?? fetchImage;
    this.onLoad = options.onLoad;
    this.onError = options.onError;
    this.onStall = options.onStall;
    this.maxInFlight = options.maxInFlight ?? 12;
    this.backoff = { ...BACKOFF, ...options.backoff };
    this.stallMs = options.stallMs ?? STALL_MS;
    this.clock = options.clock ?? { now: () => performance.now(), setTimeout: (f, ms) => setTimeout(f, ms), clearTimeout: (t) => clearTimeout(t) };
    this.random = options.random ?? Math.random;
    this.jobs = new Map(); // key -> state of a wanted job not yet loaded, most urgent first
    this.done = new Set();
    this.inFlight = new Set(); // AbortControllers of running fetches
    this.idleWaiters = [];
    this.stalled = false;
    this.lastProgress = 0;
    this.retryTimer = null;
    this.stallTimer = null;
  }

  /**
   * The jobs the view needs now, most urgent first. Jobs not listed are
   * dropped (their fetches aborted); loaded ones are not fetched again.
   */
  want(jobs) {
    const wasIdle = this.idle;
    const keys = new Set(jobs.map((j) => j.key));
    for (const [key, state] of this.jobs) if (!keys.has(key)) this.drop(state);
    const next = new Map();
    for (const job of jobs) {
      if (!this.done.has(job.key) && !next.has(job.key)) next.set(job.key, this.jobs.get(job.key) ?? newState(job));
    }
    this.jobs = next;
    if (wasIdle && !this.idle) this.lastProgress = this.clock.now(); // a new busy spell
    this.pump();
  }

  /** Forget a loaded job (its texture was evicted): it will be fetched again if wanted. */
  forget(key) {
    this.done.delete(key);
  }

  /**
   * Retry failed images now rather than at the end of their back-off; unless
   * `force`, no sooner than the first back-off step after their last failure
   * (a light dragged at 60 Hz must not become 60 requests a second).
   */
  nudge({ force = false } = {}) {
    this.bringForward(force);
    this.pump();
  }

  get idle() {
    return this.jobs.size === 0;
  }

  /** Resolves when every wanted job has loaded. */
  whenIdle() {
    if (this.idle) return Promise.resolve();
    return new Promise((resolve) => this.idleWaiters.push(resolve));
  }

  /** How many images the wanted jobs still lack. */
  get missing() {
    let count = 0;
    for (const state of this.jobs.values()) count += state.results.filter((r) => r === undefined).length;
    return count;
  }

  // --- internals ---

  bringForward(force) {
    for (const state of this.jobs.values()) {
      state.due = state.due.map((due, i) => (force ? 0 : Math.min(due, state.failedAt[i] + this.backoff.firstMs)));
    }
  }

  pump() {
    const now = this.clock.now();
    let nextDue = Infinity;
    for (const [key, state] of this.jobs) {
      state.results.forEach((result, i) => {
        if (result !== undefined || state.controllers[i]) return;
        if (state.due[i] > now) nextDue = Math.min(nextDue, state.due[i]);
        else if (this.inFlight.size < this.maxInFlight) this.start(key, state, i);
      });
    }
    this.clock.clearTimeout(this.retryTimer);
    this.retryTimer = nextDue < Infinity ? this.clock.setTimeout(() => this.pump(), nextDue - now) : null;
    this.watchProgress();
  }

  start(key, state, i) {
    const controller = new AbortController();
    state.controllers[i] = controller;
    this.inFlight.add(controller);
    Promise.resolve()
      .then(() => this.fetchImage(state.urls[i], controller.signal, state.attempts[i] > 0))
      .then((result) => this.arrived(key, state, i, controller, result), (error) => this.failed(key, state, i, controller, error));
  }

  arrived(key, state, i, controller, result) {
    if (!this.settle(state, i, controller)) return release([result]);
    state.results[i] = result;
    this.lastProgress = this.clock.now();
    if (state.attempts[i]) this.bringForward(false); // it failed before and came now: the server is back, try the others
    if (state.results.every((r) => r !== undefined)) {
      this.jobs.delete(key);
      this.done.add(key);
      this.onLoad?.(key, state.results);
    }
    return this.pump();
  }

  failed(key, state, i, controller, error) {
    if (!this.settle(state, i, controller)) return;
    state.attempts[i] += 1;
    state.failedAt[i] = this.clock.now();
    state.due[i] = state.failedAt[i] + this.delay(state.attempts[i]);
    if (!state.reported) {
      state.reported = true;
      this.onError?.(key, error);
    }
    this.pump();
  }

  /** Marks a fetch finished; false when its job was dropped meanwhile. */
  settle(state, i, controller) {
    this.inFlight.delete(controller);
    if (state.controllers[i] !== controller) return false;
    state.controllers[i] = null;
    return true;
  }

  /** The wait before attempt `attempts + 1`: doubling from firstMs to capMs, then jittered to 50-100 %. */
  delay(attempts) {
    const { firstMs, capMs } = this.backoff;
    return Math.min(capMs, firstMs * 2 ** (attempts - 1)) * (0.5 + 0.5 * this.random());
  }

  drop(state) {
    for (const controller of state.controllers) {
      if (!controller) continue;
      controller.abort();
      this.inFlight.delete(controller);
    }
    state.controllers.fill(null);
    release(state.results);
  }

  watchProgress() {
    this.clock.clearTimeout(this.stallTimer);
    this.stallTimer = null;
    if (this.idle) {
      this.setStalled(false);
      for (const resolve of this.idleWaiters.splice(0)) resolve();
      return;
    }
    if (this.stalled) return;
    const left = this.lastProgress + this.stallMs - this.clock.now();
    if (left <= 0) this.setStalled(true);
    else this.stallTimer = this.clock.setTimeout(() => this.watchProgress(), left);
  }

  setStalled(stalled) {
    if (stalled === this.stalled) return;
    this.stalled = stalled;
    this.onStall?.(stalled);
  }
}

function newState(job) {
  const n = job.urls.length;
  return {
    urls: job.urls, results: new Array(n).fill(undefined), controllers: new Array(n).fill(null),
    attempts: new Array(n).fill(0), due: new Array(n).fill(0), failedAt: new Array(n).fill(-Infinity), reported: false,
  };
}

/**
 * Fetch and decode one tile image off the main thread: an ImageBitmap. A
 * retry skips the HTTP cache: a versioned tile is cached as immutable, and a
 * copy that failed to decode must not be served again from there.
 */
export async function fetchImage(url, signal, retry = false) {
  const timeout = AbortSignal.timeout?.(REQUEST_TIMEOUT_MS);
  const range = rangeRequest(url); // a tarzoom tile: a byte range of its .tzb
  const response = await fetch(range.url, {
    signal: timeout && signal && AbortSignal.any ? AbortSignal.any([signal, timeout]) : signal ?? timeout, cache: retry ? 'reload' : 'default',
    headers: range.headers,
  });
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  let blob = await response.blob();
  if (range.first !== undefined && response.status !== 206) blob = blob.slice(range.first, range.last + 1); // a server that sent it all
  try {
    return await createImageBitmap(blob, { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });
  } catch (e) {
    throw new Error(`${url}: not an image the browser can decode (${e.message})`);
  }
}

function release(results) {
  if (Array.isArray(results)) for (const r of results) r?.close?.();
}
