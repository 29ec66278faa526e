// A deck.gl layer for particle clouds: one GL point per particle in a single non-instanced
// draw (round by discarding outside the point's disc). The core ScatterplotLayer draws one
// instanced quad per point, which a software renderer (SwiftShader, headless Chromium)
// runs at about 30 µs per instance: 20k particles were ~1.5 frames/s there; as points they
// are one cheap draw. Data: binary attributes {length, attributes: {getPosition: {value:
// Float32Array (x, y), size: 2}, getColor: {value: Uint8Array (RGBA), size: 4, normalized:
// true}}}. Not pickable.
import { project32 } from '@deck.gl/core';
import { VertexLayer } from './vertex_layer.js';

const uniformBlock = `\
layout(std140) uniform particleUniforms {
  float radius;
  float pixelRatio;
} particle;
`;

const particleUniforms = {
  name: 'particle',
  vs: uniformBlock,
  fs: uniformBlock,
  uniformTypes: { radius: 'f32', pixelRatio: 'f32' },
};

const vs = `\
#version 300 es
#define SHADER_NAME particle-layer-vertex-shader
in vec2 positions;
in vec4 colors;
out vec4 vColor;
void main(void) {
  vec3 world = vec3(positions, 0.0);
  geometry.worldPosition = world;
  gl_Position = project_position_to_clipspace(world, vec3(0.0), vec3(0.0), geometry.position);
  gl_PointSize = max(1.0, 2.0 * particle.radius * particle.pixelRatio);
  vColor = colors;
}
`;

const fs = `\
#version 300 es
#define SHADER_NAME particle-layer-fragment-shader
precision highp float;
in vec4 vColor;
out vec4 fragColor;
void main(void) {
  vec2 c = gl_PointCoord * 2.0 - 1.0;
  if (dot(c, c) > 1.0) discard;
  fragColor = vColor;
  DECKGL_FILTER_COLOR(fragColor, geometry);
}
`;

export class ParticleLayer extends VertexLayer {
  getShaders() {
    return super.getShaders({ vs, fs, modules: [project32, particleUniforms] });
  }

  initializeState() {
    this.getAttributeManager().add({
      positions: { size: 2, type: 'float32', accessor: 'getPosition' },
      colors: { size: 4, type: 'unorm8', accessor: 'getColor', defaultValue: [0, 0, 0, 255] },
    });
  }

  setShaderProps(model) {
    const ratio = this.context.device?.canvasContext?.cssToDeviceRatio?.() ?? window.devicePixelRatio ?? 1;
    model.shaderInputs.setProps({ particle: { radius: this.props.radius, pixelRatio: ratio } });
  }
}
ParticleLayer.topology = 'point-list';
ParticleLayer.layerName = 'ParticleLayer';
ParticleLayer.defaultProps = {
  radius: { type: 'number', min: 0, value: 1.6 },
  getPosition: { type: 'accessor', value: (d) => d },
  getColor: { type: 'accessor', value: [0, 0, 0, 255] },
};
