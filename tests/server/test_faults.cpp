// Faults around a real `unisat serve`: a full disk (RLIMIT_FSIZE: writes fail with EFBIG as
// they would with ENOSPC; and a real ENOSPC on a small tmpfs in a mount namespace of the
// test's own), a read-only database file, and WebSocket clients that disconnect mid-frame,
// flood commands or never read. In each, the mission that cannot go on fails with a clear
// event, everything else keeps working, nothing stored is lost, the server stays up. And an
// engine out of memory (RLIMIT_AS) answers a stable problem, never the exception's text.
// (SIGKILL at random moments is test_history's.)
#include <catch2/catch.hpp>

#include <sched.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tests/support/cost_definitions.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

const std::string kApi = "/api/v1/missions/";

/// Runs a mission to its end over HTTP; REQUIREs that it finishes.
void run_to_end(HttpClient& c, const std::string& id) {
  REQUIRE(c.post(kApi + id + "/start", "").status == 200);
  const json m = wait_for(c, id, [](const json& j) { return !in_state(j, "running"); }, 120s);
  REQUIRE(m.at("state") == "finished");
}

/// A mission of `ticks` ticks run to its end by a server of its own on `db`; its id and its
/// stored tick messages.
std::pair<std::string, std::vector<std::string>> stored_mission(const fs::path& db, int ticks) {
  ServerProcess server(db);
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(ticks, 0));
  run_to_end(c, id);
  auto stored = stored_ticks(c, id);
  REQUIRE(static_cast<int>(stored.size()) == ticks);
  CHECK(server.stop() == 0);
  return {id, std::move(stored)};
}

