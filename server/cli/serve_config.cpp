// The table of `unisat serve`'s options and its readers: the command line, the environment and
// the config file, merged by precedence; and its writers, the --help text and the Markdown
// table (server/cli/serve_config.h).
#include "server/cli/serve_config.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>

extern char** environ;

namespace unisat::cli {
namespace {

using nlohmann::json;

// The options. Defaults that are values ("8080") are filled in by resolve_serve_config, so
// this table is the one place that states them; prose defaults ("cores") mean "unset".
constexpr std::array kOptions = {
    ServeOption{
        "--config", "FILE", "none", false, true, false,
        "JSON config file: an object whose keys are these flags without the leading dashes "
        "(`{\"port\": 8080, \"max-missions\": 8, \"demo\": true}`), numbers or strings for values, "
        "`true`/`false` for switches; an unknown key is an error; paths in it are relative to the "
        "working directory"},
    ServeOption{"--host", "H", "127.0.0.1", true, true, true,
                "address to bind; a non-loopback address without `--tokens` is refused"},
    ServeOption{"--port", "P", "8080", true, true, true,
                "TCP port; `0` picks a free one (the printed URL says which)"},
    ServeOption{"--db", "PATH", "unisat.db", true, true, true,
                "SQLite file, created and migrated on first start; opening reads its header and schema only, so "
                "the server listens within a second whatever the history holds"},
    ServeOption{"--db-check", "MODE", "quick", true, true, true,
                "`quick`, `full` or `off`: the database's integrity check (SQLite's `quick_check` or "
                "`integrity_check`), run in the background after the server listens; `/readyz` says `checking` "
                "meanwhile, and `corrupt` (logged, and in `/metrics`) if it finds a problem, while the server goes "
                "on serving what it can read"},
    ServeOption{"--threads", "N", "2", true, true, true, "I/O threads (HTTP and WebSocket)"},
    ServeOption{
        "--workers", "N", "cores", false, true, true,
        "mission worker threads (ticks never run on an I/O thread); `0` = the number of cores"},
    ServeOption{
        "--tokens", "FILE", "none", false, true, true,
        "bearer tokens file `{\"tokens\": [{\"name\", \"token\", \"role\"}]}`, roles `viewer`, "
        "`operator`, `admin`; without it: loopback only, no authentication, and the log says so"},
    ServeOption{
        "--particles", "N", "256", true, true, true,
        "particle points per label stored per tick; also the stream's and `/particles`' cap"},
    ServeOption{"--max-missions", "N", "64", true, true, true,
                "missions in draft, running or paused at once"},
    ServeOption{"--tick-timeout", "S", "5", true, true, true,
                "seconds a tick may compute (filter and plan); a tick still running then is cancelled, "
                "not stored, and its mission fails naming the tick and the deadline"},
    ServeOption{"--max-particles", "N", "1e6", true, true, true,
                "a mission's prior particles (labels x `filter.particles`) at most; a definition over this or "
                "another budget is refused with 422 (docs/operations.md, Budgets)"},
    ServeOption{"--max-hypotheses", "N", "2.5e4", true, true, true,
                "a mission's initial hypotheses at most (sum over clusters of its possible counts, each at most "
                "`filter.max_hypotheses`)"},
    ServeOption{"--max-plan-work", "N", "5e8", true, true, true,
                "particle (or occupancy cell) evaluations of one plan at most: candidates x sample points x "
                "particles, every particle taken as under the sensor"},
    ServeOption{"--max-tick-kb", "N", "1024", true, true, true,
                "KiB stored per tick at most (the tick message and its particle samples, as the cost model "
                "estimates them)"},
    ServeOption{
        "--retain-days", "D", "keep", false, true, true,
        "delete ended missions (finished, stopped, failed, interrupted) not updated for D days "
        "(a number), in the background after the server listens and then every `--retention-period`"},
    ServeOption{"--retain-missions", "N", "all", false, true, true,
                "keep only the N most recently updated ended missions"},
    ServeOption{"--retain-bytes", "N", "no limit", false, true, true,
                "a budget for the database's pages in use (`N` bytes, or with `K`, `M`, `G`, `T`: KiB to TiB): "
                "over it, the oldest finished, stopped or failed missions lose their particle snapshots first, then "
                "the oldest of them are deleted whole; running, paused, interrupted and draft missions are never "
                "touched; every removal is logged and counted in `/metrics`"},
    ServeOption{"--retention-period", "S", "3600", true, true, true,
                "seconds between retention passes (a pass also runs right after the server listens); with "
                "`--retain-bytes` and this left at its default, 60"},
    ServeOption{"--max-import-mb", "N", "256", true, true, true,
                "largest bundle `POST /missions/import` takes (every other body: 4 MiB)"},
    ServeOption{
        "--web-root", "DIR", "`web` beside the executable", false, true, true,
        "the built browser app served at `/` (`make build` fills the default folder); without "
        "one, `/` lists the API routes"},
    ServeOption{"--allowed-origins", "O", "the server's own", false, true, true,
                "`O`: comma-separated `scheme://host[:port]` origins whose pages may open WebSockets and "
                "send non-GET requests besides the server's own, or `*`; other browser origins get "
                "403 (no CORS headers are ever sent)"},
    ServeOption{"--cot-push", "URL", "none", false, true, true,
                "`udp://HOST:PORT` or `tcp://HOST:PORT`: after every tick of a mission with an "
                "`origin`, its tracks as Cursor on Target events to that receiver"},
    ServeOption{"--basemap", "FILES", "none", false, true, true,
                "comma-separated MBTiles files (png, jpg or webp tiles), validated at start: the offline map "
                "under the browser app's missions with an `origin`, served at `/tiles/{z}/{x}/{y}` and listed "
                "at `/api/v1/basemaps`"},
    ServeOption{"--demo", "", "off", false, true, true,
                "create and start a simulated Base Config mission at start"},
    ServeOption{"--log-level", "L", "info", true, true, true,
                "`trace`, `debug` (one line per request), `info`, `warn`, `error`, `off`"},
    ServeOption{
        "--log-format", "F", "text", true, true, true,
        "`text` (`[local time] [level] [request id] message`, the id while there is one) or `json`: one object per line, "
        "`{\"time\", \"level\", \"msg\"}` with the time in UTC, plus `\"request_id\"` in the lines "
        "written while a request is handled or by the work it sets going (a mission's state changes and ticks, a replay)"},
    ServeOption{"--help", "", "off", false, false, false, "print this help"},
    ServeOption{"--help-markdown", "", "off", false, false, false, "print this table in Markdown"},
};

// The switches that print something instead of serving: command line only, left out of the
// usage line.
bool is_info_switch(const ServeOption& o) {
  return !o.takes_value() && !o.from_env && !o.from_file;
}

const ServeOption* find_flag(std::string_view flag) {
  for (const auto& o : kOptions)
    if (o.flag == flag) return &o;
  return nullptr;
}

void set_value(ServeConfig& c, const ServeOption& o, std::string value, ConfigSource src) {
  const std::string flag(o.flag);
  c.args.values[flag] = std::move(value);
  c.source[flag] = std::move(src);
}

void set_switch(ServeConfig& c, const ServeOption& o, bool on, ConfigSource src) {
  const std::string flag(o.flag);
  if (on)
    c.args.switches.insert(flag);
  else
    c.args.switches.erase(flag);
  c.source[flag] = std::move(src);
}

// nlohmann's parse error without its "[json.exception.parse_error.101] " prefix: "parse error
// at line 3, column 5: syntax error ...".
std::string parse_error_text(const json::parse_error& e) {
  std::string s = e.what();
  if (s.rfind("[json.exception.", 0) == 0) {
    if (const auto end = s.find("] "); end != std::string::npos) s.erase(0, end + 2);
  }
  return s;
}

bool apply_file(const std::string& path, ServeConfig& c, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = path + ": is a folder, not a config file";
    return false;
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = path + ": cannot read it (" + std::strerror(errno) + ")";
    return false;
  }
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    error = path + ": not JSON: " + parse_error_text(e);
    return false;
  }
  if (!j.is_object()) {
    error = path + ": must be a JSON object of settings like {\"port\": 8080}, not " +
            std::string(j.type_name());
    return false;
  }
  for (const auto& [key, v] : j.items()) {
    const ServeOption* o = nullptr;
    for (const auto& row : kOptions)
      if (file_key(row) == key) o = &row;
    if (o && !o->from_file) {
      error = path + ": '" + key + "' cannot be set in a config file";
      return false;
    }
    if (!o) {
      error = path + ": unknown key '" + key + "'";
      std::string dashed = key;
      std::replace(dashed.begin(), dashed.end(), '_', '-');
      if (const ServeOption* near = find_flag("--" + dashed); near && near->from_file)
        error += " (did you mean '" + dashed + "'?)";
      return false;
    }
    const ConfigSource src{ConfigSource::File, path, key};
    if (o->takes_value()) {
      if (v.is_string())
        set_value(c, *o, v.get<std::string>(), src);
      else if (v.is_number())
        set_value(c, *o, v.dump(), src);
      else {
        error = path + ": '" + key + "' must be a number or a string, not " +
                std::string(v.type_name());
        return false;
      }
    } else {
      if (!v.is_boolean()) {
        error = path + ": '" + key + "' must be true or false, not " + std::string(v.type_name());
        return false;
      }
      set_switch(c, *o, v.get<bool>(), src);
    }
  }
  return true;
}

