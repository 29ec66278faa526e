#include "server/cli/cli_db.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

#include "db/integrity.h"
#include "db/store.h"
#include "server/cli/cli_args.h"

namespace unisat::cli {
namespace {

constexpr const char* kUsage =
    "usage: unisat db check PATH [--full] [--quiet]\n"
    "  Checks the mission database PATH without writing to it (a running server may hold it):\n"
    "  SQLite's quick_check (every page's structure; the default) or, with --full, its\n"
    "  integrity_check (also every index against its table; slower). Progress goes to stderr\n"
    "  every 2 s, as of the last table checked (--quiet: none), the report to stdout.\n"
    "  Exit status: 0 sound, 1 corrupt, 2 bad arguments or a file that cannot be checked\n"
    "  (missing, not SQLite, another application's database).";

int fail(const std::string& msg) { return usage_error("db", kUsage, msg); }

std::string gib(std::int64_t bytes) {
  char buf[48];
  const double b = static_cast<double>(bytes);
  if (b >= 1024.0 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1024.0 * 1024 * 1024));
  else
    std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  return buf;
}

int run_check(const std::string& path, db::CheckMode mode, bool quiet) {
  const auto t0 = std::chrono::steady_clock::now();
  // SQLite reports progress between b-trees only (db/integrity.h), so a line every 2 s comes
  // from a thread of its own, with the pages read as of the last b-tree checked.
  std::atomic<std::int64_t> read{0}, total{0};
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::thread ticker;
  if (!quiet)
    ticker = std::thread([&] {
      std::unique_lock lock(m);
      while (!cv.wait_for(lock, std::chrono::seconds(2), [&] { return done; })) {
        const std::int64_t n = total, k = read;
        std::fprintf(stderr, "unisat db check: %s: %lld of %lld pages read as of the last table checked (%.0f%%), %.0f s\n",
                     path.c_str(), static_cast<long long>(k), static_cast<long long>(n),
                     n > 0 ? 100.0 * static_cast<double>(k) / static_cast<double>(n) : 0.0,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
    });
  const db::CheckReport r = db::check_database(path, mode, [&](std::int64_t pages, std::int64_t of) {
    read = std::min(pages, of);
    total = of;
    return true;
  });
  {
    std::lock_guard lock(m);
    done = true;
  }
  cv.notify_all();
  if (ticker.joinable()) ticker.join();
  if (!r.ran()) {
    spdlog::error("db check: {}", r.error);
    return 2;
  }
  if (!quiet)
    std::fprintf(stderr, "unisat db check: %s: %lld pages read, done, %.1f s\n", path.c_str(),
                 static_cast<long long>(r.pages_read), r.seconds);
  const int ours = db::current_schema_version();
  std::printf("unisat db check: %s\n", path.c_str());
  std::printf("  check:          %s (PRAGMA %s)\n", db::to_string(mode),
              mode == db::CheckMode::Full ? "integrity_check" : "quick_check");
  std::printf("  schema version: %d (this binary's: %d%s)\n", r.schema_version, ours,
              r.schema_version > ours ? "; newer: this binary's server refuses it" : "");
  std::printf("  pages:          %lld of %lld bytes (%s), %lld free\n", static_cast<long long>(r.page_count),
              static_cast<long long>(r.page_size), gib(r.page_count * r.page_size).c_str(),
              static_cast<long long>(r.freelist_count));
  std::printf("  read:           %lld pages in %.1f s\n", static_cast<long long>(r.pages_read), r.seconds);
  if (r.ok()) {
    std::printf("  result:         ok, no problem found\n");
    return 0;
  }
  std::printf("  result:         CORRUPT: %zu problem%s%s\n", r.problems.size(), r.problems.size() == 1 ? "" : "s",
              r.problems.size() >= 100 ? " (SQLite stops listing at 100)" : "");
  for (std::size_t i = 0; i < r.problems.size(); ++i) std::printf("    %zu. %s\n", i + 1, r.problems[i].c_str());
  std::printf("  what to do:     keep a copy of the file; a server serves what it can read of it; `sqlite3 %s "
              "'.recover'` salvages the readable rows into a new database\n",
              path.c_str());
  return 1;
}

}  // namespace

int run_db(const std::vector<std::string>& args) {
  if (args.empty()) return fail("a subcommand is needed (check)");
  if (args[0] == "--help" || args[0] == "-h") {
    std::printf("%s\n", kUsage);
    return 0;
  }
  if (args[0] != "check") return fail("unknown subcommand '" + args[0] + "' (the one there is: check)");
  std::string path;
  bool full = false, quiet = false;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--full") {
      full = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--help" || a == "-h") {
      std::printf("%s\n", kUsage);
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      return fail("unknown argument '" + a + "'");
    } else if (!path.empty()) {
      return fail("one PATH only (got '" + path + "' and '" + a + "')");
    } else {
      path = a;
    }
  }
  if (path.empty()) return fail("PATH is needed: the database file to check");
  return run_check(path, full ? db::CheckMode::Full : db::CheckMode::Quick, quiet);
}

}  // namespace unisat::cli
