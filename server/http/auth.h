// Bearer tokens with roles, from the --tokens file:
//   {"tokens": [{"name": "ops-1", "token": "…", "role": "viewer" | "operator" | "admin"}]}
// Tokens must be at least 16 characters and distinct. A request carries its token as
// "Authorization: Bearer TOKEN"; a browser's WebSocket may instead pass it as the
// subprotocol "bearer.TOKEN" or the query parameter access_token. Comparison takes the
// same time whatever the token (every known token is compared in full).
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "api/routes/http_message.h"

namespace unisat::server {

struct TokenEntry {
  std::string name;
  std::string token;
  api::Role role = api::Role::Viewer;
};

class TokenTable {
 public:
  /// An empty table: no authentication (the server then binds loopback only).
  TokenTable() = default;
  /// Reads the tokens file; on error a message naming the file, the field and the reason.
  static std::variant<TokenTable, std::string> load(const std::string& path);
  static std::variant<TokenTable, std::string> parse(const std::string& text, const std::string& source);

  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }
  /// The role of the request's token (Role::None without a valid one); with an empty table
  /// every request is Admin. `name` gets the token's name for logs.
  api::Role role_of(const api::HttpRequest& req, std::string* name = nullptr) const;

 private:
  std::vector<TokenEntry> entries_;
};

/// True when `host` is a loopback address (127.0.0.0/8, ::1, "localhost").
bool is_loopback(const std::string& host);

}  // namespace unisat::server
