#include "db/cloud_blob.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace unisat::db {
namespace {

static_assert(std::endian::native == std::endian::little, "cloud blobs are little-endian");

constexpr double kLevels = 65535.0;

float get_f32(const std::string& b, std::size_t at) {
  float f;
  std::memcpy(&f, b.data() + at, 4);
  return f;
}

void put_f32(std::string& b, float f) {
  char c[4];
  std::memcpy(c, &f, 4);
  b.append(c, 4);
}

void put_u16(std::string& b, std::uint16_t v) {
  b.push_back(static_cast<char>(v & 0xff));
  b.push_back(static_cast<char>(v >> 8));
}

std::uint16_t get_u16(const std::string& b, std::size_t at) {
  return static_cast<std::uint16_t>(static_cast<unsigned char>(b[at]) | (static_cast<unsigned char>(b[at + 1]) << 8));
}

/// v's level in [lo, hi] (0 when the range is empty or v is not finite).
std::uint16_t level(double v, double lo, double hi) {
  if (!(hi > lo) || !std::isfinite(v)) return 0;
  const double q = std::round((v - lo) / (hi - lo) * kLevels);
  return static_cast<std::uint16_t>(std::clamp(q, 0.0, kLevels));
}

double value(std::uint16_t q, double lo, double hi) { return hi > lo ? lo + q * (hi - lo) / kLevels : lo; }

}  // namespace

std::string quantise_cloud(const std::string& float_blob, int count) {
  if (count < 0 || float_blob.size() != kFloatPointBytes * static_cast<std::size_t>(count)) return "";
  const auto n = static_cast<std::size_t>(count);
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0, w1 = 0;
  bool first = true;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = get_f32(float_blob, 12 * i), y = get_f32(float_blob, 12 * i + 4), w = get_f32(float_blob, 12 * i + 8);
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    if (first) {
      x0 = x1 = x;
      y0 = y1 = y;
      first = false;
    }
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    if (std::isfinite(w)) w1 = std::max(w1, w);
  }
  std::string out;
  out.reserve(stored_cloud_bytes(count));
  for (float f : {x0, y0, x1, y1, w1}) put_f32(out, f);
  // Planar: every x, then every y, then every weight (a resampled cloud's equal weights are
  // one run, which the store's deflate takes to almost nothing).
  for (std::size_t i = 0; i < n; ++i) put_u16(out, level(get_f32(float_blob, 12 * i), x0, x1));
  for (std::size_t i = 0; i < n; ++i) put_u16(out, level(get_f32(float_blob, 12 * i + 4), y0, y1));
  for (std::size_t i = 0; i < n; ++i) put_u16(out, level(get_f32(float_blob, 12 * i + 8), 0.0, w1));
  return out;
}

std::vector<CloudPoint> decode_cloud(const std::string& b, int count) {
  if (count < 0 || b.size() != stored_cloud_bytes(count)) return {};
  const double x0 = get_f32(b, 0), y0 = get_f32(b, 4), x1 = get_f32(b, 8), y1 = get_f32(b, 12), w1 = get_f32(b, 16);
  std::vector<CloudPoint> out(static_cast<std::size_t>(count));
  const std::size_t n = out.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = kCloudHeaderBytes + 2 * i;
    out[i] = CloudPoint{static_cast<float>(value(get_u16(b, at), x0, x1)),
                        static_cast<float>(value(get_u16(b, at + 2 * n), y0, y1)),
                        static_cast<float>(value(get_u16(b, at + 4 * n), 0.0, w1))};
  }
  return out;
}

std::string float_cloud(const std::string& stored_blob, int count) {
  if (count < 0 || stored_blob.size() != stored_cloud_bytes(count)) return "";
  std::string out;
  out.reserve(kFloatPointBytes * static_cast<std::size_t>(count));
  for (const CloudPoint& p : decode_cloud(stored_blob, count)) {
    put_f32(out, p.x);
    put_f32(out, p.y);
    put_f32(out, p.w);
  }
  return out;
}

double position_error(const std::string& b) {
  if (b.size() < kCloudHeaderBytes) return 0.0;
  const double dx = static_cast<double>(get_f32(b, 8)) - get_f32(b, 0);
  const double dy = static_cast<double>(get_f32(b, 12)) - get_f32(b, 4);
  return std::max(dx, dy) / (2 * kLevels);
}

bool CloudThinner::moved(const Last& last, const std::vector<CloudPoint>& now) const {
  if (now.size() != last.drawn.size()) return true;
  if (now.empty()) return false;
  double sum2 = 0.0, top_w = 0.0;
  for (const auto& p : now) top_w = std::max(top_w, static_cast<double>(p.w));
  for (std::size_t i = 0; i < now.size(); ++i) {
    const double dx = static_cast<double>(now[i].x) - last.drawn[i].x;
    const double dy = static_cast<double>(now[i].y) - last.drawn[i].y;
    const double d2 = dx * dx + dy * dy;
    if (!(d2 <= tol_.max_m * tol_.max_m)) return true;  // NaN counts as moved
    if (!(std::fabs(static_cast<double>(now[i].w) - last.drawn[i].w) <= tol_.weight_share * top_w)) return true;
    sum2 += d2;
  }
  return !(sum2 <= tol_.rms_m * tol_.rms_m * static_cast<double>(now.size()));
}

std::vector<KeptCloud> CloudThinner::keep(int t, const std::vector<TickCloud>& clouds) {
  std::vector<KeptCloud> out;
  std::unordered_map<std::string, Last> next;
  for (const auto& c : clouds) {
    if (c.count < 0 || c.float_blob.size() != kFloatPointBytes * static_cast<std::size_t>(c.count)) continue;
    std::vector<CloudPoint> now(static_cast<std::size_t>(c.count));
    for (std::size_t i = 0; i < now.size(); ++i)
      now[i] = CloudPoint{get_f32(c.float_blob, 12 * i), get_f32(c.float_blob, 12 * i + 4), get_f32(c.float_blob, 12 * i + 8)};
    auto it = last_.find(c.label);
    const bool fresh = it == last_.end() || it->second.seen_t != t - 1 || moved(it->second, now);
    Last l;
    l.seen_t = t;
    if (fresh) {
      KeptCloud k{c.label, c.count, quantise_cloud(c.float_blob, c.count)};
      l.drawn = decode_cloud(k.blob, k.count);
      out.push_back(std::move(k));
    } else {
      l.drawn = std::move(it->second.drawn);
    }
    next.emplace(c.label, std::move(l));
  }
  last_ = std::move(next);
  return out;
}

}  // namespace unisat::db
