// A particle frame ({type: 'particles', t, labels: [{label, r, points: [[x, y, w], ...]}]})
// as binary attributes for the ParticleLayer: positions in a Float32Array (x, y pairs)
// and RGBA colours in a Uint8Array, one colour per label, alpha rising with r. projection:
// the map's plane (src/geo/projection.js); the positions are projected here, once per frame,
// not per drawn frame.
import { labelColor } from './colors.js';

export function particleData(frame, projection = null) {
  const labels = frame?.labels ?? [];
  let n = 0;
  for (const l of labels) n += l.points?.length ?? 0;
  const positions = new Float32Array(n * 2);
  const colors = new Uint8Array(n * 4);
  let i = 0;
  for (const l of labels) {
    const [r, g, b] = labelColor(l.label);
    const a = Math.round(35 + 185 * Math.min(1, Math.max(0, l.r ?? 0)));
    for (const p of l.points ?? []) {
      positions[2 * i] = p[0];
      positions[2 * i + 1] = p[1];
      colors[4 * i] = r;
      colors[4 * i + 1] = g;
      colors[4 * i + 2] = b;
      colors[4 * i + 3] = a;
      ++i;
    }
  }
  return {
    length: n,
    labels: labels.length,
    attributes: {
      getPosition: { value: projection ? projection.array(positions) : positions, size: 2 },
      getColor: { value: colors, size: 4, normalized: true },
    },
  };
}
