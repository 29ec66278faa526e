// The browser app: a hash router over the screens. Each screen's mount(root, params)
// returns an unmount function, called before the next screen mounts.
//   #/missions                 the list
//   #/new                      the mission editor (#/new?scenario=base starts from one)
//   #/missions/ID              live view of a mission
//   #/missions/ID/replay       replay of a mission from the database
import { mountMissions } from './screens/missions.js';
import { mountNewMission } from './screens/new_mission.js';
import { mountMissionView } from './screens/mission_view.js';
import { clear } from './dom.js';
import './style.css';

const root = document.getElementById('app');
let unmount = null;

function parseHash() {
  const raw = location.hash.replace(/^#/, '') || '/missions';
  const [path, qs] = raw.split('?');
  const query = Object.fromEntries(new URLSearchParams(qs ?? ''));
  const parts = path.split('/').filter(Boolean);
  return { parts, query };
}

function route() {
  if (unmount) {
    try {
      unmount();
    } catch (e) {
      console.error(e);
    }
    unmount = null;
  }
  clear(root);
  const { parts, query } = parseHash();
  let nav = '';
  if (parts[0] === 'new') {
    nav = 'new';
    unmount = mountNewMission(root, { query });
  } else if (parts[0] === 'missions' && parts[1]) {
    unmount = mountMissionView(root, { id: decodeURIComponent(parts[1]), mode: parts[2] === 'replay' ? 'replay' : 'live', query });
  } else {
    nav = 'missions';
    unmount = mountMissions(root, { query });
  }
  for (const a of document.querySelectorAll('[data-nav]')) a.classList.toggle('active', a.dataset.nav === nav);
  document.body.dataset.screen = parts[0] === 'missions' && parts[1] ? (parts[2] === 'replay' ? 'replay' : 'live') : nav;
}

window.addEventListener('hashchange', route);
route();
