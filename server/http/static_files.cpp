#include "server/http/static_files.h"

#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>

namespace unisat::server {
namespace fs = std::filesystem;

StaticFiles::StaticFiles(fs::path root) {
  std::error_code ec;
  root_ = fs::weakly_canonical(fs::absolute(std::move(root), ec), ec);
}

std::string StaticFiles::usable() const {
  std::error_code ec;
  if (!fs::is_directory(root_, ec)) return root_.string() + " is not a folder";
  if (!fs::is_regular_file(root_ / "index.html", ec)) return root_.string() + " has no index.html";
  return "";
}

bool StaticFiles::handles(const api::HttpRequest& req) {
  if (req.method != "GET" && req.method != "HEAD") return false;
  const std::string& p = req.path;
  if (p == "/api" || p.rfind("/api/", 0) == 0) return false;
  if (p.rfind("/tiles/", 0) == 0) return false;  // the basemap's tiles (api/routes/basemap_routes.h)
  return p != "/healthz" && p != "/readyz" && p != "/metrics";
}

std::string StaticFiles::content_type(const fs::path& file) {
  static const std::pair<const char*, const char*> types[] = {
      {".html", "text/html; charset=utf-8"},  {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"}, {".css", "text/css; charset=utf-8"},
      {".map", "application/json"},            {".json", "application/json"},
      {".svg", "image/svg+xml"},               {".png", "image/png"},
      {".ico", "image/x-icon"},                {".txt", "text/plain; charset=utf-8"},
      {".wasm", "application/wasm"},           {".woff2", "font/woff2"}};
  const std::string ext = file.extension().string();
  for (const auto& [e, t] : types)
    if (ext == e) return t;
  return "application/octet-stream";
}

std::optional<fs::path> StaticFiles::resolve(const std::string& path) const {
  if (path.empty() || path.front() != '/') return std::nullopt;
  if (path.find('\\') != std::string::npos || path.find('\0') != std::string::npos) return std::nullopt;
  fs::path rel;
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string seg = path.substr(start, end - start);
    if (seg == "." || seg == "..") return std::nullopt;
    if (!seg.empty()) rel /= seg;
    start = end + 1;
  }
  if (rel.empty() || path.back() == '/') rel /= "index.html";
  std::error_code ec;
  const fs::path file = fs::weakly_canonical(root_ / rel, ec);
  if (ec) return std::nullopt;
  // Confined to the root, symbolic links included.
  auto [r, f] = std::mismatch(root_.begin(), root_.end(), file.begin(), file.end());
  if (r != root_.end()) return std::nullopt;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  return file;
}

api::HttpResponse StaticFiles::serve(const api::HttpRequest& req) const {
  const auto file = resolve(req.path);
  if (!file) return api::problem(404, "no such file: " + req.path);
  std::ifstream in(*file, std::ios::binary);
  if (!in) return api::problem(404, "no such file: " + req.path);
  api::HttpResponse r;
  r.body.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  r.content_type = content_type(*file);
  r.headers.emplace_back("Cache-Control", "no-cache");
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  return r;
}

}  // namespace unisat::server
