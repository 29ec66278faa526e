// The offline basemaps of `unisat serve --basemap A.mbtiles[,B.mbtiles...]`: every file opened
// and validated at start (db/mbtiles.h), each named by its file's stem, served by
// api/routes/basemap_routes.h.
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "api/routes/basemap_service.h"
#include "db/mbtiles.h"

namespace unisat::server {

class BasemapSet : public api::BasemapService {
 public:
  /// Opens every file; the first that is refused gives the error (naming it). A stem that is
  /// not made of letters, digits, '.', '_' and '-', or that two files share, is refused too.
  static std::variant<std::shared_ptr<BasemapSet>, std::string> open(const std::vector<std::string>& paths);

  const std::vector<api::BasemapInfo>& basemaps() const override { return infos_; }
  std::optional<api::Tile> tile(const std::string& id, int z, int x, int y) const override;

 private:
  std::vector<std::unique_ptr<db::Mbtiles>> files_;
  std::vector<api::BasemapInfo> infos_;
};

/// "a.mbtiles,b.mbtiles" -> its non-empty parts.
std::vector<std::string> split_basemap_list(const std::string& list);

}  // namespace unisat::server
