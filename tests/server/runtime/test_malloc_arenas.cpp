// malloc arenas under an address-space limit (server/runtime/malloc_arenas.h): the cap is set
// only when RLIMIT_AS is finite. Each case runs in a child process, which the limit and the
// cap then concern alone. The effect itself, a later mission's allocation after an engine ran
// out of memory, is test_faults' out-of-memory case.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <functional>
#include <vector>

#include "server/runtime/malloc_arenas.h"

using namespace unisat::server;

namespace {

/// The exit status of `body` run in a child process.
int in_child(const std::function<int()>& body) {
  const pid_t pid = fork();
  if (pid == 0) _exit(body());
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("without an address-space limit nothing is capped", "[memory]") {
  CHECK(in_child([] {
          rlimit lim{};
          if (getrlimit(RLIMIT_AS, &lim) != 0) return 3;
          if (lim.rlim_max != RLIM_INFINITY) return 0;  // a hard limit above this process: nothing to lift
          lim.rlim_cur = RLIM_INFINITY;
          if (setrlimit(RLIMIT_AS, &lim) != 0) return 3;
          return cap_malloc_arenas_under_address_limit() == 0 ? 0 : 1;
        }) == 0);
}

#ifndef UNISAT_SANITIZED  // the sanitizers' shadow memory does not fit an address-space limit
TEST_CASE("under an address-space limit the arenas are capped and the limit is returned", "[memory]") {
  CHECK(in_child([] {
          const long long limit = 8LL << 30;
          rlimit lim{static_cast<rlim_t>(limit), static_cast<rlim_t>(limit)};
          if (setrlimit(RLIMIT_AS, &lim) != 0) return 3;
          if (cap_malloc_arenas_under_address_limit() != limit) return 1;
          // Allocations after the cap still get their memory.
          std::vector<std::vector<char>> blocks;
          for (int i = 0; i < 64; ++i) blocks.emplace_back(1 << 20, 'x');
          return blocks.back()[123] == 'x' ? 0 : 2;
        }) == 0);
}
#endif
