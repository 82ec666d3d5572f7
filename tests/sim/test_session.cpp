// SimSession: the per-step sequence both executables use (sensor noise, command holding,
// message filling) and the shared command line.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plant_file.hpp"
#include "sim_app.hpp"

using namespace damperctl::sim;

namespace {

SimOptions options(std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"prog", "--plant", std::string(SIM_TEST_FIXTURES) + "/two_dof_oscillator.json",
                                   "--road", "sine", "--speed-kmh", "0", "--duration", "2"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  SimOptions o;
  parse_sim_options(static_cast<int>(argv.size()), argv.data(), o);
  return o;
}

std::vector<float> sensor_series(SimSession& s, std::size_t which, int steps) {
  std::vector<float> out;
  PlantSample sample;
  float y[kMaxSensors];
  for (int k = 0; k < steps; ++k) {
    s.observe(k, sample, y);
    out.push_back(y[which]);
    s.advance(k);
  }
  return out;
}

}  // namespace

TEST(Session, SensorNoiseIsSeededAndHasTheGivenSigma) {
  const SimOptions quiet = options();
  SimSession clean(quiet);
  SimSession noisy_a(options({"--sensor-noise", "0.5", "0.001", "--seed", "3"}));
  SimSession noisy_b(options({"--sensor-noise", "0.5,0.001", "--seed", "3"}));
  SimSession noisy_c(options({"--sensor-noise", "0.5", "0.001", "--seed", "4"}));
  const int n = 2000;
  const auto y0 = sensor_series(clean, 0, n);
  const auto ya = sensor_series(noisy_a, 0, n), yb = sensor_series(noisy_b, 0, n), yc = sensor_series(noisy_c, 0, n);
  EXPECT_EQ(ya, yb);
  EXPECT_NE(ya, yc);
  double sum = 0.0, sum_sq = 0.0;
  for (int k = 0; k < n; ++k) {
    const double e = static_cast<double>(ya[k]) - static_cast<double>(y0[k]);
    sum += e;
    sum_sq += e * e;
  }
  const double mean = sum / n, sigma = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(sigma, 0.5, 0.5 * 5.0 / std::sqrt(2.0 * n));  // ~5 standard errors
  EXPECT_NEAR(mean, 0.0, 5.0 * 0.5 / std::sqrt(n));
  EXPECT_THROW(SimSession(options({"--sensor-noise", "0.1", "0.2", "0.3"})), UsageError);
}

TEST(Session, HoldsCommandsAndRejectsNonFiniteOnes) {
  SimSession s(options());
  damperctl_msgs_actuator_command_t cmd{};
  cmd.n_u = 1;
  cmd.force[0] = 300.0f;
  ASSERT_TRUE(s.hold(cmd));
  PlantSample sample;
  float y[kMaxSensors];
  s.observe(0, sample, y);
  EXPECT_DOUBLE_EQ(sample.force[0], 300.0);
  cmd.force[0] = NAN;
  EXPECT_FALSE(s.hold(cmd));
  s.observe(0, sample, y);
  EXPECT_DOUBLE_EQ(sample.force[0], 300.0);  // the last good force stays
  cmd.n_u = 0;                               // no entries: zero force
  ASSERT_TRUE(s.hold(cmd));
  s.observe(0, sample, y);
  EXPECT_DOUBLE_EQ(sample.force[0], 0.0);
}

TEST(Session, FillsTruthAndSensorMessages) {
  SimSession s(options());
  damperctl_msgs_actuator_command_t cmd{};
  cmd.n_u = 1;
  cmd.force[0] = 100.0f;
  PlantSample sample;
  float y[kMaxSensors];
  damperctl_msgs_plant_truth_t truth{};
  damperctl_msgs_sensor_sample_t sensors{};
  for (int k = 0; k < 5; ++k) {
    s.observe(k, sample, y);
    s.hold(cmd);
    s.advance(k);
  }
  s.observe(5, sample, y);
  s.fill_truth(5, sample, truth);
  s.fill_sensors(5, s.utime_of(5), y, sensors);
  EXPECT_EQ(truth.seq, 5);
  EXPECT_EQ(truth.utime, 5000);  // [us] at 1 kHz
  EXPECT_EQ(truth.n_x, 4);
  EXPECT_EQ(truth.n_z, 4);
  EXPECT_EQ(truth.n_r, 1);
  EXPECT_EQ(truth.n_u, 1);
  EXPECT_DOUBLE_EQ(truth.force_applied[0], 100.0);
  EXPECT_DOUBLE_EQ(truth.x[0], sample.x[0]);
  EXPECT_DOUBLE_EQ(truth.z[2], sample.z[2]);  // tyre load deviation, "static" left out
  EXPECT_EQ(truth.x[4], 0.0);                 // beyond n_x
  EXPECT_EQ(sensors.seq, 5);
  EXPECT_EQ(sensors.n_y, 2);
  EXPECT_EQ(sensors.y[0], y[0]);
  EXPECT_EQ(sensors.y[2], 0.0f);
  // Mean power over the last period: f times the stroke change, in W.
  EXPECT_TRUE(std::isfinite(truth.power[0]));
}

TEST(Options, ErrorsNameTheOptionAndValue) {
  auto error_of = [](std::vector<std::string> extra) -> std::string {
    try {
      options(extra);
    } catch (const UsageError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of({"--rate", "fast"}).find("--rate"), std::string::npos);
  EXPECT_NE(error_of({"--rate", "fast"}).find("fast"), std::string::npos);
  EXPECT_NE(error_of({"--iso-class", "Z"}).find("Z"), std::string::npos);
  EXPECT_NE(error_of({"--mode", "turbo"}).find("turbo"), std::string::npos);
  EXPECT_NE(error_of({"--bogus"}).find("--bogus"), std::string::npos);
  EXPECT_NE(error_of({"--substeps", "0"}).find("--substeps"), std::string::npos);
  EXPECT_NE(error_of({"--progress=1"}).find("takes no value"), std::string::npos);
  EXPECT_EQ(error_of({"--rate=500", "--substeps", "4"}), "");
  const SimOptions o = options({"--speed-kmh", "72", "--iso-class", "E", "--mode", "realtime"});
  EXPECT_DOUBLE_EQ(o.road.speed_mps, 20.0);
  EXPECT_EQ(o.road.iso_class, 'E');
  EXPECT_EQ(o.mode, RunMode::realtime);
  EXPECT_EQ(o.lcm_url, "udpm://239.255.76.67:7667?ttl=0");
}
