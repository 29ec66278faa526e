// The server's log line formats (spdlog): `text`, the human-readable pattern, or `json`, one
// JSON object per line for log collectors. Also the request id of the request being handled
// on this thread, which every line written meanwhile carries (text: "[ID] " before the message;
// json: "request_id").
#pragma once

#include <spdlog/formatter.h>

#include <memory>
#include <string>
#include <string_view>
#include <utility>

namespace unisat::server {

/// The text pattern: `[2026-12-13 19:33:04.540] [info] [r-7] message` (local time).
/// `%*` is the request id in brackets and a space while one is set (nothing otherwise).
inline constexpr const char* kTextLogPattern = "[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %*%v";

/// Sets the format of every registered logger and of those made later: "text" or "json".
/// Returns false (and changes nothing) for another name.
bool set_log_format(std::string_view name);

/// The json format: `{"time": "2026-12-13T19:33:04.540Z", "level": "info", "msg": "...",
/// "request_id": "..."}` and a newline. `time` is UTC with milliseconds, `level` is spdlog's
/// level name, `msg` is JSON-escaped (invalid UTF-8 becomes U+FFFD), `request_id` is present
/// only while a ScopedRequestId is alive on the logging thread.
std::unique_ptr<spdlog::formatter> make_json_log_formatter();
/// kTextLogPattern's formatter (with its %* flag).
std::unique_ptr<spdlog::formatter> make_text_log_formatter();

/// The request id set on this thread by the innermost live ScopedRequestId, or "".
const std::string& current_request_id();

/// Sets this thread's current request id for its lifetime; restores the previous one after.
/// Only the thread that creates it sees the id: work handed to another thread (a mission
/// strand, a later completion handler) carries it when wrapped by carrying_request_id.
class ScopedRequestId {
 public:
  explicit ScopedRequestId(std::string id);
  ~ScopedRequestId();
  ScopedRequestId(const ScopedRequestId&) = delete;
  ScopedRequestId& operator=(const ScopedRequestId&) = delete;

 private:
  std::string previous_;
};

/// `f` made to run under the request id current where it is wrapped: for work posted to a
/// strand or a timer on behalf of a request, so that the lines it logs carry the id.
template <class F>
auto carrying_request_id(F f) {
  return [id = current_request_id(), f = std::move(f)](auto&&... args) mutable {
    const ScopedRequestId scoped(id);
    return f(std::forward<decltype(args)>(args)...);
  };
}

}  // namespace unisat::server
