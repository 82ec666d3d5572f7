// damperctl-sil-inproc: the plant loop of damperctl-sim with the firmware core linked in.
// Samples and commands still go through the lcm-gen C encoders and decoders (via a bounded
// message ring), so this is the LCM message path minus the transport.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include "batch.hpp"
#include "message_ring.hpp"
#include "plant_file.hpp"
#include "sim_app.hpp"

extern "C" {
#include "fw_app.h"
#include "fw_gains.h"
#include "preview_msg.h"
}

using namespace damperctl::sim;

namespace {

constexpr const char* kProgram = "damperctl-sil-inproc";

fw_app_t g_app;  // static storage, as on the target

void usage() {
  std::printf(
      "usage: %s --plant FILE --road hump|sine|iso|flat --speed-kmh V --duration S\n"
      "       --controller NAME|passive [options]\n"
      "   or: --road earthquake --record FILE --record-dt S --time-scale K instead of the road\n"
      "Plant and firmware core in one process, lockstep, messages encoded and decoded as over LCM.\n\n%s"
      "  --controller NAME|passive design from fw_designs[] (see --list), or passive\n"
      "  --list                    list the designs and exit\n"
      "  --truth-csv FILE          write t,x...,z...,force_applied... per step\n"
      "  --io-csv FILE             write k,mode,y...,u... per step: the firmware's sensor input and\n"
      "                            its float32 command, as decoded (for accuracy checks)\n"
      "  --diverge-limit X         stop when some |state| exceeds X [m, rad, m/s] (default 1000)\n"
      "  --feedback-only           without the design's road preview feedforward (fw_previews[]), as\n"
      "                            for a float32 check of the feedback alone\n\n"
      "   or: %s --batch JOBS.jsonl [--batch-out RESULTS.jsonl]\n"
      "  --batch FILE|-            one run per JSON line {\"id\", \"args\": [options above], \"plant\"?,\n"
      "                            \"filters\"?, \"final_s\"?, \"timeout_s\"?}; one JSON result line\n"
      "                            per job (docs/INTERFACES.md, \"Batch mode\")\n"
      "  --batch-out FILE          results (default: stdout)\n\n"
      "exit: 0 done (batch: every job ran, whatever its status), 1 I/O error, 2 bad option, plant\n"
      "      file or controller, 4 firmware answered no sample 3 times, 5 the plant diverged\n",
      kProgram, sim_options_help().c_str(), kProgram);
}

const fw_gains_t* find_design(const std::string& name) {
  for (unsigned i = 0; i < fw_n_designs; ++i)
    if (name == fw_designs[i]->name) return fw_designs[i];
  return nullptr;
}

// The design's road preview feedforward (fw_previews[], generated), or null.
const fw_preview_gains_t* find_preview(const std::string& design) {
  for (unsigned i = 0; i < fw_n_previews; ++i)
    if (design == fw_previews[i]->design) return fw_previews[i];
  return nullptr;
}

std::string design_names() {
  std::string s = "passive";
  for (unsigned i = 0; i < fw_n_designs; ++i) s += std::string(", ") + fw_designs[i]->name;
  return s;
}

using Ring = MessageRing<4, 512>;

constexpr int kExitDiverged = 5;

// One run: options as parsed, the inproc program's own options, and where its results go.
struct RunSpec {
  SimOptions opt;
  std::string controller, truth_csv, io_csv;
  double diverge_limit = 1e3;
  bool feedback_only = false;  // --feedback-only: no preview feedforward
  const PlantModel* plant = nullptr;      // inline plant (batch), else opt.plant_path
  const std::vector<FilterSpec>* filters = nullptr;  // batch: statistics of the truth
  double final_s = 1.0;
  double timeout_s = 0.0;
  std::shared_ptr<const Road> road;                  // batch: a road already built for opt.road
};

struct RunOutcome {
  int rc = kExitOk;
  std::string status = "ok", message;
  RunSummary summary;
  std::unique_ptr<RunStats> stats;
};

RunOutcome fail(int rc, const char* status, std::string message) {
  RunOutcome out;
  out.rc = rc;
  out.status = status;
  out.message = std::move(message);
  return out;
}

RunOutcome run_one(const RunSpec& spec) {
  const SimOptions& opt = spec.opt;
  const std::string& controller = spec.controller;
  const fw_gains_t* gains = nullptr;
  if (controller.empty())
    return fail(kExitUsage, "usage_error", "option --controller is required (" + design_names() + ")");
  if (controller != "passive" && !(gains = find_design(controller)))
    return fail(kExitUsage, "usage_error",
                "option --controller: unknown design '" + controller + "' (known: " + design_names() + ")");

  std::unique_ptr<SimSession> session;
  try {
    if (spec.plant) session = std::make_unique<SimSession>(opt, *spec.plant, spec.road);
    else session = std::make_unique<SimSession>(opt, read_plant_file(opt.plant_path), spec.road);
  } catch (const std::exception& e) {
    return fail(kExitUsage, "usage_error", e.what());
  }
  if (gains && gains->ny != session->plant().sensors.size())
    return fail(kExitUsage, "usage_error",
                "design '" + controller + "' takes " + std::to_string(gains->ny) + " measurements but plant '" +
                    opt.plant_path + "' has " + std::to_string(session->plant().sensors.size()) + " sensors");
  RunOutcome out;
  if (spec.filters) {
    try {
      out.stats = std::make_unique<RunStats>(session->plant(), *spec.filters, session->steps(), opt.rate_hz, spec.final_s);
    } catch (const std::exception& e) {
      return fail(kExitUsage, "usage_error", e.what());
    }
  }
  if (!opt.dump_road_path.empty()) {
    try {
      dump_road(opt, *session);
      return out;
    } catch (const std::exception& e) {
      return fail(kExitRuntime, "error", e.what());
    }
  }

  FILE* truth_file = nullptr;
  if (!spec.truth_csv.empty()) {
    truth_file = std::fopen(spec.truth_csv.c_str(), "w");
    if (!truth_file) return fail(kExitRuntime, "error", "--truth-csv: cannot write '" + spec.truth_csv + "'");
    const PlantModel& p = session->plant();
    std::fprintf(truth_file, "t");
    for (std::size_t i = 0; i < p.n_x(); ++i)
      std::fprintf(truth_file, ",%s%s", i < p.n_q() ? "q_" : "qd_", p.dof[i % p.n_q()].c_str());
    for (const auto& z : p.outputs) std::fprintf(truth_file, ",%s", z.name.c_str());
    for (const auto& a : p.actuators) std::fprintf(truth_file, ",force_%s", a.name.c_str());
    std::fprintf(truth_file, "\n");
  }

  FILE* io_file = nullptr;
  if (!spec.io_csv.empty()) {
    io_file = std::fopen(spec.io_csv.c_str(), "w");
    if (!io_file) {
      if (truth_file) std::fclose(truth_file);
      return fail(kExitRuntime, "error", "--io-csv: cannot write '" + spec.io_csv + "'");
    }
  }

  fw_app_init(&g_app, gains);
  if (gains && !spec.feedback_only) {
    // the design's road preview feedforward, when it has one (as damperctl-fw does)
    if (const char* why = fw_app_set_preview(&g_app, find_preview(controller))) {
      if (truth_file) std::fclose(truth_file);
      if (io_file) std::fclose(io_file);
      return fail(kExitUsage, "usage_error", "design '" + controller + "' rejected: " + why);
    }
  }
  Ring to_fw, from_fw;
  // ROAD_PREVIEW frames (the simulator's sensor model, sim/preview.hpp) take the message path
  // too: encoded, queued, decoded, converted as the LCM HAL does (preview_msg.h).
  MessageRing<2, 1024> to_fw_preview;  // road_preview_t is 590 bytes
  damperctl_msgs_road_preview_t preview_msg{}, preview_rx{};
  fw_preview_frame_t fw_frame{};
  PlantSample sample;
  float y[kMaxSensors] = {};
  damperctl_msgs_sensor_sample_t sensor_msg{}, sensor_rx{};
  damperctl_msgs_actuator_command_t command_msg{}, command_rx{};
  damperctl_msgs_plant_truth_t truth_msg{};
  fw_sample_t fw_sample{};
  fw_command_t fw_command{};

  RunSummary& s = out.summary;
  s.controller = controller;
  int consecutive_missing = 0;
  const std::int64_t n = session->steps();
  const std::int64_t progress_every = std::llround(10.0 / session->period_s());
  const double wall0 = monotonic_s();
  for (std::int64_t k = 0; k < n; ++k) {
    session->observe(k, sample, y);
    if (plant_diverged(sample, spec.diverge_limit)) {
      out.rc = kExitDiverged;
      out.status = "diverged";
      out.message = "the plant diverged at t = " + std::to_string(session->time_of(k)) + " s (a state beyond " +
                    std::to_string(spec.diverge_limit) + " or not finite)";
      s.steps = k;
      break;
    }
    // the road preview frame of sample k first (the simulator publishes it before SENSORS)
    if (session->has_preview() && session->preview_frame(k, session->utime_of(k), preview_msg)) {
      unsigned char* pslot = to_fw_preview.reserve();
      to_fw_preview.commit(
          damperctl_msgs_road_preview_t_encode(pslot, 0, to_fw_preview.slot_bytes(), &preview_msg));
      int plen = 0;
      const unsigned char* prx = to_fw_preview.front(plen);
      const bool ok = damperctl_msgs_road_preview_t_decode(prx, 0, plen, &preview_rx) >= 0 &&
                      fw_preview_frame_from_msg(&preview_rx, &fw_frame) == 0;
      to_fw_preview.release();
      if (!ok) {
        out.rc = kExitRuntime;
        out.status = "error";
        out.message = "the ROAD_PREVIEW frame of sample " + std::to_string(k) + " did not decode";
        s.steps = k;
        break;
      }
      fw_app_on_preview(&g_app, &fw_frame);
    }
    session->fill_sensors(k, session->utime_of(k), y, sensor_msg);

    // Plant -> firmware: encode, queue, dequeue, decode, as the firmware HAL does.
    unsigned char* slot = to_fw.reserve();
    const int len = damperctl_msgs_sensor_sample_t_encode(slot, 0, Ring::slot_bytes(), &sensor_msg);
    to_fw.commit(len);
    int rx_len = 0;
    const unsigned char* rx = to_fw.front(rx_len);
    const bool sample_ok = damperctl_msgs_sensor_sample_t_decode(rx, 0, rx_len, &sensor_rx) >= 0;
    to_fw.release();
    bool answered = false;
    if (sample_ok) {
      fw_sample.utime = sensor_rx.utime;
      fw_sample.seq = sensor_rx.seq;
      fw_sample.n_y = sensor_rx.n_y;
      std::memcpy(fw_sample.y, sensor_rx.y, sizeof fw_sample.y);
      if (fw_app_on_sample(&g_app, &fw_sample, &fw_command)) {
        // Firmware -> plant.
        command_msg.utime = fw_command.utime;
        command_msg.seq = fw_command.seq;
        command_msg.sample_seq = fw_command.sample_seq;
        command_msg.mode = fw_command.mode;
        command_msg.n_u = fw_command.n_u;
        std::memcpy(command_msg.force, fw_command.force, sizeof command_msg.force);
        std::memcpy(command_msg.voltage, fw_command.voltage, sizeof command_msg.voltage);
        unsigned char* cslot = from_fw.reserve();
        from_fw.commit(damperctl_msgs_actuator_command_t_encode(cslot, 0, Ring::slot_bytes(), &command_msg));
        const unsigned char* crx = from_fw.front(rx_len);
        const bool cmd_ok = damperctl_msgs_actuator_command_t_decode(crx, 0, rx_len, &command_rx) >= 0;
        from_fw.release();
        if (cmd_ok && command_rx.sample_seq == k) {
          answered = true;
          if (io_file) {
            std::fprintf(io_file, "%lld,%d", static_cast<long long>(k), command_rx.mode);
            for (int i = 0; i < sensor_rx.n_y; ++i) std::fprintf(io_file, ",%.9g", double(sensor_rx.y[i]));
            for (int i = 0; i < command_rx.n_u; ++i) std::fprintf(io_file, ",%.9g", double(command_rx.force[i]));
            std::fputc('\n', io_file);
          }
          if (!session->hold(command_rx)) ++s.commands_invalid;
          if (out.stats && command_rx.n_u > 0) out.stats->add_command(command_rx.voltage, command_rx.n_u);
        }
      }
    }
    if (answered) {
      consecutive_missing = 0;
    } else {
      ++s.commands_missing;
      if (++consecutive_missing >= 3) {
        out.message = "firmware stopped answering (samples " + std::to_string(k - 2) + ".." + std::to_string(k) + ")";
        out.status = "firmware_stopped";
        s.steps = k + 1;
        out.rc = kExitFirmwareStopped;
        break;
      }
    }
    if (truth_file || out.stats) session->fill_truth(k, sample, truth_msg);
    if (out.stats) out.stats->add(k, truth_msg.z, truth_msg.force_applied, truth_msg.power);
    if (truth_file) {
      std::fprintf(truth_file, "%.6f", session->time_of(k));
      for (int i = 0; i < truth_msg.n_x; ++i) std::fprintf(truth_file, ",%.9e", truth_msg.x[i]);
      for (int i = 0; i < truth_msg.n_z; ++i) std::fprintf(truth_file, ",%.9e", truth_msg.z[i]);
      for (int i = 0; i < truth_msg.n_u; ++i) std::fprintf(truth_file, ",%.9e", truth_msg.force_applied[i]);
      std::fputc('\n', truth_file);
    }
    session->advance(k);
    s.steps = k + 1;
    if (opt.progress && progress_every > 0 && s.steps % progress_every == 0)
      std::fprintf(stderr, "%s: t = %.0f / %.0f s, commands missing %lld\n", kProgram,
                   session->time_of(s.steps), session->duration_s(), static_cast<long long>(s.commands_missing));
    if (spec.timeout_s > 0.0 && s.steps % 1000 == 0 && monotonic_s() - wall0 > spec.timeout_s) {
      out.rc = kExitRuntime;
      out.status = "timeout";
      out.message = "wall-clock limit of " + std::to_string(spec.timeout_s) + " s reached at t = " +
                    std::to_string(session->time_of(s.steps)) + " s";
      break;
    }
  }
  s.wall_s = monotonic_s() - wall0;
  s.sim_s = static_cast<double>(s.steps) * session->period_s();
  fw_status_t status{};
  fw_app_status(&g_app, 0, &status);
  s.fw_faults = status.faults;
  s.fw_state = status.state;
  s.fw_fault_reason = status.fault_reason;
  if (truth_file && std::fclose(truth_file) != 0 && out.rc == kExitOk)
    out = fail(kExitRuntime, "error", "--truth-csv: error writing '" + spec.truth_csv + "'");
  if (io_file && std::fclose(io_file) != 0 && out.rc == kExitOk)
    out = fail(kExitRuntime, "error", "--io-csv: error writing '" + spec.io_csv + "'");
  return out;
}

// Options of one run; `list` and `batch` are only meaningful on the program's command line.
void parse_run(int argc, char** argv, RunSpec& spec, bool* list, std::string* batch, std::string* batch_out) {
  parse_sim_options(argc, argv, spec.opt, [&](const std::string& o, ArgCursor& args) {
    if (o == "--controller") spec.controller = args.value(o);
    else if (o == "--truth-csv") spec.truth_csv = args.value(o);
    else if (o == "--io-csv") spec.io_csv = args.value(o);
    else if (o == "--feedback-only") spec.feedback_only = true;
    else if (o == "--diverge-limit") {
      spec.diverge_limit = parse_number(o, args.value(o));
      if (!(spec.diverge_limit > 0.0)) throw UsageError("option --diverge-limit: must be > 0");
    } else if (o == "--list" && list) *list = true;
    else if (o == "--batch" && batch) *batch = args.value(o);
    else if (o == "--batch-out" && batch_out) *batch_out = args.value(o);
    else return false;
    return true;
  });
}

// Every job of the file, one result line each (flushed: results stream). Returns an exit code.
int run_batch(const std::string& jobs_path, const std::string& out_path) {
  std::ifstream file;
  std::istream* in = &std::cin;
  if (jobs_path != "-") {
    file.open(jobs_path);
    if (!file) {
      std::fprintf(stderr, "%s: --batch: cannot open '%s'\n", kProgram, jobs_path.c_str());
      return kExitUsage;
    }
    in = &file;
  }
  FILE* out = stdout;
  if (!out_path.empty() && out_path != "-") {
    out = std::fopen(out_path.c_str(), "w");
    if (!out) {
      std::fprintf(stderr, "%s: --batch-out: cannot write '%s'\n", kProgram, out_path.c_str());
      return kExitRuntime;
    }
  }
  // The last few roads built: jobs that differ in plant or controller only share one (an ISO
  // road down to 0.001 cycles/m is a 2^20-point grid, longer to build than a 20 s run).
  std::vector<std::pair<std::string, std::shared_ptr<const Road>>> roads;
  constexpr std::size_t kRoadCache = 4;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(*in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank lines
    BatchResult r;
    RunOutcome outcome;
    try {
      BatchJob job = parse_batch_job(line, line_no);
      r.id_json = job.id_json;
      std::vector<std::string> args = {kProgram};
      args.insert(args.end(), job.args.begin(), job.args.end());
      if (job.has_plant) args.insert(args.end(), {"--plant", "job line " + std::to_string(line_no) + " \"plant\""});
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      RunSpec spec;
      try {
        parse_run(static_cast<int>(argv.size()), argv.data(), spec, nullptr, nullptr, nullptr);
        if (spec.opt.help) throw UsageError("option --help: not in a batch job");
        spec.plant = job.has_plant ? &job.plant : nullptr;
        spec.filters = &job.filters;
        spec.final_s = job.final_s;
        spec.timeout_s = job.timeout_s;
        r.speed_mps = spec.opt.road.speed_mps;
        const std::string key = road_key(spec.opt.road);
        for (const auto& r : roads)
          if (r.first == key) spec.road = r.second;
        if (!spec.road) {
          spec.road = make_road_checked(spec.opt.road);
          roads.emplace(roads.begin(), key, spec.road);
          if (roads.size() > kRoadCache) roads.pop_back();
        }
        outcome = run_one(spec);
      } catch (const UsageError& e) {
        outcome = fail(kExitUsage, "usage_error", "job line " + std::to_string(line_no) + ": " + e.what());
      }
    } catch (const BatchJobError& e) {
      r.id_json = e.id_json;
      outcome = fail(kExitUsage, "bad_job", e.what());
    } catch (const std::exception& e) {
      outcome = fail(kExitRuntime, "error", "job line " + std::to_string(line_no) + ": " + e.what());
    }
    r.status = outcome.status;
    r.exit_code = outcome.rc;
    r.message = outcome.message;
    r.summary = outcome.summary;
    r.stats = outcome.stats.get();
    const std::string text = format_batch_result(r);
    std::fprintf(out, "%s\n", text.c_str());
    std::fflush(out);
  }
  const bool ok = std::ferror(out) == 0 && !in->bad();
  if (out != stdout && std::fclose(out) != 0) return kExitRuntime;
  if (!ok) {
    std::fprintf(stderr, "%s: --batch: I/O error\n", kProgram);
    return kExitRuntime;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // --batch: the rest of the command line is only --batch-out
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--batch" || a.rfind("--batch=", 0) == 0) {
      std::string jobs, out;
      for (int j = 1; j < argc; ++j) {
        std::string o = argv[j], v;
        const auto eq = o.find('=');
        if (eq != std::string::npos) v = o.substr(eq + 1), o = o.substr(0, eq);
        else if (j + 1 < argc) v = argv[j + 1], ++j;
        else {
          std::fprintf(stderr, "%s: option %s needs a value\n", kProgram, o.c_str());
          return kExitUsage;
        }
        if (o == "--batch") jobs = v;
        else if (o == "--batch-out") out = v;
        else {
          std::fprintf(stderr, "%s: option %s: not with --batch (every run's options are in its job line)\n",
                       kProgram, o.c_str());
          return kExitUsage;
        }
      }
      return run_batch(jobs, out);
    }
  }

  RunSpec spec;
  bool list = false;
  std::string unused_batch, unused_out;
  try {
    parse_run(argc, argv, spec, &list, &unused_batch, &unused_out);
  } catch (const UsageError& e) {
    if (!list) {
      std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
      return kExitUsage;
    }
  }
  if (spec.opt.help) {
    usage();
    return kExitOk;
  }
  if (list) {
    for (unsigned i = 0; i < fw_n_designs; ++i) std::printf("%s\n", fw_designs[i]->name);
    std::printf("passive\n");
    return kExitOk;
  }
  RunOutcome r = run_one(spec);
  if (!r.message.empty()) std::fprintf(stderr, "%s: %s\n", kProgram, r.message.c_str());
  if (r.rc == kExitUsage || !spec.opt.dump_road_path.empty()) return r.rc;
  if (r.rc == kExitRuntime && r.status == "error" && r.summary.steps == 0) return r.rc;
  print_summary(kProgram, r.summary);
  int rc = r.rc;
  if (!spec.opt.summary_json_path.empty()) {
    try {
      write_summary_json(spec.opt.summary_json_path, r.summary);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
      if (rc == kExitOk) rc = kExitRuntime;
    }
  }
  return rc;
}
