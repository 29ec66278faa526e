// The json log formatter and the thread's current request id (server/telemetry/log_format.h).
#include "server/telemetry/log_format.h"

#include <spdlog/details/log_msg.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <utility>

namespace unisat::server {
namespace {

thread_local std::string t_request_id;

// A JSON string literal of `s`: quotes, backslashes and control characters escaped, invalid
// UTF-8 replaced by U+FFFD (a log line must stay valid JSON whatever was logged).
std::string json_string(std::string_view s) {
  return nlohmann::json(std::string(s))
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// "2026-12-13T19:33:04.540Z"
std::string utc_time(spdlog::log_clock::time_point t) {
  using namespace std::chrono;
  const auto since = t.time_since_epoch();
  const auto secs = floor<seconds>(since);
  const auto ms = duration_cast<milliseconds>(since - secs).count();
  const std::time_t tt = static_cast<std::time_t>(secs.count());
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

class JsonLogFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    const auto level = spdlog::level::to_string_view(msg.level);
    std::string line = "{\"time\":\"" + utc_time(msg.time) + "\",\"level\":\"" +
                       std::string(level.data(), level.size()) + "\",\"msg\":" +
                       json_string(std::string_view(msg.payload.data(), msg.payload.size()));
    if (!t_request_id.empty()) line += ",\"request_id\":" + json_string(t_request_id);
    line += "}\n";
    dest.append(line.data(), line.data() + line.size());
  }
  std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<JsonLogFormatter>();
  }
};

// The text pattern's %*: "[ID] " while a request id is set on the logging thread.
class RequestIdFlag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg&, const std::tm&, spdlog::memory_buf_t& dest) override {
    if (t_request_id.empty()) return;
    dest.push_back('[');
    dest.append(t_request_id.data(), t_request_id.data() + t_request_id.size());
    dest.push_back(']');
    dest.push_back(' ');
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<RequestIdFlag>(); }
};

}  // namespace

std::unique_ptr<spdlog::formatter> make_text_log_formatter() {
  auto f = std::make_unique<spdlog::pattern_formatter>();
  f->add_flag<RequestIdFlag>('*').set_pattern(kTextLogPattern);
  return f;
}

bool set_log_format(std::string_view name) {
  if (name == "text") {
    spdlog::set_formatter(make_text_log_formatter());
    return true;
  }
  if (name == "json") {
    spdlog::set_formatter(make_json_log_formatter());
    return true;
  }
  return false;
}

std::unique_ptr<spdlog::formatter> make_json_log_formatter() {
  return std::make_unique<JsonLogFormatter>();
}

const std::string& current_request_id() { return t_request_id; }

ScopedRequestId::ScopedRequestId(std::string id)
    : previous_(std::exchange(t_request_id, std::move(id))) {}

ScopedRequestId::~ScopedRequestId() { t_request_id = std::move(previous_); }

}  // namespace unisat::server
