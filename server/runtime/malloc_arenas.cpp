#include "server/runtime/malloc_arenas.h"

#include <malloc.h>
#include <sys/resource.h>

namespace unisat::server {

long long cap_malloc_arenas_under_address_limit() {
  rlimit lim{};
  if (getrlimit(RLIMIT_AS, &lim) != 0 || lim.rlim_cur == RLIM_INFINITY) return 0;
  mallopt(M_ARENA_MAX, kLimitedArenas);
  return static_cast<long long>(lim.rlim_cur);
}

}  // namespace unisat::server
