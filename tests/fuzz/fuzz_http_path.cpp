// Fuzz target: the HTTP request path behind the network front. The request target goes through
// api::split_target as server/http/http_session.cpp does, and the request through api::Router::dispatch
// with the real route table (api::add_mission_routes) over the real service the server uses
// (server::MissionManager on a scratch SQLite file). Each answer must come exactly once, with a
// status in 200..499 (a 5xx is a bug: 500 is what the server answers when a handler throws or
// drops its Responder), and a JSON body that parses wherever the content type says JSON.
//
// Input: up to kMaxRequests requests separated by a line "===" ("\n===\n"). A request is one
// control byte, the request target up to the first '\n', and the body (the rest):
//   control & 7         method: 0, 1 GET; 2 HEAD; 3 DELETE; 4, 5 POST; 6 PUT (no route has it);
//                       7 a WebSocket upgrade (GET, through Router::upgrade)
//   (control >> 3) & 3  role: 0 admin, 1 operator, 2 viewer, 3 none
//   (control >> 5) & 1  Content-Type: 0 application/json, 1 text/plain
// so that the letters read: '@'/'A' GET, 'B' HEAD, 'C' DELETE, 'D'/'E' POST, 'F' PUT, 'G' WS, as
// admin; 'H'..'O' the same as operator, 'P'..'W' as viewer, 'X'..'_' with no token; lower case
// with a text/plain body. In the target, "$0", "$1" and "$2" become the ids of the fixture's
// missions and "$n" the id of the last mission created (201) by an earlier request of the input.
//
// The fixture, made once: $0 a simulated draft of the built-in "base" scenario with an origin;
// $1 a stopped simulated mission with an origin and 3 stored ticks (a small mission stepped 3
// times, exported and imported again); $2 a live draft. After an input that changed anything
// (a 2xx answer to anything but GET or HEAD) every other mission is deleted and a fixture
// mission that was changed or deleted is made again, so every input starts from the same state.
//
// Work that would go on in the background is not started: a POST to .../start, .../resume,
// .../step or .../scans of an existing mission is skipped (not dispatched) when the role would
// let it reach the service, since it runs the engine (start and resume keep a mission ticking
// on the worker pool; step and scans run a tick of any size the definition asks for). For an
// unknown id those routes are dispatched: their body parsing and the 404 are exercised. Every
// other route is dispatched as it comes; missions created, re-run or imported stay drafts or
// end in an ended state (an active imported state becomes interrupted), so nothing runs.
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/routes/http_message.h"
#include "api/routes/mission_routes.h"
#include "api/routes/router.h"
#include "api/wire/mission_bundle.h"
#include "api/wire/mission_request.h"
#include "db/store.h"
#include "server/runtime/mission_manager.h"
#include "server/telemetry/metrics.h"

namespace {

using json = nlohmann::json;
using namespace unisat;

constexpr std::size_t kMaxRequests = 8;
constexpr auto kAnswerTimeout = std::chrono::seconds(5);

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_http_path: %s\n", what.c_str());
  std::abort();
}

/// A small simulated mission, cheap to step: stepped 3 times for the fixture's mission $1.
constexpr const char* kSmallMission = R"({
  "name": "fuzz fixture",
  "workspace": {"width": 400, "height": 400},
  "clusters": [{"name": "c", "spatial": {"type": "gaussian", "mean": [200, 200], "cov": [[900, 0], [0, 900]]},
                "cardinality": [0.2, 0.5, 0.3]}],
  "sensor": {"r_in": 80, "r_out": 120},
  "agent": {"start": [200, 200], "speed": 10, "headings": 4},
  "filter": {"particles": 32, "max_hypotheses": 10},
  "duration": 10,
  "planner": "lawnmower",
  "origin": {"lat": 46.5, "lon": 7.25, "alt": 1200},
  "seed": 5,
  "speed": 0})";
constexpr const char* kDraftMission =
    R"({"scenario": "base", "seed": 3, "origin": {"lat": -33.9, "lon": 151.2}})";
constexpr const char* kLiveMission = R"({
  "name": "fuzz live",
  "source": "live",
  "workspace": {"width": 400, "height": 400},
  "clusters": [{"spatial": {"type": "uniform_polygon", "vertices": [[0, 0], [400, 0], [200, 300]]},
                "cardinality": [0.5, 0.5]}],
  "agent": {"start": [100, 100]},
  "filter": {"particles": 32, "max_hypotheses": 10},
  "duration": 20})";

