// A deck.gl layer for many thin lines of a few pixels: every segment of every path as two
// triangles in one non-instanced draw, widened in screen space in the vertex shader. The
// core PathLayer draws an instanced mesh per segment with joints, which a software renderer
// (SwiftShader, headless Chromium) runs at ~30 µs per instance; the map's ~1500 segments
// (ellipses, rings, trail, candidates, grid) were most of a frame there. No joints: lines
// of 3 px and more get square ends half their width long, so corners close. Not pickable.
import { project32 } from '@deck.gl/core';
import { VertexLayer } from './vertex_layer.js';

// paths: [{path: [[x, y], ...], color: [r, g, b, a], width: px}] -> binary data
export function segmentData(paths) {
  let n = 0;
  for (const p of paths) n += Math.max(0, (p.path?.length ?? 0) - 1);
  const vn = n * 6;
  const pos = new Float32Array(vn * 2);
  const other = new Float32Array(vn * 2);
  const side = new Float32Array(vn);
  const width = new Float32Array(vn);
  const color = new Uint8Array(vn * 4);
  let v = 0;
  // the corners of a segment a-b: (end, side); triangles (a-, a+, b-) and (b-, a+, b+)
  const CORNERS = [[0, -1], [0, 1], [1, -1], [1, -1], [0, 1], [1, 1]];
  for (const p of paths) {
    const pts = p.path ?? [];
    const [r, g, b, a = 255] = p.color;
    for (let i = 0; i + 1 < pts.length; ++i) {
      const A = pts[i];
      const B = pts[i + 1];
      if (A[0] === B[0] && A[1] === B[1]) continue;
      for (const [end, s] of CORNERS) {
        const P = end ? B : A;
        const Q = end ? A : B;
        pos[2 * v] = P[0];
        pos[2 * v + 1] = P[1];
        other[2 * v] = Q[0];
        other[2 * v + 1] = Q[1];
        side[v] = end ? -s : s; // the direction is reversed at the b end
        width[v] = p.width;
        color[4 * v] = r;
        color[4 * v + 1] = g;
        color[4 * v + 2] = b;
        color[4 * v + 3] = a;
        ++v;
      }
    }
  }
  const sub = (arr, k) => (v * k === arr.length ? arr : arr.subarray(0, v * k));
  return {
    length: v,
    attributes: {
      getPosition: { value: sub(pos, 2), size: 2 },
      getOther: { value: sub(other, 2), size: 2 },
      getSide: { value: sub(side, 1), size: 1 },
      getWidth: { value: sub(width, 1), size: 1 },
      getColor: { value: sub(color, 4), size: 4, normalized: true },
    },
  };
}

const vs = `\
#version 300 es
#define SHADER_NAME segment-layer-vertex-shader
in vec2 positions;
in vec2 others;
in float sides;
in float widths;
in vec4 colors;
out vec4 vColor;
void main(void) {
  vec3 world = vec3(positions, 0.0);
  geometry.worldPosition = world;
  vec4 p = project_position_to_clipspace(world, vec3(0.0), vec3(0.0), geometry.position);
  vec4 common_q;
  vec4 q = project_position_to_clipspace(vec3(others, 0.0), vec3(0.0), vec3(0.0), common_q);
  vec2 d = (q.xy / q.w - p.xy / p.w) * project.viewportSize;
  vec2 dir = length(d) > 0.0 ? normalize(d) : vec2(1.0, 0.0);
  vec2 normal = vec2(-dir.y, dir.x);
  float ext = widths >= 3.0 ? widths * 0.5 : 0.0;
  vec2 px = normal * sides * widths * 0.5 - dir * ext;
  gl_Position = p + vec4(project_pixel_size_to_clipspace(px) * p.w, 0.0, 0.0);
  vColor = colors;
}
`;

const fs = `\
#version 300 es
#define SHADER_NAME segment-layer-fragment-shader
precision highp float;
in vec4 vColor;
out vec4 fragColor;
void main(void) {
  fragColor = vColor;
  DECKGL_FILTER_COLOR(fragColor, geometry);
}
`;

export class SegmentLayer extends VertexLayer {
  getShaders() {
    return super.getShaders({ vs, fs, modules: [project32] });
  }

  initializeState() {
    this.getAttributeManager().add({
      positions: { size: 2, type: 'float32', accessor: 'getPosition' },
      others: { size: 2, type: 'float32', accessor: 'getOther' },
      sides: { size: 1, type: 'float32', accessor: 'getSide' },
      widths: { size: 1, type: 'float32', accessor: 'getWidth', defaultValue: 1 },
      colors: { size: 4, type: 'unorm8', accessor: 'getColor', defaultValue: [0, 0, 0, 255] },
    });
  }
}
SegmentLayer.topology = 'triangle-list';
SegmentLayer.layerName = 'SegmentLayer';
SegmentLayer.defaultProps = {
  getPosition: { type: 'accessor', value: (d) => d },
  getOther: { type: 'accessor', value: (d) => d },
  getSide: { type: 'accessor', value: 1 },
  getWidth: { type: 'accessor', value: 1 },
  getColor: { type: 'accessor', value: [0, 0, 0, 255] },
};
