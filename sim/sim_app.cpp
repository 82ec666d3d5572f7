#include "sim_app.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>

#include "plant_file.hpp"

namespace damperctl::sim {

std::string ArgCursor::value(const std::string& name) {
  if (has_inline_) {
    has_inline_ = false;
    return inline_value_;
  }
  if (done()) throw UsageError("option " + name + " needs a value");
  return next();
}

double parse_number(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw UsageError("option " + option + ": '" + text + "' is not a finite number");
  return v;
}

long long parse_integer(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE)
    throw UsageError("option " + option + ": '" + text + "' is not an integer");
  return v;
}

std::string sim_options_help() {
  return
      "  --plant FILE              plant file (sim/plants/<plant>.json)\n"
      "  --road hump|sine|iso|flat|profile|earthquake  road profile (flat: r = 0; profile: a\n"
      "                            measured road file), or a ground acceleration record\n"
      "  --speed-kmh V             [km/h] driving speed (not for earthquake)\n"
      "  --duration S              [s] simulated time (earthquake: default the scaled record + 2 s)\n"
      "  --rate HZ                 [Hz] control/sample rate (default 1000)\n"
      "  --substeps N              RK4 sub-steps per period (default 10)\n"
      "  --seed N                  seed of the ISO road and the sensor noise (default 1)\n"
      "  --iso-class A..H          ISO 8608 class (default C)\n"
      "  --iso-n-min N --iso-n-max N  [cycles/m] synthesized band (default 0.01, 10)\n"
      "  --iso-fade-in M           [m] raised-cosine fade-in, so r_dot does not jump where the\n"
      "                            road starts (default 0: r starts at 0, its slope jumps)\n"
      "  --iso-track-m B           [m] two tracks B apart (left: inputs with lateral_m > 0, right:\n"
      "                            < 0), isotropic coherence x K1(x), x = 2 pi n B (default 0: one)\n"
      "  --profile FILE            profile road: CSV 'x_m,z_m' or 'x_m,z_left_m,z_right_m'\n"
      "  --profile-start S         [s] of driving before the profile starts (default 0)\n"
      "  --hump-height H           [m] (default 0.01)\n"
      "  --hump-length L           [m] (default 0.10)\n"
      "  --hump-start S            [s] of driving before the hump (default 2.0)\n"
      "  --sine-amplitude A        [m] (default 0.01)\n"
      "  --sine-frequency F        [Hz] (default 1.0)\n"
      "  --record FILE             earthquake: ground acceleration record (one or more values a\n"
      "                            line, '#' lines skipped)\n"
      "  --record-dt S             earthquake: [s] sample interval of the record\n"
      "  --time-scale K            earthquake: a_g(t) = record(t / K) (0.2: five times faster)\n"
      "  --record-units m/s2|g     earthquake: units of the record (default m/s2)\n"
      "  --sensor-noise SIGMA...   Gaussian noise, one sigma for all sensors or one per sensor\n"
      "                            (plant file units; values or a comma list; default 0)\n"
      "  --sensor-bias B...        constant bias added to the sensors, one for all or one per sensor\n"
      "                            (plant file units; values or a comma list; default 0)\n"
      "  --accel-bias B            [m/s^2] bias step on every sensor whose unit is m/s^2\n"
      "  --accel-bias-time S       [s] the step from the first sample at t >= S (default 0)\n"
      "  --payload-mass KG         [kg] payload step: mass added to the plant and its weight\n"
      "                            (KG x 9.81 N, downwards) applied there (default 0: none)\n"
      "  --payload-time S          [s] from the first sample at t >= S (default 0)\n"
      "  --payload-dof NAME        heave dof the payload sits on (default body)\n"
      "  --payload-x M             [m] forward of that dof's point, on the lever of the dof\n"
      "                            NAME.pitch (parallel-axis inertia added; default 0: at the CoM)\n"
      "  --actuator NAME           every actuator's device variant NAME of the plant file's\n"
      "                            \"variants\" (e.g. realistic: bandwidth, delay, rate limit);\n"
      "                            ideal: the ideal force actuator (default: the file's device)\n"
      "  --f-max N                 [N] force limit of every ideal_force or lagged_force actuator\n"
      "                            (default: the plant file's)\n"
      "  --mr-force-scale S        every MR damper's force parameters (c0a c0b k0 c1a c1b k1\n"
      "                            alpha_a alpha_b) times S (default 1)\n"
      "  --preview-lookahead-m D   [m] road preview sensor (ROAD_PREVIEW, docs/INTERFACES.md \"Road\n"
      "                            preview\"): heights up to D ahead of the front wheel (default 0: none)\n"
      "  --preview-start-m D0      [m] its nearest point (default 0)\n"
      "  --preview-spacing-m S     [m] between points (default 0.05; at most 64 points a track)\n"
      "  --preview-noise-m SIGMA   [m] height noise, one sigma per point and frame (default 0)\n"
      "  --preview-latency-s L     [s] measurement to publication (default 0)\n"
      "  --preview-rate-hz F       [Hz] frame rate, <= --rate (default 100)\n"
      "  --preview-loss P          probability a frame is lost (default 0)\n"
      "  --preview-dropout T0:DUR  [s] frames of [T0, T0 + DUR) say valid = 0 (repeatable)\n"
      "  --dump-road FILE          write t,x_m,r0,rd0,... per sub-step for the duration and exit\n"
      "  --summary-json FILE       write {steps, commands_missing, samples_resent, wall_s, sim_s,\n"
      "                            realtime_factor, resent_fraction (re-sends / steps), lockstep over\n"
      "                            LCM: round_trip {samples, srtt_ms, rttvar_ms, min_ms, max_ms,\n"
      "                            rto_ms, loss}}\n"
      "  --progress                progress on stderr once per 10 s simulated\n"
      "  --help                    this text\n";
}