/// One answer, as the server's Responder sees it: how many calls, and whether every copy of
/// the Responder is gone.
struct Answer {
  std::mutex m;
  std::condition_variable cv;
  int calls = 0;
  bool released = false;
  api::HttpResponse response;
};

/// Held by every copy of a Responder: when the last one goes, the answer is released.
struct Release {
  std::shared_ptr<Answer> a;
  ~Release() {
    std::lock_guard lock(a->m);
    a->released = true;
    a->cv.notify_all();
  }
};

/// Waits for the service's asynchronous answer (JsonDone) of an action the fixture takes.
json await(const std::function<void(api::JsonDone)>& call, const char* what) {
  std::mutex m;
  std::condition_variable cv;
  std::optional<api::JsonResult> got;
  call([&](api::JsonResult r) {
    std::lock_guard lock(m);
    got = std::move(r);
    cv.notify_all();
  });
  std::unique_lock lock(m);
  if (!cv.wait_for(lock, std::chrono::seconds(60), [&] { return got.has_value(); }))
    fail(std::string("fixture: no answer to ") + what);
  if (const auto* e = std::get_if<api::ApiError>(&*got))
    fail(std::string("fixture: ") + what + ": " + e->detail);
  return std::get<json>(*got);
}

json must(const api::JsonResult& r, const char* what) {
  if (const auto* e = std::get_if<api::ApiError>(&r))
    fail(std::string("fixture: ") + what + ": " + e->detail);
  return std::get<json>(r);
}

api::MissionRequest request_of(const char* text) {
  auto r = api::mission_request_from_json(json::parse(text));
  if (const auto* e = std::get_if<ParamError>(&r))
    fail("fixture definition: " + e->field + " " + e->reason);
  return std::get<api::MissionRequest>(std::move(r));
}

constexpr const char* kScratchPrefix = "unisat-fuzz-http-";

/// Scratch folders of earlier runs whose process is gone (libFuzzer may end a run without
/// running static destructors), named kScratchPrefix PID "-" random.
void remove_stale(const std::string& base) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(base, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(kScratchPrefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + std::strlen(kScratchPrefix), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      std::filesystem::remove_all(e.path(), ec);
  }
}

class Fixture {
 public:
  Fixture() {
    spdlog::set_level(spdlog::level::off);
    std::error_code ec;
    const std::filesystem::path shm("/dev/shm");
    std::string base = (std::filesystem::is_directory(shm, ec) && ::access("/dev/shm", W_OK) == 0)
                           ? shm.string()
                           : std::filesystem::temp_directory_path().string();
    remove_stale(base);
    std::string templ = base + "/" + kScratchPrefix + std::to_string(::getpid()) + "-XXXXXX";
    if (!::mkdtemp(templ.data())) fail("cannot make a scratch folder under " + base);
    dir_ = templ;
    auto opened = db::Store::open((dir_ / "fuzz.db").string());
    if (const auto* e = std::get_if<std::string>(&opened))
      fail("cannot open the scratch database: " + *e);
    store_ = std::get<std::unique_ptr<db::Store>>(std::move(opened));
    server::ManagerOptions options;
    options.workers = 1;
    manager_ = std::make_unique<server::MissionManager>(*store_, metrics_, options);
    api::add_mission_routes(router_, *manager_);

    // $1's bundle: the small mission stepped 3 times and stopped, as its export.
    const json m = must(manager_->create(request_of(kSmallMission)), "create");
    const std::string id = m.at("id").get<std::string>();
    for (int i = 0; i < 3; ++i)
      await(
          [&](api::JsonDone d) {
            manager_->act(id, api::MissionAction::Step, std::nullopt, std::move(d));
          },
          "step");
    await(
        [&](api::JsonDone d) {
          manager_->act(id, api::MissionAction::Stop, std::nullopt, std::move(d));
        },
        "stop");
    auto exported = manager_->export_bundle(id);
    if (const auto* e = std::get_if<api::ApiError>(&exported))
      fail("fixture: export: " + e->detail);
    bundle_ = std::get<std::string>(std::move(exported));
    must(manager_->remove(id), "remove");
    for (std::size_t k = 0; k < ids_.size(); ++k) make(k);
  }

