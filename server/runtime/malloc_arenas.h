// Under an address-space limit (RLIMIT_AS: `ulimit -v`, `prlimit --as`), glibc's per-thread
// malloc arenas starve the server. Each thread that allocates gets an arena of its own (up to
// 8 per core), an arena grows by heaps of 64 MiB of reserved address space, and the memory a
// thread frees stays mapped in its arena; an allocation that its own arena cannot grow for
// falls back to the main arena only, never to another thread's free heaps. So once a large
// engine allocation has failed out of memory on one thread (the limit reached, then freed into
// that thread's arena), a thread that starts later (the next mission's, or one whose arena is a
// finished thread's, such as the background database check's) fails even a small allocation
// with most of the space free (test_faults: a 5-tick mission after a 4 GB one under 768 MiB).
// With the arenas capped at one, every thread allocates from the main arena and reuses what
// any other freed (capped at two, a thread could still be handed the arena that cannot grow:
// test_faults failed 1 run in 6, two at a time; at one, 15 in 15, three at a time).
#pragma once

namespace unisat::server {

/// When the process has a finite RLIMIT_AS, caps glibc's malloc arenas at kLimitedArenas and
/// returns that limit in bytes; returns 0 (and changes nothing) without a limit.
long long cap_malloc_arenas_under_address_limit();

inline constexpr int kLimitedArenas = 1;

}  // namespace unisat::server