/// A folder of the test's own that a server run as another user (nobody) can reach wherever
/// the clone lives: the build tree may be inside a folder only its owner may enter (a clone
/// in `mktemp -d`), so the binary and the web root beside it are copied into the system's
/// temporary folder, every folder 0755 and every file readable, the binary 0755. The layout
/// is the build tree's (the web root beside the binary, where `unisat serve` looks by
/// default), so the server serves what it serves from the build tree. Removed at the end.
struct ReachableCopy {
  fs::path dir;
  fs::path binary;
  bool web = false;
  explicit ReachableCopy(const std::string& name)
      : dir(fs::temp_directory_path() / ("unisat_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir / "bin");
    binary = dir / "bin" / "unisat";
    fs::copy_file(UNISAT_BINARY, binary);
    const fs::path web_root = fs::path(UNISAT_BINARY).parent_path() / "web";
    web = fs::exists(web_root / "index.html");
    if (web) fs::copy(web_root, dir / "bin" / "web", fs::copy_options::recursive);
    const auto dir_mode = fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                          fs::perms::others_read | fs::perms::others_exec;
    const auto file_mode = fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                           fs::perms::others_read;
    fs::permissions(dir, dir_mode);
    for (const auto& e : fs::recursive_directory_iterator(dir))
      fs::permissions(e.path(), e.is_directory() ? dir_mode : file_mode);
    fs::permissions(binary, dir_mode);
  }
  ~ReachableCopy() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  ReachableCopy(const ReachableCopy&) = delete;
  ReachableCopy& operator=(const ReachableCopy&) = delete;
};

/// How many tick messages a replay of `id` at 16x sends before it ends.
int replayed_ticks(std::uint16_t port, const std::string& id) {
  WsClient replay(port, kApi + id + "/replay?speed=16");
  int n = 0;
  while (auto msg = replay.read(10s)) {
    const json j = json::parse(*msg);
    if (j.at("type") == "tick") ++n;
    if (j.at("type") == "replay" && j.value("state", "") == "ended") break;
  }
  return n;
}

/// The tick t of every "tick" message a viewer receives until the mission's state leaves
/// running (or 60 s pass), and that final state.
struct Watched {
  std::vector<int> ticks;
  std::string final_state;
};
Watched watch(WsClient& ws) {
  Watched w;
  while (auto msg = ws.read(60s)) {
    const json j = json::parse(*msg);
    if (j.at("type") == "tick") w.ticks.push_back(j.at("t").get<int>());
    if (j.at("type") == "state" && j.at("state") != "running") {
      w.final_state = j.at("state");
      break;
    }
  }
  return w;
}

/// Watches mission `id` on `viewer` until it leaves running; REQUIREs that it failed, with an
/// error saying a tick could not be stored. The mission then, and what the viewer saw.
std::pair<json, Watched> watch_failure(WsClient& viewer, HttpClient& c, const std::string& id) {
  Watched w = watch(viewer);
  CHECK(w.final_state == "failed");
  const json failed = wait_for(c, id, [](const json& j) { return !in_state(j, "running"); });
  REQUIRE(failed.at("state") == "failed");
  INFO(failed.dump());
  CHECK(failed.at("error").get<std::string>().find("could not be stored") != std::string::npos);
  return {failed, std::move(w)};
}

/// The full-disk case on `db`: a 10-tick mission is stored while there is room; `fill()` then
/// leaves about 1 MB and gives the server's child options; a 500-tick mission started on that
/// server fails with a clear event, keeping every tick it stored; a replay of the stored
/// mission, /healthz and /readyz still work; `make_room(server)` gives room again, and a new
/// mission runs to its end; after a restart everything is consistent.
void full_disk_case(const fs::path& db, const std::function<ChildOptions()>& fill,
                    const std::function<bool(ServerProcess&)>& make_room) {
  const auto [done_id, done_ticks] = stored_mission(db, 10);
  ServerProcess server(db, {}, fill());
  HttpClient c(server.port());
  const std::string big = create(c, short_mission(500, 0));
  WsClient viewer(server.port(), kApi + big + "/stream");
  REQUIRE(viewer.read(5s));  // hello
  REQUIRE(c.post(kApi + big + "/start", "").status == 200);

  const auto [failed, w] = watch_failure(viewer, c, big);
  const std::string error = failed.at("error");
  INFO(error);
  CHECK(failed.at("ticks").get<int>() > 0);
  CHECK(failed.at("ticks").get<int>() < 500);
  // Every tick the viewer saw before the failure is stored, in order.
  CHECK(static_cast<int>(stored_ticks(c, big).size()) == failed.at("ticks").get<int>());
  CHECK(static_cast<int>(w.ticks.size()) >= failed.at("ticks").get<int>());
  for (std::size_t i = 0; i < w.ticks.size(); ++i) CHECK(w.ticks[i] == static_cast<int>(i));
  CHECK(server.log().find("could not be stored") != std::string::npos);

  // A replay of the stored mission sends its ten ticks on the full disk.
  CHECK(replayed_ticks(server.port(), done_id) == 10);
  CHECK(stored_ticks(c, done_id) == done_ticks);
  CHECK(c.get("/healthz").status == 200);
  CHECK(c.get("/readyz").status == 200);

  // Room again: new missions run to their end on the same server.
  REQUIRE(make_room(server));
  const std::string after = create(c, short_mission(10, 0));
  run_to_end(c, after);
  CHECK(stored_ticks(c, after).size() == 10);
  CHECK(server.stop() == 0);
  // When the failed state itself could not be stored on the full disk (it depends on where
  // the limit fell), it was once there was room.
  if (server.log().find("storing state failed failed") != std::string::npos)
    CHECK(server.log().find("state failed stored after all") != std::string::npos);

  CHECK(stored_problems(db).empty());
  ServerProcess again(db);
  HttpClient c2(again.port());
  CHECK(stored_ticks(c2, done_id) == done_ticks);
  CHECK(mission(c2, big).at("state") == "failed");
  CHECK(stored_ticks(c2, after).size() == 10);
  CHECK(again.stop() == 0);
}

void write_file(const char* path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

/// Mounts a tmpfs of `bytes` on `dir` in a mount namespace of this process's own, which the
/// servers it starts inherit: the rest of the machine never sees it, and it is gone when the
/// test process ends. As root directly; otherwise inside a user namespace that maps this user
/// to root (where the kernel allows unprivileged ones). "" or why it could not.
std::string mount_private_tmpfs(const fs::path& dir, std::size_t bytes) {
  const auto failed = [](const std::string& what) { return what + ": " + std::strerror(errno); };
  if (::unshare(CLONE_NEWNS) != 0) {
    const auto uid = ::geteuid();
    const auto gid = ::getegid();
    if (::unshare(CLONE_NEWUSER | CLONE_NEWNS) != 0) return failed("unshare");
    write_file("/proc/self/setgroups", "deny");
    write_file("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1");
    write_file("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1");
  }
  // Mounts made here must not propagate back to the machine's namespace.
  if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) return failed("making / private");
  fs::create_directories(dir);
  const std::string size = "size=" + std::to_string(bytes);
  if (::mount("unisat-test", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, size.c_str()) != 0)
    return failed("mount tmpfs");
  return "";
}

/// Changes the size of the tmpfs on `dir` (never below what its files use).
bool resize_tmpfs(const fs::path& dir, std::uintmax_t bytes) {
  const std::string size = "size=" + std::to_string(bytes);
  return ::mount("unisat-test", dir.c_str(), "tmpfs", MS_REMOUNT | MS_NOSUID | MS_NODEV, size.c_str()) == 0;
}

/// Bytes in use on the file system of `dir`.
std::uintmax_t used_bytes(const fs::path& dir) {
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) != 0) return 0;
  return static_cast<std::uintmax_t>(v.f_blocks - v.f_bfree) * v.f_frsize;
}

}  // namespace

