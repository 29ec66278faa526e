// Colours of the map: one stable colour per track label (a hash of the label string, so a
// label keeps its colour across ticks, reloads and between live and replay), a ramp for
// the plan candidates' values, and one fixed colour per aircraft of a team (by its index).

// FNV-1a over the label's UTF-16 code units.
function hash(s) {
  let h = 0x811c9dc5;
  for (let i = 0; i < s.length; ++i) {
    h ^= s.charCodeAt(i);
    h = Math.imul(h, 0x01000193) >>> 0;
  }
  return h >>> 0;
}

function hslToRgb(h, s, l) {
  const k = (n) => (n + h / 30) % 12;
  const a = s * Math.min(l, 1 - l);
  const f = (n) => l - a * Math.max(-1, Math.min(k(n) - 3, Math.min(9 - k(n), 1)));
  return [Math.round(f(0) * 255), Math.round(f(8) * 255), Math.round(f(4) * 255)];
}

const cache = new Map();
// [r, g, b] (0..255) of a label; saturated and mid-dark so it reads on the light map.
export function labelColor(label) {
  let c = cache.get(label);
  if (!c) {
    const h = hash(String(label));
    const hue = (h % 360);
    const light = 0.38 + ((h >>> 9) % 12) / 100; // 0.38 .. 0.49
    c = hslToRgb(hue, 0.78, light);
    cache.set(label, c);
  }
  return c;
}

export const cssColor = ([r, g, b], a = 1) => `rgba(${r}, ${g}, ${b}, ${a})`;

// A perceptual blue -> yellow ramp (viridis-like stops) for v in [0, 1].
const RAMP = [
  [68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37],
];
export function ramp(v) {
  const x = Math.min(1, Math.max(0, Number.isFinite(v) ? v : 0)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const f = x - i;
  const a = RAMP[i];
  const b = RAMP[i + 1];
  return [0, 1, 2].map((k) => Math.round(a[k] + (b[k] - a[k]) * f));
}
export const RAMP_CSS = `linear-gradient(to right, ${RAMP.map((c) => cssColor(c)).join(', ')})`;

// Fixed colours of the other map elements.
export const COLORS = {
  workspace: [40, 48, 60, 255],
  workspaceFaint: [40, 48, 60, 90], // the rectangle around a search area
  searchArea: [11, 114, 133, 255],
  outsideSearchArea: [23, 32, 44, 24],
  grid: [120, 130, 145, 50],
  prior: [90, 100, 120, 110],
  priorFill: [90, 100, 120, 14],
  poa: [138, 63, 252],  // areas shaded by POA (alpha by value): the P(all found) chart's colour
  agent: [220, 30, 60, 255],
  trail: [220, 30, 60, 150],
  ringIn: [220, 30, 60, 160],
  ringOut: [220, 30, 60, 80],
  best: [255, 90, 0, 255],
  waypoint: [255, 90, 0, 255],
  detection: [255, 200, 0, 255],
  detectionLine: [60, 40, 0, 255],
  truth: [20, 20, 20, 255],
};

// The aircraft of a team, by index (agent i -> AGENT_COLORS[i]); the first is the one agent's
// colour of a mission without a team. Eight: a team's most (Mission::kMaxAgents).
export const AGENT_COLORS = [
  [220, 30, 60], // red (COLORS.agent)
  [30, 100, 230], // blue
  [0, 150, 70], // green
  [150, 60, 210], // violet
  [235, 140, 0], // amber
  [0, 160, 175], // teal
  [140, 90, 40], // brown
  [225, 50, 175], // magenta
];
export const agentColor = (i) => AGENT_COLORS[((i % AGENT_COLORS.length) + AGENT_COLORS.length) % AGENT_COLORS.length];
