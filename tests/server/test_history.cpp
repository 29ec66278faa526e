// Mission history end to end, on a real `unisat serve` with a real SQLite file: replay from the
// database, resume after SIGKILL, re-run, export/import, tracks.csv, crashes at random points,
// retention.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <sstream>

#include <sqlite3.h>
#include <zlib.h>

#include "api/wire/base64.h"
#include "api/wire/tick_json.h"
#include "db/cloud_blob.h"
#include "db/packed_text.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using namespace unisat::test;

namespace {

const std::string kApi = "/api/v1/missions/";
/// The size check's planner: lawnmower finds objects late, so most labels keep a particle cloud
/// (stored at the cap) for most of the mission: the large case (unisat: 29.8 MB, measured).
const char* const kSizePlanner = "lawnmower";

/// What a socket sent per tick: the tick message and its particle frame, as text.
struct Frames {
  std::map<int, std::string> ticks, particles;
  std::vector<int> order;  ///< t of each tick message, as they came
  std::vector<json> status;  ///< replay status events
  std::vector<json> errors;
};

/// Reads until `stop` says so (given the message just read) or `timeout` passes without a message.
template <class Stop>
void read_frames(WsClient& w, Frames& f, Stop stop, std::chrono::milliseconds timeout = 20s) {
  while (auto msg = w.read(timeout)) {
    const json j = json::parse(*msg);
    const std::string type = j.at("type");
    if (type == "tick") {
      f.ticks[j.at("t").get<int>()] = *msg;
      f.order.push_back(j.at("t").get<int>());
    } else if (type == "particles") {
      f.particles[j.at("t").get<int>()] = *msg;
    } else if (type == "replay") {
      f.status.push_back(j);
    } else if (type == "error") {
      f.errors.push_back(j);
    }
    if (stop(j)) return;
  }
  FAIL("the socket went quiet before the expected message");
}

bool ended(const json& j) { return j.at("type") == "replay" && j.at("state") == "ended"; }

std::string gunzip(const std::string& gz) {
  z_stream z{};
  REQUIRE(inflateInit2(&z, 15 + 16) == Z_OK);
  std::string out;
  char buf[1 << 16];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gz.data()));
  z.avail_in = static_cast<uInt>(gz.size());
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof buf - z.avail_out);
  }
  inflateEnd(&z);
  REQUIRE(rc == Z_STREAM_END);
  return out;
}

/// What a replay draws of a tick's clouds against what the live stream drew (the engine's
/// clouds, uncompacted): the same labels with the same r, the same number of points, each
/// point within the store's tolerance (db/cloud_blob.h: a cloud is stored again when it moves
/// further) plus half the quantisation step of the cloud's box, and the weights within their
/// tolerance. Returns the largest point error seen.
double check_drawn_like_live(const std::string& replayed, const std::string& live) {
  const unisat::db::CloudTolerance tol;
  const json a = json::parse(replayed), b = json::parse(live);
  REQUIRE(a.at("t") == b.at("t"));
  INFO("tick " << a.at("t"));
  REQUIRE(a.at("labels").size() == b.at("labels").size());
  double worst = 0;
  for (std::size_t k = 0; k < a.at("labels").size(); ++k) {
    const json& la = a.at("labels")[k];
    const json& lb = b.at("labels")[k];
    CHECK(la.at("label") == lb.at("label"));
    CHECK(la.at("r") == lb.at("r"));
    const json& pa = la.at("points");
    const json& pb = lb.at("points");
    REQUIRE(pa.size() == pb.size());
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, top_w = 0, sum2 = 0;
    for (const auto& p : pb) {
      x0 = std::min(x0, p[0].get<double>()), x1 = std::max(x1, p[0].get<double>());
      y0 = std::min(y0, p[1].get<double>()), y1 = std::max(y1, p[1].get<double>());
      top_w = std::max(top_w, p[2].get<double>());
    }
    // The step of the box of the stored cloud, which may be an earlier one: its box is within
    // the tolerance of this one's.
    const double step = (std::max(x1 - x0, y1 - y0) + 2 * tol.max_m) / 65535.0;
    for (std::size_t i = 0; i < pa.size(); ++i) {
      const double d = std::hypot(pa[i][0].get<double>() - pb[i][0].get<double>(),
                                  pa[i][1].get<double>() - pb[i][1].get<double>());
      CHECK(d <= tol.max_m + step);
      worst = std::max(worst, d);
      sum2 += d * d;
      CHECK(std::fabs(pa[i][2].get<double>() - pb[i][2].get<double>()) <= tol.weight_share * top_w + top_w / 65535.0);
    }
    if (!pa.empty()) CHECK(std::sqrt(sum2 / static_cast<double>(pa.size())) <= tol.rms_m + step);
  }
  return worst;
}

/// Runs a mission to its end at full speed.
void run_to_end(HttpClient& c, const std::string& id) {
  REQUIRE(c.post(kApi + id + "/start", R"({"speed": 0})").status == 200);
  const json m = wait_for(c, id, [](const json& j) { return !in_state(j, "running"); }, 120s);
  REQUIRE(m.at("state") == "finished");
}

/// Resumes an interrupted mission at speed 0 and waits until it has finished.
/// Resumes the interrupted live mission `id`, which had taken scans[0 .. taken), posts it the
/// rest, and flies `def` uninterrupted on all of `scans`: the two store the same ticks, returned.
std::vector<std::string> resume_live_as_uninterrupted(HttpClient& c, const std::string& id, const json& def,
                                                      const std::vector<std::string>& scans, std::size_t taken) {
  REQUIRE(c.post(kApi + id + "/resume", "").status == 200);
  for (std::size_t i = taken; i < scans.size(); ++i) REQUIRE(c.post(kApi + id + "/scans", scans[i]).status == 200);
  const std::string ref = create(c, def);
  REQUIRE(c.post(kApi + ref + "/start", "").status == 200);
  for (const auto& s : scans) REQUIRE(c.post(kApi + ref + "/scans", s).status == 200);
  const auto a = stored_ticks(c, id), b = stored_ticks(c, ref);
  REQUIRE(a.size() == scans.size());
  CHECK(a == b);
  return a;
}

void resume_to_end(HttpClient& c, const std::string& id) {
  REQUIRE(mission(c, id).at("state") == "interrupted");
  const auto resumed = c.post(kApi + id + "/resume", R"({"speed": 0})");
  INFO(resumed.body);
  REQUIRE(resumed.status == 200);
  CHECK(wait_for(c, id, [](const json& j) { return !in_state(j, "running"); }, 120s).at("state") == "finished");
}

/// The value of the /metrics line that starts with `name` and a space (labels included in
/// `name`), -1 when absent.
double metric_value(HttpClient& c, const std::string& name) {
  const std::string m = c.get("/metrics").body;
  const auto at = m.find("\n" + name + " ");
  return at == std::string::npos ? -1.0 : std::stod(m.substr(at + name.size() + 2));
}

