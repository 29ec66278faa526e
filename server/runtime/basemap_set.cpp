#include "server/runtime/basemap_set.h"

#include <cctype>
#include <filesystem>
#include <sstream>

namespace unisat::server {

std::vector<std::string> split_basemap_list(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string part;
  while (std::getline(ss, part, ','))
    if (!part.empty()) out.push_back(part);
  return out;
}

std::variant<std::shared_ptr<BasemapSet>, std::string> BasemapSet::open(const std::vector<std::string>& paths) {
  auto set = std::make_shared<BasemapSet>();
  for (const std::string& path : paths) {
    auto opened = db::Mbtiles::open(path);
    if (auto* e = std::get_if<std::string>(&opened)) return *e;
    auto file = std::get<std::unique_ptr<db::Mbtiles>>(std::move(opened));
    const db::MbtilesInfo& in = file->info();
    api::BasemapInfo b;
    b.id = std::filesystem::path(path).stem().string();
    bool plain = !b.id.empty();
    for (char c : b.id)
      plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-');
    if (!plain) return path + ": the file's name (before .mbtiles) must be letters, digits, '.', '_' or '-': it names "
                       "the basemap in /tiles/NAME/{z}/{x}/{y}";
    for (const auto& other : set->infos_)
      if (other.id == b.id) return path + ": another basemap file is also named '" + b.id + "'";
    b.name = in.name;
    b.format = in.format;
    b.attribution = in.attribution;
    b.bounds = in.bounds;
    b.minzoom = in.minzoom;
    b.maxzoom = in.maxzoom;
    set->infos_.push_back(std::move(b));
    set->files_.push_back(std::move(file));
  }
  return set;
}

std::optional<api::Tile> BasemapSet::tile(const std::string& id, int z, int x, int y) const {
  for (std::size_t i = 0; i < files_.size(); ++i) {
    if (!id.empty() && infos_[i].id != id) continue;
    if (auto data = files_[i]->tile(z, x, y)) return api::Tile{std::move(*data), infos_[i].format};
    if (!id.empty()) break;
  }
  return std::nullopt;
}

}  // namespace unisat::server