std::optional<bool> parse_switch_env(std::string v) {
  std::transform(v.begin(), v.end(), v.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (v == "1" || v == "true") return true;
  if (v == "0" || v == "false") return false;
  return std::nullopt;
}

bool apply_env(const std::map<std::string, std::string>& env, ServeConfig& c, std::string& error) {
  for (const auto& [name, value] : env) {
    if (name.rfind("UNISAT_", 0) != 0) continue;
    const ServeOption* o = nullptr;
    for (const auto& row : kOptions)
      if (row.from_env && env_name(row) == name) o = &row;
    if (!o) {
      c.notes.push_back("config: ignoring " + name + ": not an option of unisat serve");
      continue;
    }
    if (value.empty()) {
      error = name + ": is empty (unset it to use the default)";
      return false;
    }
    const ConfigSource src{ConfigSource::Env, name, ""};
    if (o->takes_value()) {
      set_value(c, *o, value, src);
    } else if (const auto on = parse_switch_env(value)) {
      set_switch(c, *o, *on, src);
    } else {
      error = name + ": '" + value + "' is not 1, 0, true or false";
      return false;
    }
  }
  return true;
}

std::string strip_code_spans(std::string_view s) {
  std::string out;
  for (char ch : s)
    if (ch != '`') out += ch;
  return out;
}

// Appends `text` to `out` in lines of at most `width` columns, each after `indent`; the first
// line continues the current one, which is already `used` columns long.
void wrap(std::string& out, std::string_view text, std::size_t indent, std::size_t used,
          std::size_t width) {
  std::size_t col = used;
  bool first_word = true;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t j = std::min(text.find(' ', i), text.size());
    const std::string_view word = text.substr(i, j - i);
    if (!first_word && col + 1 + word.size() > width) {
      out += '\n';
      out.append(indent, ' ');
      col = indent;
    } else if (!first_word) {
      out += ' ';
      ++col;
    }
    out += word;
    col += word.size();
    first_word = false;
    i = j + 1;
  }
}

