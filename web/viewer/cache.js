// A byte-bounded least-recently-used cache of tile textures.

export class TextureCache {
  /** maxBytes: the budget; dispose(key, value) frees what is evicted. */
  constructor(maxBytes, dispose) {
    this.maxBytes = maxBytes;
    this.dispose = dispose;
    this.entries = new Map(); // insertion order = use order, oldest first
    this.bytes = 0;
  }

  has(key) {
    return this.entries.has(key);
  }

  /** The value for `key` (marking it used), or undefined. */
  get(key) {
    const entry = this.entries.get(key);
    if (!entry) return undefined;
    this.entries.delete(key);
    this.entries.set(key, entry);
    return entry.value;
  }

  /** Add a value; evicts the oldest entries not in `keep` until within budget. */
  put(key, value, bytes, keep = new Set()) {
    if (this.entries.has(key)) this.remove(key);
    this.entries.set(key, { value, bytes });
    this.bytes += bytes;
    for (const [old] of this.entries) {
      if (this.bytes <= this.maxBytes) break;
      if (old !== key && !keep.has(old)) this.remove(old);
    }
  }

  remove(key) {
    const entry = this.entries.get(key);
    if (!entry) return;
    this.entries.delete(key);
    this.bytes -= entry.bytes;
    this.dispose?.(key, entry.value);
  }

  clear() {
    for (const key of [...this.entries.keys()]) this.remove(key);
  }
}
