// The bridge between `unisat serve` and the mission's autopilots: every `pollMs` it reads
// the live missions that are running or paused (or the one mission it was given) and each
// one's autopilot board (GET /missions/{id}/autopilot), opens a link per aircraft that has
// one (again when its URL changes), gives each its follow switch and plan in force, and
// closes the links of aircraft and missions that no longer have one.
import { AircraftLink } from './aircraft.mjs';
import { ServerApi } from './server_api.mjs';

export class Bridge {
  /// {server: URL, token?, mission?: id, pollMs (250), log, ...AircraftLink options}
  constructor(o) {
    this.o = { pollMs: 250, log: () => {}, ...o };
    this.api = new ServerApi(o.server, o.token ?? null);
    this.links = new Map();  // "mission\nagent" -> AircraftLink
    this.closed = false;
  }

  async start() {
    await this.poll();
    this.timer = setInterval(() => {
      if (!this.busy) this.poll();
    }, this.o.pollMs);
  }

  async missions() {
    if (this.o.mission) {
      const m = await this.api.get(`/missions/${this.o.mission}`);
      return [m];
    }
    const out = [];
    for (const state of ['running', 'paused']) {
      let cursor = null;
      do {
        const page = await this.api.get(`/missions?state=${state}&limit=200${cursor ? `&cursor=${encodeURIComponent(cursor)}` : ''}`);
        out.push(...page.missions);
        cursor = page.next;
      } while (cursor);
    }
    return out;
  }

  async poll() {
    this.busy = true;
    try {
      const wanted = new Map();
      for (const m of await this.missions()) {
        if (m.source !== 'live' || (m.state !== 'running' && m.state !== 'paused')) continue;
        const board = await this.api.get(`/missions/${m.id}/autopilot`);
        for (const a of board.aircraft) if (a.link) wanted.set(`${m.id}\n${a.agent}`, { mission: m.id, view: a });
      }
      for (const [key, link] of this.links) {
        const w = wanted.get(key);
        if (!w || w.view.link !== link.o.link) {
          this.links.delete(key);
          await link.close();
        }
      }
      for (const [key, w] of wanted) {
        if (this.closed) return;
        let link = this.links.get(key);
        if (!link) {
          link = new AircraftLink({ ...this.o, api: this.api, mission: w.mission, agent: w.view.agent, link: w.view.link });
          this.links.set(key, link);
          await link.start();
        }
        link.update(w.view);
      }
    } catch (e) {
      this.o.log(`server: ${e.message}`);
    } finally {
      this.busy = false;
    }
  }

  async stop() {
    this.closed = true;
    clearInterval(this.timer);
    for (const link of this.links.values()) await link.close();
    this.links.clear();
  }
}
