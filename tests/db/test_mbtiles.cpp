// Offline basemaps (db/mbtiles.h, server/runtime/basemap_set.h, api/routes/basemap_routes.h): an
// MBTiles file made here with GDAL (gdal_translate -of MBTILES on a generated raster, gdaladdo
// for the zoom levels) is served by `unisat serve --basemap` at /tiles/{z}/{x}/{y} (XYZ, the
// file's TMS rows flipped) byte for byte, with its content type and caching headers, 404
// outside the set, listed at /api/v1/basemaps; files that are not MBTiles are refused at start
// with a message naming them.
#include <catch2/catch.hpp>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "db/mbtiles.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
namespace fs = std::filesystem;

namespace {

// The raster's corners: a 512 x 512 image over 8.50..8.58 E, 47.34..47.40 N (near Zurich).
constexpr double kWest = 8.50, kEast = 8.58, kSouth = 47.34, kNorth = 47.40;

void run_ok(const std::string& cmd) {
  const auto r = run_command(cmd);
  INFO(cmd << "\n" << r.out << r.err);
  REQUIRE(r.exit_code == 0);
}

/// A GDAL-made MBTiles file (PNG tiles, zoom 11..13), made once per test process.
fs::path gdal_mbtiles(const std::string& name = "zurich") {
  const fs::path out = scratch_dir() / (name + ".mbtiles");
  if (fs::exists(out)) return out;
  REQUIRE(fs::exists("/usr/bin/gdal_translate"));  // Debian gdal-bin (scripts/setup.sh)
  const fs::path ppm = scratch_dir() / (name + ".ppm");
  {
    std::ofstream f(ppm, std::ios::binary);
    f << "P6 512 512 255\n";
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 512; ++x) {
        const bool line = x % 64 == 0 || y % 64 == 0;
        f.put(static_cast<char>(x / 2)).put(static_cast<char>(y / 2)).put(static_cast<char>(line ? 255 : 40));
      }
  }
  char ullr[128];
  std::snprintf(ullr, sizeof ullr, "%.2f %.2f %.2f %.2f", kWest, kNorth, kEast, kSouth);
  run_ok("/usr/bin/gdal_translate -q -of MBTILES -a_srs EPSG:4326 -a_ullr " + std::string(ullr) +
         " -co TILE_FORMAT=PNG " + ppm.string() + " " + out.string());
  run_ok("/usr/bin/gdaladdo -q -r average " + out.string() + " 2 4 8");
  return out;
}

/// The XYZ tile holding (lat, lon) at zoom z (Web Mercator).
std::pair<int, int> xyz(double lat, double lon, int z) {
  const double n = std::ldexp(1.0, z);
  const double r = lat * std::numbers::pi / 180.0;
  const int x = static_cast<int>(std::floor((lon + 180.0) / 360.0 * n));
  const int y = static_cast<int>(std::floor((1.0 - std::asinh(std::tan(r)) / std::numbers::pi) / 2.0 * n));
  return {x, y};
}

/// The file's own bytes at TMS (z, column, row), read with SQLite directly.
std::string stored_tile(const fs::path& file, int z, int col, long long row) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(db, "SELECT tile_data FROM tiles WHERE zoom_level=? AND tile_column=? AND tile_row=?", -1,
                             &st, nullptr) == SQLITE_OK);
  sqlite3_bind_int(st, 1, z);
  sqlite3_bind_int(st, 2, col);
  sqlite3_bind_int64(st, 3, row);
  std::string out;
  if (sqlite3_step(st) == SQLITE_ROW)
    out.assign(static_cast<const char*>(sqlite3_column_blob(st, 0)), static_cast<std::size_t>(sqlite3_column_bytes(st, 0)));
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

void sql(const fs::path& file, const std::string& statement) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open(file.c_str(), &db) == SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, statement.c_str(), nullptr, nullptr, &err);
  INFO(statement << ": " << (err ? err : ""));
  sqlite3_free(err);
  sqlite3_close(db);
  REQUIRE(rc == SQLITE_OK);
}

fs::path copy_of(const fs::path& from, const std::string& name) {
  const fs::path to = scratch_dir() / name;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  return to;
}

}  // namespace

