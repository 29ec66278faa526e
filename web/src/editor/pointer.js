// JSON pointers (RFC 6901) into plain objects: read, write and delete a field by pointer,
// and relate two pointers.
const parse = (ptr) => (ptr === '' || ptr === '/' ? [] : ptr.slice(1).split('/').map((t) => t.replace(/~1/g, '/').replace(/~0/g, '~')));

export function getAt(obj, ptr) {
  let cur = obj;
  for (const t of parse(ptr)) {
    if (cur === null || typeof cur !== 'object') return undefined;
    cur = cur[t];
  }
  return cur;
}

// Sets the field, creating objects (or arrays for numeric tokens) on the way; `undefined`
// deletes it (the server then uses its default).
export function setAt(obj, ptr, value) {
  const toks = parse(ptr);
  let cur = obj;
  for (let i = 0; i < toks.length - 1; ++i) {
    const t = toks[i];
    if (cur[t] === null || typeof cur[t] !== 'object') {
      if (value === undefined) return;
      cur[t] = /^\d+$/.test(toks[i + 1]) ? [] : {};
    }
    cur = cur[t];
  }
  const last = toks[toks.length - 1];
  if (value === undefined) {
    if (Array.isArray(cur)) cur[last] = undefined;
    else delete cur[last];
  } else cur[last] = value;
}

// Whether a is b or one of its ancestors ("/sensor" covers "/sensor/p_d").
export function covers(a, b) {
  if (a === '/' || a === '') return true;
  return b === a || b.startsWith(a + '/');
}

// Whether one of the two pointers covers the other.
export const related = (a, b) => covers(a, b) || covers(b, a);

export function parents(ptr) {
  const out = [];
  let p = ptr;
  while (p.lastIndexOf('/') > 0) {
    p = p.slice(0, p.lastIndexOf('/'));
    out.push(p);
  }
  return out;
}