namespace {

void add_noise_values(const std::string& option, const std::string& text, std::vector<double>& out,
                      bool signed_values = false) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const double v = parse_number(option, item);
    if (v < 0.0 && !signed_values) throw UsageError("option " + option + ": sigma '" + item + "' is negative");
    out.push_back(v);
  }
}

// One value for every sensor, one per sensor, or none (zeros).
std::vector<double> per_sensor(const std::vector<double>& given, std::size_t n_y, const char* option,
                               const std::string& plant_path) {
  if (given.size() == 1) return std::vector<double>(n_y, given[0]);
  if (given.empty()) return std::vector<double>(n_y, 0.0);
  if (given.size() == n_y) return given;
  throw UsageError(std::string("option ") + option + ": " + std::to_string(given.size()) + " values, expected 1 or " +
                   std::to_string(n_y) + " (one per sensor of '" + plant_path + "')");
}

}  // namespace

void parse_sim_options(int argc, char** argv, SimOptions& o, const ExtraOptionHandler& extra) {
  ArgCursor args(argc, argv);
  while (!args.done()) {
    std::string opt = args.next();
    if (opt.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + opt + "'");
    const auto eq = opt.find('=');
    if (eq != std::string::npos) {
      args.set_inline_value(opt.substr(eq + 1));
      opt = opt.substr(0, eq);
    }
    if (opt == "--help") o.help = true;
    else if (opt == "--plant") o.plant_path = args.value(opt);
    else if (opt == "--road") {
      const std::string v = args.value(opt);
      if (!parse_road_kind(v, o.road.kind))
        throw UsageError("option --road: unknown road '" + v + "' (hump, sine, iso, flat or earthquake)");
      o.road_given = true;
    } else if (opt == "--speed-kmh") {
      o.speed_kmh = parse_number(opt, args.value(opt));
      if (o.speed_kmh < 0.0) throw UsageError("option --speed-kmh: must be >= 0");
    } else if (opt == "--duration") {
      o.duration_s = parse_number(opt, args.value(opt));
      if (!(o.duration_s > 0.0)) throw UsageError("option --duration: must be > 0");
    } else if (opt == "--rate") {
      o.rate_hz = parse_number(opt, args.value(opt));
      if (!(o.rate_hz > 0.0) || o.rate_hz > 1e6) throw UsageError("option --rate: must be in (0, 1e6] Hz");
    } else if (opt == "--substeps") {
      const long long n = parse_integer(opt, args.value(opt));
      if (n < 1 || n > 100000) throw UsageError("option --substeps: must be 1..100000");
      o.substeps = static_cast<int>(n);
    } else if (opt == "--lcm-url") o.lcm_url = args.value(opt);
    else if (opt == "--mode") {
      const std::string v = args.value(opt);
      if (v == "lockstep") o.mode = RunMode::lockstep;
      else if (v == "realtime") o.mode = RunMode::realtime;
      else throw UsageError("option --mode: unknown mode '" + v + "' (lockstep or realtime)");
    } else if (opt == "--seed") {
      const long long s = parse_integer(opt, args.value(opt));
      if (s < 0) throw UsageError("option --seed: must be >= 0");
      o.seed = static_cast<std::uint64_t>(s);
    } else if (opt == "--iso-class") {
      const std::string v = args.value(opt);
      if (v.size() != 1 || v[0] < 'A' || v[0] > 'H')
        throw UsageError("option --iso-class: '" + v + "' is not an ISO 8608 class A..H");
      o.road.iso_class = v[0];
    } else if (opt == "--iso-n-min") o.road.iso_n_min = parse_number(opt, args.value(opt));
    else if (opt == "--iso-n-max") o.road.iso_n_max = parse_number(opt, args.value(opt));
    else if (opt == "--iso-track-m") {
      o.road.iso_track_m = parse_number(opt, args.value(opt));
      if (!(o.road.iso_track_m >= 0.0) || o.road.iso_track_m > 100.0)
        throw UsageError("option --iso-track-m: must be in [0, 100] m");
    } else if (opt == "--profile") o.road.profile_path = args.value(opt);
    else if (opt == "--profile-start") {
      o.road.profile_start_s = parse_number(opt, args.value(opt));
      if (!(o.road.profile_start_s >= 0.0)) throw UsageError("option --profile-start: must be >= 0");
    } else if (opt == "--iso-fade-in") {
      o.road.iso_fade_in_m = parse_number(opt, args.value(opt));
      if (o.road.iso_fade_in_m < 0.0) throw UsageError("option --iso-fade-in: must be >= 0");
    }
    else if (opt == "--hump-height") o.road.hump_height_m = parse_number(opt, args.value(opt));
    else if (opt == "--hump-length") {
      o.road.hump_length_m = parse_number(opt, args.value(opt));
      if (!(o.road.hump_length_m > 0.0)) throw UsageError("option --hump-length: must be > 0");
    } else if (opt == "--hump-start") o.road.hump_start_s = parse_number(opt, args.value(opt));
    else if (opt == "--sine-amplitude") o.road.sine_amplitude_m = parse_number(opt, args.value(opt));
    else if (opt == "--sine-frequency") o.road.sine_frequency_hz = parse_number(opt, args.value(opt));
    else if (opt == "--dump-road") o.dump_road_path = args.value(opt);
    else if (opt == "--record") o.road.record_path = args.value(opt);
    else if (opt == "--record-dt") {
      o.road.record_dt_s = parse_number(opt, args.value(opt));
      if (!(o.road.record_dt_s > 0.0)) throw UsageError("option --record-dt: must be > 0");
    } else if (opt == "--time-scale") {
      o.road.time_scale = parse_number(opt, args.value(opt));
      if (!(o.road.time_scale > 0.0)) throw UsageError("option --time-scale: must be > 0");
    } else if (opt == "--record-units") {
      const std::string v = args.value(opt);
      if (v == "m/s2" || v == "m/s^2") o.road.record_in_g = false;
      else if (v == "g") o.road.record_in_g = true;
      else throw UsageError("option --record-units: unknown unit '" + v + "' (m/s2 or g)");
    }
    else if (opt == "--sensor-noise") {
      o.sensor_noise.clear();
      add_noise_values(opt, args.value(opt), o.sensor_noise);
      while (!args.has_inline_value() && args.value_follows()) add_noise_values(opt, args.next(), o.sensor_noise);
    } else if (opt == "--sensor-bias") {
      o.sensor_bias.clear();
      add_noise_values(opt, args.value(opt), o.sensor_bias, true);
      while (!args.has_inline_value() && args.value_follows()) add_noise_values(opt, args.next(), o.sensor_bias, true);
    } else if (opt == "--accel-bias") o.accel_bias = parse_number(opt, args.value(opt));
    else if (opt == "--accel-bias-time") {
      o.accel_bias_t0_s = parse_number(opt, args.value(opt));
      if (o.accel_bias_t0_s < 0.0) throw UsageError("option --accel-bias-time: must be >= 0");
    } else if (opt == "--payload-mass") {
      o.payload_kg = parse_number(opt, args.value(opt));
      if (o.payload_kg < 0.0) throw UsageError("option --payload-mass: '" + std::to_string(o.payload_kg) + "' must be >= 0");
    } else if (opt == "--payload-time") {
      o.payload_t0_s = parse_number(opt, args.value(opt));
      if (o.payload_t0_s < 0.0) throw UsageError("option --payload-time: must be >= 0");
    } else if (opt == "--payload-dof") o.payload_dof = args.value(opt);
    else if (opt == "--payload-x") o.payload_x_m = parse_number(opt, args.value(opt));
    else if (opt == "--actuator") {
      o.actuator_variant = args.value(opt);
      if (o.actuator_variant.empty()) throw UsageError("option --actuator: needs a variant name");
    } else if (opt == "--f-max") {
      o.f_max = parse_number(opt, args.value(opt));
      if (!(o.f_max > 0.0)) throw UsageError("option --f-max: must be > 0");
    } else if (opt == "--mr-force-scale") {
      o.mr_force_scale = parse_number(opt, args.value(opt));
      if (!(o.mr_force_scale > 0.0)) throw UsageError("option --mr-force-scale: must be > 0");
    } else if (opt == "--preview-lookahead-m") o.preview.lookahead_m = parse_number(opt, args.value(opt));
    else if (opt == "--preview-start-m") o.preview.start_m = parse_number(opt, args.value(opt));
    else if (opt == "--preview-spacing-m") o.preview.spacing_m = parse_number(opt, args.value(opt));
    else if (opt == "--preview-noise-m") o.preview.noise_m = parse_number(opt, args.value(opt));
    else if (opt == "--preview-latency-s") o.preview.latency_s = parse_number(opt, args.value(opt));
    else if (opt == "--preview-rate-hz") o.preview.rate_hz = parse_number(opt, args.value(opt));
    else if (opt == "--preview-loss") o.preview.loss = parse_number(opt, args.value(opt));
    else if (opt == "--preview-dropout") {
      const std::string v = args.value(opt);
      const auto colon = v.find(':');
      if (colon == std::string::npos) throw UsageError("option --preview-dropout: '" + v + "': expected T0:DURATION [s]");
      PreviewDropout d;
      d.t0_s = parse_number(opt, v.substr(0, colon));
      d.duration_s = parse_number(opt, v.substr(colon + 1));
      o.preview.dropouts.push_back(d);
    } else if (opt == "--wait-ready-ms") {
      const long long v = parse_integer(opt, args.value(opt));
      if (v < 0 || v > 3600000) throw UsageError("option --wait-ready-ms: must be 0..3600000");
      o.wait_ready_ms = static_cast<int>(v);
    } else if (opt == "--command-timeout-ms") {
      const long long v = parse_integer(opt, args.value(opt));
      if (v < 1 || v > 3600000) throw UsageError("option --command-timeout-ms: must be 1..3600000");
      o.command_timeout_ms = static_cast<int>(v);
    } else if (opt == "--progress") o.progress = true;
    else if (opt == "--summary-json") o.summary_json_path = args.value(opt);
    else if (!(extra && extra(opt, args))) throw UsageError("unknown option '" + opt + "' (see --help)");
    if (args.has_inline_value()) throw UsageError("option " + opt + " takes no value");
  }
  if (o.help) return;
  if (o.plant_path.empty()) throw UsageError("option --plant is required");
  if (!o.road_given) throw UsageError("option --road is required (hump, sine, iso, flat, profile or earthquake)");
  if (o.road.kind == RoadKind::profile && o.road.profile_path.empty())
    throw UsageError("option --profile is required for --road profile");
  if (o.road.kind != RoadKind::profile && !o.road.profile_path.empty())
    throw UsageError("option --profile: only with --road profile");
  if (o.road.kind != RoadKind::iso && o.road.iso_track_m != 0.0)
    throw UsageError("option --iso-track-m: only with --road iso");
  if (o.road.kind == RoadKind::earthquake) {
    if (o.road.record_path.empty()) throw UsageError("option --record is required for --road earthquake");
    if (!(o.road.record_dt_s > 0.0)) throw UsageError("option --record-dt is required for --road earthquake");
    if (!(o.road.time_scale > 0.0)) throw UsageError("option --time-scale is required for --road earthquake");
    if (o.speed_kmh < 0.0) o.speed_kmh = 0.0;
  } else {
    if (!o.road.record_path.empty()) throw UsageError("option --record: only with --road earthquake");
    if (o.speed_kmh < 0.0) throw UsageError("option --speed-kmh is required");
    if (o.duration_s < 0.0) throw UsageError("option --duration is required");
  }
  if (!(o.road.iso_n_min > 0.0) || !(o.road.iso_n_max > o.road.iso_n_min))
    throw UsageError("options --iso-n-min/--iso-n-max: need 0 < n_min < n_max");
  o.road.speed_mps = o.speed_kmh / 3.6;
  o.road.duration_s = o.duration_s;
  if (o.preview.lookahead_m < 0.0) throw UsageError("option --preview-lookahead-m: must be >= 0");
  if (o.preview.enabled() && o.road.kind == RoadKind::earthquake)
    throw UsageError("option --preview-lookahead-m: no road preview under an earthquake");
  try {
    o.preview.check(o.rate_hz, o.road.speed_mps);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  o.road.seed = o.seed;
}

SimSession::SimSession(const SimOptions& opt) : SimSession(opt, read_plant_file(opt.plant_path), nullptr) {}

SimSession::SimSession(const SimOptions& opt, PlantModel plant, std::shared_ptr<const Road> road)
    : plant_(std::move(plant)), noise_rng_(opt.seed, kStreamSensorNoise) {
  setup(opt, std::move(road));
}

std::string road_key(const RoadConfig& c) {
  std::ostringstream os;
  os.precision(17);
  os << static_cast<int>(c.kind) << '|' << c.speed_mps << '|' << c.duration_s << '|' << c.hump_height_m << '|'
     << c.hump_length_m << '|' << c.hump_start_s << '|' << c.sine_amplitude_m << '|' << c.sine_frequency_hz << '|'
     << c.iso_class << '|' << c.iso_n_min << '|' << c.iso_n_max << '|' << c.iso_fade_in_m << '|' << c.seed << '|'
     << c.record_path << '|' << c.record_dt_s << '|' << c.time_scale << '|' << c.record_in_g << '|'
     << c.iso_track_m << '|' << c.profile_path << '|' << c.profile_start_s;
  return os.str();
}

std::shared_ptr<const Road> make_road_checked(const RoadConfig& c) {
  try {
    return make_road(c);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("road: ") + e.what());
  } catch (const RecordFileError& e) {
    throw UsageError(e.what());
  } catch (const ProfileFileError& e) {
    throw UsageError(e.what());
  }
}

