// The keys of the editor map: a tool's letter (map_tools.js), Space held to pan, Enter, Esc and
// Backspace on the polygon being clicked, Delete, Esc and the arrows on the selection, F and + / -
// for the view. Not while a field, or a dialog, has the keys.
import { TOOLS } from './map_tools.js';

const isEditable = (t) => t && (t.isContentEditable || /^(INPUT|TEXTAREA|SELECT)$/.test(t.tagName));

export function createKeys(ed, polygonTool) {
  const { ctx, st, svg, render, fit, zoomCentre, setTool } = ed;
  const { closeDraft, clearArea } = polygonTool;

  function removeSelected() {
    const sel = ctx.selected();
    const list = ctx.clusters();
    if (sel === null || !list[sel]) return;
    list.splice(sel, 1);
    ctx.select(null);
    ctx.changed('remove', sel);
    render();
  }

  function nudge(dx, dy) {
    const sel = ctx.selected();
    const c = ctx.clusters()[sel];
    if (!c) return false;
    const sp = c.spatial;
    if (sp.type === 'gaussian') sp.mean = [sp.mean[0] + dx, sp.mean[1] + dy];
    else if (sp.type === 'uniform_polygon') sp.vertices = sp.vertices.map(([x, y]) => [x + dx, y + dy]);
    else return false;
    ctx.changed('geometry', sel);
    render();
    return true;
  }

  function onKeyDown(e) {
    if (isEditable(e.target) || e.ctrlKey || e.metaKey || e.altKey) return;
    if (document.querySelector('dialog[open]')) return;
    const k = e.key;
    if (k === ' ' && (st.pointerInside || e.target === svg)) {
      e.preventDefault();
      st.spaceHeld = true;
      svg.classList.add('space');
      return;
    }
    if (st.draft) {
      if (k === 'Enter') { e.preventDefault(); closeDraft(); return; }
      if (k === 'Escape') { st.draft = null; render(); return; }
      if (k === 'Backspace' || k === 'Delete') {
        e.preventDefault();
        st.draft.pop();
        if (!st.draft.length) st.draft = null;
        render();
        return;
      }
    }
    if (k === 'Delete' || k === 'Backspace') {
      if (ctx.selected() !== null) { e.preventDefault(); removeSelected(); }
      else if (st.areaSelected) { e.preventDefault(); clearArea(); }
      return;
    }
    if (k === 'Escape') {
      if (ctx.selected() !== null) { ctx.select(null); render(); }
      else if (st.areaSelected) { st.areaSelected = false; render(); }
      return;
    }
    if (k.startsWith('Arrow') && ctx.selected() !== null && e.target === svg) {
      const step = e.shiftKey ? 10 : 1;
      const d = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, step], ArrowDown: [0, -step] }[k];
      if (nudge(...d)) e.preventDefault();
      return;
    }
    if (k === 'f' || k === 'F') { fit(); return; }
    if (k === '+' || k === '=') { zoomCentre(1.25); return; }
    if (k === '-') { zoomCentre(0.8); return; }
    const t = TOOLS.find((x) => x.key === k.toLowerCase());
    if (t && !e.shiftKey) setTool(t.id);
  }

  function onKeyUp(e) {
    if (e.key === ' ') {
      st.spaceHeld = false;
      svg.classList.remove('space');
    }
  }

  return { onKeyDown, onKeyUp };
}
