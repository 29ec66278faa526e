// The start of `unisat serve` on a database with a large history, and what runs after it in
// the background (issue 35): the start reads the schema, not the history (pages read, not
// seconds: bench_startup times it on 10 GB); the integrity check runs after the server listens
// and shows in /readyz and /metrics, a corrupt file is served as far as it can be read; a
// foreign or newer file is still refused at start (test_history).
#include <catch2/catch.hpp>

#include <set>

#include "tests/support/big_history.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"
#include "tests/support/page_size.h"

using namespace unisat::test;

namespace {

const std::string kApi = "/api/v1/missions/";

/// The value of an unlabelled line "NAME VALUE" of a /metrics text; REQUIREs it.
double metric(const std::string& text, const std::string& name) {
  const auto at = text.find("\n" + name + " ");
  INFO(name);
  REQUIRE(at != std::string::npos);
  return std::stod(text.substr(at + name.size() + 2));
}

/// /readyz until its db_check has ended (at most `timeout`); the last answer.
json readyz_after_check(HttpClient& c, std::chrono::seconds timeout = 120s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  json j;
  do {
    const auto r = c.get("/readyz");
    REQUIRE(r.status == 200);
    j = r.json();
    if (j.at("db_check").at("state") != "checking") return j;
    std::this_thread::sleep_for(50ms);
  } while (std::chrono::steady_clock::now() < end);
  return j;
}

/// A database with one finished 40-tick mission (returned) and one killed while running.
std::pair<std::string, std::string> history_with_a_killed_mission(const std::filesystem::path& db) {
  ServerProcess server(db);
  HttpClient c(server.port());
  const std::string done = create(c, short_mission(40, 0));
  REQUIRE(c.post(kApi + done + "/start", "").status == 200);
  REQUIRE(in_state(wait_for(c, done, [](const json& m) { return !in_state(m, "running"); }, 120s), "finished"));
  const std::string running = create(c, short_mission(100000, 20));
  REQUIRE(c.post(kApi + running + "/start", "").status == 200);
  wait_for(c, running, [](const json& m) { return m.at("ticks").get<int>() >= 5; });
  server.kill_now();
  return {done, running};
}

}  // namespace

TEST_CASE("a restart after SIGKILL on a 256 MB history reads a few pages before it listens, then checks the file "
          "in the background",
          "[startup]") {
  const auto db = fresh_db("startup-big.db");
  const auto [done, running] = history_with_a_killed_mission(db);
  const auto copies = grow_by_copies(db.string(), done, 256ll << 20);
  const auto page = static_cast<std::int64_t>(sqlite_page_size(db.string()));
  const std::int64_t pages = static_cast<std::int64_t>(std::filesystem::file_size(db)) / page;
  REQUIRE(pages >= (256 << 20) / page);

  ServerProcess server(db);
  HttpClient c(server.port());
  const auto first = c.get("/readyz");  // as soon as it listens: checking, or already done
  REQUIRE(first.status == 200);
  const json early = first.json();
  INFO("first /readyz: " << early.dump());
  CHECK(std::set<std::string>{"checking", "ready"}.count(early.at("status").get<std::string>()) == 1);
  CHECK(c.get("/healthz").status == 200);
  // The API answers while the check runs: the mission killed mid-run is interrupted.
  CHECK(mission(c, running).at("state") == "interrupted");
  CHECK(c.get("/api/v1/missions?limit=5").status == 200);

  const std::string m = c.get("/metrics").body;
  const double start_pages = metric(m, "unisat_db_start_pages_read");
  INFO("pages read to start: " << start_pages << " of " << pages << "; started in " << metric(m, "unisat_start_seconds")
                               << " s");
  CHECK(start_pages >= 1);
  CHECK(start_pages <= 64);  // the header, the schema, the missions rows: not the history's 65 000 pages

  const json after = readyz_after_check(c);
  INFO("after the check: " << after.dump());
  CHECK(after.at("status") == "ready");
  CHECK(after.at("db_check").at("state") == "ok");
  CHECK(after.at("db_check").at("mode") == "quick");
  CHECK(after.at("db_check").at("problem_count") == 0);
  CHECK(after.at("db_check").at("pages_read").get<std::int64_t>() >= pages * 9 / 10);  // it read the file
  const std::string m2 = c.get("/metrics").body;
  CHECK(m2.find("unisat_db_check_state{state=\"ok\"} 1") != std::string::npos);
  CHECK(metric(m2, "unisat_db_check_problems") == 0);

  // The interrupted mission resumes and its stored ticks run 0..n-1.
  REQUIRE(c.post(kApi + running + "/resume", "").status == 200);
  wait_for(c, running, [](const json& j) { return j.at("ticks").get<int>() >= 12; });
  REQUIRE(c.post(kApi + running + "/stop", "").status == 200);
  CHECK(mission(c, copies.back()).at("ticks") == 40);
  CHECK(server.stop() == 0);
  CHECK(stored_problems(db).empty());
  CHECK(server.log().find("db check: " + db.string() + " is sound") != std::string::npos);
}