TEST_CASE("a GDAL-made MBTiles file opens with its metadata", "[mbtiles]") {
  auto opened = unisat::db::Mbtiles::open(gdal_mbtiles().string());
  if (auto* e = std::get_if<std::string>(&opened)) FAIL(*e);
  const auto& m = *std::get<std::unique_ptr<unisat::db::Mbtiles>>(opened);
  CHECK(m.info().format == "png");
  CHECK(m.info().minzoom == 11);
  CHECK(m.info().maxzoom == 13);
  CHECK(m.info().bounds[0] == Approx(kWest).margin(1e-4));
  CHECK(m.info().bounds[1] == Approx(kSouth).margin(1e-4));
  CHECK(m.info().bounds[2] == Approx(kEast).margin(1e-4));
  CHECK(m.info().bounds[3] == Approx(kNorth).margin(1e-4));
  const auto [x, y] = xyz(47.37, 8.54, 13);
  const auto t = m.tile(13, x, y);
  REQUIRE(t);
  CHECK(*t == stored_tile(gdal_mbtiles(), 13, x, (1LL << 13) - 1 - y));  // the TMS row flipped
  CHECK(!m.tile(13, x + 40, y));
  CHECK(!m.tile(10, x >> 3, y >> 3));  // below minzoom
  CHECK(!m.tile(13, -1, y));
  CHECK(!m.tile(31, 0, 0));
}

TEST_CASE("the server serves the basemap's tiles byte for byte, 404 outside, and lists it", "[mbtiles][server]") {
  const fs::path file = gdal_mbtiles();
  ServerProcess server(fresh_db("mbtiles.db"), {"--basemap", file.string()});
  HttpClient c(server.port());

  const json list = c.get("/api/v1/basemaps").json();
  REQUIRE(list.at("basemaps").size() == 1);
  const json& b = list.at("basemaps").at(0);
  CHECK(b.at("id") == "zurich");
  CHECK(b.at("format") == "png");
  CHECK(b.at("minzoom") == 11);
  CHECK(b.at("maxzoom") == 13);
  CHECK(b.at("bounds").at(0).get<double>() == Approx(kWest).margin(1e-4));
  CHECK(b.at("bounds").at(3).get<double>() == Approx(kNorth).margin(1e-4));
  CHECK(b.at("tiles") == "/tiles/zurich/{z}/{x}/{y}");
  CHECK(b.contains("attribution"));
  CHECK(list.at("tiles") == "/tiles/{z}/{x}/{y}");

  for (int z = 11; z <= 13; ++z) {
    const auto [x, y] = xyz(47.37, 8.54, z);
    const std::string path = std::to_string(z) + "/" + std::to_string(x) + "/" + std::to_string(y);
    INFO(path);
    const auto r = c.get("/tiles/" + path);
    REQUIRE(r.status == 200);
    CHECK(r.header("content-type") == "image/png");
    CHECK(r.header("cache-control") == "public, max-age=86400");
    CHECK(r.body == stored_tile(file, z, x, (1LL << z) - 1 - y));
    CHECK(r.body.substr(1, 3) == "PNG");
    CHECK(c.get("/tiles/zurich/" + path).body == r.body);
    const std::string tag = r.header("etag");
    REQUIRE(!tag.empty());
    const auto again = c.request("GET", "/tiles/" + path, "", {{"If-None-Match", tag}});
    CHECK(again.status == 304);
    CHECK(again.body.empty());
  }
  const auto [x, y] = xyz(47.37, 8.54, 13);
  const std::vector<std::string> outside_set{"13/" + std::to_string(x + 50) + "/" + std::to_string(y),
                                             "10/" + std::to_string(x >> 3) + "/" + std::to_string(y >> 3),
                                             "14/0/0", "31/0/0", "13/-1/0", "13/8192/0", "13/1.5/2", "a/b/c"};
  for (const std::string& outside : outside_set) {
    INFO(outside);
    const auto r = c.get("/tiles/" + outside);
    CHECK(r.status == 404);
    CHECK(r.header("content-type") == "application/problem+json");
  }
  CHECK(c.get("/tiles/other/13/" + std::to_string(x) + "/" + std::to_string(y)).status == 404);
  CHECK(c.get("/tiles/13/" + std::to_string(x) + "/" + std::to_string(y) + "?v=1").status == 422);
  CHECK(server.stop() == 0);
}