TEST_CASE("a full disk fails the writing mission with a clear event, and stored missions, replays and the server carry on",
          "[faults]") {
  // Writes past the limit fail with EFBIG, which SQLite reports as it would ENOSPC.
  const auto db = fresh_db("disk_full.db");
  full_disk_case(
      db,
      [&db] {
        // Room for about 1 MB more in any file (the WAL grows by ~60 kB per tick).
        return ChildOptions{static_cast<long long>(fs::file_size(db)) + (1 << 20), -1, "", ""};
      },
      [](ServerProcess& server) { return server.lift_file_size_limit(); });
}

TEST_CASE("a really full file system (ENOSPC on a small tmpfs of the test's own) is handled as the full disk above",
          "[faults]") {
  const fs::path dir = scratch_dir() / "enospc";
  fs::remove_all(dir);
  const std::string why = mount_private_tmpfs(dir, 256u << 20);
  if (!why.empty()) {
    WARN("no private tmpfs on this machine (" << why << "): only the RLIMIT_FSIZE case ran");
    return;
  }
  const fs::path log = scratch_dir() / "enospc-server.log";  // off the file system that fills
  fs::remove(log);
  full_disk_case(
      dir / "full.db",
      [&] {
        REQUIRE(resize_tmpfs(dir, used_bytes(dir) + (1 << 20)));  // about 1 MB left
        return ChildOptions{-1, -1, log.string(), ""};
      },
      [&](ServerProcess&) { return resize_tmpfs(dir, 256u << 20); });
  INFO(log.string());
  CHECK(std::ifstream(log).good());
}

TEST_CASE("a read-only database file: the server serves what is stored and refuses writes with 503, changing nothing",
          "[faults]") {
  // The server runs as nobody when the tests run as root (root writes through mode 0444):
  // its binary, web root and database folder must be reachable by nobody wherever the clone
  // is, so they are a copy in a folder of this test's own.
  const bool as_nobody = ::geteuid() == 0;
  const ReachableCopy copy("faults_ro");
  const fs::path dir = copy.dir / "db";
  fs::create_directories(dir);
  const auto db = dir / "ro.db";
  const auto [id, ticks] = stored_mission(db, 5);
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().string().find("-wal") != std::string::npos || e.path().string().find("-shm") != std::string::npos)
      fs::remove(e.path());
  fs::permissions(db, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  // The folder stays writable: SQLite may make its -shm beside a read-only WAL database.
  fs::permissions(dir, fs::perms::all);
  const auto bytes_before = fs::file_size(db);
  ServerProcess server(db, {}, ChildOptions{-1, as_nobody ? 65534 : -1, "", copy.binary.string()});
  HttpClient c(server.port());
  CHECK(server.log().find("read-only") != std::string::npos);
  if (copy.web) {  // and it serves the app from the copy beside its binary
    const auto app = c.get("/");
    CHECK(app.status == 200);
    CHECK(app.body.find("<main id=\"app\">") != std::string::npos);
  }
  CHECK(stored_ticks(c, id) == ticks);
  const auto made = c.post("/api/v1/missions", short_mission(5, 0).dump());
  CHECK(made.status == 503);
  CHECK(made.json().at("detail").get<std::string>().find("could not be stored") != std::string::npos);
  CHECK(made.body.find("readonly") == std::string::npos);  // no SQLite text in the answer
  CHECK(c.post(kApi + id + "/rerun", "{}").status == 503);
  const auto del = c.del(kApi + id);
  CHECK(del.status == 503);
  CHECK(del.json().at("detail").get<std::string>().find("unchanged") != std::string::npos);
  CHECK(c.get(kApi + id).status == 200);  // still there
  CHECK(replayed_ticks(server.port(), id) == 5);
  CHECK(c.get("/healthz").status == 200);
  CHECK(server.stop() == 0);
  CHECK(fs::file_size(db) == bytes_before);
  fs::permissions(db, fs::perms::owner_read | fs::perms::owner_write);
}

