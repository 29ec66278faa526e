// Writes a recorded scene as scan lines (the input of `unisat filter`) and the truth.
// It made data/demo/scans.jsonl:
//   build/record_scene data/demo/mission.json 120 7 data/demo/scans.jsonl data/demo/truth.jsonl
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "api/wire/mission_json.h"
#include "scene.h"

using namespace unisat;

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: record_scene MISSION.json STEPS SEED SCANS.jsonl TRUTH.jsonl\n");
    return 2;
  }
  const auto mission = bench::load_mission(argv[1]);
  if (!mission) return 2;
  const auto scene = bench::record_scene(*mission, std::stoi(argv[2]), std::stoull(argv[3]));
  std::ofstream scans(argv[4]), truth(argv[5]);
  for (std::size_t t = 0; t < scene.scans.size(); ++t) {
    scans << api::scan_to_json(scene.scans[t]).dump() << "\n";
    nlohmann::json objs = nlohmann::json::array();
    for (const auto& o : scene.truth[t])
      objs.push_back({{"id", o.id}, {"cluster", o.cluster}, {"x", o.pos().x()}, {"y", o.pos().y()}});
    truth << nlohmann::json{{"t", t}, {"objects", objs}}.dump() << "\n";
  }
  return 0;
}
