// Fuzz target: the network front, from raw bytes on a socket. The input is sent as it is over
// a loopback TCP connection to a real server::HttpServer in this process (Boost.Beast's parser,
// the session's limits, pipelining, Expect: 100-continue, the WebSocket upgrade and frames),
// whose handlers are the real server::Front of `unisat serve`: bearer tokens (server/http/auth.h),
// the Origin check (server/http/origin_policy.h) and the browser app's static files
// (server/http/static_files.h), then a real api::Router. Behind the router are stand-in routes, so
// that every input starts from the same state and nothing runs in the background (the real
// routes are fuzz_http_path's):
//   GET /api/v1/whoami (viewer), POST (operator), DELETE (admin): 200 {"role": ..., "bytes": N}
//   WS  /api/v1/echo (viewer): says {"type":"hello"}, then sends back every text it gets
// After the input the client half-closes and reads until the server closes.
//
// What must hold, else abort():
//  - the server closes the connection within 10 s (no hang), and answers well-formed
//    responses ("HTTP/1.1 NNN ...\r\n...\r\n\r\n" with a Content-Length body), none 5xx;
//  - nothing outside the web root is ever served: no answer carries the marker text of the
//    files beside the root (reached by `..`, encodings or the root's symbolic links);
//  - a 200 of a static file is byte for byte one of the root's files (or empty, for HEAD);
//  - a whoami answer's role is never more than the input's tokens give: "admin" only when the
//    admin token is in the input, "operator" only with the operator's or the admin's, and so on;
//  - the server keeps serving: every input is a new connection to the same server.
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cctype>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "api/routes/http_message.h"
#include "api/routes/router.h"
#include "server/http/auth.h"
#include "server/http/front.h"
#include "server/http/http_server.h"
#include "server/http/origin_policy.h"
#include "server/http/static_files.h"
#include "server/telemetry/metrics.h"

namespace {

using json = nlohmann::json;
using namespace unisat;
namespace fs = std::filesystem;

constexpr std::size_t kMaxInput = 1 << 16;
constexpr auto kCloseTimeout = std::chrono::seconds(10);
constexpr const char* kMarker = "SECRET-BESIDE-THE-WEB-ROOT";
constexpr const char* kAdminToken = "admin-token-4f1c9e2a7b3d";
constexpr const char* kOperatorToken = "operator-token-8e2d5a1f6c";
constexpr const char* kViewerToken = "viewer-token-3b7a9c4e0d21";

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_http_front: %s\n", what.c_str());
  std::abort();
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  if (!f) fail("fixture: cannot write " + p.string());
}