TEST_CASE("the database file moved away under a running server: the running mission fails with a clear event, reads go on, writes resume once it is back",
          "[faults]") {
  // A file cannot turn read-only under a process that holds it open for writing (chmod and a
  // read-only bind mount leave the open descriptor writable; remounting read-only fails while
  // it is open), but it can be moved or deleted. SQLite in WAL mode would go on writing to it
  // (into nothing, when deleted); the store refuses writes instead until it is back.
  const auto db = fresh_db("moved.db");
  const fs::path moved = db.string() + ".moved";
  fs::remove(moved);
  const auto [done_id, done_ticks] = stored_mission(db, 10);
  ServerProcess server(db);
  HttpClient c(server.port());
  const std::string big = create(c, short_mission(500, 20));
  WsClient viewer(server.port(), kApi + big + "/stream");
  REQUIRE(viewer.read(5s));  // hello
  REQUIRE(c.post(kApi + big + "/start", "").status == 200);
  while (auto msg = viewer.read(10s)) {  // a few ticks stored, then the file goes
    const json j = json::parse(*msg);
    if (j.at("type") == "tick" && j.at("t").get<int>() >= 3) break;
  }
  fs::rename(db, moved);

  const auto [failed, w] = watch_failure(viewer, c, big);
  const std::string error = failed.at("error");
  INFO(error);
  CHECK(error.find("moved or deleted") != std::string::npos);
  const int stored = failed.at("ticks").get<int>();
  CHECK(stored >= 4);
  CHECK(stored < 500);
  CHECK(static_cast<int>(stored_ticks(c, big).size()) == stored);
  // Reads and replays go on; a new mission cannot be stored and says so; not ready.
  CHECK(replayed_ticks(server.port(), done_id) == 10);
  CHECK(stored_ticks(c, done_id) == done_ticks);
  const auto made = c.post("/api/v1/missions", short_mission(5, 0).dump());
  CHECK(made.status == 503);
  CHECK(made.json().at("detail").get<std::string>().find("could not be stored") != std::string::npos);
  CHECK(c.get("/healthz").status == 200);
  const auto ready = c.get("/readyz");
  CHECK(ready.status == 503);
  CHECK(ready.body.find("moved or deleted") != std::string::npos);

  // Back in its place: writes resume on the same server.
  fs::rename(moved, db);
  CHECK(c.get("/readyz").status == 200);
  const std::string after = create(c, short_mission(10, 0));
  run_to_end(c, after);
  CHECK(server.stop() == 0);
  CHECK(server.log().find("moved or deleted") != std::string::npos);

  CHECK(stored_problems(db).empty());
  ServerProcess again(db);
  HttpClient c2(again.port());
  CHECK(stored_ticks(c2, done_id) == done_ticks);
  CHECK(static_cast<int>(stored_ticks(c2, big).size()) == stored);
  CHECK(mission(c2, big).at("state") == "failed");  // stored once the file was back
  CHECK(stored_ticks(c2, after).size() == 10);
  CHECK(again.stop() == 0);
}

