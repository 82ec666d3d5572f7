// The road preview sensor (sim/preview.hpp): a noise-free frame of a known sine road is that
// sine ahead of the wheel; the wheel meets a previewed height d / V later; latency delays the
// measurement; noise has its stated rms; dropout windows, frame rate and frame loss.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "preview.hpp"

using namespace damperctl::sim;

namespace {
constexpr double kPi = 3.14159265358979323846;

PreviewConfig config(double lookahead, double spacing) {
  PreviewConfig c;
  c.lookahead_m = lookahead;
  c.spacing_m = spacing;
  c.rate_hz = 1000.0;
  return c;
}
}  // namespace

TEST(PreviewSensor, NoiseFreeFrameIsTheSineAhead) {
  const double v = 20.0, a = 0.01, f = 2.0;  // [m/s], [m], [Hz]: wavelength 10 m
  SineRoad road(v, a, f);
  PreviewConfig c = config(2.0, 0.05);
  ASSERT_EQ(c.points(), 41);
  PreviewSensor s(c, v, 1, 7);
  damperctl_msgs_road_preview_t m{};
  for (std::int64_t k = 0; k < 3000; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    ASSERT_TRUE(s.frame(k, t, k * 1000, road, m));
    ASSERT_EQ(m.valid, 1);
    ASSERT_EQ(m.n_points, 41);
    ASSERT_EQ(m.n_tracks, 1);
    ASSERT_FLOAT_EQ(m.speed_mps, static_cast<float>(v));
    for (int j = 0; j < m.n_points; ++j) {
      const double d = j * 0.05;
      // a point d ahead is where the front wheel is d / V later: r = a sin(2 pi f (t + d / V))
      // (the road starts when the wheel reaches it: flat before s = 0, none here at t >= 0)
      ASSERT_NEAR(m.height[0][j], a * std::sin(2 * kPi * f * (t + d / v)), 2e-8) << "k " << k << " j " << j;
    }
    for (int j = m.n_points; j < kMaxPreviewPoints; ++j) ASSERT_EQ(m.height[0][j], 0.0f);
    for (int j = 0; j < kMaxPreviewPoints; ++j) ASSERT_EQ(m.height[1][j], 0.0f);
  }
}

TEST(PreviewSensor, TheWheelMeetsThePreviewedHeightDOverVLater) {
  // ISO road: the height previewed d ahead at t is the front wheel's road at t + d / V
  const double v = 20.0, d = 1.6;
  IsoRoad road(v, 'C', 0.01, 10.0, 8608, 400.0, 20.0);
  PreviewConfig c = config(2.0, 0.4);
  PreviewSensor s(c, v, 1, 3);
  damperctl_msgs_road_preview_t m{};
  for (std::int64_t k = 0; k < 5000; k += 7) {
    const double t = 1e-3 * static_cast<double>(k);
    PreviewSensor s1(c, v, 1, 3);
    ASSERT_TRUE(s1.frame(0, t, 0, road, m));
    double r, rd;
    road.sample(t + d / v, 0.0, 0.0, r, rd);
    ASSERT_NEAR(m.height[0][4], r, 1e-7) << "t " << t;
  }
}

TEST(PreviewSensor, LatencyDelaysTheMeasurement) {
  const double v = 20.0, a = 0.01, f = 2.0, L = 0.03;
  SineRoad road(v, a, f);
  PreviewConfig c = config(1.0, 0.1);
  c.latency_s = L;
  PreviewSensor s(c, v, 1, 7);
  damperctl_msgs_road_preview_t m{};
  for (std::int64_t k = 0; k < 200; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    ASSERT_TRUE(s.frame(k, t, k * 1000, road, m));
    ASSERT_EQ(m.measured_utime, k * 1000 - 30000);
    if (t < L - 1e-12) {  // nothing measured yet
      ASSERT_EQ(m.valid, 0) << "k " << k;
      continue;
    }
    ASSERT_EQ(m.valid, 1) << "k " << k;
    for (int j = 0; j < m.n_points; ++j)
      ASSERT_NEAR(m.height[0][j], a * std::sin(2 * kPi * f * (t - L + 0.1 * j / v)), 2e-8);
  }
}

