#include "db/mbtiles.h"

#include <sqlite3.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

namespace unisat::db {
namespace {

constexpr double kMaxMercatorLat = 85.0511288;

/// A number with nothing after it, or nullopt.
std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  while (end && (*end == ' ' || *end == '\t')) ++end;
  if (!end || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> zoom(const std::string& s) {
  const auto v = number(s);
  if (!v || *v != std::floor(*v) || *v < 0 || *v > 30) return std::nullopt;
  return static_cast<int>(*v);
}

struct Statement {
  sqlite3_stmt* s = nullptr;
  ~Statement() { sqlite3_finalize(s); }
};

}  // namespace

Mbtiles::~Mbtiles() { sqlite3_close(db_); }

std::variant<std::unique_ptr<Mbtiles>, std::string> Mbtiles::open(const std::string& path) {
  const std::string where = path + ": ";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return where + "no such file";
  std::unique_ptr<Mbtiles> m(new Mbtiles());
  m->info_.path = path;
  if (sqlite3_open_v2(path.c_str(), &m->db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK)
    return where + "cannot open: " + (m->db_ ? sqlite3_errmsg(m->db_) : "out of memory");
  const auto fail = [&](const std::string& why) { return where + "not an MBTiles tile set: " + why; };
  {
    Statement st;
    if (sqlite3_prepare_v2(m->db_, "SELECT name FROM sqlite_master WHERE type IN ('table', 'view')", -1, &st.s,
                           nullptr) != SQLITE_OK)
      return fail(sqlite3_errmsg(m->db_));
    bool metadata = false, tiles = false;
    while (sqlite3_step(st.s) == SQLITE_ROW) {
      const std::string n = reinterpret_cast<const char*>(sqlite3_column_text(st.s, 0));
      metadata = metadata || n == "metadata";
      tiles = tiles || n == "tiles";
    }
    if (!metadata || !tiles) return fail("it has no 'metadata' and 'tiles' tables");
  }
  std::map<std::string, std::string> meta;
  {
    Statement st;
    if (sqlite3_prepare_v2(m->db_, "SELECT name, value FROM metadata", -1, &st.s, nullptr) != SQLITE_OK)
      return fail(std::string("metadata: ") + sqlite3_errmsg(m->db_));
    while (sqlite3_step(st.s) == SQLITE_ROW) {
      const auto* n = sqlite3_column_text(st.s, 0);
      const auto* v = sqlite3_column_text(st.s, 1);
      if (n && v) meta[reinterpret_cast<const char*>(n)] = reinterpret_cast<const char*>(v);
    }
  }
  {
    Statement st;
    if (sqlite3_prepare_v2(m->db_, "SELECT zoom_level, tile_column, tile_row, tile_data FROM tiles LIMIT 0", -1, &st.s,
                           nullptr) != SQLITE_OK)
      return fail(std::string("tiles: ") + sqlite3_errmsg(m->db_));
  }
  MbtilesInfo& info = m->info_;
  info.name = meta.count("name") && !meta["name"].empty() ? meta["name"] : std::filesystem::path(path).stem().string();
  info.attribution = meta["attribution"];
  info.description = meta["description"];
  info.format = meta["format"];
  if (info.format == "jpeg") info.format = "jpg";
  if (info.format != "png" && info.format != "jpg" && info.format != "webp")
    return fail("metadata format must be png, jpg or webp, got '" + meta["format"] + "'");
  if (!meta.count("bounds")) return fail("metadata has no bounds");
  {
    std::vector<double> b;
    std::stringstream ss(meta["bounds"]);
    std::string part;
    while (std::getline(ss, part, ',')) {
      const auto v = number(part);
      if (!v) return fail("metadata bounds must be four numbers left,bottom,right,top, got '" + meta["bounds"] + "'");
      b.push_back(*v);
    }
    if (b.size() != 4 || !(b[0] >= -180 && b[2] <= 180 && b[0] < b[2]) ||
        !(b[1] >= -kMaxMercatorLat - 1e-6 && b[3] <= kMaxMercatorLat + 1e-6 && b[1] < b[3]))
      return fail("metadata bounds must be left,bottom,right,top in WGS84 degrees (left < right, bottom < top, "
                  "latitudes within 85.0511), got '" + meta["bounds"] + "'");
    info.bounds = {b[0], b[1], b[2], b[3]};
  }
  const auto minz = zoom(meta["minzoom"]);
  const auto maxz = zoom(meta["maxzoom"]);
  if (!minz || !maxz || *minz > *maxz)
    return fail("metadata minzoom and maxzoom must be integers in 0..30 with minzoom <= maxzoom, got '" +
                meta["minzoom"] + "' and '" + meta["maxzoom"] + "'");
  info.minzoom = *minz;
  info.maxzoom = *maxz;
  return m;
}

std::optional<std::string> Mbtiles::tile(int z, int x, int y) const {
  if (z < info_.minzoom || z > info_.maxzoom || z < 0 || z > 30) return std::nullopt;
  const long long n = 1LL << z;
  if (x < 0 || y < 0 || x >= n || y >= n) return std::nullopt;
  const std::lock_guard lock(mu_);
  Statement st;
  if (sqlite3_prepare_v2(db_, "SELECT tile_data FROM tiles WHERE zoom_level = ? AND tile_column = ? AND tile_row = ?", -1,
                         &st.s, nullptr) != SQLITE_OK)
    return std::nullopt;
  sqlite3_bind_int(st.s, 1, z);
  sqlite3_bind_int(st.s, 2, x);
  sqlite3_bind_int64(st.s, 3, n - 1 - y);
  if (sqlite3_step(st.s) != SQLITE_ROW) return std::nullopt;
  const void* data = sqlite3_column_blob(st.s, 0);
  const int size = sqlite3_column_bytes(st.s, 0);
  if (!data || size <= 0) return std::nullopt;
  return std::string(static_cast<const char*>(data), static_cast<std::size_t>(size));
}

}  // namespace unisat::db