/// Waits until retention has run `passes` passes (it runs in the background once the server listens).
void wait_for_retention(HttpClient& c, double passes = 1) {
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (metric_value(c, "unisat_retention_passes_total") < passes && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(20ms);
  REQUIRE(metric_value(c, "unisat_retention_passes_total") >= passes);
}

std::string sqlite_scalar(const std::filesystem::path& db, const std::string& sql) {
  const auto r = run_command("sqlite3 " + db.string() + " \"" + sql + "\"");
  REQUIRE(r.exit_code == 0);
  std::string out = r.out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

json live_definition(std::uint64_t seed) {
  std::ifstream mf(std::string(UNISAT_SOURCE_DIR) + "/data/demo/mission.json");
  json def = json::parse(mf);
  def["source"] = "live";
  def["seed"] = seed;
  return def;
}

std::vector<std::string> demo_scans() {
  std::ifstream sf(std::string(UNISAT_SOURCE_DIR) + "/data/demo/scans.jsonl");
  std::vector<std::string> out;
  std::string line;
  while (std::getline(sf, line)) out.push_back(line);
  return out;
}


}  // namespace

TEST_CASE("a replay sends every stored tick exactly as the live stream sent it, forward and reverse", "[history]") {
  ServerProcess server(fresh_db("history-replay.db"));
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(20, 40));
  Frames live;
  // Every point of every cloud (the store's 256 a label), so that the frames compare point by point.
  WsClient stream(server.port(), kApi + id + "/stream?particles=256");
  REQUIRE(c.post(kApi + id + "/start", "").status == 200);
  read_frames(stream, live, [](const json& j) { return j.at("type") == "state" && j.at("state") == "finished"; });
  REQUIRE(live.ticks.size() == 20);
  REQUIRE(live.particles.size() == 20);

  // Forward at 16x (dt = 1 s): every tick, in order, byte for byte, with its particle frame:
  // the clouds as the store keeps them, quantised and stored when they move, drawn within the
  // tolerance of the live ones.
  Frames fwd;
  WsClient replay(server.port(), kApi + id + "/replay?speed=16&particles=256");
  read_frames(replay, fwd, ended);
  CHECK(fwd.order == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19});
  CHECK(fwd.ticks == live.ticks);
  REQUIRE(fwd.particles.size() == live.particles.size());
  for (int t = 0; t < 20; ++t) check_drawn_like_live(fwd.particles[t], live.particles[t]);
  CHECK(fwd.status.front().at("state") == "playing");
  CHECK(fwd.status.front().at("first") == 0);
  CHECK(fwd.status.front().at("last") == 19);
  CHECK(fwd.status.back().at("t") == 19);
  // The REST routes serve the same stored ticks and particle frames.
  const auto rest = stored_ticks(c, id);
  for (int t = 0; t < 20; ++t) {
    CHECK(json::parse(rest[static_cast<std::size_t>(t)]) == json::parse(live.ticks[t]));
    CHECK(c.get(kApi + id + "/particles?max=256&tick=" + std::to_string(t)).body == fwd.particles[t]);
  }

  // Reverse from tick 12 by time (12.4 s = tick 12 at dt 1 s).
  Frames rev;
  WsClient back(server.port(), kApi + id + "/replay?speed=16&direction=reverse&at=12.4");
  read_frames(back, rev, ended);
  CHECK(rev.order == std::vector<int>{12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0});
  for (int t : rev.order) CHECK(rev.ticks[t] == live.ticks[t]);
  CHECK(rev.particles.empty());
  CHECK(server.stop() == 0);
}

TEST_CASE("a replay that catches up with a running mission waits for its next ticks", "[history]") {
  ServerProcess server(fresh_db("history-follow.db"));
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(8, 4));  // 2 s of ticks
  REQUIRE(c.post(kApi + id + "/start", "").status == 200);
  wait_for(c, id, [](const json& j) { return j.at("ticks").get<int>() >= 1; });
  Frames f;
  WsClient w(server.port(), kApi + id + "/replay?speed=16");
  read_frames(w, f, ended);
  CHECK(f.order == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7});
  CHECK(mission(c, id).at("state") == "finished");
  const auto rest = stored_ticks(c, id);
  for (int t = 0; t < 8; ++t) CHECK(f.ticks[t] == rest[static_cast<std::size_t>(t)]);
  CHECK(server.stop() == 0);
}

TEST_CASE("replay commands pause, seek by tick and by time, change speed and direction, and bad ones are refused",
          "[history]") {
  ServerProcess server(fresh_db("history-commands.db"));
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(30, 0));
  run_to_end(c, id);
  const auto rest = stored_ticks(c, id);

  // At 1/4x the next tick is 4 s away: a pause right after opening stops it at tick 0.
  WsClient w(server.port(), kApi + id + "/replay?speed=0.25&from=5");
  Frames f;
  auto status_is = [](const char* st) { return [st](const json& j) { return j.at("type") == "replay" && j.at("state") == st; }; };
  read_frames(w, f, status_is("playing"));
  w.send(R"({"type": "pause"})");
  read_frames(w, f, status_is("paused"));
  CHECK(f.status.back().at("t") == 5);
  CHECK(f.ticks.count(5) == 1);

  w.send(R"({"type": "seek", "tick": 17})");
  read_frames(w, f, status_is("paused"));
  CHECK(f.status.back().at("t") == 17);
  CHECK(f.ticks.at(17) == rest[17]);

  w.send(R"({"type": "seek", "time": 8.9})");
  read_frames(w, f, status_is("paused"));
  CHECK(f.status.back().at("t") == 8);
  CHECK(f.status.back().at("time") == 8.0);

  w.send(R"({"type": "speed", "speed": 16})");
  read_frames(w, f, status_is("paused"));
  CHECK(f.status.back().at("speed") == 16.0);

  w.send(R"({"type": "direction", "direction": "reverse"})");
  read_frames(w, f, status_is("paused"));
  CHECK(f.status.back().at("direction") == "reverse");
  f.order.clear();
  w.send(R"({"type": "resume"})");
  read_frames(w, f, ended);
  CHECK(f.order == std::vector<int>{7, 6, 5, 4, 3, 2, 1, 0});

  // Each bad command gets an error naming the field; the replay goes on as it was.
  for (const char* bad : {"not json", R"({"type": "rewind"})", R"({"type": "speed", "speed": 100})",
                          R"({"type": "seek"})", R"({"type": "seek", "tick": -1})", R"([1, 2])"}) {
    INFO(bad);
    const std::size_t before = f.errors.size();
    w.send(bad);
    read_frames(w, f, [](const json& j) { return j.at("type") == "error"; });
    CHECK(f.errors.size() == before + 1);
  }
  CHECK(f.errors[1].at("field") == "/type");
  CHECK(f.errors[2].at("field") == "/speed");
  w.send(R"({"type": "seek", "tick": 2})");
  read_frames(w, f, [](const json& j) { return j.at("type") == "replay"; });
  CHECK(f.status.back().at("t") == 2);

  // Bad query parameters are refused before the upgrade.
  auto refused = [&](const std::string& target) {
    try {
      WsClient ws(server.port(), target);
    } catch (const WsRefused& e) {
      return e.status;
    }
    return 101;
  };
  for (const char* q : {"?speed=32", "?speed=0.1", "?direction=up", "?from=3&at=2", "?from=x", "?frame=1"}) {
    INFO(q);
    CHECK(refused(kApi + id + "/replay" + q) == 422);
  }
  CHECK(refused(kApi + "m-0000000000000000/replay") == 404);
  CHECK(server.stop() == 0);
}

