// Replays fuzz inputs without libFuzzer: for every argument (a file, or a folder read
// recursively in sorted order) calls the target's LLVMFuzzerTestOneInput on each file's bytes.
// The g++ trees (Release and the ASan+UBSan one) build one fuzz_replay_<name> per target from
// this file and the target's source, and ctest runs each over tests/fuzz/corpus/<name>/, so a
// committed input that once crashed is checked again by every `make test`.
//
// Exit status 0 when every file ran; 1 (and a message on stderr) when an argument is missing or
// unreadable, when no file was found, or when the target returned other than 0 or -1. A crash or a
// sanitizer report aborts the process: a signal handler names the file being run first.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

/// The file being run, for the crash handler (written before each call).
char g_current[4096] = "";

void write_str(const char* s) {
  // write(2) only: the handler may run in any state.
  for (std::size_t n = std::strlen(s); n > 0;) {
    const ssize_t w = ::write(2, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

extern "C" void on_fatal_signal(int sig) {
  write_str("fuzz replay: FAILED on ");
  write_str(g_current[0] ? g_current : "(no input yet)");
  write_str(": ");
  write_str(sig == SIGABRT
                ? "aborted (an assertion, a sanitizer report or an uncaught exception above)"
            : sig == SIGSEGV ? "segmentation fault"
            : sig == SIGFPE  ? "arithmetic exception"
            : sig == SIGBUS  ? "bus error"
                             : "illegal instruction");
  write_str("\n");
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

bool collect(const std::string& arg, std::vector<fs::path>& out) {
  std::error_code ec;
  const fs::path p(arg);
  if (fs::is_regular_file(p, ec)) {
    out.push_back(p);
    return true;
  }
  if (!fs::is_directory(p, ec)) {
    std::fprintf(stderr, "fuzz replay: %s: no such file or folder\n", arg.c_str());
    return false;
  }
  std::vector<fs::path> files;
  for (fs::recursive_directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) files.push_back(it->path());
  if (ec) {
    std::fprintf(stderr, "fuzz replay: %s: cannot list the folder: %s\n", arg.c_str(),
                 ec.message().c_str());
    return false;
  }
  std::sort(files.begin(), files.end());
  out.insert(out.end(), files.begin(), files.end());
  return true;
}

bool read_file(const fs::path& p, std::vector<std::uint8_t>& bytes) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE_OR_FOLDER...  (runs the fuzz target on every file)\n",
                 argv[0]);
    return 1;
  }
  for (int sig : {SIGABRT, SIGSEGV, SIGFPE, SIGBUS, SIGILL}) std::signal(sig, on_fatal_signal);
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i)
    if (!collect(argv[i], files)) return 1;
  if (files.empty()) {
    std::fprintf(stderr, "fuzz replay: no input files under the arguments given\n");
    return 1;
  }
  std::vector<std::uint8_t> bytes;
  for (const auto& f : files) {
    const std::string name = f.string();
    std::snprintf(g_current, sizeof g_current, "%s", name.c_str());
    if (!read_file(f, bytes)) {
      std::fprintf(stderr, "fuzz replay: %s: cannot read the file\n", name.c_str());
      return 1;
    }
    static const std::uint8_t kNothing = 0;  // an empty file: a valid pointer and size 0
    const int rc = LLVMFuzzerTestOneInput(bytes.empty() ? &kNothing : bytes.data(), bytes.size());
    if (rc != 0 && rc != -1) {  // -1: libFuzzer's "do not add to the corpus", not a failure
      std::fprintf(stderr, "fuzz replay: FAILED on %s: the target returned %d\n", name.c_str(), rc);
      return 1;
    }
  }
  return 0;
}
