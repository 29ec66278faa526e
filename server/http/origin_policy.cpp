#include "server/http/origin_policy.h"

#include <algorithm>
#include <cctype>

namespace unisat::server {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::string header(const api::HttpRequest& req, const char* name) {
  const auto it = req.headers.find(name);
  return it == req.headers.end() ? std::string() : it->second;
}

bool safe_method(const std::string& m) { return m == "GET" || m == "HEAD"; }

}  // namespace

std::optional<std::string> normalise_origin(const std::string& origin) {
  const std::string o = lower(trim(origin));
  const auto sep = o.find("://");
  if (sep == std::string::npos) return std::nullopt;
  const std::string scheme = o.substr(0, sep);
  if (scheme != "http" && scheme != "https") return std::nullopt;
  std::string authority = o.substr(sep + 3);
  if (authority.empty() || authority.find_first_of("/?#@ \t") != std::string::npos) return std::nullopt;
  // Host, optionally [IPv6], then an optional :port of digits.
  std::string host = authority, port;
  const auto close = authority.rfind(']');
  const auto colon = authority.rfind(':');
  if (colon != std::string::npos && (close == std::string::npos || colon > close)) {
    host = authority.substr(0, colon);
    port = authority.substr(colon + 1);
    if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) return std::nullopt;
    if (std::stol(port) > 65535) return std::nullopt;
  }
  if (host.empty() || host == "[]") return std::nullopt;
  if ((scheme == "http" && port == "80") || (scheme == "https" && port == "443")) port.clear();
  return scheme + "://" + host + (port.empty() ? "" : ":" + port);
}

std::optional<OriginPolicy> OriginPolicy::parse(const std::string& list, std::string& error) {
  OriginPolicy p;
  std::size_t start = 0;
  while (start <= list.size()) {
    const auto comma = list.find(',', start);
    const std::string item = trim(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (item == "*") {
      p.any_ = true;
    } else if (auto o = normalise_origin(item)) {
      p.origins_.push_back(*o);
    } else {
      error = "'" + item + "' is not an origin (scheme://host[:port] with scheme http or https, or *)";
      return std::nullopt;
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return p;
}

std::string OriginPolicy::refusal(const api::HttpRequest& req, bool websocket) const {
  const auto it = req.headers.find("origin");
  if (it == req.headers.end()) return "";
  if (!websocket && safe_method(req.method)) return "";
  if (any_) return "";
  const auto origin = normalise_origin(it->second);
  if (!origin) return "Origin '" + it->second + "' is not an origin this server accepts";
  const std::string host = lower(trim(header(req, "host")));
  for (const char* scheme : {"http://", "https://"}) {
    const auto own = normalise_origin(scheme + host);
    if (own && *own == *origin) return "";
  }
  if (std::find(origins_.begin(), origins_.end(), *origin) != origins_.end()) return "";
  return "Origin " + *origin + " is not this server's own and not in --allowed-origins";
}

bool OriginPolicy::allows(const api::HttpRequest& req, bool websocket) const {
  return refusal(req, websocket).empty();
}

}  // namespace unisat::server
