// Cancellation of engine work from another thread: a flag the engine's long loops (the
// filter's prediction, association and update, the planner's candidates and sample points)
// read, and the exception a step throws when it saw the flag set. The flag is only read; a
// check costs one relaxed atomic load, and work that is not cancelled is exactly the work
// without a flag (same results bit for bit: no random draw depends on it).
#pragma once

#include <atomic>
#include <stdexcept>

namespace unisat {

/// Thrown by a step that stopped because its cancel flag was set. What the step was
/// changing is left as the type's documentation says (GlmbFilter: unchanged; MissionEngine and
/// Simulation: to be discarded).
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

/// True when `flag` is given and set.
inline bool is_cancelled(const std::atomic<bool>* flag) {
  return flag && flag->load(std::memory_order_relaxed);
}

}  // namespace unisat
