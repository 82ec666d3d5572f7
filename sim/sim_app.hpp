// What damperctl-sim and damperctl-sil-inproc share: command line, plant/road/noise set-up,
// the per-step observe/hold/advance sequence, message filling, summary, --dump-road.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ground_motion.hpp"
#include "plant_model.hpp"
#include "plant_sim.hpp"
#include "preview.hpp"
#include "rng.hpp"
#include "road.hpp"

extern "C" {
#include "damperctl_msgs_actuator_command_t.h"
#include "damperctl_msgs_plant_truth_t.h"
#include "damperctl_msgs_sensor_sample_t.h"
}

namespace damperctl::sim {

enum ExitCode : int {
  kExitOk = 0,
  kExitRuntime = 1,          // unexpected failure (I/O, ...)
  kExitUsage = 2,            // bad option or plant file
  kExitLcm = 3,              // LCM not usable, or firmware not ready
  kExitFirmwareStopped = 4,  // lockstep: firmware dead (no command within --command-timeout-ms)
  kExitInterrupted = 130,    // SIGINT / SIGTERM
};

// Bad command line or plant file: the message names the option or key and the value.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class RunMode { lockstep, realtime };

// [m/s^2] the weight of a payload: the host models' GRAVITY (host/damperctl/models/assembly.py).
constexpr double kVehicleGravity = 9.81;

struct SimOptions {
  std::string plant_path;
  RoadConfig road;          // kind, speed, duration, road parameters, seed
  double speed_kmh = -1.0;  // [km/h] (earthquake: optional, 0)
  double duration_s = -1.0; // [s] (earthquake: optional, see SimSession::duration_s())
  bool road_given = false;
  double rate_hz = 1000.0;
  int substeps = 10;
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  RunMode mode = RunMode::lockstep;
  std::uint64_t seed = 1;
  std::string dump_road_path;
  std::vector<double> sensor_noise;  // [SI] one sigma for all sensors, or one per sensor
  // Scenario events and plant overrides (docs/INTERFACES.md, "Scenario events and overrides").
  double payload_kg = 0.0;            // [kg] payload step (0: none)
  double payload_t0_s = 0.0;          // [s] from the first sample at t >= t0
  std::string payload_dof = "body";   // heave dof it sits on
  double payload_x_m = 0.0;           // [m] forward of that dof's point (lever on "<dof>.pitch")
  double accel_bias = 0.0;            // [m/s^2] bias step on every sensor in m/s^2
  double accel_bias_t0_s = 0.0;       // [s]
  std::vector<double> sensor_bias;    // [SI] constant bias, one for all sensors or one per sensor
  double f_max = 0.0;                 // [N] > 0: every ideal_force actuator's limit
  double mr_force_scale = 1.0;        // [-] times every MR damper's force parameters
  std::string actuator_variant;       // "": the plant file's devices; else each actuator's variant
  PreviewConfig preview;              // the road preview sensor (ROAD_PREVIEW; lookahead 0: none)
  int wait_ready_ms = 10000;
  int command_timeout_ms = 1000;  // lockstep: no command (after re-sends) this long -> firmware dead
  bool progress = false;
  std::string summary_json_path;
  bool help = false;
};

// Reads one option's value(s); lets a program add options of its own.
class ArgCursor {
 public:
  ArgCursor(int argc, char** argv) : args_(argv + 1, argv + argc) {}
  bool done() const { return i_ >= args_.size(); }
  std::string next() { return args_[i_++]; }
  // The value of option `name` (from "--name value" or "--name=value").
  std::string value(const std::string& name);
  bool value_follows() const { return i_ < args_.size() && args_[i_].rfind("--", 0) != 0; }
  void set_inline_value(std::string v) { inline_value_ = std::move(v); has_inline_ = true; }
  bool has_inline_value() const { return has_inline_; }
  void clear_inline_value() { has_inline_ = false; }

 private:
  std::vector<std::string> args_;
  std::size_t i_ = 0;
  std::string inline_value_;
  bool has_inline_ = false;
};

double parse_number(const std::string& option, const std::string& text);
long long parse_integer(const std::string& option, const std::string& text);

// Returns true if the option was consumed.
using ExtraOptionHandler = std::function<bool(const std::string& option, ArgCursor& args)>;
void parse_sim_options(int argc, char** argv, SimOptions& out, const ExtraOptionHandler& extra = {});
std::string sim_options_help();

// Plant + road + devices + sensor noise for one run.
class SimSession {
 public:
  explicit SimSession(const SimOptions& opt);  // throws UsageError / PlantFileError
  // With the plant given (an inline plant of a batch job); opt.plant_path only names it.
  // `road`, when given, must be make_road(opt.road) (a batch reuses roads: road_key()).
  SimSession(const SimOptions& opt, PlantModel plant, std::shared_ptr<const Road> road = nullptr);

  const PlantModel& plant() const { return plant_; }
  const Road& road() const { return *road_; }
  PlantSimulator& simulator() { return *sim_; }
  std::int64_t steps() const { return steps_; }
  double duration_s() const { return duration_s_; }  // [s] given, or the earthquake default
  // The earthquake road (nullptr for the others).
  const EarthquakeRoad* earthquake() const { return earthquake_; }
  double period_s() const { return period_s_; }
  int substeps() const { return substeps_; }
  double time_of(std::int64_t k) const { return static_cast<double>(k) / rate_hz_; }
  std::int64_t utime_of(std::int64_t k) const;  // [us] simulated time

