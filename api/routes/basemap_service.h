// What the basemap routes need from the server, as an interface (api/routes/basemap_routes.h holds
// the routes; server/runtime/basemap_set.h implements it with the MBTiles files of
// `unisat serve --basemap`).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace unisat::api {

struct BasemapInfo {
  std::string id;           ///< URL name: the file's stem ("alps" for alps.mbtiles)
  std::string name;         ///< the tile set's metadata name
  std::string format;       ///< png, jpg or webp
  std::string attribution;  ///< "" when the file has none
  std::array<double, 4> bounds{};  ///< west, south, east, north (WGS84 degrees)
  int minzoom = 0;
  int maxzoom = 0;
};

struct Tile {
  std::string data;
  std::string format;  ///< png, jpg or webp
};

class BasemapService {
 public:
  virtual ~BasemapService() = default;
  /// The tile sets, in the order given at start.
  virtual const std::vector<BasemapInfo>& basemaps() const = 0;
  /// The tile at XYZ (z, x, y) of set `id`, or with `id` empty of the first set that has one
  /// there; nullopt when none has.
  virtual std::optional<Tile> tile(const std::string& id, int z, int x, int y) const = 0;
};

}  // namespace unisat::api
