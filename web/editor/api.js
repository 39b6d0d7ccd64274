// The editor's server (`relume edit`): the collection's text, validation,
// saving, media, sources and the faces' build. Every request carries the token
// from the page's address, without which the server changes nothing.

export class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

export class Api {
  /** base: the server's root URL; token: the one `relume edit` printed. */
  constructor(base, token) {
    this.base = base;
    this.token = token;
  }

  async request(path, { method = 'GET', json, body, type } = {}) {
    const headers = { 'X-Relume-Token': this.token };
    if (json !== undefined) headers['Content-Type'] = 'application/json';
    if (type) headers['Content-Type'] = type;
    const response = await fetch(new URL(path, this.base), {
      method, headers, body: json !== undefined ? JSON.stringify(json) : body, cache: 'no-store',
    });
    const reply = response.status === 204 || response.status === 202 ? {} : await response.json().catch(() => ({}));
    if (!response.ok) throw new ApiError(response.status, reply.error ?? `${path}: HTTP ${response.status}`);
    return reply;
  }

  /** {name, text, encoding, digest} of the file on disk. */
  collection() {
    return this.request('api/collection');
  }

  /** {problems, warnings} of a draft, by `relume validate`'s rules. */
  check(text) {
    return this.request('api/check', { method: 'POST', json: { text } });
  }

  /** {digest, backup, problems, warnings}; an ApiError 409 where the file changed on disk since `digest`. */
  save(text, digest) {
    return this.request('api/save', { method: 'POST', json: { text, digest } });
  }

  /** Keep `text` for the preview (/preview/ shows the site on it). */
  draft(text) {
    return this.request('api/draft', { method: 'POST', json: { text } });
  }

  /** {src} of a media file copied beside the collection. */
  media(file) {
    return this.request(`api/media?name=${encodeURIComponent(file.name)}`, { method: 'POST', body: file, type: 'application/octet-stream' });
  }

  /** {sources: [{kind, path}]}: stacks, fitted files and faces under the collection's folder. */
  sources() {
    return this.request('api/sources');
  }

  /** {digest, faces: {state, done, total, current, message}}. */
  status() {
    return this.request('api/status');
  }
}