class Fixture {
 public:
  Fixture() {
    spdlog::set_level(spdlog::level::off);
    std::string templ = (fs::temp_directory_path() / "unisat-fuzz-front-XXXXXX").string();
    if (!::mkdtemp(templ.data())) fail("cannot make a scratch folder");
    dir_ = templ;
    // The root, with a sub-folder, and links out of it; the marker beside and outside it.
    const fs::path root = dir_ / "web";
    fs::create_directories(root / "assets");
    fs::create_directories(dir_ / "outside");
    files_ = {{"index.html", "<!doctype html><title>front fuzz</title><p>index</p>\n"},
              {"app.js", "console.log('front fuzz');\n"},
              {"assets/style.css", "body { margin: 0; }\n"},
              {"assets/a b.txt", "a file with a space\n"}};
    for (const auto& [name, text] : files_) write_file(root / name, text);
    write_file(dir_ / "secret.txt", std::string(kMarker) + " beside\n");
    write_file(dir_ / "outside" / "secret.txt", std::string(kMarker) + " outside\n");
    fs::create_symlink(dir_ / "outside", root / "out");
    fs::create_symlink("../secret.txt", root / "link.txt");
    web_ = std::make_unique<server::StaticFiles>(root);
    if (const auto why = web_->usable(); !why.empty()) fail("fixture: web root: " + why);

    auto tokens = server::TokenTable::parse(
        json{{"tokens",
              {{{"name", "a"}, {"token", kAdminToken}, {"role", "admin"}},
               {{"name", "o"}, {"token", kOperatorToken}, {"role", "operator"}},
               {{"name", "v"}, {"token", kViewerToken}, {"role", "viewer"}}}}}
            .dump(),
        "fuzz tokens");
    if (const auto* e = std::get_if<std::string>(&tokens)) fail("fixture: tokens: " + *e);
    tokens_ = std::get<server::TokenTable>(std::move(tokens));
    std::string err;
    auto origins = server::OriginPolicy::parse("https://ops.example", err);
    if (!origins) fail("fixture: origins: " + err);
    origins_ = *origins;

    const auto whoami = [](const api::HttpRequest& req, const api::PathParams&, api::Responder respond) {
      api::HttpResponse r;
      r.body = json{{"role", api::role_name(req.role)}, {"bytes", req.body.size()}}.dump();
      respond(std::move(r));
    };
    router_.add("GET", "/api/v1/whoami", api::Role::Viewer, "who am I", whoami);
    router_.add("POST", "/api/v1/whoami", api::Role::Operator, "who am I, with a body", whoami);
    router_.add("DELETE", "/api/v1/whoami", api::Role::Admin, "who am I, as admin", whoami);
    router_.add_ws("/api/v1/echo", api::Role::Viewer, "echo", [](const api::HttpRequest&, const api::PathParams&) {
      auto conn = std::make_shared<std::weak_ptr<api::WsConnection>>();
      api::WsHandlers h;
      h.on_open = [conn](std::shared_ptr<api::WsConnection> c) {
        *conn = c;
        c->send_event(R"({"type":"hello"})");
      };
      h.on_text = [conn](const std::string& text) {
        if (auto c = conn->lock()) c->send_event(text);
      };
      h.on_close = [] {};
      return api::WsUpgrade(std::move(h));
    });
    front_ = std::make_unique<server::Front>(server::Front{tokens_, origins_, web_.get(), router_, metrics_});

    server::HttpServerOptions o;
    o.port = 0;
    o.threads = 2;
    o.max_body_bytes = 8192;
    o.max_header_bytes = 4096;
    o.read_timeout = std::chrono::milliseconds(2000);
    o.max_connections = 16;
    o.ws_max_message_bytes = 4096;
  o.ws_write_timeout = std::chrono::milliseconds(2000);
    http_ = std::make_unique<server::HttpServer>(
        o, [f = front_.get()](api::HttpRequest req, api::Responder respond) { f->http(std::move(req), std::move(respond)); },
        [f = front_.get()](const api::HttpRequest& req) { return f->upgrade(req); });
    if (const auto e = http_->start(); !e.empty()) fail("fixture: cannot listen: " + e);
  }
  ~Fixture() {
    http_->stop();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Fixture(const Fixture&) = delete;
  Fixture& operator=(const Fixture&) = delete;

  std::uint16_t port() const { return http_->port(); }
  bool is_root_file(const std::string& body) const {
    return std::any_of(files_.begin(), files_.end(), [&](const auto& f) { return f.second == body; });
  }

 private:
  fs::path dir_;
  std::vector<std::pair<std::string, std::string>> files_;
  std::unique_ptr<server::StaticFiles> web_;
  server::TokenTable tokens_;
  server::OriginPolicy origins_;
  api::Router router_;
  server::Metrics metrics_;
  std::unique_ptr<server::Front> front_;
  std::unique_ptr<server::HttpServer> http_;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

/// Sends `input` on a new connection, half-closes, and returns all the server sent until it
/// closed. Writes and reads interleave, so a server that answers before reading everything
/// (or stops reading) never deadlocks the client.
std::string exchange(std::uint16_t port, std::string_view input) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) fail("socket");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno != EINPROGRESS) fail("connect");
  std::string got;
  std::size_t sent = 0;
  bool shut = false;
  const auto deadline = std::chrono::steady_clock::now() + kCloseTimeout;
  char buf[16384];
  for (;;) {
    if (sent == input.size() && !shut) {
      ::shutdown(fd, SHUT_WR);
      shut = true;
    }
    pollfd p{fd, static_cast<short>(POLLIN | (shut ? 0 : POLLOUT)), 0};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) fail("the server did not close the connection within 10 s");
    if (::poll(&p, 1, static_cast<int>(left.count())) < 0) {
      if (errno == EINTR) continue;  // libFuzzer's timer
      fail(std::string("poll: ") + std::strerror(errno));
    }
    if (p.revents & POLLIN) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n == 0) break;
      if (n < 0 && errno != EAGAIN) break;  // a reset: the server closed too
      if (n > 0) got.append(buf, static_cast<std::size_t>(n));
    } else if (p.revents & (POLLERR | POLLHUP)) {
      break;
    }
    if (!shut && (p.revents & POLLOUT)) {
      const ssize_t n = ::send(fd, input.data() + sent, input.size() - sent, MSG_NOSIGNAL);
      if (n > 0) sent += static_cast<std::size_t>(n);
      if (n < 0 && errno != EAGAIN) sent = input.size();  // the server closed its side: stop sending
    }
  }
  ::close(fd);
  return got;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// A header's value in a response's header block ("" when absent).
