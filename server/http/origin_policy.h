// Which browser origins may talk to the server. A browser sends `Origin` with every
// WebSocket handshake and with every request that is not a plain GET/HEAD; a page from
// another site must not open a mission stream or start, stop or delete missions with the
// credentials (or, without --tokens, the loopback trust) of the operator's browser. Requests
// without an Origin header (curl, C2 tools, the server's own app on GET) are not affected.
// The server's own origin (scheme + the request's Host) is always allowed; `--allowed-origins`
// adds others. The server sends no CORS headers: cross-origin pages cannot read answers.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "api/routes/http_message.h"

namespace unisat::server {

class OriginPolicy {
 public:
  /// Only the server's own origin.
  OriginPolicy() = default;
  /// From the --allowed-origins value: comma-separated `scheme://host[:port]` origins, or `*`
  /// (any origin). On error returns nullopt and sets `error` to the offending entry and why.
  static std::optional<OriginPolicy> parse(const std::string& list, std::string& error);

  /// True when `req` carries no Origin, or one this policy allows. `websocket` is true for an
  /// upgrade request (checked whatever the method).
  bool allows(const api::HttpRequest& req, bool websocket) const;

  /// "" or the reason `req` is refused, for the 403 problem.
  std::string refusal(const api::HttpRequest& req, bool websocket) const;

 private:
  bool any_ = false;
  std::vector<std::string> origins_;  ///< normalised: lower-case scheme and host, no default port
};

/// "HTTP://Ops.Example:80" -> "http://ops.example"; nullopt when it is not an origin
/// (a path, a query, userinfo, another scheme than http/https, an empty host).
std::optional<std::string> normalise_origin(const std::string& origin);

}  // namespace unisat::server