namespace {

// --actuator, then --f-max and --mr-force-scale on the plant's devices.
void override_devices(const SimOptions& opt, PlantModel& p) {
  bool ideal = false, mr = false;
  for (auto& a : p.actuators) {
    if (!apply_variant(a, opt.actuator_variant)) {
      std::string known = a.type == "ideal_force" ? "ideal" : "";
      for (const auto& v : a.variants) known += (known.empty() ? "" : ", ") + v.name;
      throw UsageError("option --actuator: actuator '" + a.name + "' of plant '" + opt.plant_path +
                       "' has no variant '" + opt.actuator_variant + "' (known: " +
                       (known.empty() ? std::string("none") : known) + ")");
    }
    if (a.type == "ideal_force" || a.type == "lagged_force") {
      ideal = true;
      if (opt.f_max > 0.0) a.f_max = opt.f_max;
    } else if (a.type == "mr_damper") {
      mr = true;
      for (const char* k : {"c0a", "c0b", "k0", "c1a", "c1b", "k1", "alpha_a", "alpha_b"})
        a.params.at(k) *= opt.mr_force_scale;
    }
  }
  if (opt.f_max > 0.0 && !ideal)
    throw UsageError("option --f-max: plant '" + opt.plant_path + "' has no ideal_force or lagged_force actuator");
  if (opt.mr_force_scale != 1.0 && !mr)
    throw UsageError("option --mr-force-scale: plant '" + opt.plant_path + "' has no mr_damper actuator");
}

std::size_t dof_index(const PlantModel& p, const std::string& name, const char* option) {
  for (std::size_t i = 0; i < p.dof.size(); ++i)
    if (p.dof[i] == name) return i;
  std::string known;
  for (const auto& d : p.dof) known += (known.empty() ? "" : ", ") + d;
  throw UsageError(std::string("option ") + option + ": plant has no dof '" + name + "' (dof: " + known + ")");
}

}  // namespace