// "--port P" for a value option, "--demo" for a switch.
std::string flag_and_metavar(const ServeOption& o) {
  std::string s(o.flag);
  if (o.takes_value()) {
    s += ' ';
    s += o.metavar;
  }
  return s;
}

std::string code_span(std::string_view s) {
  std::string out = "`";
  out += s;
  out += '`';
  return out;
}

std::string markdown_cell(std::string_view s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

}  // namespace

std::span<const ServeOption> serve_options() { return kOptions; }

std::string env_name(const ServeOption& o) {
  std::string s(o.flag.substr(2));
  for (char& ch : s)
    ch = ch == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return "UNISAT_" + s;
}

std::string file_key(const ServeOption& o) { return std::string(o.flag.substr(2)); }

std::string ConfigSource::describe() const {
  switch (kind) {
    case Default:
      return "default";
    case CommandLine:
      return "command line";
    case Env:
      return where;
    case File:
      return where + ", key '" + key + "'";
  }
  return "";
}

std::string ServeConfig::source_note(const std::string& flag) const {
  const auto it = source.find(flag);
  if (it == source.end() || it->second.kind == ConfigSource::Default ||
      it->second.kind == ConfigSource::CommandLine)
    return "";
  return " (from " + it->second.describe() + ")";
}

std::map<std::string, std::string> unisat_environment() {
  std::map<std::string, std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string_view kv(*e);
    const auto eq = kv.find('=');
    if (eq == std::string_view::npos || kv.rfind("UNISAT_", 0) != 0) continue;
    env.emplace(std::string(kv.substr(0, eq)), std::string(kv.substr(eq + 1)));
  }
  return env;
}

