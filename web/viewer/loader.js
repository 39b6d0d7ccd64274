// The loader: fetches and decodes tile images, a bounded number at a time,
// cancels what the view no longer wants, retries failures with back-off, and
// reports each tile that stays broken once.
//
// A job is {key, urls}: one tile of one layer, whose images all load or fail
// together. `fetchJob(job, signal)` resolves to what the renderer uploads; the
// default fetches each URL and decodes it off the main thread.

export class TileLoader {
  /**
   * options: fetchJob(job, signal) -> Promise, onLoad(key, result),
   * onError(key, error), maxInFlight (jobs), retries, backoffMs, wait(ms, signal).
   */
  constructor(options) {
    this.fetchJob = options.fetchJob ?? fetchImages;
    this.onLoad = options.onLoad;
    this.onError = options.onError;
    this.maxInFlight = options.maxInFlight ?? 4;
    this.retries = options.retries ?? 3;
    this.backoffMs = options.backoffMs ?? 200;
    this.wait = options.wait ?? wait;
    this.queue = [];
    this.inFlight = new Map(); // key -> AbortController
    this.failed = new Set();
    this.done = new Set();
    this.idleWaiters = [];
  }

  /**
   * The jobs the view needs now, most urgent first. Queued jobs not listed are
   * dropped, running ones aborted; finished and failed ones are not fetched again.
   */
  want(jobs) {
    const keys = new Set(jobs.map((j) => j.key));
    for (const [key, controller] of this.inFlight) {
      if (!keys.has(key)) {
        controller.abort();
        this.inFlight.delete(key);
      }
    }
    this.queue = jobs.filter((j) => !this.done.has(j.key) && !this.failed.has(j.key) && !this.inFlight.has(j.key));
    this.pump();
  }

  /** Forget a loaded job (its texture was evicted): it will be fetched again if wanted. */
  forget(key) {
    this.done.delete(key);
  }

  get idle() {
    return this.queue.length === 0 && this.inFlight.size === 0;
  }

  /** Resolves when nothing is queued or in flight. */
  whenIdle() {
    if (this.idle) return Promise.resolve();
    return new Promise((resolve) => this.idleWaiters.push(resolve));
  }

  pump() {
    while (this.inFlight.size < this.maxInFlight && this.queue.length) {
      const job = this.queue.shift();
      const controller = new AbortController();
      this.inFlight.set(job.key, controller);
      this.run(job, controller);
    }
    if (this.idle) {
      for (const resolve of this.idleWaiters.splice(0)) resolve();
    }
  }

  async run(job, controller) {
    const { signal } = controller;
    let error;
    for (let attempt = 0; attempt <= this.retries; attempt++) {
      try {
        if (attempt) await this.wait(this.backoffMs * 2 ** (attempt - 1), signal);
        const result = await this.fetchJob(job, signal);
        if (signal.aborted) return release(result);
        this.finish(job.key, controller);
        this.done.add(job.key);
        this.onLoad?.(job.key, result);
        return undefined;
      } catch (e) {
        if (signal.aborted) return undefined;
        error = e;
      }
    }
    this.finish(job.key, controller);
    this.failed.add(job.key);
    this.onError?.(job.key, error);
    return undefined;
  }

  finish(key, controller) {
    if (this.inFlight.get(key) === controller) this.inFlight.delete(key);
    queueMicrotask(() => this.pump());
  }
}

/** Fetch and decode every image of a job: an array of ImageBitmaps. */
export async function fetchImages(job, signal) {
  const bitmaps = [];
  try {
    for (const blob of await Promise.all(job.urls.map((url) => fetchBlob(url, signal)))) {
      bitmaps.push(await createImageBitmap(blob, { premultiplyAlpha: 'none', colorSpaceConversion: 'none' }));
    }
    return bitmaps;
  } catch (e) {
    release(bitmaps);
    throw e;
  }
}

async function fetchBlob(url, signal) {
  const response = await fetch(url, { signal });
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return response.blob();
}

function release(result) {
  if (Array.isArray(result)) for (const b of result) b?.close?.();
}

function wait(ms, signal) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(resolve, ms);
    signal?.addEventListener('abort', () => {
      clearTimeout(timer);
      reject(new Error('aborted'));
    });
  });
}
