#include "server/cli/cli_serve.h"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "api/formats/cot.h"
#include "api/routes/basemap_routes.h"
#include "api/routes/geo_export.h"
#include "api/routes/mission_routes.h"
#include "api/routes/router.h"
#include "db/store.h"
#include "server/cli/budget_flags.h"
#include "server/cli/cli_args.h"
#include "server/cli/serve_config.h"
#include "server/http/auth.h"
#include "server/http/front.h"
#include "server/http/http_server.h"
#include "server/http/origin_policy.h"
#include "server/http/static_files.h"
#include "server/runtime/basemap_set.h"
#include "server/runtime/cot_push.h"
#include "server/runtime/db_checker.h"
#include "server/runtime/malloc_arenas.h"
#include "server/runtime/mission_manager.h"
#include "server/telemetry/log_format.h"
#include "server/telemetry/metrics.h"

namespace unisat::cli {
namespace {

// Generated from the option table (server/cli/serve_config.h), so it matches the table in docs/operations.md.
const std::string& usage() {
  static const std::string text = serve_usage();
  return text;
}

int fail(const std::string& msg) { return usage_error("serve", usage().c_str(), msg); }

// The web app's folder: --web-root, or `web` beside the executable when it holds the app.
std::optional<server::StaticFiles> web_root(const std::optional<std::string>& flag, std::string& err) {
  if (flag) {
    server::StaticFiles files(*flag);
    if (auto why = files.usable(); !why.empty()) {
      err = "--web-root " + *flag + ": " + why;
      return std::nullopt;
    }
    return files;
  }
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    server::StaticFiles files(exe.parent_path() / "web");
    if (files.usable().empty()) return files;
    spdlog::warn("web: {}: / lists the API routes instead of the browser app (make build builds it)",
                 files.usable());
  }
  return std::nullopt;
}

/// "5G" = 5 GiB: an integer of bytes, or with K, M, G or T (KiB to TiB); at least 1 MiB.
std::optional<std::int64_t> parse_bytes(const std::string& v) {
  std::size_t used = 0;
  long long n = 0;
  try {
    n = std::stoll(v, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || n < 1) return std::nullopt;
  int shift = 0;
  if (used + 1 == v.size()) {
    const std::string units = "KMGT";
    const auto at = units.find(static_cast<char>(std::toupper(static_cast<unsigned char>(v.back()))));
    if (at == std::string::npos) return std::nullopt;
    shift = 10 * static_cast<int>(at + 1);
  } else if (used != v.size()) {
    return std::nullopt;
  }
  if (n > (std::int64_t{1} << 50) >> shift) return std::nullopt;  // at most 1 PiB
  const std::int64_t bytes = static_cast<std::int64_t>(n) << shift;
  if (bytes < (std::int64_t{1} << 20)) return std::nullopt;
  return bytes;
}

bool parse_int(const std::optional<std::string>& v, long lo, long hi, long& out) {
  if (!v) return true;
  std::size_t used = 0;
  try {
    const long x = std::stol(*v, &used);
    if (used != v->size() || x < lo || x > hi) return false;
    out = x;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

int run_serve(const std::vector<std::string>& argv) {
  const auto started = std::chrono::steady_clock::now();
  std::string err;
  auto config = resolve_serve_config(argv, unisat_environment(), err);
  if (!config) return fail(err);
  const Args* args = &config->args;
  if (args->has("--help")) {
    std::fprintf(stdout, "%s\n", usage().c_str());
    return 0;
  }
  if (args->has("--help-markdown")) {
    std::fputs(serve_options_markdown().c_str(), stdout);
    return 0;
  }
  const auto from = [&config](const char* flag) { return config->source_note(flag); };
  if (!server::set_log_format(args->get("--log-format").value_or("text")))
    return fail("--log-format must be text or json" + from("--log-format"));
  if (const long long limit = server::cap_malloc_arenas_under_address_limit(); limit > 0)
    spdlog::info("memory: address space limited to {} MiB: malloc arenas capped at {} so that the threads reuse "
                 "what the others free (malloc_arenas.h)",
                 limit >> 20, server::kLimitedArenas);
  server::HttpServerOptions http_opts;
  http_opts.host = args->get("--host").value_or("127.0.0.1");
  long port = 8080, threads = 2, workers = 0, particles = 256, max_missions = 64;
  if (!parse_int(args->get("--port"), 0, 65535, port))
    return fail("--port must be an integer in 0..65535" + from("--port"));
  if (!parse_int(args->get("--threads"), 1, 64, threads))
    return fail("--threads must be an integer in 1..64" + from("--threads"));
  if (!parse_int(args->get("--workers"), 0, 256, workers))
    return fail("--workers must be an integer in 0..256" + from("--workers"));
  if (!parse_int(args->get("--particles"), 0, 5000, particles))
    return fail("--particles must be an integer in 0..5000" + from("--particles"));
  if (!parse_int(args->get("--max-missions"), 1, 10000, max_missions))
    return fail("--max-missions must be an integer in 1..10000" + from("--max-missions"));
  long retain_missions = -1, max_import_mb = 256;
  if (!parse_int(args->get("--retain-missions"), 0, 100000000, retain_missions))
    return fail("--retain-missions must be an integer in 0..100000000" + from("--retain-missions"));
  if (!parse_int(args->get("--max-import-mb"), 1, 4096, max_import_mb))
    return fail("--max-import-mb must be an integer in 1..4096" + from("--max-import-mb"));
  CostBudget budget;
  if (auto e = read_budget(*args, budget, from)) return fail(*e);
  double tick_timeout = 5.0;
  if (auto v = args->get("--tick-timeout")) {
    std::size_t used = 0;
    try {
      tick_timeout = std::stod(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v->size() || !(tick_timeout >= 0.01 && tick_timeout <= 86400))
      return fail("--tick-timeout must be a number of seconds in [0.01, 86400]" + from("--tick-timeout"));
  }
  std::optional<double> retain_days;
  if (auto v = args->get("--retain-days")) {
    std::size_t used = 0;
    double d = -1;
    try {
      d = std::stod(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v->size() || !(d > 0 && d <= 100000))
      return fail("--retain-days must be a number of days in (0, 100000]" + from("--retain-days"));
    retain_days = d;
  }
  std::optional<std::int64_t> retain_bytes;
  if (auto v = args->get("--retain-bytes")) {
    retain_bytes = parse_bytes(*v);
    if (!retain_bytes)
      return fail("--retain-bytes must be a number of bytes of at least 1 MiB, optionally with K, M, G or T "
                  "(KiB to TiB), at most 1 PiB" + from("--retain-bytes"));
  }
  long retention_period = 3600;
  if (!parse_int(args->get("--retention-period"), 1, 86400 * 30, retention_period))
    return fail("--retention-period must be an integer number of seconds in 1..2592000" + from("--retention-period"));
  if (retain_bytes && config->source["--retention-period"].kind == ConfigSource::Default) retention_period = 60;
  const std::string check_mode = args->get("--db-check").value_or("quick");
  if (check_mode != "quick" && check_mode != "full" && check_mode != "off")
    return fail("--db-check must be quick, full or off" + from("--db-check"));
  std::string web_err;
  const auto web = web_root(args->get("--web-root"), web_err);
  if (!web_err.empty()) return fail(web_err + from("--web-root"));
  if (web) spdlog::info("web: serving the browser app from {}", web->root().string());
  http_opts.port = static_cast<std::uint16_t>(port);
  const std::size_t import_bytes = static_cast<std::size_t>(max_import_mb) << 20;
  http_opts.body_limit_for = [import_bytes](std::string_view method, std::string_view target) -> std::size_t {
    const std::string_view path = target.substr(0, target.find('?'));
    return method == "POST" && path == api::kImportPath ? import_bytes : 0;
  };
  http_opts.threads = static_cast<int>(threads);
  if (auto lvl = args->get("--log-level")) {
    const auto level = spdlog::level::from_str(*lvl);
    if (level == spdlog::level::off && *lvl != "off")
      return fail("--log-level must be trace, debug, info, warn, error or off" +
                  from("--log-level"));
    spdlog::set_level(level);
  }
  for (const auto& note : config->notes) spdlog::debug("{}", note);
  for (const auto& [flag, src] : config->source)
    if (src.kind != ConfigSource::Default)
      spdlog::debug("config: {} from {}", flag, src.describe());

  server::TokenTable tokens;
  if (auto path = args->get("--tokens")) {
    auto t = server::TokenTable::load(*path);
    if (auto* e = std::get_if<std::string>(&t)) return fail(*e + from("--tokens"));
    tokens = std::get<server::TokenTable>(std::move(t));
    spdlog::info("auth: {} bearer tokens from {}", tokens.size(), *path);
  } else if (!server::is_loopback(http_opts.host)) {
    return fail("--host " + http_opts.host + from("--host") +
                " is not a loopback address: give --tokens so that clients authenticate");
  } else {
    spdlog::warn("auth: no --tokens given: the server answers loopback clients only, without authentication");
  }

  server::OriginPolicy origins;
  if (auto list = args->get("--allowed-origins")) {
    std::string err;
    auto parsed = server::OriginPolicy::parse(*list, err);
    if (!parsed) return fail("--allowed-origins: " + err + from("--allowed-origins"));
    origins = std::move(*parsed);
  }

  std::shared_ptr<server::BasemapSet> basemaps = std::make_shared<server::BasemapSet>();
  if (auto list = args->get("--basemap")) {
    const auto files = server::split_basemap_list(*list);
    if (files.empty()) return fail("--basemap must name at least one MBTiles file" + from("--basemap"));
    auto opened = server::BasemapSet::open(files);
    if (auto* e = std::get_if<std::string>(&opened)) return fail("--basemap " + *e + from("--basemap"));
    basemaps = std::get<std::shared_ptr<server::BasemapSet>>(std::move(opened));
    for (const auto& b : basemaps->basemaps())
      spdlog::info("basemap '{}': {} ({} tiles, zoom {}..{}, bounds {},{},{},{})", b.id, b.name, b.format, b.minzoom,
                   b.maxzoom, b.bounds[0], b.bounds[1], b.bounds[2], b.bounds[3]);
  }

  // SIGINT and SIGTERM are taken by this thread with sigwait; every thread started below
  // inherits the mask, so none of them is interrupted by the signal.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const std::string db_path = args->get("--db").value_or("unisat.db");
  auto opened = db::Store::open(db_path);
  if (auto* e = std::get_if<std::string>(&opened)) {
    spdlog::error("serve: {}", *e);
    return 1;
  }
  std::unique_ptr<db::Store> store = std::get<std::unique_ptr<db::Store>>(std::move(opened));
  for (const char* st : {"running", "paused"}) {
    const auto ids = store->transition_all(st, "interrupted", server::now_ms());
    for (const auto& id : ids) spdlog::warn("mission {} was {} when the server last stopped: now interrupted", id, st);
  }
  const std::int64_t start_pages = store->pages_read();
  spdlog::info("database {} (schema version {}; {} pages read to open it)", db_path, store->schema_version(),
               start_pages);

  // Declared before the manager, which reads it for /readyz and /metrics until it is gone.
  server::DbChecker checker;

  server::Metrics metrics;
  server::ManagerOptions mopts;
  mopts.limits.stored_particles = static_cast<std::size_t>(particles);
  mopts.max_active = static_cast<std::size_t>(max_missions);
  mopts.workers = static_cast<int>(workers);
  mopts.budget = budget;
  mopts.limits.tick_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(tick_timeout * 1000)));
  if (retain_days)
    mopts.retain_age = std::chrono::milliseconds(static_cast<std::int64_t>(*retain_days * 86400e3));
  if (retain_missions >= 0) mopts.retain_count = static_cast<int>(retain_missions);
  mopts.retain_bytes = retain_bytes;
  mopts.retention_period = std::chrono::seconds(retention_period);
  // The CoT pusher outlives the missions that feed it (declared before the manager).
  std::unique_ptr<server::CotPush> cot;
  if (auto url = args->get("--cot-push")) {
    auto made = server::CotPush::create(*url);
    if (auto* e = std::get_if<std::string>(&made)) return fail(*e);
    cot = std::get<std::unique_ptr<server::CotPush>>(std::move(made));
    mopts.limits.on_tick = [push = cot.get()](const std::string& id, const api::MissionRequest& req,
                                              const nlohmann::json& tick) {
      // A live feed: the events carry the time they are sent (the tick was just stored), where
      // an export of a stored tick carries the tick's own time (api/routes/geo_export.h).
      if (req.origin)
        push->send(api::cot_events(*req.origin, tick, {id, req.scenario.mission.name}, server::now_ms(),
                                   api::kCotStaleSeconds));
    };
  }
  server::MissionManager missions(*store, metrics, mopts);

  api::Router router;
  api::add_mission_routes(router, missions);
  api::add_basemap_routes(router, basemaps);

  const server::Front front{tokens, origins, web ? &*web : nullptr, router, metrics};
  server::HttpServer http(
      http_opts, [&front](api::HttpRequest req, api::Responder respond) { front.http(std::move(req), std::move(respond)); },
      [&front](const api::HttpRequest& req) { return front.upgrade(req); });
  if (auto e = http.start(); !e.empty()) {
    spdlog::error("serve: cannot listen on {}:{}: {}", http_opts.host, port, e);
    missions.shutdown();
    return 1;
  }
  server::NetStats net{[&http] { return http.connections(); }, [&http] { return http.websockets(); },
                       [&http] { return http.dropped_frames(); }, nullptr, nullptr};
  if (cot) {
    net.cot_sent = [push = cot.get()] { return push->sent(); };
    net.cot_dropped = [push = cot.get()] { return push->dropped(); };
  }
  missions.set_net_stats(std::move(net));
  // Off the start path, now that the server answers: the integrity check and the retention.
  missions.set_db_checker(&checker);
  if (check_mode != "off" && db_path != ":memory:")
    checker.start(db_path, check_mode == "full" ? db::CheckMode::Full : db::CheckMode::Quick);
  missions.start_maintenance();
  const double start_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  missions.set_start_figures({start_seconds, start_pages});
  spdlog::info("serve: listening {:.3f} s after start", start_seconds);

  if (args->has("--demo")) {
    auto req = api::mission_request_from_json({{"scenario", "base"}, {"seed", 1}, {"name", "demo: Base Config"}});
    auto created = missions.create(std::get<api::MissionRequest>(req));
    if (auto* m = std::get_if<nlohmann::json>(&created)) {
      missions.act(m->at("id").get<std::string>(), api::MissionAction::Start, std::nullopt, [](api::JsonResult r) {
        if (auto* e = std::get_if<api::ApiError>(&r)) spdlog::error("demo mission did not start: {}", e->detail);
      });
    } else {
      spdlog::error("demo mission not created: {}", std::get<api::ApiError>(created).detail);
    }
  }

  const std::string host = http_opts.host.find(':') != std::string::npos ? "[" + http_opts.host + "]" : http_opts.host;
  std::printf("UniSaT Mission Server: http://%s:%u/  (API http://%s:%u/api/v1, database %s)\n", host.c_str(),
              static_cast<unsigned>(http.port()), host.c_str(), static_cast<unsigned>(http.port()), db_path.c_str());
  std::fflush(stdout);

  int sig = 0;
  sigwait(&signals, &sig);
  spdlog::info("serve: {} received: cancelling the ticks in progress", sig == SIGINT ? "SIGINT" : "SIGTERM");
  checker.stop();
  missions.shutdown();
  http.stop();
  spdlog::info("serve: stopped");
  return 0;
}

}  // namespace unisat::cli