void SimSession::setup(const SimOptions& opt, std::shared_ptr<const Road> road) {
  override_devices(opt, plant_);
  road_ = road ? std::move(road) : make_road_checked(opt.road);
  duration_s_ = opt.duration_s;
  earthquake_ = dynamic_cast<const EarthquakeRoad*>(road_.get());
  if (earthquake_) {
    if (!plant_.has_ground_input())
      throw UsageError("--road earthquake: plant '" + opt.plant_path +
                       "' has no ground acceleration input (\"Bg\" missing or zero)");
    if (duration_s_ < 0.0) duration_s_ = earthquake_->scaled_length_s() + kEarthquakeTailS;
  }
  if (road_->tracks() == 2) {  // each input takes the track on its side of the centre line
    for (std::size_t j = 0; j < plant_.road_inputs.size(); ++j)
      if (plant_.road_inputs[j].lateral_m == 0.0)
        throw UsageError("a two-track road: plant '" + opt.plant_path + "' road_inputs[" + std::to_string(j) +
                         "] (" + plant_.road_inputs[j].name +
                         ") has lateral_m 0, on neither the left (> 0) nor the right (< 0) track");
  }
  if (const auto* iso = dynamic_cast<const IsoRoad*>(road_.get())) {
    const double drive_m = opt.road.speed_mps * opt.duration_s;
    if (drive_m > iso->period_m())
      std::fprintf(stderr, "note: the ISO road repeats every %.0f m (grid limit), the drive is %.0f m\n",
                   iso->period_m(), drive_m);
  }
  sim_ = std::make_unique<PlantSimulator>(plant_, *road_);
  rate_hz_ = opt.rate_hz;
  period_s_ = 1.0 / opt.rate_hz;
  substeps_ = opt.substeps;
  steps_ = std::llround(duration_s_ * opt.rate_hz);
  if (steps_ < 1) throw UsageError("option --duration: shorter than one period at --rate");
  // first sample index k with t_k >= t0 (a relative slack keeps t0 = k / rate on k)
  auto first_sample_at = [&](double t0) {
    return static_cast<std::int64_t>(std::ceil(t0 * opt.rate_hz * (1.0 - 1e-12) - 1e-9));
  };

  const std::size_t n_y = plant_.sensors.size();
  noise_sigma_ = per_sensor(opt.sensor_noise, n_y, "--sensor-noise", opt.plant_path);
  for (double s : noise_sigma_) any_noise_ = any_noise_ || s > 0.0;

  bias_const_ = per_sensor(opt.sensor_bias, n_y, "--sensor-bias", opt.plant_path);
  bias_step_.assign(n_y, 0.0);
  if (opt.accel_bias != 0.0) {
    bool any = false;
    for (std::size_t i = 0; i < n_y; ++i)
      if (plant_.sensors[i].unit == "m/s^2") bias_step_[i] = opt.accel_bias, any = true;
    if (!any) throw UsageError("option --accel-bias: plant '" + opt.plant_path + "' has no sensor in m/s^2");
    accel_k_ = first_sample_at(opt.accel_bias_t0_s);
  }
  for (double b : bias_const_) any_bias_ = any_bias_ || b != 0.0;
  any_bias_ = any_bias_ || accel_k_ >= 0;

  if (opt.payload_kg > 0.0) {
    // A point mass dm whose vertical displacement is e.q: M += dm e e^T (at x != 0 the pitch
    // entry gains dm x^2, the parallel-axis term), and its weight -dm g e as a constant force.
    const std::size_t n = plant_.n_q();
    std::vector<double> e(n, 0.0);
    const std::size_t i = dof_index(plant_, opt.payload_dof, "--payload-dof");
    if (plant_.dof_kind[i] != "heave")
      throw UsageError("option --payload-dof: '" + opt.payload_dof + "' is a " + plant_.dof_kind[i] +
                       " dof; name the heave dof");
    e[i] = 1.0;
    if (opt.payload_x_m != 0.0) {
      std::size_t j = 0;
      while (j < plant_.dof.size() && !(plant_.dof_kind[j] == "pitch" && plant_.dof_body[j] == plant_.dof_body[i])) ++j;
      if (j == plant_.dof.size())
        throw UsageError("option --payload-x: plant '" + plant_.name + "' has no pitch dof of '" + plant_.dof_body[i] +
                         "' for a lever arm");
      e[j] = opt.payload_x_m;
    }
    payload_plant_ = plant_;
    payload_force_.assign(n, 0.0);
    for (std::size_t r = 0; r < n; ++r) {
      payload_force_[r] = -opt.payload_kg * kVehicleGravity * e[r];
      for (std::size_t c = 0; c < n; ++c) payload_plant_.M(r, c) += opt.payload_kg * e[r] * e[c];
    }
    payload_k_ = first_sample_at(opt.payload_t0_s);
  }
  if (opt.preview.enabled())
    preview_ = std::make_unique<PreviewSensor>(opt.preview, opt.road.speed_mps, road_->tracks(), opt.seed);
}

