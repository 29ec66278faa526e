// The browser app's static files (server/http/static_files.h) through a real `unisat serve` with
// its own web root: what is served, with which type, and that nothing outside the root is.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "server/http/static_files.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using namespace unisat::test;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A web root with an index, a script, a nested file and a link pointing out of the root,
// next to a secret file that must never be served.
fs::path make_root() {
  const fs::path base = scratch_dir() / "static";
  fs::remove_all(base);
  const fs::path root = base / "web";
  write(root / "index.html", "<!doctype html><title>app</title>");
  write(root / "app.js", "export const x = 1;");
  write(root / "app.css", "body{}");
  write(root / "assets" / "logo.svg", "<svg/>");
  write(base / "secret.txt", "do not serve");
  fs::create_symlink(base / "secret.txt", root / "leak.txt");
  fs::create_directory_symlink(base, root / "up");
  return root;
}

}  // namespace

TEST_CASE("the web root's files are served with their types, the API beside them", "[static]") {
  const fs::path root = make_root();
  ServerProcess server(fresh_db("static.db"), {"--web-root", root.string()});
  HttpClient c(server.port());

  const auto index = c.get("/");
  CHECK(index.status == 200);
  CHECK(index.body == "<!doctype html><title>app</title>");
  CHECK(index.header("content-type") == "text/html; charset=utf-8");
  CHECK(index.header("cache-control") == "no-cache");
  CHECK(c.get("/index.html").body == index.body);
  CHECK(c.get("/app.js").header("content-type") == "text/javascript; charset=utf-8");
  CHECK(c.get("/app.css").header("content-type") == "text/css; charset=utf-8");
  const auto svg = c.get("/assets/logo.svg");
  CHECK(svg.status == 200);
  CHECK(svg.header("content-type") == "image/svg+xml");
  CHECK(c.get("/assets/").status == 404);  // a folder without index.html
  const auto head = c.request("HEAD", "/app.js", "");
  CHECK(head.status == 200);
  CHECK(head.body.empty());
  CHECK(head.header("content-length") == "19");

  // The API and the operations routes are not files.
  CHECK(c.get("/api/v1/missions").status == 200);
  CHECK(c.get("/healthz").status == 200);
  CHECK(c.get("/metrics").status == 200);
  const auto routes = c.get("/api/v1");
  CHECK(routes.status == 200);
  CHECK(routes.body.find("/api/v1/missions/{id}/definition") != std::string::npos);
  CHECK(c.get("/api/v1/nothing").status == 404);
  CHECK(c.post("/app.js", "{}").status == 404);  // not a route: only GET and HEAD read files
}

TEST_CASE("nothing outside the web root is served (dot segments, encodings, links)", "[static]") {
  const fs::path root = make_root();
  ServerProcess server(fresh_db("static-confined.db"), {"--web-root", root.string()});
  HttpClient c(server.port());
  for (const char* target : {"/../secret.txt", "/%2e%2e/secret.txt", "/assets/../../secret.txt", "/..%2fsecret.txt",
                             "/%2E%2E%2Fsecret.txt", "/./index.html", "/leak.txt", "/up/secret.txt",
                             "/assets%5c..%5c..%5csecret.txt", "/index.html%00.js", "/nothing.js"}) {
    INFO(target);
    const auto r = c.get(target);
    CHECK(r.status >= 400);
    CHECK(r.status < 500);
    CHECK(r.body.find("do not serve") == std::string::npos);
  }
  // The raw request line too (no client normalisation in between).
  const std::string raw = raw_exchange(server.port(), "GET /../../secret.txt HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  CHECK(raw.find("404") != std::string::npos);
  CHECK(raw.find("do not serve") == std::string::npos);
  CHECK(c.get("/").status == 200);  // and it still serves
}

TEST_CASE("a web root that is not a built app is refused at start, the default one is optional", "[static]") {
  const auto missing = run_cli("serve --port 0 --db " + (scratch_dir() / "static-bad.db").string() +
                               " --web-root " + (scratch_dir() / "no-such-folder").string());
  CHECK(missing.exit_code == 2);
  CHECK(missing.err.find("--web-root") != std::string::npos);
  CHECK(missing.err.find("is not a folder") != std::string::npos);
  const fs::path empty = scratch_dir() / "static-empty";
  fs::create_directories(empty);
  const auto no_index = run_cli("serve --port 0 --db " + (scratch_dir() / "static-bad.db").string() + " --web-root " +
                                empty.string());
  CHECK(no_index.exit_code == 2);
  CHECK(no_index.err.find("has no index.html") != std::string::npos);

  // Without --web-root: the app beside the executable when the build made it (make build),
  // otherwise / lists the API routes.
  ServerProcess server(fresh_db("static-default.db"));
  HttpClient c(server.port());
  const auto index = c.get("/");
  CHECK(index.status == 200);
  if (fs::exists(fs::path(UNISAT_BINARY).parent_path() / "web" / "index.html"))
    CHECK(index.body.find("<main id=\"app\">") != std::string::npos);
  else
    CHECK(index.body.find("/api/v1/missions/{id}/definition") != std::string::npos);

  CHECK(unisat::server::StaticFiles::content_type("a/b.wasm") == "application/wasm");
  CHECK(unisat::server::StaticFiles::content_type("noext") == "application/octet-stream");
}
