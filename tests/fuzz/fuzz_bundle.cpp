// Fuzz target: the import bundle (the body of POST /api/v1/missions/import): the input bytes
// parsed as JSON with exceptions off, then api::parse_bundle. A refused bundle names its field
// with a JSON pointer. An accepted one must hold what the format promises (ticks and scans in
// increasing t and paired, particle blobs of 20 + 6 bytes per particle (versions 1 and 2: 12),
// events within the ticks, a stored definition that reads back), and writing it again with
// api::BundleWriter, as an export of the imported mission does, must give a bundle that parses
// to the same rows. (A version-1 or 2 bundle's float32 clouds are re-encoded by the import,
// which is the store's, db/cloud_blob.h: its rewrite here leaves them out and the rest must match.)
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <variant>

#include "api/wire/mission_bundle.h"
#include "api/wire/mission_request.h"
#include "param_error_check.h"

namespace {

using json = nlohmann::json;
using namespace unisat;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_bundle: %s\n", what.c_str());
  std::abort();
}

void check(const api::MissionBundle& b) {
  const json def = json::parse(b.definition_json, nullptr, false);
  if (def.is_discarded()) fail("the stored definition is not JSON");
  if (!std::holds_alternative<api::MissionRequest>(api::mission_request_from_json(def)))
    fail("the stored definition does not read back: " + b.definition_json.substr(0, 2000));
  if (b.scans.size() != b.ticks.size()) fail("scans and ticks are not paired");
  for (std::size_t i = 0; i < b.ticks.size(); ++i) {
    const auto& t = b.ticks[i];
    if (b.scans[i].t != t.t) fail("scan and tick " + std::to_string(i) + " differ in t");
    if (i > 0 && t.t <= b.ticks[i - 1].t) fail("ticks out of order");
    if (t.t < 0 || t.t >= b.request.scenario.mission.duration_steps)
      fail("a tick beyond the mission");
    for (const auto& p : t.particles) {
      const auto n = static_cast<std::size_t>(p.count);
      if (p.count < 0 || p.blob.size() != (b.float_clouds ? 12 * n : 20 + 6 * n))
        fail("a particle blob of the wrong size");
    }
  }
  const int last = b.ticks.empty() ? -1 : b.ticks.back().t;
  for (const auto& e : b.events)
    if (e.t < -1 || e.t > last) fail("an event beyond the ticks");
}

/// The bundle written again, as MissionManager::export_bundle writes a stored mission.
std::string rewrite(const api::MissionBundle& b) {
  api::BundleWriter w(b.mission, b.definition_json);
  for (const auto& s : b.scans) w.add_scan(s);
  for (const auto& t : b.ticks) {
    if (!b.float_clouds) {
      w.add_tick(t);
      continue;
    }
    api::BundleTick without = t;  // float32 clouds: the import's to re-encode
    without.particles.clear();
    without.clouds.clear();
    w.add_tick(without);
  }
  for (const auto& e : b.events) w.add_event(e);
  return std::move(w).finish();
}

void same(const api::MissionBundle& a, const api::MissionBundle& b) {
  const auto& m = a.mission;
  const auto& n = b.mission;
  if (m.name != n.name || m.state != n.state || m.source != n.source || m.planner != n.planner ||
      m.scenario != n.scenario || m.error != n.error || m.seed != n.seed || m.speed != n.speed ||
      m.created_ms != n.created_ms || m.updated_ms != n.updated_ms)
    fail("the mission's fields differ after a rewrite");
  if (a.definition_json != b.definition_json) fail("the definition differs after a rewrite");
  if (a.scans.size() != b.scans.size() || a.ticks.size() != b.ticks.size() ||
      a.events.size() != b.events.size())
    fail("the row counts differ after a rewrite");
  for (std::size_t i = 0; i < a.scans.size(); ++i)
    if (a.scans[i].t != b.scans[i].t || a.scans[i].json != b.scans[i].json)
      fail("scan " + std::to_string(i) + " differs after a rewrite");
  for (std::size_t i = 0; i < a.ticks.size(); ++i) {
    const auto& s = a.ticks[i];
    const auto& t = b.ticks[i];
    if (s.t != t.t || s.at_ms != t.at_ms || s.agent_x != t.agent_x || s.agent_y != t.agent_y ||
        s.action != t.action || s.entropy != t.entropy || s.ospa2 != t.ospa2 ||
        s.estimates != t.estimates || s.json != t.json)
      fail("tick " + std::to_string(i) + " differs after a rewrite");
    if (a.float_clouds) {
      if (!t.particles.empty() || !t.clouds.empty()) fail("a rewritten version-2 tick kept its clouds");
      continue;
    }
    if (s.particles.size() != t.particles.size() || s.clouds != t.clouds)
      fail("tick " + std::to_string(i) + "'s clouds differ after a rewrite");
    for (std::size_t k = 0; k < s.particles.size(); ++k)
      if (s.particles[k].label != t.particles[k].label ||
          s.particles[k].count != t.particles[k].count ||
          s.particles[k].blob != t.particles[k].blob)
        fail("tick " + std::to_string(i) + "'s particles " + std::to_string(k) +
             " differ after a rewrite");
  }
  for (std::size_t i = 0; i < a.events.size(); ++i)
    if (a.events[i].t != b.events[i].t || a.events[i].at_ms != b.events[i].at_ms ||
        a.events[i].kind != b.events[i].kind || a.events[i].json != b.events[i].json)
      fail("event " + std::to_string(i) + " differs after a rewrite");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const json j = json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  auto r = api::parse_bundle(j);
  if (const auto* e = std::get_if<ParamError>(&r)) {
    if (const std::string p = fuzz::param_error_problem(*e); !p.empty()) fail(p);
    return 0;
  }
  const auto& b = std::get<api::MissionBundle>(r);
  check(b);
  const std::string text = rewrite(b);
  const json again_json = json::parse(text, nullptr, false);
  if (again_json.is_discarded()) fail("the rewritten bundle is not JSON:\n" + text.substr(0, 2000));
  auto again = api::parse_bundle(again_json);
  if (const auto* e = std::get_if<ParamError>(&again))
    fail("the rewritten bundle is refused: " + e->field + " " + e->reason + "\n" +
         text.substr(0, 2000));
  same(b, std::get<api::MissionBundle>(again));
  return 0;
}
