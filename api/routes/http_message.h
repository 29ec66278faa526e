// The HTTP request and response as the route handlers see them, independent of the network
// library: server/http_server turns Beast messages into these and back, so that api/ holds
// the routes and their wire format without depending on the server.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace unisat::api {

/// Roles of bearer tokens, in increasing power: each role may do what the ones below may.
enum class Role { None = 0, Viewer = 1, Operator = 2, Admin = 3 };

struct HttpRequest {
  std::string method;                          ///< "GET", "POST", ... (upper case)
  std::string target;                          ///< as received: "/api/v1/missions?state=running"
  std::string path;                            ///< percent-decoded path without the query
  std::map<std::string, std::string> query;    ///< percent-decoded query parameters (last one wins)
  std::map<std::string, std::string> headers;  ///< header names in lower case
  std::string body;
  std::string remote;                          ///< peer address, "127.0.0.1"
  std::string request_id;                      ///< set by the server for logs
  Role role = Role::None;                      ///< set by the server from the bearer token

  /// The header's value, or "" when absent. `name` in lower case.
  const std::string& header(const std::string& name) const;
  /// The query parameter's value, or nullptr when absent.
  const std::string* param(const std::string& name) const;
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  ///< extra headers (Location, Allow, ...)
};

/// Answers a request exactly once, from any thread. A handler must call it exactly once: later
/// calls are ignored, a call after the connection (or the server) is gone is a no-op, and a
/// Responder whose every copy is destroyed uncalled answers 500 (a bug in the handler, logged)
/// so that the connection does not wait for an answer that never comes.
using Responder = std::function<void(HttpResponse)>;

/// An RFC 9457 problem: {"type", "title", "status", "detail", "pointer"?} as
/// application/problem+json. `pointer` is the JSON pointer of the offending field in the
/// request body, or the name of the offending query parameter / header ("?limit").
HttpResponse problem(int status, const std::string& detail, const std::string& pointer = "");

/// The reason phrase of an HTTP status (RFC 9110 wording: 413 "Content Too Large",
/// 422 "Unprocessable Content"); a generic one for codes it does not know.
std::string reason_phrase(int status);

/// A JSON body with the given status.
HttpResponse json_response(int status, const std::string& body);

/// Splits "/a%20b?x=1&y=%2F" into the decoded path and query; false when the percent
/// encoding is invalid or the path has an encoded '/' (%2F) or NUL (%00).
bool split_target(const std::string& target, std::string& path, std::map<std::string, std::string>& query);

}  // namespace unisat::api