TEST_CASE("a mission killed with SIGKILL resumes and gives the same ticks as an uninterrupted run", "[history]") {
  const auto db = fresh_db("history-resume.db");
  std::string sim, live, dropped;
  const auto scans = demo_scans();
  REQUIRE(scans.size() > 10);
  const std::size_t half = scans.size() / 2;
  int stored_before = 0;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    sim = create(c, short_mission(40, 25, 21));
    live = create(c, live_definition(7));
    REQUIRE(c.post(kApi + live + "/start", "").status == 200);
    for (std::size_t i = 0; i < half; ++i) REQUIRE(c.post(kApi + live + "/scans", scans[i]).status == 200);
    dropped = create(c, short_mission(40, 25, 22));
    REQUIRE(c.post(kApi + dropped + "/step", "").status == 200);  // paused when killed
    REQUIRE(c.post(kApi + sim + "/start", "").status == 200);
    stored_before = wait_for(c, sim, [](const json& j) { return j.at("ticks").get<int>() >= 8; }).at("ticks");
    server.kill_now();  // no chance to store anything more, or to mark anything
  }
  CHECK(stored_problems(db).empty());
  ServerProcess server(db);
  HttpClient c(server.port());
  const json m = mission(c, sim);
  REQUIRE(m.at("state") == "interrupted");
  const int stored = m.at("ticks");
  CHECK(stored >= stored_before);
  CHECK(stored < 40);
  CHECK(mission(c, live).at("state") == "interrupted");
  CHECK(c.post(kApi + sim + "/start", "").status == 409);  // resume, not start
  CHECK(c.post(kApi + live + "/scans", scans[half]).status == 409);  // not until resumed

  const auto resumed = c.post(kApi + sim + "/resume", R"({"speed": 0})");
  INFO(resumed.body);
  REQUIRE(resumed.status == 200);
  CHECK(resumed.json().at("state") == "running");
  CHECK(wait_for(c, sim, [](const json& j) { return !in_state(j, "running"); }, 120s).at("state") == "finished");
  // The same seed, never interrupted.
  const std::string ref = create(c, short_mission(40, 0, 21));
  run_to_end(c, ref);
  const auto a = stored_ticks(c, sim), b = stored_ticks(c, ref);
  REQUIRE(a.size() == 40);
  CHECK(a == b);

  // The live mission takes the rest of its scans after resuming and ends where an uninterrupted one does.
  REQUIRE(c.post(kApi + live + "/resume", "").status == 200);
  for (std::size_t i = half; i < scans.size(); ++i) REQUIRE(c.post(kApi + live + "/scans", scans[i]).status == 200);
  const std::string live_ref = create(c, live_definition(7));
  REQUIRE(c.post(kApi + live_ref + "/start", "").status == 200);
  for (const auto& s : scans) REQUIRE(c.post(kApi + live_ref + "/scans", s).status == 200);
  CHECK(stored_ticks(c, live) == stored_ticks(c, live_ref));

  // An interrupted mission may also be stopped for good.
  CHECK(mission(c, dropped).at("state") == "interrupted");
  CHECK(c.post(kApi + dropped + "/stop", "").json().at("state") == "stopped");

  // The events tell what happened.
  const auto bundle = c.get(kApi + sim + "/export").json();
  bool saw_resume = false;
  for (const auto& e : bundle.at("events"))
    if (e.at("kind") == "state" && e.at("event").at("from") == "interrupted") saw_resume = true;
  CHECK(saw_resume);
  CHECK(server.stop() == 0);
}

namespace {

/// A candidate's path as the builds before issue 33 sent it: every sample point, the hover's
/// repeats and a straight leg's middles included (here: each point twice, a middle between
/// two). Returns how many points it added.
std::size_t inflate_paths(json& node) {
  std::size_t added = 0;
  if (node.is_array()) {
    for (auto& v : node) added += inflate_paths(v);
  } else if (node.is_object()) {
    for (auto& [key, v] : node.items()) {
      if (key != "candidates" || !v.is_array()) {
        added += inflate_paths(v);
        continue;
      }
      for (auto& cand : v) {
        const json path = cand.at("path");
        json full = json::array();
        for (std::size_t i = 0; i < path.size(); ++i) {
          full.push_back(path[i]);
          if (i + 1 == path.size()) break;
          full.push_back(path[i]);
          const double mx = 0.5 * (path[i][0].get<double>() + path[i + 1][0].get<double>());
          const double my = 0.5 * (path[i][1].get<double>() + path[i + 1][1].get<double>());
          full.push_back(json::array({mx, my}));
        }
        added += full.size() - path.size();
        cand["path"] = std::move(full);
      }
    }
  }
  return added;
}

}  // namespace