TEST(PreviewSensor, NoiseHasItsRms) {
  const double v = 20.0, sigma = 0.003;
  FlatRoad road;
  PreviewConfig c = config(2.0, 0.05);
  c.noise_m = sigma;
  PreviewSensor s(c, v, 1, 11);
  damperctl_msgs_road_preview_t m{};
  double sum = 0.0, sum2 = 0.0, lag1 = 0.0;
  long n = 0;
  double prev = 0.0;
  for (std::int64_t k = 0; k < 2000; ++k) {
    ASSERT_TRUE(s.frame(k, 1e-3 * static_cast<double>(k), k * 1000, road, m));
    ASSERT_FLOAT_EQ(m.noise_rms_m, static_cast<float>(sigma));
    for (int j = 0; j < m.n_points; ++j) {
      const double e = m.height[0][j];
      sum += e, sum2 += e * e, lag1 += e * prev, prev = e, ++n;
    }
  }
  const double mean = sum / n, rms = std::sqrt(sum2 / n);
  // 82 000 draws: the rms within 2 % (its standard error 0.25 %), the mean within 5 standard errors
  EXPECT_NEAR(rms, sigma, 0.02 * sigma);
  EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(lag1 / n, 0.0, 0.02 * sigma * sigma);  // independent from point to point
}

TEST(PreviewSensor, DropoutWindowRateAndLoss) {
  const double v = 20.0;
  SineRoad road(v, 0.01, 1.0);
  PreviewConfig c = config(2.0, 0.05);
  c.rate_hz = 100.0;
  c.dropouts.push_back({1.0, 0.5});
  PreviewSensor s(c, v, 1, 5);
  damperctl_msgs_road_preview_t m{};
  int frames = 0;
  for (std::int64_t k = 0; k < 3000; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    if (!s.frame(k, t, k * 1000, road, m)) {
      ASSERT_NE(k % 10, 0) << "no frame at k " << k;
      continue;
    }
    ASSERT_EQ(k % 10, 0) << "a frame at k " << k << " (100 Hz of a 1 kHz loop: every 10th sample)";
    ASSERT_EQ(m.seq, frames);
    ++frames;
    const bool out = t >= 1.0 - 1e-9 && t < 1.5 - 1e-9;
    ASSERT_EQ(m.valid, out ? 0 : 1) << "t " << t;
    if (out) {
      ASSERT_EQ(m.height[0][5], 0.0f);
    }
  }
  EXPECT_EQ(frames, 300);

  PreviewConfig lossy = config(2.0, 0.5);
  lossy.loss = 0.2;
  PreviewSensor l(lossy, v, 1, 9);
  int published = 0;
  const int n = 20000;
  for (std::int64_t k = 0; k < n; ++k) published += l.frame(k, 1e-3 * static_cast<double>(k), 0, road, m) ? 1 : 0;
  const double lost = 1.0 - static_cast<double>(published) / n;
  EXPECT_NEAR(lost, 0.2, 4 * std::sqrt(0.2 * 0.8 / n));  // binomial: 4 standard errors
  EXPECT_EQ(l.frames(), n);  // every frame is drawn, the lost ones leave gaps in seq
}

TEST(PreviewSensor, TwoTracksAreTheLeftAndRightRoads) {
  const double v = 20.0;
  IsoRoad road(v, 'C', 0.01, 10.0, 8608, 400.0, 20.0, 1.8);
  PreviewSensor s(config(1.0, 0.25), v, 2, 3);
  damperctl_msgs_road_preview_t m{};
  ASSERT_TRUE(s.frame(0, 3.0, 3000000, road, m));
  ASSERT_EQ(m.n_tracks, 2);
  double diff = 0.0;
  for (int j = 0; j < m.n_points; ++j) {
    double rl, rr, rd;
    road.sample(3.0, -0.25 * j, 1.0, rl, rd);
    road.sample(3.0, -0.25 * j, -1.0, rr, rd);
    ASSERT_NEAR(m.height[0][j], rl, 1e-7);
    ASSERT_NEAR(m.height[1][j], rr, 1e-7);
    diff += std::fabs(rl - rr);
  }
  EXPECT_GT(diff, 1e-4);  // two different tracks
}

TEST(PreviewConfig, BadValuesNameTheOption) {
  PreviewConfig c = config(10.0, 0.05);  // 201 points
  try {
    c.check(1000.0, 20.0);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--preview-spacing-m"), std::string::npos) << e.what();
  }
  c = config(2.0, 0.05);
  c.rate_hz = 2000.0;
  EXPECT_THROW(c.check(1000.0, 20.0), std::invalid_argument);
  c = config(2.0, 0.05);
  EXPECT_THROW(c.check(1000.0, 0.0), std::invalid_argument);  // standing still
  EXPECT_NO_THROW(c.check(1000.0, 20.0));
}
