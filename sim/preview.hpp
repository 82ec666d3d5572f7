// The road preview sensor (docs/INTERFACES.md, "Road preview"): a model of a camera (or a map of
// earlier drives) that measures the road heights ahead of the front wheels and publishes them as
// ROAD_PREVIEW frames (lcmtypes/road_preview_t.lcm).
//
// Frame f is due at the first sample k with t_k >= f / rate_hz. It carries the heights measured
// at t_m = t_k - latency_s: point j of track i is the road at distance start_m + j spacing_m
// ahead of the front road input at t_m (Road::sample with offset -d), plus Gaussian noise of
// noise_m rms (independent per point and frame). Inside a dropout window [t0, t0 + duration) the
// frame says valid = 0 (heights 0); a frame is lost (not published at all) with probability
// loss. Before t_m >= 0 (the sensor's first measurement) frames are invalid.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rng.hpp"
#include "road.hpp"

extern "C" {
#include "damperctl_msgs_road_preview_t.h"
}

namespace damperctl::sim {

constexpr int kMaxPreviewTracks = 2;   // road_preview_t.height[2][64]
constexpr int kMaxPreviewPoints = 64;

struct PreviewDropout {
  double t0_s = 0.0;        // [s] start
  double duration_s = 0.0;  // [s]
};

struct PreviewConfig {
  double lookahead_m = 0.0;  // [m] distance of the farthest point (0: no preview sensor)
  double start_m = 0.0;      // [m] distance of the nearest point
  double spacing_m = 0.05;   // [m] between points
  double noise_m = 0.0;      // [m] height noise, one sigma
  double latency_s = 0.0;    // [s] measurement to publication
  double rate_hz = 100.0;    // [Hz] frame rate (<= the control rate)
  double loss = 0.0;         // [-] probability a frame is lost
  std::vector<PreviewDropout> dropouts;
  bool enabled() const { return lookahead_m > 0.0; }
  int points() const;  // points per track: floor((lookahead - start) / spacing) + 1
  // Throws std::invalid_argument naming the option on a bad value (rate: the control rate).
  void check(double control_rate_hz, double speed_mps) const;
};

class PreviewSensor {
 public:
  // `tracks`: 1, or 2 (left: lateral +1 m, right: -1 m, as the two-track roads split them).
  PreviewSensor(const PreviewConfig& cfg, double speed_mps, int tracks, std::uint64_t seed);
  // The frame of sample k at time t_k (utime [us]) if one is due and not lost: fills m (every
  // field but auth_tag, which is 0) and returns true.
  bool frame(std::int64_t k, double t_k, std::int64_t utime, const Road& road, damperctl_msgs_road_preview_t& m);
  std::int64_t frames() const { return next_frame_; }
  bool in_dropout(double t) const;

 private:
  PreviewConfig cfg_;
  double speed_;
  int tracks_, points_;
  Xoshiro256 rng_;
  std::int64_t next_frame_ = 0;
};

}  // namespace damperctl::sim
