// A label's particle cloud as the store keeps it from schema version 3 on, and which clouds it
// keeps. The stream and the API carry a cloud as float32 x, y, w triples (12 bytes a point,
// api/wire/tick_json.h); the store keeps it quantised to the cloud's own bounding box:
//
//   header  float32 x_min, y_min, x_max, y_max, w_max       (20 bytes, little-endian)
//   points  uint16 qx of every point, then qy of every point, then qw of every point
//           (6 bytes a point, little-endian; planar, so that the store's deflate finds the
//           runs: db/packed_text.h packs the blob as it packs a tick message)
//   x = x_min + qx (x_max - x_min) / 65535, y likewise, w = qw w_max / 65535
//
// so a position is off by at most half a step, (x_max - x_min) / 131070 (0.003 m for a cloud
// 360 m wide), and a weight by w_max / 131070. The stored cloud is a replay's only: a live
// mission's stream sends the engine's cloud as it is.
//
// CloudThinner picks the clouds a tick stores: a label's cloud when it is new (or back after a
// tick without one), has another number of points, or has moved from the last stored one by
// more than the tolerance (see CloudTolerance); a replay draws, for each label of a tick, the
// last cloud stored at or before it (Store::particles_at), which is then within the tolerance
// of the tick's own. A cloud nothing observes only diffuses with the motion model, by
// decimetres a tick on Base, so it is stored a few times a minute instead of every tick.
#pragma once

#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

namespace unisat::db {

inline constexpr std::size_t kCloudHeaderBytes = 20;
inline constexpr std::size_t kCloudPointBytes = 6;
/// Bytes of the float32 x, y, w triples of one point in the stream's form.
inline constexpr std::size_t kFloatPointBytes = 12;

struct CloudPoint {
  float x = 0, y = 0, w = 0;
};

/// A cloud of `count` points: the stream's float32 triples (12 * count bytes) to the stored
/// blob and back. Both return "" (and decode_cloud an empty vector) on a blob of the wrong size.
std::string quantise_cloud(const std::string& float_blob, int count);
std::string float_cloud(const std::string& stored_blob, int count);
std::vector<CloudPoint> decode_cloud(const std::string& stored_blob, int count);
/// The stored blob's size for `count` points.
inline std::size_t stored_cloud_bytes(int count) {
  return kCloudHeaderBytes + kCloudPointBytes * static_cast<std::size_t>(count < 0 ? 0 : count);
}
/// The largest position error of the stored blob: half its quantisation step (metres).
double position_error(const std::string& stored_blob);

/// When a cloud counts as moved (metres, and the weights' share of the largest weight).
struct CloudTolerance {
  /// Root mean square of the points' displacements since the last stored cloud.
  double rms_m = 1.0;
  /// The largest displacement of one point.
  double max_m = 4.0;
  /// The largest change of one weight, as a share of the cloud's largest weight.
  double weight_share = 0.01;
};

/// One tick's cloud of one label: the stream's float32 triples.
struct TickCloud {
  std::string label;
  int count = 0;
  std::string float_blob;
};
/// A cloud to store: the quantised blob.
struct KeptCloud {
  std::string label;
  int count = 0;
  std::string blob;
};

/// Picks, tick after tick of one mission, the clouds to store (see above). Fed every tick in
/// t order; a thinner that starts mid-mission (a resume) stores every cloud of its first tick.
class CloudThinner {
 public:
  explicit CloudThinner(CloudTolerance tol = {}) : tol_(tol) {}
  /// The clouds of tick `t` to store, in the order given. A cloud of a label not in `clouds`
  /// is forgotten: when it comes back it is stored again.
  std::vector<KeptCloud> keep(int t, const std::vector<TickCloud>& clouds);

 private:
  struct Last {
    int seen_t = 0;                 ///< the last tick the label had a cloud
    std::vector<CloudPoint> drawn;  ///< what a replay draws: the stored cloud decoded
  };
  bool moved(const Last& last, const std::vector<CloudPoint>& now) const;

  CloudTolerance tol_;
  std::unordered_map<std::string, Last> last_;
};

}  // namespace unisat::db
