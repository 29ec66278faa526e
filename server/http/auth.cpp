#include "server/http/auth.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace unisat::server {
namespace {

/// Equal in time independent of where the strings differ (length leaks, content does not).
bool same(const std::string& a, const std::string& b) {
  const std::size_t n = std::max(a.size(), b.size());
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0;
}

std::string presented_token(const api::HttpRequest& req) {
  const std::string& auth = req.header("authorization");
  if (auth.size() > 7 && (auth.compare(0, 7, "Bearer ") == 0 || auth.compare(0, 7, "bearer ") == 0))
    return auth.substr(7);
  // Browsers cannot set headers on a WebSocket: the subprotocol list or the query.
  const std::string& proto = req.header("sec-websocket-protocol");
  std::size_t i = 0;
  while (i < proto.size()) {
    std::size_t j = proto.find(',', i);
    if (j == std::string::npos) j = proto.size();
    std::string p = proto.substr(i, j - i);
    while (!p.empty() && p.front() == ' ') p.erase(p.begin());
    while (!p.empty() && p.back() == ' ') p.pop_back();
    if (p.rfind("bearer.", 0) == 0) return p.substr(7);
    i = j + 1;
  }
  if (const std::string* q = req.param("access_token")) return *q;
  return "";
}

}  // namespace

std::variant<TokenTable, std::string> TokenTable::parse(const std::string& text, const std::string& source) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return source + ": not valid JSON";
  if (!j.is_object() || !j.contains("tokens") || !j["tokens"].is_array())
    return source + ": /tokens: must be an array of {\"name\", \"token\", \"role\"}";
  for (const auto& [k, v] : j.items())
    if (k != "tokens") return source + ": /" + k + ": is not a known field";
  TokenTable t;
  for (std::size_t i = 0; i < j["tokens"].size(); ++i) {
    const auto& e = j["tokens"][i];
    const std::string at = source + ": /tokens/" + std::to_string(i);
    if (!e.is_object()) return at + ": must be an object";
    for (const auto& [k, v] : e.items())
      if (k != "name" && k != "token" && k != "role") return at + "/" + k + ": is not a known field";
    TokenEntry te;
    if (!e.contains("token") || !e["token"].is_string()) return at + "/token: is required (a string)";
    te.token = e["token"].get<std::string>();
    if (te.token.size() < 16) return at + "/token: must be at least 16 characters";
    for (char c : te.token)
      if (c <= ' ' || c == ',' || c == 127) return at + "/token: must not contain spaces, commas or control characters";
    if (!e.contains("role") || !e["role"].is_string()) return at + "/role: is required (viewer, operator or admin)";
    const std::string role = e["role"].get<std::string>();
    if (role == "viewer") te.role = api::Role::Viewer;
    else if (role == "operator") te.role = api::Role::Operator;
    else if (role == "admin") te.role = api::Role::Admin;
    else return at + "/role: must be viewer, operator or admin";
    te.name = e.value("name", "token" + std::to_string(i));
    if (e.contains("name") && !e["name"].is_string()) return at + "/name: must be a string";
    for (const auto& other : t.entries_)
      if (other.token == te.token) return at + "/token: the same token is listed twice";
    t.entries_.push_back(std::move(te));
  }
  if (t.entries_.empty()) return source + ": /tokens: lists no token (omit --tokens for loopback without tokens)";
  return t;
}

std::variant<TokenTable, std::string> TokenTable::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open the tokens file";
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse(buf.str(), path);
}

api::Role TokenTable::role_of(const api::HttpRequest& req, std::string* name) const {
  if (entries_.empty()) {
    if (name) *name = "anonymous";
    return api::Role::Admin;
  }
  const std::string tok = presented_token(req);
  api::Role role = api::Role::None;
  for (const auto& e : entries_) {
    if (same(tok, e.token) && !tok.empty()) {
      role = e.role;
      if (name) *name = e.name;
    }
  }
  return role;
}

bool is_loopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace unisat::server
