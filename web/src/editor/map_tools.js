// The tools of the editor map (map_editor.js): each one's button, key and title, and the hint
// the toolbar shows while it is chosen.
export const TOOLS = [
  { id: 'select', key: 'v', label: 'Select', title: 'Select / move (V): click a cluster to select it, drag it or its handles; drag empty ground to pan' },
  { id: 'workspace', key: 'w', label: 'Workspace', title: 'Workspace (W): drag out the rectangle [0, width] x [0, height]; it is anchored at the origin and never cuts the search area' },
  { id: 'area', key: 'a', label: 'Search area', title: 'Search area (A): click the vertices of the polygon the agent searches and the objects stay in (x, y >= 0); double-click, Enter or a click on the first vertex closes it (it replaces any earlier search area; the workspace grows to contain it); Backspace removes the last vertex; Esc cancels; select its outline and press Delete to remove it' },
  { id: 'gaussian', key: 'g', label: 'Gaussian', title: 'Gaussian cluster (G): press at the mean and drag out the first axis of the 2-sigma ellipse; the second axis has its own handle' },
  { id: 'polygon', key: 'p', label: 'Polygon', title: 'Uniform polygon cluster (P): click the vertices; double-click, Enter or a click on the first vertex closes; Backspace removes the last; Esc cancels' },
  { id: 'agent', key: 's', label: 'Agent', title: 'Agent start (S): click where the agent starts (inside the search area, if there is one); in a team, the aircraft chosen in the team list' },
  { id: 'pan', key: 'h', label: 'Pan', title: 'Pan (H): drag to move the map (or the middle button, or Space + drag, with any tool); wheel zooms' },
];

export const HINTS = {
  select: 'Click a cluster to select it; drag it or its handles. Delete removes it.',
  workspace: 'Drag from anywhere: the workspace is [0, x] x [0, y] of the pointer.',
  gaussian: 'Press at the mean, drag out the first 2-sigma axis.',
  polygon: 'Click vertices; double-click or Enter closes, Esc cancels.',
  area: 'Click the search area\'s vertices; double-click or Enter closes, Esc cancels.',
  agent: 'Click where the agent starts.',
  pan: 'Drag to pan, wheel to zoom.',
};