bool SimSession::preview_frame(std::int64_t k, std::int64_t utime, damperctl_msgs_road_preview_t& m) {
  return preview_ && preview_->frame(k, time_of(k), utime, *road_, m);
}

std::int64_t SimSession::utime_of(std::int64_t k) const {
  return std::llround(static_cast<double>(k) * 1e6 / rate_hz_);
}

void SimSession::observe(std::int64_t k, PlantSample& truth, float* y) {
  if (payload_k_ >= 0 && !payload_applied_ && k >= payload_k_) {
    sim_->change_plant(payload_plant_, payload_force_);
    payload_applied_ = true;
  }
  sim_->evaluate(time_of(k), truth);
  const bool step_on = accel_k_ >= 0 && k >= accel_k_;
  for (std::size_t i = 0; i < truth.n_y; ++i) {
    double v = truth.y[i];
    if (any_bias_) v += bias_const_[i] + (step_on ? bias_step_[i] : 0.0);
    if (any_noise_ && noise_sigma_[i] > 0.0) v += noise_sigma_[i] * noise_rng_.gaussian();
    y[i] = static_cast<float>(v);
  }
}

bool SimSession::hold(const damperctl_msgs_actuator_command_t& cmd) {
  ActuatorCommand c[kMaxActuators];
  const std::size_t n_a = plant_.n_a();
  const std::size_t n = cmd.n_u < 0 ? 0 : static_cast<std::size_t>(cmd.n_u);
  for (std::size_t i = 0; i < n_a; ++i) {
    if (i < n && i < kMaxActuators) {
      c[i].force = cmd.force[i];
      c[i].voltage = cmd.voltage[i];
      if (!std::isfinite(c[i].force) || !std::isfinite(c[i].voltage)) return false;
    }
  }
  sim_->set_command(c, n < n_a ? n : n_a);
  return true;
}

