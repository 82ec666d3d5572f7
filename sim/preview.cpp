#include "preview.hpp"

#include <cmath>
#include <stdexcept>

namespace damperctl::sim {

int PreviewConfig::points() const {
  if (!enabled()) return 0;
  return static_cast<int>(std::floor((lookahead_m - start_m) / spacing_m * (1.0 + 1e-12) + 1e-9)) + 1;
}

void PreviewConfig::check(double control_rate_hz, double speed_mps) const {
  auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
  if (!enabled()) return;
  if (!(lookahead_m <= 100.0)) bad("option --preview-lookahead-m: must be 0..100 [m]");
  if (!(spacing_m > 0.0 && spacing_m <= lookahead_m)) bad("option --preview-spacing-m: must be > 0 and <= the look-ahead");
  if (!(start_m >= 0.0 && start_m < lookahead_m)) bad("option --preview-start-m: must be 0 <= start < the look-ahead");
  if (points() > kMaxPreviewPoints)
    bad("options --preview-lookahead-m / --preview-spacing-m: " + std::to_string(points()) +
        " points per track, at most " + std::to_string(kMaxPreviewPoints) + " (road_preview_t.height)");
  if (!(noise_m >= 0.0 && noise_m <= 1.0)) bad("option --preview-noise-m: must be 0..1 [m]");
  if (!(latency_s >= 0.0 && latency_s <= 1.0)) bad("option --preview-latency-s: must be 0..1 [s]");
  if (!(rate_hz > 0.0 && rate_hz <= control_rate_hz)) bad("option --preview-rate-hz: must be > 0 and <= --rate");
  if (!(loss >= 0.0 && loss < 1.0)) bad("option --preview-loss: must be 0 <= p < 1");
  for (const auto& d : dropouts)
    if (!(d.t0_s >= 0.0 && d.duration_s > 0.0)) bad("option --preview-dropout: expected T0:DURATION, T0 >= 0, DURATION > 0 [s]");
  if (!(speed_mps > 0.0)) bad("option --preview-lookahead-m: a preview needs a moving car (--speed-kmh > 0)");
}

PreviewSensor::PreviewSensor(const PreviewConfig& cfg, double speed_mps, int tracks, std::uint64_t seed)
    : cfg_(cfg), speed_(speed_mps), tracks_(tracks < 1 ? 1 : tracks > kMaxPreviewTracks ? kMaxPreviewTracks : tracks),
      points_(cfg.points()), rng_(seed, 0x5052455649455755ULL /* "PREVIEWU": its own stream */) {}

bool PreviewSensor::in_dropout(double t) const {
  for (const auto& d : cfg_.dropouts)
    if (t >= d.t0_s && t < d.t0_s + d.duration_s) return true;
  return false;
}

bool PreviewSensor::frame(std::int64_t /*k*/, double t_k, std::int64_t utime, const Road& road,
                          damperctl_msgs_road_preview_t& m) {
  // due: frame f at the first sample with t_k >= f / rate (slack as the scenario events' times)
  if (t_k < static_cast<double>(next_frame_) / cfg_.rate_hz * (1.0 - 1e-12) - 1e-9) return false;
  const std::int64_t f = next_frame_++;
  // the loss draw and the noise draws happen for every frame, so a run's noise does not depend on
  // which frames were lost or dropped out
  const bool lost = cfg_.loss > 0.0 && rng_.uniform01() < cfg_.loss;
  const double t_m = t_k - cfg_.latency_s;
  const bool valid = t_m >= 0.0 && !in_dropout(t_k);
  m.utime = utime;
  m.seq = f;
  m.measured_utime = utime - std::llround(cfg_.latency_s * 1e6);
  m.valid = valid ? 1 : 0;
  m.speed_mps = static_cast<float>(speed_);
  m.start_m = static_cast<float>(cfg_.start_m);
  m.spacing_m = static_cast<float>(cfg_.spacing_m);
  m.noise_rms_m = static_cast<float>(cfg_.noise_m);
  m.n_tracks = static_cast<int8_t>(tracks_);
  m.n_points = static_cast<int8_t>(points_);
  m.auth_tag = 0;
  for (int i = 0; i < kMaxPreviewTracks; ++i) {
    const double lateral = tracks_ == 1 ? 0.0 : (i == 0 ? 1.0 : -1.0);
    for (int j = 0; j < kMaxPreviewPoints; ++j) {
      double h = 0.0;
      if (i < tracks_ && j < points_) {
        const double noise = cfg_.noise_m > 0.0 ? cfg_.noise_m * rng_.gaussian() : 0.0;
        if (valid) {
          double r, rd;
          road.sample(t_m, -(cfg_.start_m + j * cfg_.spacing_m), lateral, r, rd);
          h = r + noise;
        }
      }
      m.height[i][j] = static_cast<float>(h);
    }
  }
  return !lost;
}

}  // namespace damperctl::sim
