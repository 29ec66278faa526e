// The REST client: JSON in and out, problem+json errors as ApiError (with the JSON pointer
// of the field the server names), and the bearer token. The token is asked once, when the
// server first answers 401, and kept in sessionStorage for the browser session.
const BASE = '/api/v1';
const TOKEN_KEY = 'unisat.token';

export class ApiError extends Error {
  constructor(status, problem) {
    super(problem?.detail || problem?.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem ?? {};
    this.pointer = problem?.pointer ?? null;
  }
}

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || '';
}

let asking = null;
// Shows the token dialog (once at a time) and resolves when a token was entered.
function askToken(reason) {
  if (asking) return asking;
  asking = new Promise((resolve, reject) => {
    const dlg = document.createElement('dialog');
    dlg.className = 'token-dialog';
    dlg.innerHTML = `<form method="dialog">
        <h2>Access token</h2>
        <p class="reason"></p>
        <label>Bearer token <input name="token" type="password" autocomplete="off" required data-testid="token-input"></label>
        <menu><button value="cancel" type="button" data-testid="token-cancel">Cancel</button>
              <button value="ok" data-testid="token-ok">Use token</button></menu>
      </form>`;
    dlg.querySelector('.reason').textContent = reason;
    document.body.append(dlg);
    const done = (ok) => {
      const v = dlg.querySelector('input').value.trim();
      dlg.close();
      dlg.remove();
      asking = null;
      if (ok && v) {
        sessionStorage.setItem(TOKEN_KEY, v);
        resolve(v);
      } else {
        reject(new ApiError(401, { title: 'Unauthorized', detail: 'no token given' }));
      }
    };
    dlg.querySelector('form').addEventListener('submit', (e) => { e.preventDefault(); done(true); });
    dlg.querySelector('[value=cancel]').addEventListener('click', () => done(false));
    dlg.showModal();
  });
  return asking;
}

// request('GET', '/missions') -> parsed JSON (or text for non-JSON answers).
// opts: {query: {k: v}, raw: true (return the Response), headers}
export async function request(method, path, body, opts = {}) {
  for (let attempt = 0; ; ++attempt) {
    const headers = { Accept: 'application/json, application/problem+json', ...(opts.headers ?? {}) };
    const t = token();
    if (t) headers.Authorization = `Bearer ${t}`;
    let payload;
    if (body !== undefined) {
      headers['Content-Type'] = 'application/json';
      payload = typeof body === 'string' ? body : JSON.stringify(body);
    }
    const url = new URL(BASE + path, location.origin);
    for (const [k, v] of Object.entries(opts.query ?? {})) if (v !== undefined && v !== null) url.searchParams.set(k, v);
    const res = await fetch(url, { method, headers, body: payload });
    if (res.status === 401 && attempt < 3) {
      sessionStorage.removeItem(TOKEN_KEY);
      await askToken(t ? 'The server did not accept the token: give another.' : 'This server needs a token.');
      continue;
    }
    if (opts.raw && res.ok) return res;
    const type = res.headers.get('Content-Type') || '';
    const data = type.includes('json') ? await res.json().catch(() => null) : await res.text();
    if (!res.ok) throw new ApiError(res.status, typeof data === 'object' ? data : { title: res.statusText, detail: data });
    return data;
  }
}

export const get = (path, query) => request('GET', path, undefined, { query });
export const post = (path, body) => request('POST', path, body ?? {});
export const del = (path) => request('DELETE', path);
export const put = (path, body) => request('PUT', path, body ?? {});