TEST_CASE("a mission interrupted on a build before the compact history resumes on this one", "[history]") {
  const auto db = fresh_db("history-resume-older.db");
  std::string sim;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    sim = create(c, short_mission(40, 25, 31));
    REQUIRE(c.post(kApi + sim + "/start", "").status == 200);
    wait_for(c, sim, [](const json& j) { return j.at("ticks").get<int>() >= 12; });
    server.kill_now();
  }
  // Its stored messages as the build before stored them: the candidates' whole paths.
  std::vector<std::string> older;
  {
    auto opened = unisat::db::Store::open(db.string());
    REQUIRE(std::holds_alternative<std::unique_ptr<unisat::db::Store>>(opened));
    for (const auto& k : std::get<std::unique_ptr<unisat::db::Store>>(opened)->ticks(sim, 0, 1000, 1000))
      older.push_back(k.json);
  }
  REQUIRE(older.size() >= 12);
  std::size_t added = 0;
  sqlite3* raw = nullptr;
  REQUIRE(sqlite3_open(db.string().c_str(), &raw) == SQLITE_OK);
  sqlite3_stmt* up = nullptr;
  REQUIRE(sqlite3_prepare_v2(raw, "UPDATE ticks SET json = ?1, ref_t = NULL WHERE mission_id = ?2 AND t = ?3", -1,
                             &up, nullptr) == SQLITE_OK);
  for (std::size_t t = 0; t < older.size(); ++t) {
    json m = json::parse(older[t]);
    added += inflate_paths(m);
    older[t] = m.dump();
    const std::string packed = unisat::db::pack_text(older[t]);
    sqlite3_bind_blob(up, 1, packed.data(), static_cast<int>(packed.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(up, 2, sim.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(up, 3, static_cast<int>(t));
    REQUIRE(sqlite3_step(up) == SQLITE_DONE);
    sqlite3_reset(up);
  }
  sqlite3_finalize(up);
  sqlite3_close(raw);
  CHECK(added > 100);  // the plans' paths, at every tick

  ServerProcess server(db);
  HttpClient c(server.port());
  resume_to_end(c, sim);
  const std::string ref = create(c, short_mission(40, 0, 31));
  run_to_end(c, ref);
  const auto a = stored_ticks(c, sim), b = stored_ticks(c, ref);
  REQUIRE(a.size() == 40);
  REQUIRE(b.size() == 40);
  for (std::size_t t = 0; t < a.size(); ++t) {
    INFO("tick " << t);
    if (t < older.size()) {
      // Kept as the older build stored it, and drawn the same: in this build's form, equal.
      CHECK(a[t] == older[t]);
      CHECK(unisat::api::tick_in_current_form(json::parse(a[t])).dump() == b[t]);
    } else {
      CHECK(a[t] == b[t]);  // flown on by this build
    }
  }
  // A message already in this build's form is its own current form.
  CHECK(unisat::api::tick_in_current_form(json::parse(b.back())).dump() == b.back());
  CHECK(server.stop() == 0);
}

TEST_CASE("SIGKILL at random moments leaves every stored mission consistent, replayable and resumable",
          "[history]") {
  const auto db = fresh_db("history-crash.db");
  std::mt19937 rng(20261213);  // seeded: the same kill points on every run
  std::uniform_int_distribution<int> delay_ms(30, 700);
  // UNISAT_CRASH_RUNS=N repeats the kill N times (6 in make test).
  const char* runs_env = std::getenv("UNISAT_CRASH_RUNS");
  const int runs = runs_env ? std::max(1, std::atoi(runs_env)) : 6;
  for (int run = 0; run < runs; ++run) {
    ServerProcess server(db);
    HttpClient c(server.port());
    // One mission as fast as it goes, one at 60 ticks/s (still running at most kill points).
    for (int k = 0; k < 2; ++k) {
      const std::string id = create(c, short_mission(25, k == 0 ? 0 : 60, static_cast<std::uint64_t>(100 + run * 2 + k)));
      REQUIRE(c.post(kApi + id + "/start", "").status == 200);
    }
    // Deletes and imports in flight too, when there is something to delete or import.
    const json list = c.get("/api/v1/missions?state=finished&limit=1").json();
    std::thread importer;
    if (!list.at("missions").empty()) {
      const std::string old = list.at("missions")[0].at("id");
      const std::string bundle = c.get(kApi + old + "/export").body;
      importer = std::thread([port = server.port(), bundle] {
        try {
          HttpClient other(port);
          other.post("/api/v1/missions/import", bundle);
        } catch (const std::exception&) {  // killed mid-request: expected
        }
      });
      c.del(kApi + old);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    server.kill_now();
    if (importer.joinable()) importer.join();
    const auto problems = stored_problems(db);
    INFO("run " << run);
    for (const auto& p : problems) INFO(p);
    CHECK(problems.empty());
  }
  // Everything left is replayable, and the interrupted ones resume to the end.
  ServerProcess server(db);
  HttpClient c(server.port());
  const json all = c.get("/api/v1/missions?limit=500").json().at("missions");
  REQUIRE(static_cast<int>(all.size()) >= runs);
  int resumed = 0;
  for (const auto& m : all) {
    const std::string id = m.at("id");
    INFO(id << " " << m.dump());
    CHECK((m.at("state") == "finished" || m.at("state") == "interrupted"));
    CHECK(static_cast<int>(stored_ticks(c, id).size()) == m.at("ticks").get<int>());
    if (m.at("state") == "interrupted") {
      REQUIRE(c.post(kApi + id + "/resume", R"({"speed": 0})").status == 200);
      ++resumed;
    }
  }
  for (const auto& m : all) {
    const json end = wait_for(c, m.at("id"), [](const json& j) { return !in_state(j, "running"); }, 120s);
    CHECK(end.at("state") == "finished");
    CHECK(end.at("ticks") == 25);
  }
  CHECK(resumed > 0);
  CHECK(stored_problems(db).empty());
  CHECK(server.stop() == 0);
}

TEST_CASE("SIGKILL while unisat serve makes and migrates a new database file: the next start finishes it",
          "[history]") {
  // How long a start on a new file takes to print its URL: the kills are spread over it.
  const auto first = fresh_db("history-newfile.db");
  const auto t0 = std::chrono::steady_clock::now();
  std::chrono::microseconds up{};
  {
    ServerProcess server(first);
    up = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
    CHECK(server.stop() == 0);
  }
  std::mt19937 rng(20261217);  // seeded: the same kill points on every run
  std::uniform_int_distribution<long long> at_us(0, up.count());
  for (int run = 0; run < 12; ++run) {
    const auto db = fresh_db("history-newfile-" + std::to_string(run) + ".db");
    const std::chrono::microseconds at(at_us(rng));
    INFO("run " << run << ": killed " << at.count() << " us after the fork (a start takes " << up.count() << " us)");
    kill_serve_after(db, at);
    ServerProcess server(db);
    HttpClient c(server.port());
    const std::string id = create(c, short_mission(3, 0));
    run_to_end(c, id);
    CHECK(stored_ticks(c, id).size() == 3);
    CHECK(server.stop() == 0);
    CHECK(stored_problems(db).empty());
  }
}

TEST_CASE("export and import: the imported mission replays identically, and a bad bundle is refused and writes nothing",
          "[history]") {
  std::string bundle_text, id;
  std::vector<std::string> ticks;
  Frames original;
  {
    ServerProcess a(fresh_db("history-export.db"));
    HttpClient c(a.port());
    id = create(c, short_mission(15, 0, 9));
    run_to_end(c, id);
    const auto r = c.get(kApi + id + "/export");
    REQUIRE(r.status == 200);
    CHECK(r.headers.at("content-disposition").find(id + ".json") != std::string::npos);
    bundle_text = r.body;
    ticks = stored_ticks(c, id);
    WsClient w(a.port(), kApi + id + "/replay?speed=16&particles=8");
    read_frames(w, original, ended);
    CHECK(a.stop() == 0);
  }
  const json bundle = json::parse(bundle_text);
  CHECK(bundle.at("format") == "unisat-mission-bundle");
  CHECK(bundle.at("version") == 3);
  CHECK(bundle.at("ticks").size() == 15);
  CHECK(bundle.at("scans").size() == 15);

  const auto db = fresh_db("history-import.db");
  ServerProcess b(db);
  HttpClient c(b.port());
  const auto before = counts(db);
  struct Broken {
    const char* what;
    std::function<void(json&)> edit;
    const char* pointer;
  };
  const std::vector<Broken> broken{
      {"unknown format", [](json& j) { j["format"] = "zip"; }, "/format"},
      {"unknown version", [](json& j) { j["version"] = 4; }, "/version"},
      {"no definition", [](json& j) { j.erase("definition"); }, "/definition"},
      {"bad definition", [](json& j) { j["definition"]["sensor"]["p_d"] = 2; }, "/definition/sensor/p_d"},
      {"ticks out of order", [](json& j) { std::swap(j["ticks"][3], j["ticks"][4]); }, "/ticks/4/t"},
      {"unknown label", [](json& j) { j["ticks"][2]["tick"]["estimates"].push_back(j["ticks"][2]["tick"]["lmb"][0]);
                                      j["ticks"][2]["tick"]["estimates"].back()["label"] = "c9:99"; },
       nullptr},
      {"scan without tick", [](json& j) { j["ticks"].erase(j["ticks"].size() - 1); }, nullptr},
      {"bad particle data", [](json& j) { j["ticks"][0]["particles"][0]["data"] = "@@@"; }, "/ticks/0/particles/0/data"},
  };
  for (const auto& k : broken) {
    INFO(k.what);
    json j = bundle;
    k.edit(j);
    const auto r = c.post("/api/v1/missions/import", j.dump());
    INFO(r.body);
    CHECK(r.status == 422);
    CHECK(r.headers.at("content-type") == "application/problem+json");
    if (k.pointer) CHECK(r.json().at("pointer") == k.pointer);
    CHECK(!r.json().at("pointer").get<std::string>().empty());
  }
  CHECK(c.post("/api/v1/missions/import", "{\"format\":").status == 400);
  CHECK(counts(db) == before);

  // A client that waits for 100 Continue before its body (curl does above 1 MB) is told to
  // go on before it sends the body.
  {
    RawConnection raw(b.port());
    REQUIRE(raw.send("POST /api/v1/missions/import HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                     "Expect: 100-continue\r\nConnection: close\r\nContent-Length: " +
                     std::to_string(bundle_text.size()) + "\r\n\r\n"));
    for (int i = 0; i < 50 && raw.received().find("\r\n\r\n") == std::string::npos; ++i)
      raw.wait_closed(100ms);
    CHECK(raw.received() == "HTTP/1.1 100 Continue\r\n\r\n");
    REQUIRE(raw.send(bundle_text));
    raw.wait_closed(20s);
    CHECK(raw.received().find("HTTP/1.1 201 Created\r\n") != std::string::npos);
  }
  const auto r = c.post("/api/v1/missions/import", bundle_text);
  INFO(r.body);
  REQUIRE(r.status == 201);
  const std::string copy = r.json().at("id");
  CHECK(copy != id);
  CHECK(r.json().at("state") == "finished");
  CHECK(r.headers.at("location") == kApi + copy);
  CHECK(stored_ticks(c, copy) == ticks);
  Frames again;
  WsClient w(b.port(), kApi + copy + "/replay?speed=16&particles=8");
  read_frames(w, again, ended);
  CHECK(again.ticks == original.ticks);
  CHECK(again.particles == original.particles);
  // Exported again, it is the same bundle but for what the import itself recorded.
  json re = c.get(kApi + copy + "/export").json();
  CHECK(re.at("ticks") == bundle.at("ticks"));
  CHECK(re.at("scans") == bundle.at("scans"));
  CHECK(re.at("definition") == bundle.at("definition"));
  CHECK(re.at("events").size() == bundle.at("events").size() + 1);

  // Gzipped when the client takes it: the same bundle, in a fraction of the bytes.
  const auto gz = c.get(kApi + copy + "/export", {{"Accept-Encoding", "deflate, gzip;q=0.8"}});
  REQUIRE(gz.status == 200);
  CHECK(gz.headers.at("content-encoding") == "gzip");
  CHECK(gz.headers.at("vary") == "Accept-Encoding");
  const std::string plain = c.get(kApi + copy + "/export").body;
  CHECK(gunzip(gz.body) == plain);
  CHECK(gz.body.size() < plain.size() / 2);
  CHECK(c.get(kApi + copy + "/export", {{"Accept-Encoding", "gzip;q=0"}}).headers.count("content-encoding") == 0);

  // A version-2 bundle (before the store kept clouds compactly: every tick's every cloud as
  // float32 triples) imports and replays within the store's tolerance of the original.
  json old = bundle;
  old["version"] = 2;
  std::map<std::string, std::pair<int, std::string>> last;  // label -> (count, float32 triples)
  for (auto& t : old["ticks"]) {
    for (const auto& p : t["particles"]) {
      const auto blob = unisat::api::base64_decode(p["data"].get<std::string>());
      REQUIRE(blob);
      last[p["label"]] = {p["count"].get<int>(), unisat::db::float_cloud(*blob, p["count"].get<int>())};
    }
    json every = json::array();
    for (const auto& label : t["clouds"])
      every.push_back({{"label", label}, {"count", last.at(label).first},
                       {"data", unisat::api::base64_encode(last.at(label).second)}});
    t["particles"] = every;
    t.erase("clouds");
  }
  const auto r2 = c.post("/api/v1/missions/import", old.dump());
  INFO(r2.body.substr(0, 300));
  REQUIRE(r2.status == 201);
  const std::string from_v2 = r2.json().at("id");
  CHECK(stored_ticks(c, from_v2) == ticks);
  Frames v2;
  WsClient w2(b.port(), kApi + from_v2 + "/replay?speed=16&particles=256");
  read_frames(w2, v2, ended);
  Frames v3;
  WsClient w3(b.port(), kApi + copy + "/replay?speed=16&particles=256");
  read_frames(w3, v3, ended);
  CHECK(v2.ticks == original.ticks);
  REQUIRE(v2.particles.size() == v3.particles.size());
  for (const auto& [t, frame] : v2.particles) check_drawn_like_live(frame, v3.particles.at(t));
  CHECK(b.stop() == 0);
}

TEST_CASE("rerun flies another planner over the same world and seed", "[history]") {
  ServerProcess server(fresh_db("history-rerun.db"));
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(12, 0, 31));
  run_to_end(c, id);
  const auto r = c.post(kApi + id + "/rerun", R"({"planner": "lawnmower", "planner_params": {"lane_spacing": 120}})");
  INFO(r.body);
  REQUIRE(r.status == 201);
  const json m = r.json();
  CHECK(m.at("state") == "draft");
  CHECK(m.at("planner") == "lawnmower");
  CHECK(m.at("seed") == 31);
  CHECK(m.at("rerun_of") == id);
  CHECK(mission(c, m.at("id")).at("rerun_of") == id);
  run_to_end(c, m.at("id"));
  const auto a = stored_ticks(c, id), b = stored_ticks(c, m.at("id"));
  REQUIRE(a.size() == b.size());
  bool paths_differ = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const json ta = json::parse(a[i]), tb = json::parse(b[i]);
    CHECK(ta.at("truth") == tb.at("truth"));  // the same world
    paths_differ = paths_differ || ta.at("agent") != tb.at("agent");
  }
  CHECK(paths_differ);
  // The listing shows the lineage too.
  bool listed = false;
  const json listing = c.get("/api/v1/missions").json();
  for (const auto& x : listing.at("missions")) listed = listed || x.value("rerun_of", std::string()) == id;
  INFO(listing.dump());
  CHECK(listed);
  // No body: the same planner again, the same ticks.
  const auto same = c.post(kApi + id + "/rerun", "");
  REQUIRE(same.status == 201);
  run_to_end(c, same.json().at("id"));
  CHECK(stored_ticks(c, same.json().at("id")) == a);

  const auto bad = c.post(kApi + id + "/rerun", R"({"planner": "genius"})");
  CHECK(bad.status == 422);
  CHECK(bad.json().at("pointer") == "/planner");
  CHECK(c.post(kApi + id + "/rerun", R"({"seed": 4})").json().at("pointer") == "/seed");
  CHECK(c.post(kApi + id + "/rerun", R"({"planner_params": {"horizon": -1}})").json().at("pointer") ==
        "/planner_params/horizon");
  const std::string live = create(c, live_definition(2));
  CHECK(c.post(kApi + live + "/rerun", "").status == 409);
  CHECK(c.post(kApi + "m-0000000000000000/rerun", "").status == 404);
  CHECK(server.stop() == 0);
}

TEST_CASE("tracks.csv has a line for every estimate of every stored tick", "[history]") {
  ServerProcess server(fresh_db("history-csv.db"));
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(20, 0, 5));
  run_to_end(c, id);
  const auto r = c.get(kApi + id + "/tracks.csv");
  REQUIRE(r.status == 200);
  CHECK(r.headers.at("content-type").rfind("text/csv", 0) == 0);
  std::istringstream in(r.body);
  std::string line;
  REQUIRE(std::getline(in, line));
  CHECK(line == "t,time_s,label,kind,r,x,y,var_x,cov_xy,var_y\r");
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  std::size_t estimates = 0;
  json first;
  for (const auto& t : stored_ticks(c, id)) {
    const json tj = json::parse(t);
    estimates += tj.at("estimates").size();
    if (first.is_null() && !tj.at("estimates").empty()) first = tj;
  }
  CHECK(lines.size() == estimates);
  REQUIRE(!first.is_null());
  // The first line is the first estimate, numbers as stored.
  const json& e = first.at("estimates")[0];
  std::istringstream cells(lines.at(0));
  std::vector<std::string> col;
  for (std::string cell; std::getline(cells, cell, ',');) col.push_back(cell);
  REQUIRE(col.size() == 10);
  CHECK(std::stoi(col[0]) == first.at("t").get<int>());
  CHECK(col[2] == e.at("label"));
  CHECK(col[3] == e.at("kind"));
  CHECK(std::stod(col[5]) == e.at("mean")[0].get<double>());
  CHECK(std::stod(col[6]) == e.at("mean")[1].get<double>());
  CHECK(c.get(kApi + "m-0000000000000000/tracks.csv").status == 404);
  CHECK(server.stop() == 0);
}

