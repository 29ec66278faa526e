// A real `unisat serve` child process for the server tests: started on a free loopback
// port with its own database file, its port read from the line it prints, stopped with
// SIGTERM (or killed with SIGKILL) and waited for.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <grp.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace unisat::test {

/// How the child runs, for the fault tests.
struct ChildOptions {
  /// RLIMIT_FSIZE in bytes (-1: unchanged), with SIGXFSZ ignored: a write that would make any
  /// file larger fails with EFBIG, as on a full disk.
  long long file_size_limit = -1;
  /// Run as this user and group id (-1: unchanged), e.g. 65534 (nobody) so that file modes
  /// bind even when the tests run as root.
  int uid = -1;
  /// Where the child's stderr (its log) goes; "" = DB.log, beside the database.
  std::string log_path;
  /// The executable to run; "" = UNISAT_BINARY (the build tree's). A child of another uid
  /// may need a copy it can reach (test_faults).
  std::string binary;
  /// RLIMIT_AS in bytes (-1: unchanged): an allocation beyond it fails (std::bad_alloc), as
  /// when the machine has no memory left, instead of the kernel's OOM killer taking the process.
  long long address_space_limit = -1;
};

class ServerProcess {
 public:
  /// Starts `unisat serve --port 0 --db DB ARGS...`; throws when it does not print its URL
  /// within 20 s. Its log goes to LOG (a file beside the database).
  explicit ServerProcess(const std::filesystem::path& db, std::vector<std::string> args = {},
                         ChildOptions child = {})
      : db_(db) {
    log_ = child.log_path.empty() ? db.string() + ".log" : child.log_path;
    int out[2];
    if (pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
    const std::string binary = child.binary.empty() ? std::string(UNISAT_BINARY) : child.binary;
    std::vector<std::string> argv{binary, "serve", "--port", "0", "--db", db.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork");
    if (pid_ == 0) {
      // The child: only async-signal-safe calls until exec. It dies with the test process,
      // so a test that crashes leaves no server behind.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      dup2(out[1], 1);
      close(out[0]);
      close(out[1]);
      const int err = open(log_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (err >= 0) dup2(err, 2);
      const int in = open("/dev/null", O_RDONLY);
      if (in >= 0) dup2(in, 0);
      if (child.file_size_limit >= 0) {
        signal(SIGXFSZ, SIG_IGN);  // kept across exec: the write fails instead of killing
        rlimit lim{};
        getrlimit(RLIMIT_FSIZE, &lim);  // the soft limit only: lift_file_size_limit raises it again
        lim.rlim_cur = static_cast<rlim_t>(child.file_size_limit);
        if (setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(126);
      }
      if (child.address_space_limit >= 0) {
        rlimit lim{static_cast<rlim_t>(child.address_space_limit), static_cast<rlim_t>(child.address_space_limit)};
        if (setrlimit(RLIMIT_AS, &lim) != 0) _exit(126);
      }
      if (child.uid >= 0 && (setgroups(0, nullptr) != 0 || setgid(static_cast<gid_t>(child.uid)) != 0 ||
                             setuid(static_cast<uid_t>(child.uid)) != 0))
        _exit(126);
      execv(binary.c_str(), cargv.data());
      _exit(127);
    }
    close(out[1]);
    out_fd_ = out[0];
    const std::string line = read_line(std::chrono::seconds(20));
    const auto at = line.find("http://127.0.0.1:");
    if (at == std::string::npos) {
      kill_now();
      throw std::runtime_error("server did not start: '" + line + "'; log: " + log());
    }
    port_ = static_cast<std::uint16_t>(std::stoi(line.substr(at + 17)));
  }
  ~ServerProcess() {
    if (pid_ > 0) stop();
    if (out_fd_ >= 0) close(out_fd_);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  std::uint16_t port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string log() const {
    std::ifstream f(log_);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }

  /// SIGTERM, then waits up to 30 s; returns the exit status (-1 when it had to be killed).
  int stop() {
    if (pid_ <= 0) return exit_code_;
    ::kill(pid_, SIGTERM);
    return wait_for(std::chrono::seconds(30));
  }
  /// Lifts the file size limit of ChildOptions (the disk has room again).
  bool lift_file_size_limit() {
    rlimit lim{};
    if (prlimit(pid_, RLIMIT_FSIZE, nullptr, &lim) != 0) return false;
    lim.rlim_cur = lim.rlim_max;
    return prlimit(pid_, RLIMIT_FSIZE, &lim, nullptr) == 0;
  }
  /// SIGKILL: no chance to store anything.
  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    wait_for(std::chrono::seconds(10));
  }
  /// Sends `sig` and waits up to `timeout` for the exit; returns the exit status (-1 when it
  /// had to be killed).
  int signal_and_wait(int sig, std::chrono::milliseconds timeout) {
    if (pid_ <= 0) return exit_code_;
    ::kill(pid_, sig);
    return wait_for(timeout);
  }
  /// Resident memory in KiB (VmRSS), 0 when unknown.
  long rss_kib() const { return status_kib("VmRSS:"); }
  /// Peak resident memory in KiB (VmHWM), 0 when unknown.
  long peak_rss_kib() const { return status_kib("VmHWM:"); }
  long status_kib(const std::string& field) const {
    std::ifstream f("/proc/" + std::to_string(pid_) + "/status");
    std::string key;
    while (f >> key) {
      if (key == field) {
        long v = 0;
        f >> v;
        return v;
      }
      std::getline(f, key);
    }
    return 0;
  }

 private:
  std::string read_line(std::chrono::milliseconds timeout) {
    std::string line;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{out_fd_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char c;
      if (read(out_fd_, &c, 1) != 1) break;
      if (c == '\n') return line;
      line += c;
    }
    return line;
  }
  int wait_for(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < end) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        return exit_code_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
    pid_ = -1;
    exit_code_ = -1;
    return -1;
  }

  std::filesystem::path db_;
  std::string log_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int exit_code_ = -1;
  std::uint16_t port_ = 0;
};

/// Starts `unisat serve --port 0 --db DB` with its output discarded and SIGKILLs it `after`
/// its fork (nothing when it has ended by then): a kill at a moment of its start-up.
inline void kill_serve_after(const std::filesystem::path& db, std::chrono::microseconds after) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    const int null = open("/dev/null", O_RDWR);
    if (null >= 0) {
      dup2(null, 0);
      dup2(null, 1);
      dup2(null, 2);
    }
    execl(UNISAT_BINARY, UNISAT_BINARY, "serve", "--port", "0", "--db", db.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(after);
  ::kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

}  // namespace unisat::test
