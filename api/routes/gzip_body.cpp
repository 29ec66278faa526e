#include "api/routes/gzip_body.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>

namespace unisat::api {
namespace {

std::string trimmed_lower(std::string s) {
  const auto space = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!s.empty() && space(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && space(static_cast<unsigned char>(s[i]))) ++i;
  s.erase(0, i);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

bool accepts_gzip(const std::string& accept_encoding) {
  std::size_t at = 0;
  while (at <= accept_encoding.size()) {
    const std::size_t end = std::min(accept_encoding.find(',', at), accept_encoding.size());
    const std::string item = accept_encoding.substr(at, end - at);
    at = end + 1;
    const std::size_t semi = item.find(';');
    const std::string coding = trimmed_lower(item.substr(0, semi));
    if (coding != "gzip" && coding != "x-gzip" && coding != "*") continue;
    double q = 1.0;
    if (semi != std::string::npos) {
      const std::string param = trimmed_lower(item.substr(semi + 1));
      if (param.rfind("q=", 0) == 0) q = std::strtod(param.c_str() + 2, nullptr);
    }
    if (q > 0.0) return true;
  }
  return false;
}

std::string gzip(const std::string& data) {
  z_stream z{};
  // windowBits 15 + 16: a gzip header and trailer instead of zlib's.
  if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) return "";
  std::string out(deflateBound(&z, static_cast<uLong>(data.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return rc == Z_STREAM_END ? out : "";
}

void gzip_if_accepted(const HttpRequest& req, HttpResponse& resp) {
  resp.headers.emplace_back("Vary", "Accept-Encoding");
  if (!accepts_gzip(req.header("accept-encoding"))) return;
  std::string packed = gzip(resp.body);
  if (packed.empty() && !resp.body.empty()) return;  // not reached: deflate on memory does not fail
  resp.body = std::move(packed);
  resp.headers.emplace_back("Content-Encoding", "gzip");
}

}  // namespace unisat::api