TEST_CASE("retention deletes ended missions by age and by count, and leaves the others", "[history]") {
  const auto db = fresh_db("history-retention.db");
  std::vector<std::string> ended;
  std::string draft;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    for (int i = 0; i < 3; ++i) {
      ended.push_back(create(c, short_mission(3, 0, static_cast<std::uint64_t>(i))));
      run_to_end(c, ended.back());
    }
    draft = create(c, short_mission(3, 0));
    CHECK(server.stop() == 0);
  }
  // The oldest was last updated ten days ago.
  const std::string sql = "UPDATE missions SET updated_ms = updated_ms - 864000000 WHERE id = '" + ended[0] + "';";
  REQUIRE(std::system(("sqlite3 " + db.string() + " \"" + sql + "\"").c_str()) == 0);
  {
    ServerProcess server(db, {"--retain-days", "2"});
    HttpClient c(server.port());
    wait_for_retention(c);
    CHECK(metric_value(c, "unisat_retention_missions_deleted_total{reason=\"retain-days\"}") == 1);
    CHECK(c.get(kApi + ended[0]).status == 404);
    CHECK(c.get(kApi + ended[1]).status == 200);
    CHECK(c.get(kApi + ended[2]).status == 200);
    CHECK(c.get(kApi + draft).status == 200);
    CHECK(server.stop() == 0);
  }
  {
    ServerProcess server(db, {"--retain-missions", "1"});
    HttpClient c(server.port());
    wait_for_retention(c);
    CHECK(metric_value(c, "unisat_retention_missions_deleted_total{reason=\"retain-missions\"}") == 1);
    CHECK(server.log().find("retention: mission " + ended[1] + " deleted (--retain-missions)") != std::string::npos);
    CHECK(c.get(kApi + ended[1]).status == 404);
    CHECK(c.get(kApi + ended[2]).status == 200);
    CHECK(c.get(kApi + draft).status == 200);
    CHECK(server.stop() == 0);
  }
  for (const auto& [table, n] : counts(db))
    if (table == "ticks") CHECK(n == 3);  // only the kept mission's
  const auto bad = run_cli("serve --retain-days -1 --db " + db.string());
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--retain-days") != std::string::npos);
}