std::optional<ServeConfig> resolve_serve_config(const std::vector<std::string>& argv,
                                                const std::map<std::string, std::string>& env,
                                                std::string& error) {
  std::set<std::string> with_value, switches;
  for (const auto& o : kOptions)
    (o.takes_value() ? with_value : switches).insert(std::string(o.flag));
  const auto cl = parse_args(argv, with_value, switches, error);
  if (!cl) return std::nullopt;

  ServeConfig c;
  const bool info = cl->has("--help") || cl->has("--help-markdown");
  if (!info) {
    for (const auto& o : kOptions)
      if (o.takes_value() && o.default_is_value) set_value(c, o, std::string(o.default_text), {});
    std::string path;
    bool path_from_env = false;
    if (auto p = cl->get("--config")) {
      path = *p;
    } else if (auto e = env.find("UNISAT_CONFIG"); e != env.end() && !e->second.empty()) {
      path = e->second;
      path_from_env = true;
    }
    if (!path.empty() && !apply_file(path, c, error)) {
      if (path_from_env) error += " (UNISAT_CONFIG)";
      return std::nullopt;
    }
    if (!apply_env(env, c, error)) return std::nullopt;
  }
  const ConfigSource command_line{ConfigSource::CommandLine, "", ""};
  for (const auto& [flag, value] : cl->values) set_value(c, *find_flag(flag), value, command_line);
  for (const auto& flag : cl->switches) set_switch(c, *find_flag(flag), true, command_line);
  return c;
}

std::string serve_usage() {
  constexpr std::size_t kWidth = 100, kHelpColumn = 24;
  std::string out = "usage: unisat serve";
  const std::string lead(20, ' ');
  std::size_t col = out.size();
  for (const auto& o : kOptions) {
    if (is_info_switch(o)) continue;
    std::string item = "[";
    item += flag_and_metavar(o);
    item += ']';
    if (col + 1 + item.size() > kWidth) {
      out += '\n';
      out += lead;
      col = lead.size();
    } else {
      out += ' ';
      ++col;
    }
    out += item;
    col += item.size();
  }
  out +=
      "\n  Starts the mission server: REST API and WebSocket stream under /api/v1 on one port.\n"
      "  Every option can also be set in the environment, UNISAT_ and the flag in upper case with\n"
      "  underscores (UNISAT_MAX_MISSIONS=8; switches 1, 0, true or false; other UNISAT_ "
      "variables\n"
      "  are ignored), or in the JSON config file of --config or UNISAT_CONFIG. Precedence: flag,\n"
      "  then environment, then config file, then the default.\n";
  for (const auto& o : kOptions) {
    std::string head = "  ";
    head += flag_and_metavar(o);
    out += head;
    if (head.size() + 1 > kHelpColumn) {
      out += '\n';
      out.append(kHelpColumn, ' ');
    } else {
      out.append(kHelpColumn - head.size(), ' ');
    }
    wrap(out, strip_code_spans(o.help), kHelpColumn, kHelpColumn, kWidth);
    out += '\n';
    std::string where;
    if (o.from_env || o.from_file) where = "default " + strip_code_spans(o.default_text);
    if (o.from_env) where += ", " + env_name(o);
    if (o.from_file) where += ", file key \"" + file_key(o) + "\"";
    if (!o.from_env && !o.from_file) where = "command line only";
    out.append(kHelpColumn, ' ');
    wrap(out, where, kHelpColumn, kHelpColumn, kWidth);
    out += '\n';
  }
  out +=
      "  SIGINT or SIGTERM: running missions finish their tick, are stored and marked interrupted.";
  return out;
}

std::string serve_options_markdown() {
  std::string out =
      "| flag | environment | file key | default | meaning |\n|---|---|---|---|---|\n";
  for (const auto& o : kOptions) {
    const std::string def =
        o.default_is_value ? code_span(o.default_text) : std::string(o.default_text);
    for (const std::string& cell :
         {code_span(o.flag), o.from_env ? code_span(env_name(o)) : std::string("-"),
          o.from_file ? code_span(file_key(o)) : std::string("-"), def, std::string(o.help)}) {
      out += "| ";
      out += markdown_cell(cell);
      out += ' ';
    }
    out += "|\n";
  }
  return out;
}

}  // namespace unisat::cli