void SimSession::fill_truth(std::int64_t k, const PlantSample& s, damperctl_msgs_plant_truth_t& m) const {
  m.utime = utime_of(k);
  m.seq = k;
  m.n_x = static_cast<int8_t>(s.n_x);
  for (std::size_t i = 0; i < kMaxStates; ++i) m.x[i] = i < s.n_x ? s.x[i] : 0.0;
  m.n_z = static_cast<int8_t>(s.n_z);
  for (std::size_t i = 0; i < kMaxOutputs; ++i) m.z[i] = i < s.n_z ? s.z[i] : 0.0;
  m.n_r = static_cast<int8_t>(s.n_r);
  for (std::size_t i = 0; i < kMaxRoadInputs; ++i) m.road[i] = i < s.n_r ? s.road[i] : 0.0;
  if (earthquake_) {  // road[0] carries a_g; the displacement inputs are 0 under an earthquake
    if (m.n_r < 1) m.n_r = 1;
    m.road[0] = s.ground_acc;
  }
  m.n_u = static_cast<int8_t>(s.n_a);
  // Before the first period there is no mean yet: the force applied now, no power.
  const double* f = k == 0 ? s.force : sim_->mean_force();
  const double* p = sim_->mean_power();
  for (std::size_t i = 0; i < kMaxActuators; ++i) {
    m.force_applied[i] = i < s.n_a ? f[i] : 0.0;
    m.power[i] = (i < s.n_a && k > 0) ? p[i] : 0.0;
  }
}