TEST_CASE("retention by bytes (--retain-bytes) removes the oldest ended missions' particle snapshots first, then whole ended missions, "
          "never a running, paused, interrupted or draft one",
          "[history]") {
  const auto db = fresh_db("history-retain-bytes.db");
  constexpr int kEndedTicks = 150;
  std::vector<std::string> ended;  // oldest first
  std::string interrupted, draft;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    for (int i = 0; i < 3; ++i) {
      // 150 ticks: the stored history is compact (about 7 kB a tick), and the smallest budget
      // (1 MiB) must be below what the three make up.
      ended.push_back(create(c, short_mission(kEndedTicks, 0, static_cast<std::uint64_t>(i + 1))));
      run_to_end(c, ended.back());
    }
    interrupted = create(c, short_mission(100000, 20, 7));
    REQUIRE(c.post(kApi + interrupted + "/start", "").status == 200);
    wait_for(c, interrupted, [](const json& m) { return m.at("ticks").get<int>() >= 5; });
    draft = create(c, short_mission(30, 0, 8));
    CHECK(server.stop() == 0);  // the running one is stored interrupted
  }
  const auto particle_bytes = [&](const std::string& id) {
    return std::stoll(sqlite_scalar(db, "SELECT coalesce(sum(length(blob)), 0) FROM particles WHERE mission_id = '" + id + "'"));
  };
  for (const auto& id : ended) REQUIRE(particle_bytes(id) > 100000);
  const std::int64_t interrupted_particles = particle_bytes(interrupted);
  REQUIRE(interrupted_particles > 0);
  const std::int64_t in_use = std::stoll(sqlite_scalar(db, "SELECT (page_count - freelist_count) * page_size FROM pragma_page_count, pragma_freelist_count, pragma_page_size"));

  SECTION("a budget that the oldest mission's particles make up: only those go") {
    const std::int64_t budget = in_use - particle_bytes(ended[0]) / 2;
    INFO("in use " << in_use << ", the oldest mission's particles " << particle_bytes(ended[0]));
    REQUIRE(budget > 0);
    ServerProcess server(db, {"--retain-bytes", std::to_string(budget)});
    HttpClient c(server.port());
    wait_for_retention(c);
    CHECK(metric_value(c, "unisat_retention_particle_removals_total") == 1);
    CHECK(metric_value(c, "unisat_retention_missions_deleted_total{reason=\"retain-bytes\"}") == 0);
    CHECK(metric_value(c, "unisat_db_bytes_in_use") <= static_cast<double>(budget));
    CHECK(particle_bytes(ended[0]) == 0);
    CHECK(mission(c, ended[0]).at("ticks") == kEndedTicks);  // its ticks, scans and events stay
    CHECK(stored_ticks(c, ended[0]).size() == kEndedTicks);
    for (const auto& id : {ended[1], ended[2]}) CHECK(particle_bytes(id) > 100000);
    CHECK(particle_bytes(interrupted) == interrupted_particles);
    CHECK(server.log().find("retention: particle snapshots of mission " + ended[0] + " removed (--retain-bytes)") !=
          std::string::npos);
    CHECK(server.stop() == 0);
    CHECK(stored_problems(db).empty());
  }
  SECTION("the smallest budget: every finished mission goes, particles first, and the others stay whole") {
    ServerProcess server(db, {"--retain-bytes", "1M", "--retention-period", "1"});
    HttpClient c(server.port());
    const std::string running = create(c, short_mission(100000, 20, 9));
    REQUIRE(c.post(kApi + running + "/start", "").status == 200);
    const std::string paused = create(c, short_mission(100000, 20, 10));
    REQUIRE(c.post(kApi + paused + "/start", "").status == 200);
    wait_for(c, paused, [](const json& m) { return m.at("ticks").get<int>() >= 3; });
    REQUIRE(c.post(kApi + paused + "/pause", "").status == 200);
    const double passes = metric_value(c, "unisat_retention_passes_total");
    wait_for_retention(c, passes + 2);  // two whole passes with both active
    CHECK(metric_value(c, "unisat_retention_particle_removals_total") == 3);
    CHECK(metric_value(c, "unisat_retention_missions_deleted_total{reason=\"retain-bytes\"}") == 3);
    CHECK(metric_value(c, "unisat_retention_rows_deleted_total") > 0);
    for (const auto& id : ended) CHECK(c.get(kApi + id).status == 404);
    CHECK(mission(c, interrupted).at("state") == "interrupted");
    CHECK(particle_bytes(interrupted) == interrupted_particles);
    CHECK(mission(c, draft).at("state") == "draft");
    CHECK(mission(c, running).at("state") == "running");
    CHECK(mission(c, paused).at("state") == "paused");
    // Once the running mission alone holds more than the budget, a pass finds nothing it may
    // remove and says so.
    const auto until = std::chrono::steady_clock::now() + 120s;
    while (metric_value(c, "unisat_db_bytes_in_use") <= 1024.0 * 1024.0 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(100ms);
    REQUIRE(metric_value(c, "unisat_db_bytes_in_use") > 1024.0 * 1024.0);
    wait_for_retention(c, metric_value(c, "unisat_retention_passes_total") + 2);
    const std::string log = server.log();
    for (const auto& id : ended) {
      const auto stripped = log.find("retention: particle snapshots of mission " + id + " removed");
      const auto deleted = log.find("retention: mission " + id + " deleted (--retain-bytes)");
      CHECK(stripped != std::string::npos);
      CHECK(deleted != std::string::npos);
      CHECK(stripped < log.find("retention: mission " + ended[0] + " deleted"));  // every strip before any delete
    }
    CHECK(log.find("no finished, stopped or failed mission is left to remove") != std::string::npos);
    // The interrupted mission resumes from its stored ticks.
    REQUIRE(c.post(kApi + interrupted + "/resume", "").status == 200);
    CHECK(c.post(kApi + running + "/stop", "").status == 200);
    CHECK(server.stop() == 0);
    CHECK(stored_problems(db).empty());
  }
  const auto bad = run_cli("serve --retain-bytes 12X --db " + db.string());
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--retain-bytes must be a number of bytes") != std::string::npos);
}

