// Runs the real `unisat` binary for the CLI tests and captures its output.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace unisat::test {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// A scratch folder of this test process.
inline std::filesystem::path scratch_dir() {
  const auto d = std::filesystem::temp_directory_path() / ("unisat_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

/// Writes `text` to a file of the scratch folder and returns its path.
inline std::filesystem::path write_scratch(const std::string& name, const std::string& text) {
  const auto p = scratch_dir() / name;
  std::ofstream(p) << text;
  return p;
}

/// Runs a shell command line with stdout and stderr captured, stdin from /dev/null.
inline CliResult run_command(const std::string& command) {
  const auto d = scratch_dir();
  const std::string cmd = command + " >" + (d / "out").string() + " 2>" + (d / "err").string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(d / "out");
  r.err = slurp(d / "err");
  return r;
}

/// The unisat binary with `args`; `env` (NAME=VALUE ...) is added to its environment.
inline CliResult run_cli(const std::string& args, const std::string& env = "") {
  return run_command((env.empty() ? "" : "env " + env + " ") + UNISAT_BINARY + " " + args);
}

}  // namespace unisat::test