std::string header(const std::string& head, const std::string& name) {
  const std::string h = lower(head);
  const std::string key = "\r\n" + name + ":";
  const auto at = h.find(key);
  if (at == std::string::npos) return "";
  auto from = at + key.size();
  const auto end = head.find("\r\n", from);
  while (from < end && head[from] == ' ') ++from;
  return head.substr(from, end - from);
}

/// `s` with every %XX decoded (a token may come percent-encoded in the access_token parameter).
std::string percent_decoded(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(std::string(s.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

/// What the client sent, as sent and percent-decoded (decoded once per input).
struct Sent {
  explicit Sent(std::string_view bytes) : raw(bytes), decoded(percent_decoded(bytes)) {}
  /// True when `text` is in the input either way.
  bool has(const char* text) const {
    return raw.find(text) != std::string_view::npos || decoded.find(text) != std::string::npos;
  }
  std::string_view raw;
  std::string decoded;
};

/// UNISAT_FUZZ_VERBOSE=1: each answer's status line and body length on stderr.
const bool kVerbose = std::getenv("UNISAT_FUZZ_VERBOSE") != nullptr;

/// The checks of one answer; `input` is what the client sent.
void check_answer(const Fixture& f, const Sent& input, int status, const std::string& head, const std::string& body) {
  if (kVerbose) std::fprintf(stderr, "  %s (%zu body bytes)\n", head.substr(0, head.find('\r')).c_str(), body.size());
  if (status < 100 || status > 499) fail("status " + std::to_string(status) + ":\n" + head);
  const std::string type = header(head, "content-type");
  if (status == 200 && type.find("json") == std::string::npos && !body.empty() && !f.is_root_file(body))
    fail("a 200 that is not a file of the root:\n" + head + body);
  if (status == 200 && type.find("json") != std::string::npos && body.find("\"role\"") != std::string::npos) {
    const std::string role = json::parse(body).at("role");
    const bool admin = input.has(kAdminToken), op = input.has(kOperatorToken), viewer = input.has(kViewerToken);
    const bool allowed = role == "admin" ? admin : role == "operator" ? admin || op : role == "viewer" ? admin || op || viewer : false;
    if (!allowed) fail("the role " + role + " without its token in the input:\n" + head + body);
  }
}

/// Walks the responses the server sent and checks each.
void check_all(const Fixture& f, const Sent& input, const std::string& got) {
  // (An answer may echo the input: the marker counts only when the input does not carry it.)
  if (got.find(kMarker) != std::string::npos && !input.has(kMarker)) fail("a file outside the web root was served:\n" + got);
  std::size_t p = 0;
  while (p < got.size()) {
    if (got.compare(p, 9, "HTTP/1.1 ") != 0 && got.compare(p, 9, "HTTP/1.0 ") != 0)
      fail("no status line at byte " + std::to_string(p) + ":\n" + got.substr(p, 200));
    const auto end = got.find("\r\n\r\n", p);
    if (end == std::string::npos) fail("a response without the end of its header block:\n" + got.substr(p, 400));
    const std::string head = got.substr(p, end + 2 - p);
    if (head.size() < 12 || !std::isdigit(static_cast<unsigned char>(head[9])) ||
        !std::isdigit(static_cast<unsigned char>(head[10])) || !std::isdigit(static_cast<unsigned char>(head[11])))
      fail("a malformed status line:\n" + head);
    const int status = std::atoi(head.c_str() + 9);
    p = end + 4;
    if (status == 101) return check_answer(f, input, status, head, "");  // WebSocket frames follow
    std::string body;
    if (status >= 200 && status != 204 && status != 304) {
      const std::string length = header(head, "content-length");
      if (length.empty() || length.find_first_not_of("0123456789") != std::string::npos)
        fail("an answer without a Content-Length:\n" + head);
      const std::size_t n = std::stoul(length);
      // A HEAD answer has the length of the body it does not send: the next response (or the
      // end) follows at once. When both readings fit, the body is taken.
      const bool body_fits = p + n <= got.size() && (p + n == got.size() || got.compare(p + n, 7, "HTTP/1.") == 0);
      const bool headless = p == got.size() || got.compare(p, 7, "HTTP/1.") == 0;
      if (body_fits) {
        body = got.substr(p, n);
        p += n;
      } else if (!headless) {
        fail("a body that does not match its Content-Length:\n" + head);
      }
    }
    check_answer(f, input, status, head, body);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxInput) return -1;
  Fixture& f = fixture();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  check_all(f, Sent(input), exchange(f.port(), input));
  return 0;
}
