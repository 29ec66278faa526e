// `unisat db check PATH [--full]` (server/cli/cli_db.cpp) on real database files: the report,
// the exit status of a sound, a corrupt, a missing and a foreign file, and a file in use by a
// running server.
#include <catch2/catch.hpp>

#include "tests/support/mission_helpers.h"
#include "tests/support/page_size.h"
#include "tests/support/server_process.h"

using namespace unisat::test;

namespace {

/// A database with one finished mission of `ticks` ticks.
std::filesystem::path mission_db(const std::string& name, int ticks) {
  const auto db = fresh_db(name);
  ServerProcess server(db);
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(ticks, 0));
  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  REQUIRE(in_state(wait_for(c, id, [](const json& m) { return !in_state(m, "running"); }, 120s), "finished"));
  REQUIRE(server.stop() == 0);
  return db;
}

}  // namespace

TEST_CASE("db check: a sound file, quick and full, exits 0 with its report and leaves the file unchanged", "[cli]") {
  const auto db = mission_db("cli-db-sound.db", 60);
  const std::string before = slurp(db);
  const auto r = run_cli("db check " + db.string());
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("unisat db check: " + db.string() + "\n") == 0);
  CHECK(r.out.find("  check:          quick (PRAGMA quick_check)\n") != std::string::npos);
  CHECK(r.out.find("  schema version: " + std::to_string(unisat::db::current_schema_version()) + " (this binary's: ") !=
        std::string::npos);
  const std::size_t page = sqlite_page_size(db.string());
  CHECK(r.out.find("  pages:          " + std::to_string(std::filesystem::file_size(db) / page) + " of " +
                   std::to_string(page) + " bytes") !=
        std::string::npos);
  CHECK(r.out.find("  result:         ok, no problem found\n") != std::string::npos);
  CHECK(r.err.find("pages read, done") != std::string::npos);  // the progress's last line
  const auto full = run_cli("db check " + db.string() + " --full --quiet");
  CHECK(full.exit_code == 0);
  CHECK(full.out.find("  check:          full (PRAGMA integrity_check)\n") != std::string::npos);
  CHECK(full.err.empty());
  CHECK(slurp(db) == before);
}

TEST_CASE("db check: a corrupt file exits 1 and lists what SQLite found", "[cli]") {
  const auto db = mission_db("cli-db-corrupt.db", 120);
  std::string bytes = slurp(db);
  const std::size_t page = sqlite_page_size(db.string());
  REQUIRE(bytes.size() > 16 * page);
  const std::size_t at = (bytes.size() / page / 2) * page;
  for (std::size_t i = at; i < at + 2 * page; ++i) bytes[i] = static_cast<char>((i * 31 + 7) & 0xff);  // two pages
  std::ofstream(db, std::ios::binary | std::ios::trunc) << bytes;
  for (const char* mode : {"", " --full"}) {
    const auto r = run_cli("db check " + db.string() + mode);
    INFO(mode << ": " << r.out << r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.out.find("  result:         CORRUPT: ") != std::string::npos);
    CHECK(r.out.find("    1. ") != std::string::npos);
    CHECK(r.out.find(".recover") != std::string::npos);
  }
}

TEST_CASE("db check: a missing file, a text file, another application's database and bad arguments exit 2", "[cli]") {
  const auto missing = scratch_dir() / "cli-db-missing.db";
  std::filesystem::remove(missing);
  auto r = run_cli("db check " + missing.string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find(missing.string() + ": no such file") != std::string::npos);
  CHECK(!std::filesystem::exists(missing));  // not created

  const auto text = write_scratch("cli-db-notes.db", std::string(2000, 'n'));
  r = run_cli("db check " + text.string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find(text.string() + ": not a SQLite database") != std::string::npos);

  const auto other = fresh_db("cli-db-other.db");
  REQUIRE(std::system(("sqlite3 " + other.string() + " 'CREATE TABLE notes (x); INSERT INTO notes VALUES (1);'").c_str()) == 0);
  r = run_cli("db check " + other.string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("not a UniSaT mission database") != std::string::npos);

  for (const std::string args : {"db", "db check", "db vacuum x.db", "db check a.db b.db", "db check --fast a.db"}) {
    r = run_cli(args);
    INFO(args << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("usage: unisat db check PATH [--full]") != std::string::npos);
  }
  r = run_cli("db --help");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("Exit status: 0 sound, 1 corrupt, 2") != std::string::npos);
}

TEST_CASE("db check: a newer schema is checked and said to be newer, and a file in use by a server is checked beside it",
          "[cli]") {
  const auto db = mission_db("cli-db-newer.db", 20);
  {
    ServerProcess server(db);  // a mission ticking while the check reads the file
    HttpClient c(server.port());
    const std::string id = create(c, short_mission(100000, 50));
    REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
    wait_for(c, id, [](const json& m) { return m.at("ticks").get<int>() >= 5; });
    const auto r = run_cli("db check " + db.string());
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    const int before = mission(c, id).at("ticks");
    wait_for(c, id, [before](const json& m) { return m.at("ticks").get<int>() > before + 3; });
    CHECK(mission(c, id).at("ticks").get<int>() > before + 3);  // the check did not stop it
    CHECK(server.stop() == 0);
  }
  REQUIRE(std::system(("sqlite3 " + db.string() + " 'PRAGMA user_version = 99;'").c_str()) == 0);
  const auto r = run_cli("db check " + db.string());
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("  schema version: 99 (this binary's: " + std::to_string(unisat::db::current_schema_version()) +
                   "; newer: this binary's server refuses it)") != std::string::npos);
}
