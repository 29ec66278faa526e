// The SQLite connection of a Store, internal to the store's files (db/store*.cpp): a cached
// statement (Stmt), the connection and its statement cache (Db), a transaction (Txn), and the
// Failure they throw, which every Store method turns into its error text or its logged read
// error; it never leaves them.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>

namespace unisat::db::detail {

/// Thrown inside the store's files with the text a method returns; never leaves them.
struct Failure {
  int code = SQLITE_ERROR;  ///< SQLite (extended) result code
  std::string what;
};

[[noreturn]] inline void fail(std::string what, int code = SQLITE_ERROR) {
  throw Failure{code, std::move(what)};
}

[[noreturn]] inline void fail_sqlite(sqlite3* db) {
  fail(sqlite3_errmsg(db), sqlite3_extended_errcode(db));
}

/// A cached statement in use: bound on construction, reset and unbound when it goes.
class Stmt {
 public:
  explicit Stmt(sqlite3_stmt* s) : s_(s) {}
  Stmt(Stmt&& o) noexcept : s_(std::exchange(o.s_, nullptr)) {}
  ~Stmt() {
    if (!s_) return;
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  template <class... A>
  void bind(const A&... args) {
    int i = 0;
    (bind_one(++i, args), ...);
  }
  void bind_blob(int i, const std::string& v) {
    check(sqlite3_bind_blob64(s_, i, v.data(), v.size(), SQLITE_STATIC));
  }
  void bind_text(int i, const std::string& v) { bind_one(i, v); }
  void bind_int(int i, const std::optional<int>& v) { bind_one(i, v); }

  /// The raw result code of the next step (SQLITE_ROW, SQLITE_DONE or an error).
  int step_rc() { return sqlite3_step(s_); }
  /// True on a row, false when done; throws on an error.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail_sqlite(db());
  }
  void run() {
    while (step()) {
    }
  }

  bool is_null(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }
  bool is_blob(int c) const { return sqlite3_column_type(s_, c) == SQLITE_BLOB; }
  std::int64_t i64(int c) const { return sqlite3_column_int64(s_, c); }
  int i32(int c) const { return sqlite3_column_int(s_, c); }
  double dbl(int c) const { return sqlite3_column_double(s_, c); }
  std::string text(int c) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s_, c));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, c)))
             : std::string();
  }
  std::string blob(int c) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(s_, c));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, c)))
             : std::string();
  }

  sqlite3* db() const { return sqlite3_db_handle(s_); }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail_sqlite(db());
  }
  void bind_one(int i, const std::string& v) {
    check(sqlite3_bind_text64(s_, i, v.data(), v.size(), SQLITE_STATIC, SQLITE_UTF8));
  }
  void bind_one(int i, std::int64_t v) { check(sqlite3_bind_int64(s_, i, v)); }
  void bind_one(int i, int v) { check(sqlite3_bind_int(s_, i, v)); }
  void bind_one(int i, double v) { check(sqlite3_bind_double(s_, i, v)); }
  void bind_one(int i, const std::optional<double>& v) {
    check(v ? sqlite3_bind_double(s_, i, *v) : sqlite3_bind_null(s_, i));
  }
  void bind_one(int i, const std::optional<int>& v) {
    check(v ? sqlite3_bind_int(s_, i, *v) : sqlite3_bind_null(s_, i));
  }

  sqlite3_stmt* s_;
};

/// The connection and its statement cache.
class Db {
 public:
  Db() = default;
  ~Db() {
    for (auto& [sql, s] : cache_) sqlite3_finalize(s);
    if (handle) sqlite3_close(handle);
  }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  /// The cached statement of `sql` (a string literal: cached by its address), bound to args.
  template <class... A>
  Stmt stmt(const char* sql, const A&... args) {
    auto it = cache_.find(sql);
    if (it == cache_.end()) {
      sqlite3_stmt* s = nullptr;
      if (sqlite3_prepare_v3(handle, sql, -1, SQLITE_PREPARE_PERSISTENT, &s, nullptr) != SQLITE_OK)
        fail_sqlite(handle);
      it = cache_.emplace(sql, s).first;
    }
    Stmt st(it->second);
    st.bind(args...);
    return st;
  }
  template <class... A>
  void exec(const char* sql, const A&... args) {
    stmt(sql, args...).run();
  }
  std::int64_t scalar(const char* sql) {
    Stmt s = stmt(sql);
    if (!s.step()) fail(std::string("no result from ") + sql);
    return s.i64(0);
  }
  std::int64_t changes() const { return sqlite3_changes64(handle); }

  sqlite3* handle = nullptr;

 private:
  std::unordered_map<const char*, sqlite3_stmt*> cache_;
};

/// BEGIN (IMMEDIATE for writes) ... COMMIT; rolls back when left without commit().
class Txn {
 public:
  Txn(Db& db, bool write) : db_(db) { db_.exec(write ? "BEGIN IMMEDIATE" : "BEGIN"); }
  ~Txn() {
    if (!sqlite3_get_autocommit(db_.handle))
      sqlite3_exec(db_.handle, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Txn(const Txn&) = delete;
  Txn& operator=(const Txn&) = delete;
  void commit() { db_.exec("COMMIT"); }

 private:
  Db& db_;
};

inline bool is(const Failure& f, int primary) { return (f.code & 0xff) == primary; }

}  // namespace unisat::db::detail
