// An MBTiles 1.3 tile set (https://github.com/mapbox/mbtiles-spec): a SQLite file of map
// tiles, `metadata` (name, value) and `tiles` (zoom_level, tile_column, tile_row, tile_data),
// as GDAL (gdal_translate -of MBTILES), QGIS, Mission Planner and ATAK make them for
// offline maps. Opened read-only and never written.
//
// open() validates the file and refuses, naming it: a file that is not SQLite, one without a
// `metadata` and a `tiles` table (or view), a `format` that is not png, jpg (or jpeg) or webp,
// missing or invalid `bounds` ("left,bottom,right,top" in WGS84 degrees, left < right,
// bottom < top, within -180..180 and -85.0511..85.0511), missing or invalid `minzoom` /
// `maxzoom` (integers in 0..30, min <= max).
//
// tile() takes XYZ coordinates (the web's: row 0 at the north) and reads the TMS row of the
// file (row 0 at the south): tile_row = 2^z - 1 - y.
// Thread-safety: one connection behind a mutex; any thread may call tile().
#pragma once

#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>

struct sqlite3;

namespace unisat::db {

struct MbtilesInfo {
  std::string path;
  std::string name;         ///< metadata name, or the file's stem
  std::string format;       ///< png, jpg or webp (jpeg is jpg)
  std::string attribution;  ///< metadata attribution, or ""
  std::string description;  ///< metadata description, or ""
  std::array<double, 4> bounds{};  ///< left (west), bottom (south), right (east), top (north)
  int minzoom = 0;
  int maxzoom = 0;
};

class Mbtiles {
 public:
  static std::variant<std::unique_ptr<Mbtiles>, std::string> open(const std::string& path);
  ~Mbtiles();
  Mbtiles(const Mbtiles&) = delete;
  Mbtiles& operator=(const Mbtiles&) = delete;

  const MbtilesInfo& info() const { return info_; }
  /// The tile's bytes at XYZ (z, x, y), or nullopt when the set has none there.
  std::optional<std::string> tile(int z, int x, int y) const;

 private:
  Mbtiles() = default;
  MbtilesInfo info_;
  sqlite3* db_ = nullptr;
  mutable std::mutex mu_;
};

}  // namespace unisat::db