TEST_CASE("a file corrupt past its schema is served: /readyz and /metrics say corrupt, the log names the problem, "
          "the API answers",
          "[startup]") {
  const auto db = fresh_db("startup-corrupt.db");
  std::string done;
  {
    ServerProcess server(db);
    HttpClient c(server.port());
    done = create(c, short_mission(200, 0));
    REQUIRE(c.post(kApi + done + "/start", "").status == 200);
    REQUIRE(in_state(wait_for(c, done, [](const json& m) { return !in_state(m, "running"); }, 120s), "finished"));
    CHECK(server.stop() == 0);
  }
  std::string bytes = slurp(db);
  const std::size_t page = sqlite_page_size(db.string());
  REQUIRE(bytes.size() > 16 * page);
  const std::size_t at = (bytes.size() / page * 3 / 4) * page;  // a page of the history, past the schema
  for (std::size_t i = at; i < at + 2 * page; ++i) bytes[i] = static_cast<char>((i * 31 + 7) & 0xff);
  std::ofstream(db, std::ios::binary | std::ios::trunc) << bytes;

  ServerProcess server(db, {"--db-check", "full"});
  HttpClient c(server.port());
  CHECK(c.get("/healthz").status == 200);
  const json r = readyz_after_check(c);
  INFO(r.dump());
  CHECK(r.at("status") == "corrupt");
  CHECK(r.at("db_check").at("state") == "corrupt");
  CHECK(r.at("db_check").at("mode") == "full");
  CHECK(r.at("db_check").at("problem_count").get<int>() >= 1);
  REQUIRE(!r.at("db_check").at("problems").empty());
  const std::string m = c.get("/metrics").body;
  CHECK(m.find("unisat_db_check_state{state=\"corrupt\"} 1") != std::string::npos);
  CHECK(metric(m, "unisat_db_check_problems") >= 1);
  CHECK(server.log().find("is CORRUPT") != std::string::npos);
  CHECK(server.log().find(r.at("db_check").at("problems")[0].get<std::string>()) != std::string::npos);
  // Serving what it can read: the list and the mission row; a read of a broken page is an error
  // answer, not a crash.
  CHECK(c.get("/api/v1/missions?limit=10").status == 200);
  CHECK(mission(c, done).at("state") == "finished");
  const auto ticks = c.get(kApi + done + "/ticks?limit=1000");
  CHECK((ticks.status == 200 || ticks.status >= 500));
  CHECK(c.get("/healthz").status == 200);
  CHECK(server.stop() == 0);
}

TEST_CASE("with --db-check off no check runs, and a bad mode is refused", "[startup]") {
  const auto db = fresh_db("startup-off.db");
  {
    ServerProcess server(db, {"--db-check", "off"});
    HttpClient c(server.port());
    const auto r = c.get("/readyz");
    REQUIRE(r.status == 200);
    CHECK(r.json() == json::parse(R"({"status": "ready", "db_check": {"state": "off"}})"));
    CHECK(c.get("/metrics").body.find("unisat_db_check_state{state=\"off\"} 1") != std::string::npos);
    CHECK(server.stop() == 0);
  }
  const auto bad = run_cli("serve --port 0 --db-check sometimes --db " + db.string());
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--db-check must be quick, full or off") != std::string::npos);
}
