// The built browser app as static files (`unisat serve --web-root DIR`, by default the `web`
// folder beside the executable, which `make build` fills from web/).
//
// GET and HEAD of any path outside the API (/api/, /healthz, /readyz, /metrics) are files
// under the root: "/" is index.html; a path with a `.`/`..` segment, a backslash or a NUL, or
// one that resolves (through symbolic links too) outside the root is 404, never a file
// elsewhere. Content types by extension; index.html is not cached, the rest revalidates.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "api/routes/http_message.h"

namespace unisat::server {

class StaticFiles {
 public:
  /// `root` must be a folder with an index.html; see usable().
  explicit StaticFiles(std::filesystem::path root);

  /// "" when the root is a folder with index.html, else why not.
  std::string usable() const;
  const std::filesystem::path& root() const { return root_; }

  /// True for requests this serves: GET/HEAD of a path outside the API and /tiles/.
  static bool handles(const api::HttpRequest& req);
  /// The file's answer (200), or a 404 problem.
  api::HttpResponse serve(const api::HttpRequest& req) const;

  /// The content type for a file name, by extension ("application/octet-stream" otherwise).
  static std::string content_type(const std::filesystem::path& file);

 private:
  std::optional<std::filesystem::path> resolve(const std::string& path) const;
  std::filesystem::path root_;
};

}  // namespace unisat::server
