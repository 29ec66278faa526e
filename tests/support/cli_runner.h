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

/// A scratch folder of this test process: emptied when first used (a folder of an earlier
/// process with the same pid is not this one's), removed when the process exits (set
/// UNISAT_KEEP_SCRATCH=1 to keep it for a look; a process that crashes leaves it).
inline std::filesystem::path scratch_dir() {
  struct Folder {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("unisat_test_" + std::to_string(::getpid()));
    Folder() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
    ~Folder() {
      if (std::getenv("UNISAT_KEEP_SCRATCH")) return;
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static Folder folder;
  std::filesystem::create_directories(folder.path);
  return folder.path;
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
