// A replay of one mission's stored ticks on one WebSocket: the same tick messages (channel 0)
// and particle frames (channel 1) the live stream sent, read from the database only, paced by
// mission time (speed 1 = one tick per dt seconds; live missions may skip t, and the gap is
// kept). The client steers it with commands (api/routes/replay_command.h): pause, resume, seek to a
// tick or a time, speed, direction. Every command is answered by a status event:
//   {"type": "replay", "state": "playing" | "paused" | "ended", "t": T | null, "time": S | null,
//    "speed", "direction": "forward" | "reverse", "first": T | null, "last": T | null}
// A bad command gets {"type": "error", "field", "detail"} and changes nothing. Playing past the
// last tick of a mission that is still running waits for its next tick; otherwise it ends
// (resume then starts again from the first tick, or the last one in reverse).
// Everything runs on the session's own strand of the mission worker pool.
#pragma once

#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "api/routes/mission_service.h"
#include "api/routes/replay_command.h"
#include "db/store.h"

namespace unisat::server {

struct ReplaySetup {
  std::string mission_id;
  double dt = 1.0;                       ///< mission seconds per time step
  api::ReplayQuery query;
  std::function<bool()> still_ticking;   ///< true while the mission may store more ticks
};

/// The particle frame of a stored tick as the live stream sent it, cut to `max` points per
/// label; `tick` is the stored tick message.
nlohmann::json stored_particle_frame(const db::Store& store, const std::string& mission_id, const db::TickRow& tick,
                                  std::size_t max);

class ReplaySession : public std::enable_shared_from_this<ReplaySession> {
 public:
  using Executor = boost::asio::thread_pool::executor_type;

  ReplaySession(ReplaySetup setup, const db::Store& store, Executor ex);
  /// The socket's handlers (they keep the session alive until the socket closes).
  api::WsHandlers handlers();
  /// Stops playing and closes the socket with 1001 (server shutdown); nothing is armed after.
  void shutdown();

 private:
  enum class State { Playing, Paused, Ended };

  // On the strand.
  void open(std::shared_ptr<api::WsConnection> c);
  void command(const std::string& text);
  /// Shows the stored tick nearest `target` in the play direction (or the other way at the
  /// ends); false when the mission has no ticks.
  bool seek(int target);
  void emit(const db::TickRow& row);
  /// Finds the next tick in the play direction and arms the timer for it; without one the
  /// state becomes Ended (the caller reports it).
  void schedule();
  void on_timer(std::uint64_t epoch);
  void status();
  void stop_timer();

  const ReplaySetup setup_;
  const db::Store& store_;
  boost::asio::strand<Executor> strand_;
  boost::asio::steady_timer timer_;
  std::shared_ptr<api::WsConnection> conn_;  ///< reset when the socket closes
  State state_ = State::Playing;
  double speed_ = 1.0;
  bool reverse_ = false;
  int cur_ = -1;                      ///< t of the tick shown last, -1 before the first
  std::optional<db::TickRow> next_;   ///< the tick the timer will show
  std::uint64_t epoch_ = 0;           ///< bumps whenever the timer is re-armed or stopped
  bool shut_down_ = false;
};

}  // namespace unisat::server
