// Fuzz target: the mission definition (the body of POST /api/v1/missions, a rerun's merged
// definition, a stored definition read back): the input bytes parsed as JSON with exceptions
// off, so that text that is not JSON is exercised too, then api::mission_request_from_json.
// An accepted definition must be stored in a form that reads back as the same request
// (mission_request_to_json, as MissionManager stores it and reads it on every load: a stored
// definition that does not read back makes the mission a 500). A refused one names its field
// with a JSON pointer. Also api::geo_origin_from_json on the input and on its "origin".
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "api/formats/geodetic.h"
#include "api/wire/mission_request.h"
#include "param_error_check.h"

namespace {

using json = nlohmann::json;
using namespace unisat;

[[noreturn]] void fail(const std::string& what, const json& input) {
  std::fprintf(stderr, "fuzz_mission_request: %s\ninput: %s\n", what.c_str(),
               input.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 2000).c_str());
  std::abort();
}

void check_error(const ParamError& e, const json& input, const char* what) {
  if (const std::string p = fuzz::param_error_problem(e); !p.empty()) fail(std::string(what) + ": " + p, input);
}

void check_origin(const json& j, const json& input) {
  auto o = api::geo_origin_from_json(j, "/origin");
  if (const auto* e = std::get_if<ParamError>(&o))
    return check_error(*e, input, "geo_origin_from_json");
  const json back = api::geo_origin_to_json(std::get<api::GeoOrigin>(o));
  auto again = api::geo_origin_from_json(back, "/origin");
  if (!std::holds_alternative<api::GeoOrigin>(again) ||
      api::geo_origin_to_json(std::get<api::GeoOrigin>(again)) != back)
    fail("an origin does not read back: " + back.dump(), input);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const json j = json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  check_origin(j, j);
  if (j.is_object())
    if (const auto it = j.find("origin"); it != j.end()) check_origin(*it, j);

  auto r = api::mission_request_from_json(j);
  if (const auto* e = std::get_if<ParamError>(&r)) {
    check_error(*e, j, "mission_request_from_json");
    return 0;
  }
  const json stored = api::mission_request_to_json(std::get<api::MissionRequest>(r));
  auto again = api::mission_request_from_json(stored);
  if (const auto* e = std::get_if<ParamError>(&again))
    fail("the stored definition is refused: " + e->field + " " + e->reason +
             "\nstored: " + stored.dump(),
         j);
  const json stored_again = api::mission_request_to_json(std::get<api::MissionRequest>(again));
  if (stored_again != stored)
    fail("the stored definition reads back differently\nstored: " + stored.dump() +
             "\nagain:  " + stored_again.dump(),
         j);
  return 0;
}
