// The shared part of the map's two custom deck.gl layers (particle_layer.js, segment_layer.js):
// one luma.gl Model over the layer's attributes, non-instanced, drawn as `topology` with one
// vertex per data element, rebuilt when deck asks for it. Subclasses give getShaders(),
// initializeState() (their attributes), static `topology`, and setShaderProps(model) for
// their uniforms before each draw.
import { Layer } from '@deck.gl/core';
import { Model } from '@luma.gl/engine';

export class VertexLayer extends Layer {
  updateState(params) {
    super.updateState(params);
    if (params.changeFlags.extensionsChanged || !this.state.model) {
      this.state.model?.destroy();
      this.state.model = this._getModel();
      this.getAttributeManager().invalidateAll();
    }
  }

  draw() {
    const { model } = this.state;
    const n = this.getNumInstances();
    if (!model || !n) return;
    model.setVertexCount(n);
    this.setShaderProps(model);
    model.draw(this.context.renderPass);
  }

  setShaderProps() {}

  _getModel() {
    return new Model(this.context.device, {
      ...this.getShaders(),
      id: this.props.id,
      bufferLayout: this.getAttributeManager().getBufferLayouts(),
      topology: this.constructor.topology,
      isInstanced: false,
      vertexCount: 0,
    });
  }
}
VertexLayer.layerName = 'VertexLayer';