void SimSession::fill_sensors(std::int64_t k, std::int64_t utime, const float* y,
                              damperctl_msgs_sensor_sample_t& m) const {
  const std::size_t n_y = plant_.sensors.size();
  m.utime = utime;
  m.seq = k;
  m.n_y = static_cast<int8_t>(n_y);
  for (std::size_t i = 0; i < kMaxSensors; ++i) m.y[i] = i < n_y ? y[i] : 0.0f;
}

void dump_road(const SimOptions& opt, const SimSession& session) {
  FILE* f = std::fopen(opt.dump_road_path.c_str(), "w");
  if (!f) throw std::runtime_error("--dump-road: cannot write '" + opt.dump_road_path + "'");
  static char buffer[1 << 20];
  std::setvbuf(f, buffer, _IOFBF, sizeof buffer);
  const PlantModel& p = session.plant();
  std::fprintf(f, "t,x_m");
  for (std::size_t j = 0; j < p.n_r(); ++j) std::fprintf(f, ",r%zu,rd%zu", j, j);
  const bool ag = session.earthquake() != nullptr;
  std::fprintf(f, ag ? ",ag\n" : "\n");
  const std::int64_t rows = session.steps() * session.substeps();
  const double h = session.period_s() / session.substeps();  // [s] uniform sub-step
  for (std::int64_t i = 0; i < rows; ++i) {
    const double t = static_cast<double>(i) * h;
    std::fprintf(f, "%.9e,%.9e", t, opt.road.speed_mps * t);
    for (std::size_t j = 0; j < p.n_r(); ++j) {
      double r, rd;
      session.road().sample(t, p.road_inputs[j].offset_m, p.road_inputs[j].lateral_m, r, rd);
      std::fprintf(f, ",%.9e,%.9e", r, rd);
    }
    if (ag) std::fprintf(f, ",%.9e", session.road().ground_acceleration(t));
    std::fputc('\n', f);
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("--dump-road: error writing '" + opt.dump_road_path + "'");
}

void print_summary(const char* program, const RunSummary& s) {
  std::fprintf(stderr,
               "%s: steps %lld, commands missing %lld, invalid %lld, wall %.3f s, sim %.3f s, "
               "realtime factor %.1f",
               program, static_cast<long long>(s.steps), static_cast<long long>(s.commands_missing),
               static_cast<long long>(s.commands_invalid), s.wall_s, s.sim_s, s.realtime_factor());
  if (s.samples_resent > 0)
    std::fprintf(stderr, ", samples resent %lld (%.2f %% of samples)", static_cast<long long>(s.samples_resent),
                 100.0 * s.resent_fraction());
  if (s.rtt_samples > 0)
    std::fprintf(stderr,
                 ", round trip %.3f ms +- %.3f (min %.3f, p99 %.3f, max %.3f), RTO %.3f ms (x %.2f, %lld spurious), "
                 "loss %.1f %%",
                 1e3 * s.srtt_s, 1e3 * s.rttvar_s, 1e3 * s.rtt_min_s, 1e3 * s.rtt_p99_s, 1e3 * s.rtt_max_s,
                 1e3 * s.rto_s, s.rto_factor, static_cast<long long>(s.spurious_resends), 100.0 * s.loss_estimate);
  if (s.sim_step_us >= 0.0) std::fprintf(stderr, ", plant %.2f us/step", s.sim_step_us);
  if (s.deadline_overruns >= 0) std::fprintf(stderr, ", overruns %lld", static_cast<long long>(s.deadline_overruns));
  std::fprintf(stderr, "\n");
}

void write_summary_json(const std::string& path, const RunSummary& s) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("--summary-json: cannot write '" + path + "'");
  std::fprintf(f,
               "{\"steps\": %lld, \"commands_missing\": %lld, \"commands_invalid\": %lld, "
               "\"samples_resent\": %lld, \"wall_s\": %.6f, \"sim_s\": %.6f, \"realtime_factor\": %.3f",
               static_cast<long long>(s.steps), static_cast<long long>(s.commands_missing),
               static_cast<long long>(s.commands_invalid), static_cast<long long>(s.samples_resent), s.wall_s,
               s.sim_s, s.realtime_factor());
  if (s.steps > 0) std::fprintf(f, ", \"resent_fraction\": %.6g", s.resent_fraction());
  if (s.rtt_samples > 0)
    std::fprintf(f,
                 ", \"round_trip\": {\"samples\": %lld, \"srtt_ms\": %.4f, \"rttvar_ms\": %.4f, \"min_ms\": %.4f, "
                 "\"p50_ms\": %.4f, \"p99_ms\": %.4f, \"p999_ms\": %.4f, \"max_ms\": %.4f, \"rto_ms\": %.4f, "
                 "\"rto_factor\": %.3f, \"spurious_resends\": %lld, \"loss\": %.4f}",
                 static_cast<long long>(s.rtt_samples), 1e3 * s.srtt_s, 1e3 * s.rttvar_s, 1e3 * s.rtt_min_s,
                 1e3 * s.rtt_p50_s, 1e3 * s.rtt_p99_s, 1e3 * s.rtt_p999_s, 1e3 * s.rtt_max_s, 1e3 * s.rto_s,
                 s.rto_factor, static_cast<long long>(s.spurious_resends), s.loss_estimate);
  if (s.sim_step_us >= 0.0) std::fprintf(f, ", \"sim_step_us\": %.4f", s.sim_step_us);
  if (s.commands_conflicting >= 0)
    std::fprintf(f, ", \"commands_conflicting\": %lld, \"commands_unexpected\": %lld",
                 static_cast<long long>(s.commands_conflicting), static_cast<long long>(s.commands_unexpected));
  if (s.commands_forged >= 0)
    std::fprintf(f,
                 ", \"commands_forged\": %lld, \"commands_replayed\": %lld, \"status_forged\": %lld, "
                 "\"status_replayed\": %lld",
                 static_cast<long long>(s.commands_forged), static_cast<long long>(s.commands_replayed),
                 static_cast<long long>(s.status_forged), static_cast<long long>(s.status_replayed));
  if (s.deadline_overruns >= 0)
    std::fprintf(f, ", \"deadline_overruns\": %lld", static_cast<long long>(s.deadline_overruns));
  if (!s.controller.empty()) {
    // Design names are identifiers; escape the two JSON specials anyway.
    std::string esc;
    for (char c : s.controller) {
      if (c == '"' || c == '\\') esc += '\\';
      esc += c;
    }
    std::fprintf(f, ", \"controller\": \"%s\"", esc.c_str());
  }
  std::fprintf(f, "}\n");
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("--summary-json: error writing '" + path + "'");
}

bool plant_diverged(const PlantSample& s, double limit) {
  for (std::size_t i = 0; i < s.n_x; ++i)
    if (!(std::fabs(s.x[i]) <= limit)) return true;  // NaN fails the comparison too
  return false;
}

double monotonic_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace damperctl::sim