TEST_CASE("several basemaps: the first that has a tile answers, each by its name too", "[mbtiles][server]") {
  const fs::path a = gdal_mbtiles();
  const fs::path b = copy_of(a, "second.mbtiles");
  sql(b, "DELETE FROM tiles WHERE zoom_level = 11; UPDATE metadata SET value = 'second' WHERE name = 'name'; "
         "UPDATE metadata SET value = '12' WHERE name = 'minzoom'; INSERT INTO metadata VALUES ('attribution', 'test data')");
  ServerProcess server(fresh_db("mbtiles2.db"), {"--basemap", b.string() + "," + a.string()});
  HttpClient c(server.port());
  const json list = c.get("/api/v1/basemaps").json().at("basemaps");
  REQUIRE(list.size() == 2);
  CHECK(list.at(0).at("id") == "second");
  CHECK(list.at(0).at("attribution") == "test data");
  CHECK(list.at(0).at("minzoom") == 12);
  CHECK(list.at(1).at("id") == "zurich");
  const auto [x, y] = xyz(47.37, 8.54, 11);
  const std::string z11 = "11/" + std::to_string(x) + "/" + std::to_string(y);
  CHECK(c.get("/tiles/" + z11).status == 200);  // from the second file
  CHECK(c.get("/tiles/second/" + z11).status == 404);
  CHECK(c.get("/tiles/zurich/" + z11).status == 200);
}

TEST_CASE("a file that is not MBTiles is refused at start, naming it", "[mbtiles][cli]") {
  const fs::path db = fresh_db("mbtiles-refused.db");
  const auto refused = [&db](const std::string& args, const std::string& env = "") {
    const auto r = run_cli("serve --port 0 --db " + db.string() + " " + args, env);
    INFO(args << " " << env << "\n" << r.err);
    CHECK(r.exit_code == 2);
    return r.err;
  };
  const fs::path text = write_scratch("notes.mbtiles", "this is not a database\n");
  CHECK(refused("--basemap " + text.string()).find(text.string() + ": not an MBTiles tile set") != std::string::npos);
  CHECK(refused("--basemap " + (scratch_dir() / "missing.mbtiles").string()).find("missing.mbtiles: no such file") !=
        std::string::npos);
  // A SQLite file of another kind (a mission database).
  const fs::path missions = copy_of(gdal_mbtiles(), "other.mbtiles");
  sql(missions, "DROP TABLE tiles");
  CHECK(refused("--basemap " + missions.string()).find("no 'metadata' and 'tiles' tables") != std::string::npos);
  const fs::path vector = copy_of(gdal_mbtiles(), "vector.mbtiles");
  sql(vector, "UPDATE metadata SET value = 'pbf' WHERE name = 'format'");
  CHECK(refused("--basemap " + vector.string()).find("format must be png, jpg or webp, got 'pbf'") != std::string::npos);
  const fs::path bounds = copy_of(gdal_mbtiles(), "bounds.mbtiles");
  sql(bounds, "UPDATE metadata SET value = '8.6,47.3,8.5,47.4' WHERE name = 'bounds'");
  CHECK(refused("--basemap " + bounds.string()).find("bounds must be") != std::string::npos);
  const fs::path zooms = copy_of(gdal_mbtiles(), "zooms.mbtiles");
  sql(zooms, "DELETE FROM metadata WHERE name = 'maxzoom'");
  CHECK(refused("--basemap " + zooms.string()).find("minzoom and maxzoom") != std::string::npos);
  // From the environment: the message says so.
  CHECK(refused("", "UNISAT_BASEMAP=" + text.string()).find("(from UNISAT_BASEMAP)") != std::string::npos);
  // The same name twice.
  const fs::path sub = scratch_dir() / "sub";
  fs::create_directories(sub);
  const fs::path twin = copy_of(gdal_mbtiles(), "sub/zurich.mbtiles");
  CHECK(refused("--basemap " + gdal_mbtiles().string() + "," + twin.string()).find("also named 'zurich'") !=
        std::string::npos);
}