TEST_CASE("a 500-tick mission with 20 labels stays under 10 MB on disk", "[history]") {
  const auto db = fresh_db("history-size.db");
  ServerProcess server(db);
  HttpClient c(server.port());
  json def = short_mission(500, 0, 17);
  // Five clusters of up to four objects each: 20 labels, each a 1000-particle cloud until found.
  json clusters = json::array();
  for (int i = 0; i < 5; ++i) {
    json cl = def.at("clusters")[static_cast<std::size_t>(i)];
    cl["cardinality"] = {0.1, 0.2, 0.3, 0.2, 0.2};
    clusters.push_back(cl);
  }
  def["clusters"] = clusters;
  def["planner"] = kSizePlanner;
  const std::string id = create(c, def);
  run_to_end(c, id);
  const json first = json::parse(stored_ticks(c, id).front());
  CHECK(first.at("lmb").size() == 20);
  const auto exported = c.get(kApi + id + "/export");
  REQUIRE(exported.status == 200);
  CHECK(server.stop() == 0);  // checkpoints the WAL into the file
  std::uintmax_t bytes = 0;
  for (const char* suffix : {"", "-wal"})
    if (std::filesystem::exists(db.string() + suffix)) bytes += std::filesystem::file_size(db.string() + suffix);
  WARN("500 ticks, 20 labels, " << kSizePlanner << " planner: " << bytes / 1e6 << " MB on disk");
  CHECK(bytes > 1'000'000);  // the particles are there
  CHECK(bytes < 10'000'000);  // 34 MB before issue 33's compact history

  // Its bundle is far above the general 4 MiB body limit; the import route takes it.
  CHECK(exported.body.size() > (4u << 20));
  ServerProcess other(fresh_db("history-size-import.db"));
  HttpClient oc(other.port());
  CHECK(oc.post(kApi + id + "/rerun", exported.body).status == 413);  // other routes keep 4 MiB
  const auto imported = oc.post("/api/v1/missions/import", exported.body);
  INFO(imported.body.substr(0, 500));
  REQUIRE(imported.status == 201);
  CHECK(imported.json().at("ticks") == 500);
  CHECK(other.stop() == 0);
}

TEST_CASE("unisat serve refuses a file that is not SQLite, one with a corrupt schema, another application's or a newer one at start, and leaves it as it was",
          "[history]") {
  const auto db = fresh_db("history-refuse.db");
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    const std::string id = create(c, short_mission(40, 0));
    run_to_end(c, id);
    CHECK(server.stop() == 0);
  }
  const std::string good = slurp(db);
  auto refused = [&](const std::string& file, const std::string& why) {
    const std::string before = slurp(file);
    const auto r = run_cli("serve --port 0 --db " + file);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(file) != std::string::npos);
    CHECK(r.err.find(why) != std::string::npos);
    CHECK(slurp(file) == before);
    CHECK(!std::filesystem::exists(file + "-wal"));
  };
  const auto text = write_scratch("history-notes.db", "these are my notes, not a database\n");
  refused(text.string(), "not a SQLite database");

  const auto newer = scratch_dir() / "history-newer.db";
  std::ofstream(newer, std::ios::binary) << good;
  REQUIRE(std::system(("sqlite3 " + newer.string() + " 'PRAGMA user_version = 99;'").c_str()) == 0);
  refused(newer.string(), "schema version 99 is newer than this binary's");

  // The schema's page (page 1 past its 100-byte header) broken: the start reads it, so it
  // refuses the file. (Corruption further in is served and reported: test_startup.)
  const auto corrupt = scratch_dir() / "history-corrupt.db";
  std::string bytes = good;
  REQUIRE(bytes.size() > 16 * 4096);
  for (std::size_t i = 100; i < 4096; ++i) bytes[i] = static_cast<char>((i * 31 + 7) & 0xff);
  std::ofstream(corrupt, std::ios::binary) << bytes;
  refused(corrupt.string(), "malformed");

  const auto foreign = scratch_dir() / "history-foreign.db";
  std::filesystem::remove(foreign);
  REQUIRE(std::system(("sqlite3 " + foreign.string() + " 'CREATE TABLE notes (x); INSERT INTO notes VALUES (1);'").c_str()) == 0);
  refused(foreign.string(), "not a UniSaT mission database");
}