  ~Fixture() {
    manager_->shutdown();
    manager_.reset();
    store_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  const api::Router& router() const { return router_; }
  const std::array<std::string, 3>& ids() const { return ids_; }
  bool exists(const std::string& id) const { return store_->mission(id).has_value(); }

  /// Back to the fixture's missions exactly: others deleted, changed ones made again.
  void reset() {
    db::MissionFilter all;
    all.limit = 1 << 30;
    for (const auto& row : store_->missions(all)) {
      bool mine = false;
      for (std::size_t k = 0; k < ids_.size(); ++k)
        mine = mine || (row.id == ids_[k] && row.state == states_[k]);
      if (!mine) must(manager_->remove(row.id), "clean-up: remove");
    }
    for (std::size_t k = 0; k < ids_.size(); ++k)
      if (!exists(ids_[k])) make(k);
  }

 private:
  void make(std::size_t k) {
    json m;
    if (k == 0) {
      m = must(manager_->create(request_of(kDraftMission)), "create $0");
    } else if (k == 1) {
      auto b = api::parse_bundle(json::parse(bundle_));
      if (const auto* e = std::get_if<ParamError>(&b))
        fail("fixture: its own export is refused: " + e->field + " " + e->reason);
      m = must(manager_->import_bundle(std::get<api::MissionBundle>(b)), "import $1");
    } else {
      m = must(manager_->create(request_of(kLiveMission)), "create $2");
    }
    ids_[k] = m.at("id").get<std::string>();
    states_[k] = m.at("state").get<std::string>();
  }

  std::filesystem::path dir_;
  std::unique_ptr<db::Store> store_;
  server::Metrics metrics_;
  std::unique_ptr<server::MissionManager> manager_;
  api::Router router_;
  std::string bundle_;
  std::array<std::string, 3> ids_, states_;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

std::vector<std::string> segments(const std::string& path) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i <= path.size()) {
    const std::size_t j = std::min(path.find('/', i), path.size());
    if (j > i) out.push_back(path.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

bool ends_with(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// True for a request that would run the engine of an existing mission (see the top).
bool runs_engine(const Fixture& f, const api::HttpRequest& req) {
  if (req.method != "POST" || req.role < api::Role::Operator) return false;
  const std::string route = f.router().route_of(req);
  if (!(ends_with(route, "/start") || ends_with(route, "/resume") || ends_with(route, "/step") ||
        ends_with(route, "/scans")))
    return false;
  const auto segs = segments(req.path);  // api, v1, missions, {id}, action
  return segs.size() == 5 && f.exists(segs[3]);
}

std::string describe(const api::HttpRequest& req, const api::HttpResponse& r) {
  std::string body = r.body.substr(0, 600);
  return req.method + " " + req.target + " answered " + std::to_string(r.status) + " " +
         r.content_type + ": " + body;
}

const std::string* header_of(const api::HttpResponse& r, const char* name) {
  for (const auto& [k, v] : r.headers)
    if (k == name) return &v;
  return nullptr;
}

void check(const api::HttpRequest& req, const api::HttpResponse& r) {
  if (r.status < 200 || r.status > 599) fail("not a final HTTP status: " + describe(req, r));
  if (r.status >= 500) fail("a server error: " + describe(req, r));
  if (r.content_type.empty()) fail("no content type: " + describe(req, r));
  const bool problem = r.content_type == "application/problem+json";
  if (problem || r.content_type == "application/json" || r.content_type == "application/geo+json") {
    const json j = json::parse(r.body, nullptr, false);
    if (j.is_discarded()) fail("the body is not JSON: " + describe(req, r));
    if (problem && (!j.is_object() || j.value("status", 0) != r.status || !j.contains("title") ||
                    !j.contains("detail")))
      fail("a problem+json without its status, title or detail: " + describe(req, r));
  }
  if (problem != (r.status >= 400))
    fail("an error is problem+json, and only an error: " + describe(req, r));
  if (r.status == 405 && !header_of(r, "Allow")) fail("405 without Allow: " + describe(req, r));
  if (r.status == 201 && !header_of(r, "Location"))
    fail("201 without Location: " + describe(req, r));
}

/// Dispatches `req` and waits for its one answer.
api::HttpResponse call(const api::Router& router, const api::HttpRequest& req) {
  auto a = std::make_shared<Answer>();
  {
    std::shared_ptr<Release> release(new Release{a});
    api::Responder respond = [a, release](api::HttpResponse r) {
      std::lock_guard lock(a->m);
      if (++a->calls == 1) a->response = std::move(r);
    };
    release.reset();
    try {
      router.dispatch(req, std::move(respond));
    } catch (const std::exception& e) {
      fail(req.method + " " + req.target +
           ": the handler threw (the server answers 500): " + e.what());
    }
  }
  std::unique_lock lock(a->m);
  if (!a->cv.wait_for(lock, kAnswerTimeout, [&] { return a->released; }))
    fail(req.method + " " + req.target + ": the Responder is still held after " +
         std::to_string(kAnswerTimeout.count()) + " s (" + std::to_string(a->calls) + " calls)");
  if (a->calls == 0)
    fail(req.method + " " + req.target +
         ": the Responder was dropped uncalled (the server answers 500)");
  if (a->calls > 1)
    fail(req.method + " " + req.target + ": answered " + std::to_string(a->calls) + " times");
  return std::move(a->response);
}

std::string substitute(std::string s, const std::array<std::string, 3>& ids,
                       const std::string& created) {
  std::string out;
  out.reserve(s.size() + 64);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '$' && i + 1 < s.size()) {
      const char c = s[i + 1];
      if (c >= '0' && c <= '2') {
        out += ids[static_cast<std::size_t>(c - '0')];
        ++i;
        continue;
      }
      if (c == 'n') {
        out += created.empty() ? "m-0000000000000000" : created;
        ++i;
        continue;
      }
    }
    out += s[i];
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Fixture& f = fixture();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSeparator = "\n===\n";
  std::string created;
  bool changed = false;
  std::size_t begin = 0;
  for (std::size_t n = 0; n < kMaxRequests && begin <= input.size(); ++n) {
    const std::size_t sep = input.find(kSeparator, begin);
    const std::string_view chunk =
        input.substr(begin, sep == std::string_view::npos ? std::string_view::npos : sep - begin);
    begin = sep == std::string_view::npos ? input.size() + 1 : sep + kSeparator.size();
    if (chunk.empty()) continue;

    const auto control = static_cast<unsigned char>(chunk[0]);
    const std::string_view rest = chunk.substr(1);
    const std::size_t nl = rest.find('\n');
    api::HttpRequest req;
    static constexpr const char* kMethods[] = {"GET",  "GET",  "HEAD", "DELETE",
                                               "POST", "POST", "PUT",  "GET"};
    static constexpr api::Role kRoles[] = {api::Role::Admin, api::Role::Operator, api::Role::Viewer,
                                           api::Role::None};
    const bool upgrade = (control & 7) == 7;
    req.method = kMethods[control & 7];
    req.role = kRoles[(control >> 3) & 3];
    req.target = substitute(std::string(rest.substr(0, nl)), f.ids(), created);
    if (nl != std::string_view::npos) req.body = std::string(rest.substr(nl + 1));
    req.headers["content-type"] = (control >> 5) & 1 ? "text/plain" : "application/json";
    req.remote = "127.0.0.1";
    req.request_id = "r-fuzz";
    // server/http/http_session.cpp answers 400 itself when the target does not split.
    if (!api::split_target(req.target, req.path, req.query)) continue;

    if (upgrade) {
      const api::WsUpgrade answer = f.router().upgrade(req);
      if (const auto* r = std::get_if<api::HttpResponse>(&answer)) {
        check(req, *r);
        if (r->status < 400) fail("a refused upgrade that is no error: " + describe(req, *r));
      } else {
        const auto& h = std::get<api::WsHandlers>(answer);
        if (!h.on_open || !h.on_text || !h.on_close)
          fail(req.target + ": an accepted upgrade without its handlers");
      }
      continue;
    }
    if (runs_engine(f, req)) continue;
    const api::HttpResponse r = call(f.router(), req);
    check(req, r);
    if (r.status < 300 && req.method != "GET" && req.method != "HEAD") changed = true;
    if (r.status == 201) {
      const std::string& where = *header_of(r, "Location");
      created = where.substr(where.rfind('/') + 1);
    }
  }
  if (changed) f.reset();
  return 0;
}
