// `unisat serve`'s configuration (server/cli/serve_config.h) and log format (server/telemetry/log_format.h):
// the precedence default < config file < environment < flag, errors that name their source and
// key, the help text and the Markdown table generated from the one table, the JSON log lines,
// and real servers started from a config file and the environment.
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "server/cli/serve_config.h"
#include "server/telemetry/log_format.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using namespace unisat::cli;
using namespace unisat::test;
using nlohmann::json;
using Env = std::map<std::string, std::string>;
using Argv = std::vector<std::string>;

namespace {

ServeConfig resolve(const Argv& argv, const Env& env) {
  std::string err;
  auto c = resolve_serve_config(argv, env, err);
  INFO(err);
  REQUIRE(c);
  return *c;
}

std::string value(const ServeConfig& c, const std::string& flag) {
  return c.args.get(flag).value_or("<unset>");
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

// Every line must be one JSON object with the three fields.
std::vector<json> json_lines(const std::string& log) {
  std::vector<json> out;
  for (const auto& line : lines_of(log)) {
    INFO(line);
    json j;
    REQUIRE_NOTHROW(j = json::parse(line));
    REQUIRE(j.is_object());
    CHECK(j.at("time").is_string());
    CHECK(j.at("level").is_string());
    CHECK(j.at("msg").is_string());
    out.push_back(j);
  }
  return out;
}

bool any_msg(const std::vector<json>& lines, const std::string& part) {
  for (const auto& j : lines)
    if (j.at("msg").get<std::string>().find(part) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("each source overrides the ones below it: default < file < environment < flag",
          "[serve_config]") {
  const std::string file =
      write_scratch("prec.json", R"({"port": 1, "db": "file.db", "host": "10.0.0.1", "threads": "3",
                                     "demo": true, "retain-days": 1.5})")
          .string();
  const std::string other = write_scratch("prec-other.json", R"({"port": 9})").string();

  const auto defaults = resolve({}, {});
  CHECK(value(defaults, "--port") == "8080");
  CHECK(value(defaults, "--host") == "127.0.0.1");
  CHECK(value(defaults, "--db") == "unisat.db");
  CHECK(value(defaults, "--log-format") == "text");
  CHECK(value(defaults, "--log-level") == "info");
  CHECK_FALSE(defaults.args.get("--tokens"));   // a prose default ("none") stays unset
  CHECK_FALSE(defaults.args.get("--workers"));  // "cores": cli_serve.cpp's 0
  CHECK_FALSE(defaults.args.has("--demo"));
  CHECK(defaults.source.at("--port").kind == ConfigSource::Default);
  CHECK(defaults.source_note("--port").empty());

  const auto from_file = resolve({"--config", file}, {});
  CHECK(value(from_file, "--port") == "1");
  CHECK(value(from_file, "--db") == "file.db");
  CHECK(value(from_file, "--host") == "10.0.0.1");
  CHECK(value(from_file, "--threads") == "3");
  CHECK(value(from_file, "--retain-days") == "1.5");
  CHECK(value(from_file, "--max-missions") == "64");
  CHECK(from_file.args.has("--demo"));
  CHECK(from_file.source.at("--port").describe() == file + ", key 'port'");
  CHECK(from_file.source_note("--port") == " (from " + file + ", key 'port')");
  CHECK(value(resolve({}, {{"UNISAT_CONFIG", file}}), "--port") == "1");
  CHECK(value(resolve({"--config", file}, {{"UNISAT_CONFIG", other}}), "--port") ==
        "1");  // the flag's file

  const Env env{{"UNISAT_PORT", "2"}, {"UNISAT_DEMO", "0"}, {"UNISAT_MAX_MISSIONS", "7"}};
  const auto from_env = resolve({"--config", file}, env);
  CHECK(value(from_env, "--port") == "2");
  CHECK(value(from_env, "--max-missions") == "7");
  CHECK(value(from_env, "--db") == "file.db");
  CHECK_FALSE(from_env.args.has("--demo"));
  CHECK(from_env.source_note("--port") == " (from UNISAT_PORT)");
  CHECK(resolve({}, {{"UNISAT_DEMO", "TRUE"}}).args.has("--demo"));
  CHECK(resolve({}, {{"UNISAT_DEMO", "1"}}).args.has("--demo"));

  const auto from_flag = resolve({"--config", file, "--port", "3", "--demo"}, env);
  CHECK(value(from_flag, "--port") == "3");
  CHECK(from_flag.args.has("--demo"));
  CHECK(from_flag.source.at("--port").kind == ConfigSource::CommandLine);
  CHECK(from_flag.source_note("--port").empty());
  CHECK(value(from_flag, "--max-missions") == "7");
  CHECK(value(from_flag, "--config") == file);
}

TEST_CASE("every configuration error names its source and key", "[serve_config]") {
  const std::string bad = (scratch_dir() / "bad.json").string();
  const std::string missing = (scratch_dir() / "no-such-config.json").string();
  struct Case {
    const char* file;  // the content of bad.json, which --config names; nullptr: no --config
    Argv argv;
    Env env;
    std::vector<std::string> want;
  };
  const std::vector<Case> cases = {
      {R"({"prot": 80})", {}, {}, {bad + ": unknown key 'prot'"}},
      {R"({"max_missions": 8})",
       {},
       {},
       {bad + ": unknown key 'max_missions'", "did you mean 'max-missions'"}},
      {R"({"port": true})", {}, {}, {bad + ": 'port' must be a number or a string, not boolean"}},
      {R"({"host": null})", {}, {}, {bad + ": 'host' must be a number or a string, not null"}},
      {R"({"demo": "yes"})", {}, {}, {bad + ": 'demo' must be true or false, not string"}},
      {R"({"config": "other.json"})", {}, {}, {bad + ": 'config' cannot be set in a config file"}},
      {R"({"help": true})", {}, {}, {bad + ": 'help' cannot be set in a config file"}},
      {"{\"port\": 80,\n \"db\": }", {}, {}, {bad + ": not JSON: parse error at line 2, column"}},
      {"", {}, {}, {bad + ": not JSON: parse error at line 1, column 1"}},
      {R"([1, 2])", {}, {}, {bad + ": must be a JSON object", "not array"}},
      {nullptr,
       {"--config", missing},
       {},
       {missing + ": cannot read it (No such file or directory)"}},
      {nullptr,
       {},
       {{"UNISAT_CONFIG", missing}},
       {missing + ": cannot read it", "(UNISAT_CONFIG)"}},
      {nullptr,
       {"--config", scratch_dir().string()},
       {},
       {scratch_dir().string() + ": is a folder"}},
      {nullptr,
       {},
       {{"UNISAT_DEMO", "maybe"}},
       {"UNISAT_DEMO: 'maybe' is not 1, 0, true or false"}},
      {nullptr, {}, {{"UNISAT_PORT", ""}}, {"UNISAT_PORT: is empty"}},
      {nullptr, {"--prot", "1"}, {}, {"unknown argument '--prot'"}},
      {nullptr, {"--port"}, {}, {"--port needs a value"}},
      {nullptr, {"--port", "1", "--port", "2"}, {}, {"--port is given twice"}},
  };
  for (const auto& c : cases) {
    Argv argv = c.argv;
    if (c.file) {
      write_scratch("bad.json", c.file);
      argv.insert(argv.begin(), {"--config", bad});
    }
    std::string err;
    const auto r = resolve_serve_config(argv, c.env, err);
    INFO((c.file ? c.file : "(no file)") << " -> " << err);
    CHECK_FALSE(r);
    for (const auto& part : c.want) CHECK(err.find(part) != std::string::npos);
  }
}

TEST_CASE(
    "other UNISAT_ variables are ignored with a note, and --help reads neither file nor "
    "environment",
    "[serve_config]") {
  const auto c =
      resolve({}, {{"UNISAT_BINARY", "/x/unisat"}, {"UNISAT_WEB_ROOTS", "typo"}, {"PATH", "/bin"}});
  REQUIRE(c.notes.size() == 2);
  CHECK(c.notes[0].find("UNISAT_BINARY") != std::string::npos);
  CHECK(c.notes[1].find("UNISAT_WEB_ROOTS") != std::string::npos);
  CHECK_FALSE(c.args.get("--web-root"));

  const auto help =
      resolve({"--help", "--config", "/no/such/file.json"}, {{"UNISAT_DEMO", "maybe"}});
  CHECK(help.args.has("--help"));
}

TEST_CASE("the --help text and the Markdown table are generated from the table, one row per option",
          "[serve_config]") {
  const std::string usage = serve_usage();
  const std::string md = serve_options_markdown();
  const auto rows = lines_of(md);
  REQUIRE(rows.size() == serve_options().size() + 2);
  CHECK(rows[0] == "| flag | environment | file key | default | meaning |");
  CHECK(rows[1] == "|---|---|---|---|---|");
  std::size_t i = 2;
  for (const auto& o : serve_options()) {
    INFO(o.flag);
    const std::string flag(o.flag);
    // Appended piece by piece: g++ 12 misreads "literal" + std::string here (-Wrestrict).
    std::string usage_line = "  ";
    usage_line.append(flag);
    if (o.takes_value()) usage_line.append(" ").append(o.metavar);
    usage_line.append(" ");
    CHECK(usage.find(usage_line) != std::string::npos);
    if (o.from_env) CHECK(usage.find(env_name(o)) != std::string::npos);
    const std::string& row = rows[i++];
    CHECK(row.rfind(std::string("| `").append(flag).append("` | "), 0) == 0);
    CHECK(row.find(o.from_env ? std::string("`").append(env_name(o)).append("`") : std::string(" - ")) !=
          std::string::npos);
    std::size_t cells = 0;
    for (std::size_t k = 0; k < row.size(); ++k)
      if (row[k] == '|' && (k == 0 || row[k - 1] != '\\')) ++cells;
    CHECK(cells == 6);
  }
  CHECK(env_name(serve_options()[0]) == "UNISAT_CONFIG");
  for (const auto& line : lines_of(usage)) CHECK(line.size() <= 100);

  const auto help = run_cli("serve --help");
  CHECK(help.exit_code == 0);
  CHECK(help.out == usage + "\n");
  const auto markdown = run_cli("serve --help-markdown");
  CHECK(markdown.exit_code == 0);
  CHECK(markdown.out == md);
  // docs/operations.md's table is this one (regenerate it with `unisat serve --help-markdown`).
  CHECK(slurp(std::filesystem::path(UNISAT_SOURCE_DIR) / "docs" / "operations.md").find(md) != std::string::npos);
}

TEST_CASE("json log lines: UTC time, level, escaped message, the request id while one is set",
          "[serve_config]") {
  using unisat::server::ScopedRequestId;
  std::ostringstream os;
  spdlog::logger log("json-test", std::make_shared<spdlog::sinks::ostream_sink_mt>(os));
  log.set_formatter(unisat::server::make_json_log_formatter());
  const std::string nasty =
      "quote \" backslash \\ newline \n tab \t bell \x07 bad \xff utf8 \xc3\xa9";
  log.info("plain");
  {
    ScopedRequestId id("req-7");
    CHECK(unisat::server::current_request_id() == "req-7");
    log.warn("{}", nasty);
    {
      ScopedRequestId inner("req-8");
      log.info("inner");
    }
    log.info("outer again");
  }
  log.info("after");
  CHECK(unisat::server::current_request_id().empty());

  const auto lines = json_lines(os.str());
  REQUIRE(lines.size() == 5);
  const std::regex utc(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)");
  for (const auto& j : lines) CHECK(std::regex_match(j.at("time").get<std::string>(), utc));
  CHECK(lines[0].at("level") == "info");
  CHECK(lines[0].at("msg") == "plain");
  CHECK_FALSE(lines[0].contains("request_id"));
  CHECK(lines[1].at("level") == "warning");
  CHECK(lines[1].at("msg") ==
        "quote \" backslash \\ newline \n tab \t bell \x07 bad \xef\xbf\xbd utf8 \xc3\xa9");
  CHECK(lines[1].at("request_id") == "req-7");
  CHECK(lines[2].at("request_id") == "req-8");
  CHECK(lines[3].at("request_id") == "req-7");
  CHECK_FALSE(lines[4].contains("request_id"));
}

TEST_CASE("text log lines: the request id in brackets while one is set", "[serve_config]") {
  std::ostringstream os;
  spdlog::logger log("text-test", std::make_shared<spdlog::sinks::ostream_sink_mt>(os));
  log.set_formatter(unisat::server::make_text_log_formatter());
  log.info("plain");
  {
    unisat::server::ScopedRequestId id("r-7");
    log.warn("during");
  }
  const std::string out = os.str();
  INFO(out);
  CHECK(std::regex_search(out, std::regex(R"(^\[\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3}\] \[info\] plain\n)")));
  CHECK(std::regex_search(out, std::regex(R"(\n\[[^\]]+\] \[warning\] \[r-7\] during\n$)")));
}

TEST_CASE(
    "a real server takes its database from the file and its port and log format from the "
    "environment",
    "[serve_config]") {
  const auto db = fresh_db("from-config.db");
  const auto cfg = write_scratch(
      "serve-config.json",
      json{{"db", db.string()}, {"log-level", "debug"}, {"port", 8080}, {"max-missions", 3}}
          .dump());
  const auto d = scratch_dir();
  // Started in the background, stopped with SIGTERM once it has printed its URL. The output
  // files are emptied first: the scratch folder is named after the pid, so a folder left by an
  // earlier run with the same pid holds a cfg-out that already has the URL, and the wait would
  // end (and SIGTERM land) before this server had set up its signal handling.
  const std::string script =
      ": >" + (d / "cfg-out").string() + "; : >" + (d / "cfg-err").string() +
      "; env UNISAT_LOG_FORMAT=json UNISAT_PORT=0 UNISAT_NOT_AN_OPTION=1 " +
      std::string(UNISAT_BINARY) + " serve --config " + cfg.string() + " >" +
      (d / "cfg-out").string() + " 2>" + (d / "cfg-err").string() +
      " </dev/null & pid=$!; i=0; while [ $i -lt 300 ] && ! grep -q 'UniSaT Mission Server' " +
      (d / "cfg-out").string() + "; do sleep 0.1; i=$((i+1)); done; kill -TERM $pid; wait $pid";
  const int status = std::system(script.c_str());
  const std::string out = slurp(d / "cfg-out"), err = slurp(d / "cfg-err");
  INFO(out << err);
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  CHECK(out.find("database " + db.string()) != std::string::npos);
  CHECK(out.find(":8080/") == std::string::npos);  // UNISAT_PORT=0 beat the file's 8080
  CHECK(std::filesystem::exists(db));
  const auto lines = json_lines(err);
  CHECK(
      any_msg(lines, "config: ignoring UNISAT_NOT_AN_OPTION"));  // debug, from the file's log-level
  CHECK(any_msg(lines, "config: --db from " + cfg.string() + ", key 'db'"));
  CHECK(any_msg(lines, "config: --port from UNISAT_PORT"));
  CHECK(any_msg(lines, "serve: stopped"));
}

TEST_CASE("log lines written while a request is handled, or by the work it hands on, carry its id", "[serve_config]") {
  const auto cfg =
      write_scratch("serve-json.json", R"({"log-format": "json", "log-level": "debug"})");
  ServerProcess server(fresh_db("json-log.db"), {"--config", cfg.string()});
  HttpClient c(server.port());
  const auto listed = c.get("/api/v1/missions");
  CHECK(listed.status == 200);
  const std::string id = listed.header("x-request-id");
  REQUIRE_FALSE(id.empty());
  const auto missing = c.get("/api/v1/missions/no-such-mission");
  CHECK(missing.status == 404);
  // Work a request hands to a mission's strand carries its id: the start's state change, and
  // the ticks it set going (their last one finishes the mission).
  const std::string mission_id = create(c, short_mission(5, 0));
  const auto started = c.post("/api/v1/missions/" + mission_id + "/start", "");
  REQUIRE(started.status == 200);
  const std::string start_id = started.header("x-request-id");
  wait_for(c, mission_id, [](const json& m) { return in_state(m, "finished"); });
  REQUIRE(server.stop() == 0);

  const auto lines = json_lines(server.log());
  // The --log-level debug line of each request is written inside its ScopedRequestId.
  bool listed_line = false, missing_line = false;
  for (const auto& j : lines) {
    if (!j.contains("request_id")) continue;
    const std::string msg = j.at("msg");
    if (j.at("request_id") == id && msg.find("GET /api/v1/missions") != std::string::npos)
      listed_line = true;
    if (j.at("request_id") == missing.header("x-request-id") &&
        msg.find("/no-such-mission") != std::string::npos)
      missing_line = true;
  }
  CHECK(listed_line);
  CHECK(missing_line);
  auto id_of = [&](const std::string& msg) -> std::string {
    for (const auto& j : lines)
      if (j.at("msg") == msg) return j.value("request_id", "(none)");
    return "(no such line)";
  };
  CHECK(id_of("mission " + mission_id + ": draft -> running (start)") == start_id);
  CHECK(id_of("mission " + mission_id + ": running -> finished (reached the mission's duration)") == start_id);
  CHECK(any_msg(lines, "serve: stopped"));
}

TEST_CASE("a bad config file or environment value stops the server at start with exit code 2",
          "[serve_config]") {
  const auto db = fresh_db("never-config.db");
  const auto cfg = write_scratch("serve-bad.json", R"({"port": 0, "prot": 8080})");
  const auto bad_key = run_cli("serve --db " + db.string() + " --config " + cfg.string());
  CHECK(bad_key.exit_code == 2);
  CHECK(bad_key.err.find(cfg.string() + ": unknown key 'prot'") != std::string::npos);
  CHECK(bad_key.err.find("usage: unisat serve") != std::string::npos);

  const auto bad_env = run_cli("serve --db " + db.string(), "UNISAT_PORT=99999");
  CHECK(bad_env.exit_code == 2);
  CHECK(bad_env.err.find("--port must be an integer in 0..65535 (from UNISAT_PORT)") !=
        std::string::npos);

  const auto out_of_range = write_scratch("serve-range.json", R"({"max-missions": 0})");
  const auto bad_range =
      run_cli("serve --db " + db.string() + " --config " + out_of_range.string());
  CHECK(bad_range.exit_code == 2);
  CHECK(bad_range.err.find("--max-missions must be an integer in 1..10000 (from " +
                           out_of_range.string() + ", key 'max-missions')") != std::string::npos);

  const auto bad_format = run_cli("serve --db " + db.string(), "UNISAT_LOG_FORMAT=yaml");
  CHECK(bad_format.exit_code == 2);
  CHECK(bad_format.err.find("--log-format must be text or json (from UNISAT_LOG_FORMAT)") !=
        std::string::npos);
  CHECK_FALSE(std::filesystem::exists(db));
}
