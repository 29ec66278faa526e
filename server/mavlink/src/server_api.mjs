// The bridge's REST client of `unisat serve` (docs/api.md): JSON in and out, the bearer
// token when one is given; a non-2xx answer throws an Error with the problem's detail.
export class ServerApi {
  constructor(base, token = null) {
    this.base = base.replace(/\/$/, '') + '/api/v1';
    this.token = token;
  }

  async call(method, path, body) {
    const headers = {};
    if (this.token) headers.Authorization = `Bearer ${this.token}`;
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    const res = await fetch(this.base + path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
    const text = await res.text();
    let data = null;
    try {
      data = text ? JSON.parse(text) : null;
    } catch {
      data = text;
    }
    if (!res.ok) {
      const e = new Error(`${method} ${path}: ${res.status} ${data?.detail ?? text}`);
      e.status = res.status;
      throw e;
    }
    return data;
  }

  get(path) { return this.call('GET', path); }
  post(path, body) { return this.call('POST', path, body); }
  put(path, body) { return this.call('PUT', path, body); }
}
