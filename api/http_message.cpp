#include "api/http_message.h"

#include <algorithm>
#include <nlohmann/json.hpp>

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
bool decode(const std::string& in, std::size_t begin, std::size_t end, bool plus_is_space,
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
      out += static_cast<char>(hi * 16 + lo);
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
  switch (status) {
    case 100: return "Continue";
    case 101: return "Switching Protocols";
    case 200: return "OK";
    case 201: return "Created";
    case 202: return "Accepted";
    case 204: return "No Content";
    case 206: return "Partial Content";
    case 301: return "Moved Permanently";
    case 302: return "Found";
    case 303: return "See Other";
    case 304: return "Not Modified";
    case 307: return "Temporary Redirect";
    case 308: return "Permanent Redirect";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 406: return "Not Acceptable";
    case 408: return "Request Timeout";
    case 409: return "Conflict";
    case 410: return "Gone";
    case 411: return "Length Required";
    case 412: return "Precondition Failed";
    case 413: return "Content Too Large";
    case 414: return "URI Too Long";
    case 415: return "Unsupported Media Type";
    case 416: return "Range Not Satisfiable";
    case 417: return "Expectation Failed";
    case 422: return "Unprocessable Content";
    case 425: return "Too Early";
    case 426: return "Upgrade Required";
    case 428: return "Precondition Required";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 501: return "Not Implemented";
    case 502: return "Bad Gateway";
    case 503: return "Service Unavailable";
    case 504: return "Gateway Timeout";
    case 505: return "HTTP Version Not Supported";
    default: break;
  }
  if (status >= 100 && status < 200) return "Informational";
  if (status >= 200 && status < 300) return "Success";
  if (status >= 300 && status < 400) return "Redirection";
  if (status >= 400 && status < 500) return "Client Error";
  return "Server Error";
}

HttpResponse problem(int status, const std::string& detail, const std::string& pointer) {
  // "about:blank": the problem is what the status says, so the title is its reason phrase.
  nlohmann::json body = {
      {"type", "about:blank"}, {"title", reason_phrase(status)}, {"status", status}, {"detail", detail}};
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

bool split_target(const std::string& target, std::string& path, std::map<std::string, std::string>& query) {
  path.clear();
  query.clear();
  const std::size_t end = std::min(target.find('#'), target.size());
  const std::size_t q = std::min(target.find('?'), end);
  if (!decode(target, 0, q, false, path)) return false;
  std::string key, value;
  for (std::size_t begin = q + 1; begin < end;) {
    const std::size_t amp = std::min(target.find('&', begin), end);
    if (amp > begin) {
      const std::size_t eq = std::min(target.find('=', begin), amp);
      if (!decode(target, begin, eq, true, key)) return false;
      if (!decode(target, std::min(eq + 1, amp), amp, true, value)) return false;
      query[key] = value;
    }
    begin = amp + 1;
  }
  return true;
}

}  // namespace unisat::api
