// Fuzz target: a scan (the body of POST /api/v1/missions/{id}/scans, a line of the CLI's scan
// files, a bundle's scans): the input bytes parsed as JSON with exceptions off, then
// api::scan_from_json. An accepted scan must read back from scan_to_json as the same scan (the
// form the database stores and a resume feeds the engine again); a refused one names its field
// with a JSON pointer.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "api/wire/mission_json.h"
#include "param_error_check.h"

namespace {

using json = nlohmann::json;
using namespace unisat;

[[noreturn]] void fail(const std::string& what, const json& input) {
  std::fprintf(stderr, "fuzz_scan: %s\ninput: %s\n", what.c_str(),
               input.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 2000).c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const json j = json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  auto r = api::scan_from_json(j);
  if (const auto* e = std::get_if<ParamError>(&r)) {
    if (const std::string p = fuzz::param_error_problem(*e); !p.empty()) fail(p, j);
    return 0;
  }
  const json stored = api::scan_to_json(std::get<Scan>(r));
  auto again = api::scan_from_json(stored);
  if (const auto* e = std::get_if<ParamError>(&again))
    fail("the stored scan is refused: " + e->field + " " + e->reason + "\nstored: " + stored.dump(),
         j);
  if (api::scan_to_json(std::get<Scan>(again)) != stored)
    fail("the stored scan reads back differently: " + stored.dump(), j);
  return 0;
}
