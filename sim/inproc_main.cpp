// damperctl-sil-inproc: the plant loop of damperctl-sim with the firmware core linked in.
// Samples and commands still go through the lcm-gen C encoders and decoders (via a bounded
// message ring), so this is the LCM message path minus the transport.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "message_ring.hpp"
#include "plant_file.hpp"
#include "sim_app.hpp"

extern "C" {
#include "fw_app.h"
#include "fw_gains.h"
}

using namespace damperctl::sim;

namespace {

constexpr const char* kProgram = "damperctl-sil-inproc";

fw_app_t g_app;  // static storage, as on the target

void usage() {
  std::printf(
      "usage: %s --plant FILE --road hump|sine|iso --speed-kmh V --duration S\n"
      "       --controller NAME|passive [options]\n"
      "   or: --road earthquake --record FILE --record-dt S --time-scale K instead of the road\n"
      "Plant and firmware core in one process, lockstep, messages encoded and decoded as over LCM.\n\n%s"
      "  --controller NAME|passive design from fw_designs[] (see --list), or passive\n"
      "  --list                    list the designs and exit\n"
      "  --truth-csv FILE          write t,x...,z...,force_applied... per step\n"
      "  --io-csv FILE             write k,mode,y...,u... per step: the firmware's sensor input and\n"
      "                            its float32 command, as decoded (for accuracy checks)\n\n"
      "exit: 0 done, 2 bad option, plant file or controller, 4 firmware answered no sample 3 times\n",
      kProgram, sim_options_help().c_str());
}

const fw_gains_t* find_design(const std::string& name) {
  for (unsigned i = 0; i < fw_n_designs; ++i)
    if (name == fw_designs[i]->name) return fw_designs[i];
  return nullptr;
}

std::string design_names() {
  std::string s = "passive";
  for (unsigned i = 0; i < fw_n_designs; ++i) s += std::string(", ") + fw_designs[i]->name;
  return s;
}

using Ring = MessageRing<4, 512>;

}  // namespace

int main(int argc, char** argv) {
  SimOptions opt;
  std::string controller, truth_csv, io_csv;
  bool list = false;
  try {
    parse_sim_options(argc, argv, opt, [&](const std::string& o, ArgCursor& args) {
      if (o == "--controller") controller = args.value(o);
      else if (o == "--truth-csv") truth_csv = args.value(o);
      else if (o == "--io-csv") io_csv = args.value(o);
      else if (o == "--list") list = true;
      else return false;
      return true;
    });
  } catch (const UsageError& e) {
    if (!list) {
      std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
      return kExitUsage;
    }
  }
  if (opt.help) {
    usage();
    return kExitOk;
  }
  if (list) {
    for (unsigned i = 0; i < fw_n_designs; ++i) std::printf("%s\n", fw_designs[i]->name);
    std::printf("passive\n");
    return kExitOk;
  }
  const fw_gains_t* gains = nullptr;
  if (controller.empty()) {
    std::fprintf(stderr, "%s: option --controller is required (%s)\n", kProgram, design_names().c_str());
    return kExitUsage;
  }
  if (controller != "passive" && !(gains = find_design(controller))) {
    std::fprintf(stderr, "%s: option --controller: unknown design '%s' (known: %s)\n", kProgram,
                 controller.c_str(), design_names().c_str());
    return kExitUsage;
  }

  std::unique_ptr<SimSession> session;
  try {
    session = std::make_unique<SimSession>(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return kExitUsage;
  }
  if (gains && gains->ny != session->plant().sensors.size()) {
    std::fprintf(stderr, "%s: design '%s' takes %u measurements but plant '%s' has %zu sensors\n", kProgram,
                 controller.c_str(), gains->ny, opt.plant_path.c_str(), session->plant().sensors.size());
    return kExitUsage;
  }
  if (!opt.dump_road_path.empty()) {
    try {
      dump_road(opt, *session);
      return kExitOk;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
      return kExitRuntime;
    }
  }

  FILE* truth_file = nullptr;
  if (!truth_csv.empty()) {
    truth_file = std::fopen(truth_csv.c_str(), "w");
    if (!truth_file) {
      std::fprintf(stderr, "%s: --truth-csv: cannot write '%s'\n", kProgram, truth_csv.c_str());
      return kExitRuntime;
    }
    const PlantModel& p = session->plant();
    std::fprintf(truth_file, "t");
    for (std::size_t i = 0; i < p.n_x(); ++i)
      std::fprintf(truth_file, ",%s%s", i < p.n_q() ? "q_" : "qd_", p.dof[i % p.n_q()].c_str());
    for (const auto& z : p.outputs) std::fprintf(truth_file, ",%s", z.name.c_str());
    for (const auto& a : p.actuators) std::fprintf(truth_file, ",force_%s", a.name.c_str());
    std::fprintf(truth_file, "\n");
  }

  FILE* io_file = nullptr;
  if (!io_csv.empty()) {
    io_file = std::fopen(io_csv.c_str(), "w");
    if (!io_file) {
      std::fprintf(stderr, "%s: --io-csv: cannot write '%s'\n", kProgram, io_csv.c_str());
      if (truth_file) std::fclose(truth_file);
      return kExitRuntime;
    }
  }

  fw_app_init(&g_app, gains);
  Ring to_fw, from_fw;
  PlantSample sample;
  float y[kMaxSensors] = {};
  damperctl_msgs_sensor_sample_t sensor_msg{}, sensor_rx{};
  damperctl_msgs_actuator_command_t command_msg{}, command_rx{};
  damperctl_msgs_plant_truth_t truth_msg{};
  fw_sample_t fw_sample{};
  fw_command_t fw_command{};

  RunSummary s;
  s.controller = controller;
  int rc = kExitOk, consecutive_missing = 0;
  const std::int64_t n = session->steps();
  const std::int64_t progress_every = std::llround(10.0 / session->period_s());
  const double wall0 = monotonic_s();
  for (std::int64_t k = 0; k < n; ++k) {
    session->observe(k, sample, y);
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
        }
      }
    }
    if (answered) {
      consecutive_missing = 0;
    } else {
      ++s.commands_missing;
      if (++consecutive_missing >= 3) {
        std::fprintf(stderr, "%s: firmware stopped answering (samples %lld..%lld)\n", kProgram,
                     static_cast<long long>(k - 2), static_cast<long long>(k));
        s.steps = k + 1;
        rc = kExitFirmwareStopped;
        break;
      }
    }
    if (truth_file) {
      session->fill_truth(k, sample, truth_msg);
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
  }
  s.wall_s = monotonic_s() - wall0;
  s.sim_s = static_cast<double>(s.steps) * session->period_s();
  if (io_file && std::fclose(io_file) != 0) {
    std::fprintf(stderr, "%s: --io-csv: error writing '%s'\n", kProgram, io_csv.c_str());
    if (rc == kExitOk) rc = kExitRuntime;
  }
  if (truth_file && std::fclose(truth_file) != 0) {
    std::fprintf(stderr, "%s: --truth-csv: error writing '%s'\n", kProgram, truth_csv.c_str());
    if (rc == kExitOk) rc = kExitRuntime;
  }
  print_summary(kProgram, s);
  if (!opt.summary_json_path.empty()) {
    try {
      write_summary_json(opt.summary_json_path, s);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
      if (rc == kExitOk) rc = kExitRuntime;
    }
  }
  return rc;
}
