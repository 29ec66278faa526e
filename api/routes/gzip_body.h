// A response body in the gzip content coding (RFC 9110 8.4.1.3), for the answers that are large
// and compress well (a mission's export bundle: JSON with base64 clouds), when the client says it
// takes it (Accept-Encoding).
#pragma once

#include <string>

#include "api/routes/http_message.h"

namespace unisat::api {

/// True when an Accept-Encoding value accepts gzip: a "gzip" (or "x-gzip", or "*") coding
/// whose q is not 0. Codings are compared without case; an empty value accepts none.
bool accepts_gzip(const std::string& accept_encoding);

/// `data` as one gzip member (deflate, level 6).
std::string gzip(const std::string& data);

/// The response with its body gzipped and Content-Encoding: gzip when `req` accepts gzip, and
/// Vary: Accept-Encoding either way.
void gzip_if_accepted(const HttpRequest& req, HttpResponse& resp);

}  // namespace unisat::api
