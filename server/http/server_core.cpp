#include "server/http/server_core.h"

#include <cstdio>
#include <utility>

namespace unisat::server {

ServerCore::ServerCore(HttpServerOptions o, HttpServer::HttpHandler h, HttpServer::UpgradeHandler u)
    : options(std::move(o)), http(std::move(h)), upgrade(std::move(u)) {}

std::string ServerCore::next_request_id() {
  const auto n = static_cast<unsigned long long>(++requests_);
  char buf[32];
  std::snprintf(buf, sizeof buf, "r-%06llu", n);
  return buf;
}

void ServerCore::note_backlog(std::size_t n) {
  std::size_t seen = frame_backlog_peak.load();
  while (n > seen && !frame_backlog_peak.compare_exchange_weak(seen, n)) {
  }
}

bool ServerCore::add(std::shared_ptr<Connection> c) {
  std::lock_guard lock(m_);
  if (stopping_) return false;
  Connection* key = c.get();
  open_.emplace(key, std::move(c));
  connections_ = open_.size();
  return true;
}

void ServerCore::remove(Connection* c) {
  std::shared_ptr<Connection> keep;  // destroyed after the lock is released
  {
    std::lock_guard lock(m_);
    const auto it = open_.find(c);
    if (it == open_.end()) return;
    keep = std::move(it->second);
    open_.erase(it);
    connections_ = open_.size();
    if (open_.empty()) cv_.notify_all();
  }
}

bool ServerCore::replace(Connection* old, std::shared_ptr<Connection> now) {
  std::shared_ptr<Connection> keep;  // destroyed after the lock is released
  std::lock_guard lock(m_);
  const auto it = open_.find(old);
  if (it != open_.end()) {
    keep = std::move(it->second);
    open_.erase(it);
  }
  if (!stopping_) {
    Connection* key = now.get();
    open_.emplace(key, std::move(now));
  }
  connections_ = open_.size();
  if (open_.empty()) cv_.notify_all();
  return !stopping_;
}

std::vector<std::shared_ptr<Connection>> ServerCore::stop_accepting() {
  {
    std::lock_guard lock(m_);
    stopping_ = true;
  }
  return snapshot();
}

std::vector<std::shared_ptr<Connection>> ServerCore::snapshot() const {
  std::lock_guard lock(m_);
  std::vector<std::shared_ptr<Connection>> out;
  out.reserve(open_.size());
  for (const auto& [key, c] : open_) out.push_back(c);
  return out;
}

bool ServerCore::wait_empty(std::chrono::steady_clock::time_point until) {
  std::unique_lock lock(m_);
  return cv_.wait_until(lock, until, [this] { return open_.empty(); });
}

}  // namespace unisat::server