TEST_CASE("WebSocket clients that disconnect mid-frame, flood commands or never read leave other viewers and the mission alone",
          "[faults]") {
  ServerProcess server(fresh_db("ws_faults.db"), {"--particles", "256"});
  HttpClient c(server.port());
  const int n = 60;
  const std::string id = create(c, short_mission(n, 30));
  const std::string stream = kApi + id + "/stream";
  WsClient good1(server.port(), stream);
  WsClient good2(server.port(), stream + "?particles=256");
  WsClient stalled(server.port(), stream + "?particles=256", {}, 4096);  // never reads
  REQUIRE(good1.read(5s));
  REQUIRE(good2.read(5s));
  REQUIRE(c.post(kApi + id + "/start", "").status == 200);

  std::thread bad([port = server.port(), stream] {
    const std::string upgrade = "GET " + stream + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\n"
                                "Upgrade: websocket\r\nSec-WebSocket-Version: 13\r\n"
                                "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n";
    for (int round = 0; round < 20; ++round) {
      // Mid-frame: a masked text frame announcing 4096 bytes, 100 sent, then gone.
      {
        RawConnection raw(port);
        raw.send(upgrade);
        std::string frame = "\x81\xfe\x10\x00" + std::string("abcd") + std::string(100, 'x');
        raw.send(frame);
      }
      // Mid-handshake: half the upgrade request.
      {
        RawConnection raw(port);
        raw.send(upgrade.substr(0, upgrade.size() / 2));
      }
      // A flood of commands from a client that does not read the answers.
      try {
        WsClient flood(port, stream, {}, 4096);
        for (int k = 0; k < 300; ++k) flood.send(R"({"type": "pause"})");
      } catch (const std::exception&) {  // closed by the server for not reading: expected
      }
      std::this_thread::sleep_for(50ms);
    }
  });
  const Watched w1 = watch(good1);
  const Watched w2 = watch(good2);
  bad.join();
  CHECK(w1.final_state == "finished");
  CHECK(w2.final_state == "finished");
  std::vector<int> all(n);
  for (int t = 0; t < n; ++t) all[static_cast<std::size_t>(t)] = t;
  CHECK(w1.ticks == all);
  CHECK(w2.ticks == all);
  const json m = mission(c, id);
  CHECK(m.at("state") == "finished");
  CHECK(m.at("ticks") == n);
  CHECK(c.get("/healthz").status == 200);
  const std::string metrics = c.get("/metrics").body;
  CHECK(metrics.find("unisat_websocket_clients") != std::string::npos);
  CHECK(server.stop() == 0);
}

#ifndef UNISAT_SANITIZED  // the sanitizers' shadow memory does not fit an address-space limit
TEST_CASE("an engine out of memory fails its mission with a stable problem, not the exception's text, and the server stays up",
          "[faults][memory]") {
  // Issue 20's first definition under a raised budget and a 768 MiB address space (an idle
  // server maps 110 MB): its belief (1e8 particles, 4 GB) cannot be made. The limit is small so
  // that the allocations fail within a second or two even on a loaded machine (the client
  // waits 10 s).
  // The background database check runs (the default): its thread's malloc arena, left when it
  // ends, once made the small mission below fail out of memory too, every time; the server now
  // caps the arenas under an address-space limit (server/runtime/malloc_arenas.h), and logs it.
  const auto db = fresh_db("faults_oom.db");
  ChildOptions child;
  child.address_space_limit = 768LL << 20;
  ServerProcess server(db, {"--max-particles", "1e9", "--max-plan-work", "1e15", "--max-tick-kb", "1e9", "--workers", "1"},
                       child);
  HttpClient c(server.port());
  const std::string id = create(c, many_objects(100, 200, 5000));
  const auto r = c.post(kApi + id + "/step", "");
  INFO(r.body);
  CHECK(r.status == 503);
  const std::string detail = r.json().at("detail").get<std::string>();
  CHECK(detail == "the mission could not start: the engine could not start (out of memory)");
  CHECK(r.body.find("bad_alloc") == std::string::npos);
  const json m = c.get(kApi + id).json();
  CHECK(m.at("state") == "failed");
  CHECK(m.at("error") == "the engine could not start (out of memory)");
  CHECK(c.get("/healthz").status == 200);
  // The server goes on: a small mission runs to its end.
  const std::string small = create(c, short_mission(5, 0));
  run_to_end(c, small);
  CHECK(server.log().find("out of memory") != std::string::npos);
  CHECK(server.log().find("malloc arenas capped at 1") != std::string::npos);
  CHECK(server.stop() == 0);
}
#endif
