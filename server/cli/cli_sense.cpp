#include "server/cli/cli_sense.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>

#include "api/wire/mission_json.h"
#include "api/wire/scenario_json.h"
#include "engine/simulation/sensed_world.h"
#include "server/cli/cli_args.h"

namespace unisat::cli {
namespace {

constexpr const char* kUsage =
    "usage: unisat sense --scenario FILE|NAME --seed N [--truth]\n"
    "  The simulated detector of a live mission: the scenario's ground truth and each aircraft's\n"
    "  simulated sensor (the streams of `unisat simulate` with the same seed), sensed from where\n"
    "  the aircraft are. Reads one line per time step on stdin, the aircraft's poses as a scan\n"
    "  without detections: {\"t\", \"agent\": {\"x\", \"y\"}} (a team of one) or {\"t\", \"scans\":\n"
    "  [{\"agent\", \"agent_pose\"}]} (any of a team's aircraft), t increasing; writes the same\n"
    "  line with the detections filled in, ready to POST to /missions/{id}/scans. --truth adds\n"
    "  \"truth\": [[x, y], ...], the objects' positions at that step (not for the server).";

int fail(const std::string& msg) { return usage_error("sense", kUsage, msg); }

}  // namespace

int run_sense(const std::vector<std::string>& argv) {
  std::string err;
  auto args = parse_args(argv, {"--scenario", "--seed"}, {"--help", "--truth"}, err);
  if (!args) return fail(err);
  if (args->has("--help")) {
    std::printf("%s\n", kUsage);
    return 0;
  }
  const auto scen = args->get("--scenario");
  if (!scen) return fail("--scenario is required");
  SimulationSetup setup;
  if (auto e = read_seed(*args, setup.seed)) return fail(*e);
  auto loaded = api::load_scenario(*scen);
  if (auto* e = std::get_if<std::string>(&loaded)) return fail(*e);
  setup.scenario = std::get<Scenario>(loaded);
  if (auto e = setup.validate()) return fail(*scen + ": " + e->field + ": " + e->reason);
  SensedWorld world(setup);
  const Mission& mission = world.mission();
  spdlog::info("sense: scenario '{}', seed {}, {} true objects", setup.scenario.name, setup.seed, world.truth().size());
  const bool truth = args->has("--truth");
  std::string line;
  int line_no = 0;
  while (std::getline(std::cin, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = "stdin:" + std::to_string(line_no);
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) return fail(where + ": not valid JSON");
    auto poses = api::team_scan_from_json(j, mission);
    if (auto* e = std::get_if<ParamError>(&poses)) return fail(where + ": " + e->field + ": " + e->reason);
    const TeamScan& in = std::get<TeamScan>(poses);
    std::vector<std::optional<Vec2>> at(mission.agents.size());
    for (const Scan& s : in.scans) {
      if (!s.detections_m.empty()) return fail(where + ": detections are what sense adds: give poses only");
      at[static_cast<std::size_t>(s.agent)] = s.agent_m;
    }
    const int last = world.t();
    auto sensed = world.sense(in.t, at);
    if (!sensed)
      return fail(where + ": /t " + std::to_string(in.t) + " must be after the last (" + std::to_string(last) +
                  ") and below the duration (" + std::to_string(mission.duration_steps) + ")");
    nlohmann::json out = api::team_scan_to_json(*sensed, mission);
    if (truth) {
      nlohmann::json pts = nlohmann::json::array();
      for (const auto& o : world.truth()) pts.push_back({o.pos().x(), o.pos().y()});
      out["truth"] = std::move(pts);
    }
    const std::string s = out.dump();
    std::fwrite(s.data(), 1, s.size(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);  // a line per step, as it is asked for
  }
  return 0;
}

}  // namespace unisat::cli