  // State at t_k (truth) and its noisy sensors.
  void observe(std::int64_t k, PlantSample& truth, float* y);
  // Hold a decoded command from now on; returns false (and holds nothing new) if it is unusable.
  bool hold(const damperctl_msgs_actuator_command_t& cmd);
  void advance(std::int64_t k) { sim_->advance(time_of(k), period_s_, substeps_); }
  // The first sample index that sees the payload / the accelerometer bias step (-1: none).
  std::int64_t payload_step_k() const { return payload_k_; }
  std::int64_t accel_bias_step_k() const { return accel_k_; }

  // The road preview sensor's frame of sample k (published time utime [us]), if one is due and
  // not lost; false without a preview sensor (sim/preview.hpp).
  bool preview_frame(std::int64_t k, std::int64_t utime, damperctl_msgs_road_preview_t& m);
  bool has_preview() const { return preview_ != nullptr; }

  void fill_truth(std::int64_t k, const PlantSample& s, damperctl_msgs_plant_truth_t& m) const;
  void fill_sensors(std::int64_t k, std::int64_t utime, const float* y,
                    damperctl_msgs_sensor_sample_t& m) const;

 private:
  PlantModel plant_;
  std::shared_ptr<const Road> road_;
  const EarthquakeRoad* earthquake_ = nullptr;
  double duration_s_ = 0.0;
  std::unique_ptr<PlantSimulator> sim_;
  Xoshiro256 noise_rng_;
  std::vector<double> noise_sigma_;
  bool any_noise_ = false;
  std::int64_t steps_ = 0;
  double rate_hz_ = 0.0, period_s_ = 0.0;
  int substeps_ = 1;
  // payload step: the plant with the payload's mass and its weight as a generalized force
  std::int64_t payload_k_ = -1;
  bool payload_applied_ = false;
  PlantModel payload_plant_;
  std::vector<double> payload_force_;
  // sensor bias: constant, and the step on the m/s^2 sensors from sample accel_k_ on
  std::int64_t accel_k_ = -1;
  std::vector<double> bias_const_, bias_step_;
  bool any_bias_ = false;
  std::unique_ptr<PreviewSensor> preview_;

  void setup(const SimOptions& opt, std::shared_ptr<const Road> road);
};

// True when the state is not finite or some |x_i| exceeds `limit` (a diverging loop).
bool plant_diverged(const PlantSample& s, double limit);

// Every field make_road() reads, as text: equal keys give equal roads.
std::string road_key(const RoadConfig& c);
// make_road() as a UsageError on bad parameters (the message names the road).
std::shared_ptr<const Road> make_road_checked(const RoadConfig& c);

// Writes the road under every input (t,x_m,r0,rd0,...; earthquake: and ag), one row per
// sub-step over [0, duration).
void dump_road(const SimOptions& opt, const SimSession& session);

struct RunSummary {
  std::int64_t steps = 0;
  std::int64_t commands_missing = 0;
  std::int64_t commands_invalid = 0;  // undecodable, or non-finite force
  std::int64_t samples_resent = 0;    // lockstep: re-sends (a sample published again: command late or lost)
  // lockstep over LCM: the round trip (sim/rto.hpp) at the end of the run; rtt_samples 0: none
  std::int64_t rtt_samples = 0;       // measurements (samples answered without a re-send)
  double srtt_s = 0.0, rttvar_s = 0.0, rtt_min_s = 0.0, rtt_max_s = 0.0, rto_s = 0.0;
  double loss_estimate = 0.0;         // fraction of sends unanswered within their timeout
  std::int64_t spurious_resends = 0;  // re-sends whose sample's earlier send was answered too
  double rto_factor = 1.0;            // the RTO's factor from spurious re-sends
  double rtt_p50_s = 0.0, rtt_p99_s = 0.0, rtt_p999_s = 0.0;  // of the measured round trips
  double resent_fraction() const { return steps > 0 ? static_cast<double>(samples_resent) / static_cast<double>(steps) : 0.0; }
  std::int64_t commands_conflicting = -1;  // lockstep over LCM: answers to a sample unlike the one taken (< 0: n/a)
  std::int64_t commands_unexpected = -1;   // lockstep over LCM: answers to samples not yet published
  // keyed run over LCM (--auth-key-file; < 0: unkeyed): dropped because the tag did not verify,
  // or authentic but repeated (more answers than copies sent; a status older than the last)
  std::int64_t commands_forged = -1, commands_replayed = -1;
  std::int64_t status_forged = -1, status_replayed = -1;
  double wall_s = 0.0;
  double sim_s = 0.0;
  double sim_step_us = -1.0;   // [us] plant compute per step (< 0: not measured)
  std::int64_t deadline_overruns = -1;  // real-time mode only
  std::string controller;      // in-process bench only
  // in-process SIL: the firmware's status at the end of the run (fw_app_status; fw_faults < 0: n/a)
  std::int64_t fw_faults = -1;  // supervisor trips (entries into FAILSAFE)
  int fw_state = -1;            // fw_state_t: 0 INIT, 1 RUN, 2 FAILSAFE, 3 PASSIVE
  int fw_fault_reason = 0;      // FW_FAULT_* bits of the latest fault, 0 if none
  double realtime_factor() const { return wall_s > 0.0 ? sim_s / wall_s : 0.0; }
};
void print_summary(const char* program, const RunSummary& s);
void write_summary_json(const std::string& path, const RunSummary& s);  // throws on I/O error

// Monotonic clock [s].
double monotonic_s();

}  // namespace damperctl::sim
