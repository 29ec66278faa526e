// The options of `unisat serve` in one table, the single source of their parsing, of the
// `--help` text and of the Markdown table in docs/operations.md. Every option can come from four places,
// lowest to highest precedence: its built-in default, a JSON config file (`--config FILE` or
// UNISAT_CONFIG), the environment (UNISAT_<FLAG>), the command line.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "server/cli/cli_args.h"

namespace unisat::cli {

/// One row of the table.
struct ServeOption {
  std::string_view flag;          ///< "--max-missions"
  std::string_view metavar;       ///< the value's name in the usage ("N"); empty for a switch
  std::string_view default_text;  ///< what the tables show as the default
  bool default_is_value;  ///< default_text is the value itself ("8080"), not prose ("cores")
  bool from_env;          ///< settable as UNISAT_<FLAG> (env_name)
  bool from_file;         ///< settable in the config file (file_key)
  std::string_view help;  ///< one sentence; Markdown code spans (`x`) allowed

  bool takes_value() const { return !metavar.empty(); }
};

/// Every option of `unisat serve`, in the order of the help text.
std::span<const ServeOption> serve_options();

/// UNISAT_MAX_MISSIONS for --max-missions: upper case, dashes to underscores.
std::string env_name(const ServeOption& o);
/// max-missions for --max-missions: the flag without its leading dashes.
std::string file_key(const ServeOption& o);

/// Where an option's value came from.
struct ConfigSource {
  enum Kind { Default, File, Env, CommandLine } kind = Default;
  std::string where;  ///< the file's path or the variable's name (File, Env)
  std::string key;    ///< the file's key (File)

  /// "default", "command line", "UNISAT_PORT" or "cfg.json, key 'port'".
  std::string describe() const;
};

/// The resolved options: what parse_args would have given for the equivalent command line,
/// plus where each value came from.
struct ServeConfig {
  Args args;  ///< values ("--port" -> "8080") and switches ("--demo"), defaults filled in
  /// flag -> its source; a switch never set and a value option without a default value
  /// (--tokens) have no entry.
  std::map<std::string, ConfigSource> source;
  std::vector<std::string> notes;  ///< debug lines for the log (ignored UNISAT_* variables)

  /// "" when the flag came from the command line or its default, otherwise " (from
  /// UNISAT_PORT)" or " (from FILE, key 'port')": appended to a validation message.
  std::string source_note(const std::string& flag) const;
};

/// The variables of the process environment whose names start with UNISAT_.
std::map<std::string, std::string> unisat_environment();

/// Resolves argv (the arguments after `serve`) with `env` (UNISAT_* variables) and the config
/// file they name. With --help or --help-markdown on the command line, neither the
/// environment nor a file is read. On error returns nullopt and sets `error` to a message
/// that names the source and the key ("cfg.json: unknown key 'prot'", "UNISAT_DEMO: ...").
/// Values are not range-checked here (cli_serve.cpp does it).
std::optional<ServeConfig> resolve_serve_config(const std::vector<std::string>& argv,
                                                const std::map<std::string, std::string>& env,
                                                std::string& error);

/// The `unisat serve --help` text (no trailing newline), generated from the table.
std::string serve_usage();

/// The table in Markdown: | flag | environment | file key | default | meaning |, one row per
/// option, each line ending in a newline.
std::string serve_options_markdown();

}  // namespace unisat::cli
