// damperctl-mr-char: the MR damper of a plant file alone under an imposed sinusoidal stroke,
// one run per voltage (thesis figs. 5.7-5.8; Spencer, Dyke, Sain & Carlson 1997).
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "actuator.hpp"
#include "mr_characterize.hpp"
#include "plant_file.hpp"
#include "sim_app.hpp"

using namespace damperctl::sim;

namespace {

constexpr const char* kProgram = "damperctl-mr-char";

void usage() {
  std::printf(
      "usage: %s --plant FILE [--actuator 0] [--amplitude 0.015] [--frequency 2.5]\n"
      "       [--voltages 0,0.75,1.5,2.25] [--cycles 3] [--dt 1e-5] [--sample 1e-3] --csv OUT.csv\n"
      "Drives the stroke of the plant file's mr_damper actuator alone, x = A sin(2 pi f t), at each\n"
      "constant voltage (the voltage filter settled before the drive starts) and writes CSV\n"
      "voltage,t,x,x_dot,force every --sample s of the last cycle (t from the start of the drive;\n"
      "force = Spencer F [N], damper convention: resisting extension, accumulator preload k1 x0\n"
      "removed). Prints, per voltage, the force range and the energy dissipated over the last cycle.\n\n"
      "  --actuator N          index into the plant file's actuators (default 0)\n"
      "  --amplitude A         [m] (default 0.015)\n"
      "  --frequency F         [Hz] (default 2.5)\n"
      "  --voltages V,V,...    [V] (default 0,0.75,1.5,2.25; clamped to [0, v_max])\n"
      "  --cycles N            cycles per voltage (default 3)\n"
      "  --dt S                [s] largest RK4 step (default 1e-5)\n"
      "  --sample S            [s] output interval (default 1e-3; a cycle must be whole intervals)\n"
      "  --csv FILE            output (omit: summary only)\n"
      "  --all-cycles          every cycle, with a column cycle (0-based)\n"
      "  --with-preload        force = c1 y_dot + k1 (x - x0), the published F with the preload\n"
      "  --summary-json FILE   {voltages, force_min, force_max, peak_force, energy_j}\n\n"
      "exit: 0 done, 2 bad option or plant file (or the actuator is not an mr_damper), 1 I/O error\n",
      kProgram);
}

std::vector<double> parse_list(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(parse_number(option, item));
  if (out.empty()) throw UsageError("option " + option + ": no values in '" + text + "'");
  return out;
}

struct Options {
  std::string plant, csv, summary_json;
  long long actuator = 0;
  MrDrive drive;
  std::vector<double> voltages = {0.0, 0.75, 1.5, 2.25};
  bool all_cycles = false, with_preload = false, help = false;
};

Options parse(int argc, char** argv) {
  Options o;
  ArgCursor args(argc, argv);
  while (!args.done()) {
    std::string opt = args.next();
    if (opt.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + opt + "'");
    const auto eq = opt.find('=');
    if (eq != std::string::npos) {
      args.set_inline_value(opt.substr(eq + 1));
      opt = opt.substr(0, eq);
    }
    auto positive = [&](double& dst) {
      dst = parse_number(opt, args.value(opt));
      if (!(dst > 0.0)) throw UsageError("option " + opt + ": must be > 0");
    };
    if (opt == "--help") o.help = true;
    else if (opt == "--plant") o.plant = args.value(opt);
    else if (opt == "--csv") o.csv = args.value(opt);
    else if (opt == "--summary-json") o.summary_json = args.value(opt);
    else if (opt == "--actuator") {
      o.actuator = parse_integer(opt, args.value(opt));
      if (o.actuator < 0) throw UsageError("option --actuator: must be >= 0");
    } else if (opt == "--amplitude") positive(o.drive.amplitude_m);
    else if (opt == "--frequency") positive(o.drive.frequency_hz);
    else if (opt == "--dt") positive(o.drive.dt_s);
    else if (opt == "--sample") positive(o.drive.sample_s);
    else if (opt == "--cycles") {
      const long long n = parse_integer(opt, args.value(opt));
      if (n < 1 || n > 1000) throw UsageError("option --cycles: must be 1..1000");
      o.drive.cycles = static_cast<int>(n);
    } else if (opt == "--voltages") {
      o.voltages = parse_list(opt, args.value(opt));
      for (double v : o.voltages)
        if (v < 0.0) throw UsageError("option --voltages: negative voltage");
    } else if (opt == "--all-cycles") o.all_cycles = true;
    else if (opt == "--with-preload") o.with_preload = true;
    else throw UsageError("unknown option '" + opt + "' (see --help)");
    if (args.has_inline_value()) throw UsageError("option " + opt + " takes no value");
  }
  if (!o.help && o.plant.empty()) throw UsageError("option --plant is required");
  if (o.drive.dt_s > o.drive.sample_s) throw UsageError("option --dt: must not exceed --sample");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::unique_ptr<MrDamper> damper;
  try {
    o = parse(argc, argv);
    if (o.help) {
      usage();
      return kExitOk;
    }
    const PlantModel p = read_plant_file(o.plant);
    if (static_cast<std::size_t>(o.actuator) >= p.n_a())
      throw UsageError("option --actuator: " + std::to_string(o.actuator) + " but plant '" + o.plant + "' has " +
                       std::to_string(p.n_a()) + " actuator(s)");
    const ActuatorSpec& spec = p.actuators[static_cast<std::size_t>(o.actuator)];
    if (spec.type != "mr_damper")
      throw UsageError("option --actuator: actuator " + std::to_string(o.actuator) + " (\"" + spec.name + "\") of '" +
                       o.plant + "' is " + spec.type + ", not mr_damper");
    damper = std::make_unique<MrDamper>(mr_params(spec));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return kExitUsage;
  }

  FILE* csv = nullptr;
  if (!o.csv.empty()) {
    csv = std::fopen(o.csv.c_str(), "w");
    if (!csv) {
      std::fprintf(stderr, "%s: --csv: cannot write '%s'\n", kProgram, o.csv.c_str());
      return kExitRuntime;
    }
    std::fprintf(csv, o.all_cycles ? "voltage,t,x,x_dot,force,cycle\n" : "voltage,t,x,x_dot,force\n");
  }
  const MrParams& mp = damper->params();
  const double preload = o.with_preload ? -mp.k1 * mp.x0 : 0.0;  // F = ... + k1 (x - x0)
  std::vector<MrCharacterization> results;
  for (double v : o.voltages) {
    MrDrive d = o.drive;
    d.voltage = v;
    try {
      results.push_back(characterize_mr(*damper, d));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
      if (csv) std::fclose(csv);
      return kExitUsage;
    }
    const MrCharacterization& r = results.back();
    if (v > mp.v_max) std::fprintf(stderr, "%s: note: %.4g V clamped to v_max = %.4g V\n", kProgram, v, mp.v_max);
    std::printf("voltage %.4g V: force %.1f .. %.1f N (peak %.1f N), dissipated %.4f J per cycle%s\n", v,
                r.force_min + preload, r.force_max + preload,
                std::fmax(std::fabs(r.force_min + preload), std::fabs(r.force_max + preload)), r.energy_j,
                o.with_preload ? " (preload included)" : "");
    if (csv) {
      const std::size_t first = o.all_cycles ? 0 : r.last_cycle_first;
      for (std::size_t i = first; i < r.samples.size(); ++i) {
        const MrSample& s = r.samples[i];
        std::fprintf(csv, "%.6g,%.9g,%.9e,%.9e,%.9e", v, s.t, s.x, s.x_dot, s.force + preload);
        if (o.all_cycles) std::fprintf(csv, ",%d", s.cycle);
        std::fputc('\n', csv);
      }
    }
  }
  if (csv) {
    const bool ok = std::ferror(csv) == 0;
    if (std::fclose(csv) != 0 || !ok) {
      std::fprintf(stderr, "%s: --csv: error writing '%s'\n", kProgram, o.csv.c_str());
      return kExitRuntime;
    }
  }
  if (!o.summary_json.empty()) {
    FILE* f = std::fopen(o.summary_json.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "%s: --summary-json: cannot write '%s'\n", kProgram, o.summary_json.c_str());
      return kExitRuntime;
    }
    auto list = [&](const char* key, auto get, bool last = false) {
      std::fprintf(f, "\"%s\": [", key);
      for (std::size_t i = 0; i < results.size(); ++i) std::fprintf(f, "%s%.9g", i ? ", " : "", get(i));
      std::fprintf(f, "]%s", last ? "" : ", ");
    };
    std::fprintf(f, "{\"amplitude_m\": %.9g, \"frequency_hz\": %.9g, \"preload_included\": %s, ", o.drive.amplitude_m,
                 o.drive.frequency_hz, o.with_preload ? "true" : "false");
    list("voltages", [&](std::size_t i) { return o.voltages[i]; });
    list("force_min", [&](std::size_t i) { return results[i].force_min + preload; });
    list("force_max", [&](std::size_t i) { return results[i].force_max + preload; });
    list("peak_force", [&](std::size_t i) {
      return std::fmax(std::fabs(results[i].force_min + preload), std::fabs(results[i].force_max + preload));
    });
    list("energy_j", [&](std::size_t i) { return results[i].energy_j; }, true);
    std::fprintf(f, "}\n");
    const bool ok = std::ferror(f) == 0;
    if (std::fclose(f) != 0 || !ok) {
      std::fprintf(stderr, "%s: --summary-json: error writing '%s'\n", kProgram, o.summary_json.c_str());
      return kExitRuntime;
    }
  }
  return kExitOk;
}