namespace {

/// A Base Config mission flown by two aircraft (the second with a sensor of its own).
json team_mission(json def) {
  def.erase("agent");
  def["agents"] = json::parse(R"([{"name": "alpha", "start": [600, 600], "speed": 10},
      {"name": "bravo", "start": [300, 900], "speed": 12, "headings": 8,
       "sensor": {"p_d": 0.9, "r_in": 70, "r_out": 110, "sigma": 4, "clutter_rate": 0.01}}])");
  return def;
}

/// A live team's scans: alpha every tick, bravo every other tick, with a detection now and then.
std::vector<std::string> team_scans(int n) {
  std::vector<std::string> out;
  for (int t = 0; t < n; ++t) {
    json scans = json::array();
    scans.push_back({{"agent", "alpha"}, {"agent_pose", {{"x", 600 + 5 * t}, {"y", 600}}},
                     {"detections", t % 4 == 0 ? json::array({json::array({610 + 5 * t, 598})}) : json::array()}});
    if (t % 2 == 0) scans.push_back({{"agent", "bravo"}, {"agent_pose", {{"x", 300}, {"y", 900 - 6 * t}}}});
    out.push_back(json{{"t", t}, {"scans", scans}}.dump());
  }
  return out;
}

}  // namespace

TEST_CASE("a live mission that learns birth places resumes after SIGKILL and learns them again from its ticks",
          "[history][birth]") {
  // An object enters at (560, 1110) and moves off (t = 0..9): its track's start is learnt as a
  // birth place. After the kill (12 scans) and the resume, a second object enters at the same
  // place (t = 15..23): the place's birth takes it (label b15:1, after the tick's one
  // detection; without the place an adaptive birth, b15:0), as in a mission that never stopped.
  const auto db = fresh_db("history-places.db");
  std::vector<std::string> scans;
  for (int t = 0; t < 24; ++t) {
    json det = json::array();
    if (t <= 9) det.push_back(json::array({560 + 6 * t, 1110}));
    if (t >= 15) det.push_back(json::array({560, 1110}));
    scans.push_back(json{{"t", t}, {"agent", {{"x", 600}, {"y", 1100}}}, {"detections", det}}.dump());
  }
  json def = live_definition(5);
  def["duration"] = 24;
  def["birth"]["learn_places"] = true;
  std::string id;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    id = create(c, def);
    REQUIRE(c.post(kApi + id + "/start", "").status == 200);
    for (std::size_t i = 0; i < 12; ++i) REQUIRE(c.post(kApi + id + "/scans", scans[i]).status == 200);
    server.kill_now();
  }
  CHECK(stored_problems(db).empty());
  ServerProcess server(db);
  HttpClient c(server.port());
  REQUIRE(mission(c, id).at("state") == "interrupted");
  const auto a = resume_live_as_uninterrupted(c, id, def, scans, 12);
  CHECK(a[15].find("\"b15:1\"") != std::string::npos);
  CHECK(a[20].find("\"b15:1\"") != std::string::npos);
  CHECK(a[20].find("\"b15:0\"") == std::string::npos);
  CHECK(server.stop() == 0);
}

TEST_CASE("a two-agent mission resumes after SIGKILL and replays byte for byte like a one-agent one", "[history][team]") {
  const auto db = fresh_db("history-team.db");
  const auto scans = team_scans(24);
  std::string sim, live;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    sim = create(c, team_mission(short_mission(40, 25, 41)));
    json ld = team_mission(live_definition(9));
    ld["duration"] = 24;
    live = create(c, ld);
    REQUIRE(c.post(kApi + live + "/start", "").status == 200);
    for (std::size_t i = 0; i < 12; ++i) {
      const auto r = c.post(kApi + live + "/scans", scans[i]);
      INFO(r.body);
      REQUIRE(r.status == 200);
    }
    REQUIRE(c.post(kApi + sim + "/start", "").status == 200);
    wait_for(c, sim, [](const json& j) { return j.at("ticks").get<int>() >= 8; });
    server.kill_now();
  }
  CHECK(stored_problems(db).empty());
  ServerProcess server(db);
  HttpClient c(server.port());
  resume_to_end(c, sim);
  const std::string ref = create(c, team_mission(short_mission(40, 0, 41)));
  run_to_end(c, ref);
  const auto a = stored_ticks(c, sim), b = stored_ticks(c, ref);
  REQUIRE(a.size() == 40);
  CHECK(a == b);
  // Every tick holds the team: both aircraft, their plans, the first one's at the top level.
  for (const auto& text : a) {
    const json t = json::parse(text);
    REQUIRE(t.at("agents").size() == 2);
    CHECK(t.at("agents")[0].at("name") == "alpha");
    CHECK(t.at("agents")[1].at("name") == "bravo");
    CHECK(t.at("agents")[0].at("agent") == t.at("agent"));
    CHECK(t.at("agents")[0].at("plan") == [&] {
      json p = t.at("plan");
      if (p.is_object()) p.erase("outlook");
      return p;
    }());
    CHECK(t.at("agents")[1].at("scanned") == true);
  }

  // The live team resumes and takes the rest of its scans like an uninterrupted one.
  json ld = team_mission(live_definition(9));
  ld["duration"] = 24;
  const auto la = resume_live_as_uninterrupted(c, live, ld, scans, 12);
  CHECK(json::parse(la[1]).at("agents")[1].at("scanned") == false);  // bravo scans every other tick

  // The replay sends the stored ticks byte for byte, as for one aircraft.
  Frames fwd;
  WsClient replay(server.port(), kApi + sim + "/replay?speed=16");
  read_frames(replay, fwd, ended);
  REQUIRE(fwd.ticks.size() == 40);
  for (int t = 0; t < 40; ++t) CHECK(json::parse(fwd.ticks[t]) == json::parse(a[static_cast<std::size_t>(t)]));

  // Export and import: the team comes back and replays the same.
  const auto bundle = c.get(kApi + sim + "/export");
  REQUIRE(bundle.status == 200);
  const auto imported = c.post(kApi + "import", bundle.body);
  INFO(imported.body);
  REQUIRE(imported.status == 201);
  const std::string copy = imported.json().at("id");
  CHECK(stored_ticks(c, copy) == a);
  CHECK(c.get(kApi + copy + "/definition").json().at("agents").size() == 2);
  CHECK(server.stop() == 0);
}
