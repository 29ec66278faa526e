#include "api/routes/http_message.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <utility>

namespace unisat::api {
namespace {

const std::string kEmpty;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Percent-decodes in[begin, end) into `out`; `plus_is_space` for query components (form
// encoding). False on a '%' not followed by two hex digits.
// In a path (`in_path`), an encoded '/' or NUL is refused: "/missions/m-1%2Fstart" must not
// reach the router as a different route, nor a NUL a file name.
bool decode(const std::string& in, std::size_t begin, std::size_t end, bool plus_is_space, bool in_path,
            std::string& out) {
  out.clear();
  out.reserve(end - begin);
  for (std::size_t i = begin; i < end; ++i) {
    const char c = in[i];
    if (c == '%') {
      if (i + 2 >= end) return false;
      const int hi = hex_value(in[i + 1]);
      const int lo = hex_value(in[i + 2]);
      if (hi < 0 || lo < 0) return false;
      const int byte = hi * 16 + lo;
      if (in_path && (byte == '/' || byte == 0)) return false;
      out += static_cast<char>(byte);
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return true;
}

}  // namespace

const std::string& HttpRequest::header(const std::string& name) const {
  const auto it = headers.find(name);
  return it == headers.end() ? kEmpty : it->second;
}

const std::string* HttpRequest::param(const std::string& name) const {
  const auto it = query.find(name);
  return it == query.end() ? nullptr : &it->second;
}

std::string reason_phrase(int status) {
  static constexpr std::pair<int, const char*> kPhrases[] = {
      {100, "Continue"},
      {101, "Switching Protocols"},
      {200, "OK"},
      {201, "Created"},
      {202, "Accepted"},
      {204, "No Content"},
      {206, "Partial Content"},
      {301, "Moved Permanently"},
      {302, "Found"},
      {303, "See Other"},
      {304, "Not Modified"},
      {307, "Temporary Redirect"},
      {308, "Permanent Redirect"},
      {400, "Bad Request"},
      {401, "Unauthorized"},
      {403, "Forbidden"},
      {404, "Not Found"},
      {405, "Method Not Allowed"},
      {406, "Not Acceptable"},
      {408, "Request Timeout"},
      {409, "Conflict"},
      {410, "Gone"},
      {411, "Length Required"},
      {412, "Precondition Failed"},
      {413, "Content Too Large"},
      {414, "URI Too Long"},
      {415, "Unsupported Media Type"},
      {416, "Range Not Satisfiable"},
      {417, "Expectation Failed"},
      {422, "Unprocessable Content"},
      {425, "Too Early"},
      {426, "Upgrade Required"},
      {428, "Precondition Required"},
      {429, "Too Many Requests"},
      {431, "Request Header Fields Too Large"},
      {500, "Internal Server Error"},
      {501, "Not Implemented"},
      {502, "Bad Gateway"},
      {503, "Service Unavailable"},
      {504, "Gateway Timeout"},
      {505, "HTTP Version Not Supported"},
  };
  for (const auto& [code, phrase] : kPhrases)
    if (code == status) return phrase;
  if (status >= 100 && status < 200) return "Informational";
  if (status >= 200 && status < 300) return "Success";
  if (status >= 300 && status < 400) return "Redirection";
  if (status >= 400 && status < 500) return "Client Error";
  return "Server Error";
}

HttpResponse problem(int status, const std::string& detail, const std::string& pointer) {
  // "about:blank": the problem is what the status says, so the title is its reason phrase.
  nlohmann::json body = {{"type", "about:blank"},
                         {"title", reason_phrase(status)},
                         {"status", status},
                         {"detail", detail}};
  if (!pointer.empty()) body["pointer"] = pointer;
  HttpResponse r;
  r.status = status;
  r.content_type = "application/problem+json";
  r.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return r;
}

HttpResponse json_response(int status, const std::string& body) {
  HttpResponse r;
  r.status = status;
  r.body = body;
  return r;
}

bool split_target(const std::string& target, std::string& path,
                  std::map<std::string, std::string>& query) {
  path.clear();
  query.clear();
  const std::size_t end = std::min(target.find('#'), target.size());
  const std::size_t q = std::min(target.find('?'), end);
  if (!decode(target, 0, q, false, true, path)) return false;
  std::string key, value;
  for (std::size_t begin = q + 1; begin < end;) {
    const std::size_t amp = std::min(target.find('&', begin), end);
    if (amp > begin) {
      const std::size_t eq = std::min(target.find('=', begin), amp);
      if (!decode(target, begin, eq, true, false, key)) return false;
      if (!decode(target, std::min(eq + 1, amp), amp, true, false, value)) return false;
      query[key] = value;
    }
    begin = amp + 1;
  }
  return true;
}

}  // namespace unisat::api
