#include "batch.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "plant_file.hpp"

namespace damperctl::sim {

using nlohmann::json;

SosFilter::SosFilter(std::vector<std::array<double, 6>> sos) : sos_(std::move(sos)), z_(sos_.size(), {0.0, 0.0}) {
  for (auto& s : sos_) {
    const double a0 = s[3];
    for (auto& c : s) c /= a0;
  }
}

double SosFilter::step(double x) {
  for (std::size_t i = 0; i < sos_.size(); ++i) {
    const auto& s = sos_[i];
    auto& z = z_[i];
    const double y = s[0] * x + z[0];
    z[0] = s[1] * x - s[4] * y + z[1];
    z[1] = s[2] * x - s[5] * y;
    x = y;
  }
  return x;
}

RunStats::RunStats(const PlantModel& plant, const std::vector<FilterSpec>& filters, std::int64_t steps,
                   double rate, double final_seconds)
    : final_s(final_seconds), rate_hz(rate) {
  for (const auto& o : plant.outputs) output_names.push_back(o.name);
  for (const auto& a : plant.actuators) {
    actuator_names.push_back(a.name);
    const auto v = a.params.find("v_max");
    v_max_.push_back(a.type == "mr_damper" && v != a.params.end() ? v->second : HUGE_VAL);
  }
  outputs.resize(output_names.size());
  forces.resize(actuator_names.size());
  // samples t_k = k / rate >= t_end - final_s, t_end = steps / rate (the run's duration)
  final_from_ = steps - static_cast<std::int64_t>(std::llround(final_s * rate));
  if (final_from_ < 0) final_from_ = 0;
  for (const auto& f : filters)
    for (const auto& name : f.outputs) {
      std::size_t i = 0;
      while (i < output_names.size() && output_names[i] != name) ++i;
      if (i == output_names.size())
        throw UsageError("filter \"" + f.name + "\": plant '" + plant.name + "' has no output '" + name + "'");
      Filtered flt{f.name, name, i, SosFilter(f.sos), 0.0, 0.0, 0.0, 0, 1, {}, 0.0};
      flt.window = std::max<std::int64_t>(1, std::llround(f.running_rms_s * rate));
      flt.ring.assign(static_cast<std::size_t>(flt.window), 0.0);
      filtered.push_back(std::move(flt));
    }
}

namespace {
inline double logged(double v) { return static_cast<double>(static_cast<float>(v)); }

inline void accumulate(RunStats::Signal& s, double v, bool final) {
  s.sum += v;
  s.sum_sq += v * v;
  const double a = std::fabs(v);
  if (a > s.peak || std::isnan(v)) s.peak = a;
  ++s.n;
  if (final) s.final_sum += v, ++s.final_n;
}
}  // namespace

void RunStats::add_command(const float* voltage, int n) {
  for (std::size_t i = 0; i < forces.size() && static_cast<int>(i) < n; ++i) {
    double v = static_cast<double>(voltage[i]);
    v = v > v_max_[i] ? v_max_[i] : (v > 0.0 ? v : 0.0);
    forces[i].voltage_sq_sum += v * v;
    ++forces[i].voltage_n;
  }
}

void RunStats::add(std::int64_t k, const double* z, const double* force, const double* power) {
  const bool final = k >= final_from_;
  for (std::size_t i = 0; i < outputs.size(); ++i) accumulate(outputs[i], logged(z[i]), final);
  for (std::size_t i = 0; i < forces.size(); ++i) {
    accumulate(forces[i], logged(force[i]), final);
    if (power) {
      const double p = logged(power[i]);
      RunStats::Signal& f = forces[i];
      f.power_sum += p;
      f.power_sum_sq += p * p;
      if (std::fabs(p) > f.power_peak || std::isnan(p)) f.power_peak = std::fabs(p);
      if (p > 0.0) f.power_pos_sum += p;
    }
  }
  for (auto& f : filtered) {
    const double y = f.sos.step(logged(z[f.index]));
    const double y2 = y * y;
    // the cumulative sum of squares c_{n+1} = c_n + y_n^2 (sequential, as numpy.cumsum); the ring
    // slot n % window holds c_{n+1-window} (stored at sample n - window; 0 before a full window)
    const std::size_t slot = static_cast<std::size_t>(f.n % f.window);
    const double back = f.ring[slot];
    f.sum_sq += y2;
    f.sum_4 += y2 * y2;
    f.ring[slot] = f.sum_sq;
    const double a = std::fabs(y);
    if (a > f.peak || std::isnan(y)) f.peak = a;
    ++f.n;
    if (f.n >= f.window) {
      const double w = f.sum_sq - back;
      if (w > f.max_window_sq || std::isnan(w)) f.max_window_sq = w;
    }
  }
}

namespace {

thread_local std::string g_job_id = "null";  // id of the job being parsed, for its errors

[[noreturn]] void bad(std::size_t line_no, const std::string& key, const std::string& what) {
  throw BatchJobError("job line " + std::to_string(line_no) + ": key \"" + key + "\": " + what, g_job_id);
}

std::string show(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

double positive_number(const json& v, std::size_t line_no, const std::string& key) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0.0))
    bad(line_no, key, "expected a number > 0, got " + show(v));
  return v.get<double>();
}

}  // namespace

BatchJob parse_batch_job(const std::string& line, std::size_t line_no) {
  json doc;
  g_job_id = "null";
  try {
    doc = json::parse(line);
  } catch (const json::exception& e) {
    throw BatchJobError("job line " + std::to_string(line_no) + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object()) throw BatchJobError("job line " + std::to_string(line_no) + ": not a JSON object");
  BatchJob job;
  if (doc.contains("id")) job.id_json = doc["id"].dump();
  g_job_id = job.id_json;
  static const char* known[] = {"id", "args", "plant", "filters", "final_s", "timeout_s"};
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) bad(line_no, it.key(), "unknown key (known: id, args, plant, filters, final_s, timeout_s)");
  }
  if (!doc.contains("args") || !doc["args"].is_array()) bad(line_no, "args", "missing or not an array of strings");
  for (std::size_t i = 0; i < doc["args"].size(); ++i) {
    const json& a = doc["args"][i];
    if (!a.is_string()) bad(line_no, "args[" + std::to_string(i) + "]", "expected a string, got " + show(a));
    job.args.push_back(a.get<std::string>());
  }
  if (doc.contains("plant")) {
    if (!doc["plant"].is_object()) bad(line_no, "plant", "expected a plant file object, got " + show(doc["plant"]));
    for (const auto& a : job.args)
      if (a == "--plant" || a.rfind("--plant=", 0) == 0) bad(line_no, "plant", "given inline and as --plant in args");
    try {
      job.plant = parse_plant_json(doc["plant"].dump(), "job line " + std::to_string(line_no) + " \"plant\"");
    } catch (const PlantFileError& e) {
      throw BatchJobError(e.what(), job.id_json);
    }
    job.has_plant = true;
  }
  if (doc.contains("final_s")) job.final_s = positive_number(doc["final_s"], line_no, "final_s");
  if (doc.contains("timeout_s")) job.timeout_s = positive_number(doc["timeout_s"], line_no, "timeout_s");
  if (doc.contains("filters")) {  // {name: {sos, outputs, running_rms_s (optional, default 1 s)}}
    const json& fs = doc["filters"];
    if (!fs.is_object()) bad(line_no, "filters", "expected an object {name: {sos, outputs}}, got " + show(fs));
    for (auto it = fs.begin(); it != fs.end(); ++it) {
      const std::string key = "filters." + it.key();
      const json& f = it.value();
      if (!f.is_object() || !f.contains("sos") || !f.contains("outputs"))
        bad(line_no, key, "expected {\"sos\": [[b0, b1, b2, a0, a1, a2], ...], \"outputs\": [names]}");
      FilterSpec spec;
      spec.name = it.key();
      const json& sos = f["sos"];
      if (!sos.is_array() || sos.empty()) bad(line_no, key + ".sos", "expected a non-empty array of sections");
      for (std::size_t i = 0; i < sos.size(); ++i) {
        const std::string sk = key + ".sos[" + std::to_string(i) + "]";
        if (!sos[i].is_array() || sos[i].size() != 6) bad(line_no, sk, "expected 6 numbers [b0, b1, b2, a0, a1, a2]");
        std::array<double, 6> s{};
        for (std::size_t j = 0; j < 6; ++j) {
          if (!sos[i][j].is_number() || !std::isfinite(sos[i][j].get<double>()))
            bad(line_no, sk, "expected finite numbers, got " + show(sos[i]));
          s[j] = sos[i][j].get<double>();
        }
        if (s[3] == 0.0) bad(line_no, sk, "a0 is 0");
        spec.sos.push_back(s);
      }
      for (auto kt = f.begin(); kt != f.end(); ++kt)
        if (kt.key() != "sos" && kt.key() != "outputs" && kt.key() != "running_rms_s")
          bad(line_no, key + "." + kt.key(), "unknown key (known: sos, outputs, running_rms_s)");
      if (f.contains("running_rms_s")) spec.running_rms_s = positive_number(f["running_rms_s"], line_no, key + ".running_rms_s");
      const json& outs = f["outputs"];
      if (!outs.is_array()) bad(line_no, key + ".outputs", "expected an array of output names");
      for (const auto& o : outs) {
        if (!o.is_string()) bad(line_no, key + ".outputs", "expected output names, got " + show(o));
        spec.outputs.push_back(o.get<std::string>());
      }
      job.filters.push_back(std::move(spec));
    }
  }
  return job;
}

namespace {

// NaN and infinities are not JSON: null.
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json signal_json(const RunStats::Signal& s) {
  const double n = static_cast<double>(s.n);
  return {{"rms", s.n ? num(std::sqrt(s.sum_sq / n)) : json(nullptr)},
          {"peak", s.n ? num(s.peak) : json(nullptr)},
          {"mean", s.n ? num(s.sum / n) : json(nullptr)},
          {"final", s.final_n ? num(s.final_sum / static_cast<double>(s.final_n)) : json(nullptr)}};
}

// Statistics of a weighted output: rms, peak |.|, VDV (sum y^4 / rate)^(1/4), MTVV (largest running
// RMS over the window; a run shorter than the window: the RMS over the run scaled to the window).
json filtered_json(const RunStats::Filtered& f, double rate_hz) {
  if (!f.n) return {{"rms", nullptr}, {"peak", nullptr}, {"vdv", nullptr}, {"mtvv", nullptr}};
  const double n = static_cast<double>(f.n), w = static_cast<double>(f.window);
  const double mtvv = f.n >= f.window ? std::sqrt(std::fmax(f.max_window_sq, 0.0) / w)
                                      : std::sqrt(f.sum_sq / rate_hz / (w / rate_hz));
  return {{"rms", num(std::sqrt(f.sum_sq / n))}, {"peak", num(f.peak)},
          {"vdv", num(std::pow(f.sum_4 / rate_hz, 0.25))}, {"mtvv", num(mtvv)}};
}

}  // namespace

std::string format_batch_result(const BatchResult& r) {
  json out = json::object();
  out["id"] = json::parse(r.id_json);
  out["status"] = r.status;
  out["exit_code"] = r.exit_code;
  out["message"] = r.message;
  out["steps"] = r.summary.steps;
  out["commands_missing"] = r.summary.commands_missing;
  out["commands_invalid"] = r.summary.commands_invalid;
  out["sim_s"] = num(r.summary.sim_s);
  out["wall_s"] = num(r.summary.wall_s);
  out["controller"] = r.summary.controller;
  out["speed_mps"] = r.speed_mps > 0.0 ? num(r.speed_mps) : json(nullptr);
  if (r.summary.fw_faults >= 0)
    out["supervisor"] = {{"state", r.summary.fw_state}, {"faults", r.summary.fw_faults},
                         {"fault_reason", r.summary.fw_fault_reason}};
  if (r.stats) {
    const RunStats& s = *r.stats;
    json outputs = json::object(), forces = json::object(), filtered = json::object(), fstats = json::object();
    for (std::size_t i = 0; i < s.outputs.size(); ++i) outputs[s.output_names[i]] = signal_json(s.outputs[i]);
    for (std::size_t i = 0; i < s.forces.size(); ++i) {
      json f = signal_json(s.forces[i]);
      const RunStats::Signal& fi = s.forces[i];
      const double n = static_cast<double>(fi.n);
      f["energy"] = fi.n ? num(fi.power_sum * (1.0 / s.rate_hz)) : json(nullptr);
      f["power_rms"] = fi.n ? num(std::sqrt(fi.power_sum_sq / n)) : json(nullptr);
      f["power_peak"] = fi.n ? num(fi.power_peak) : json(nullptr);
      f["power_positive_mean"] = fi.n ? num(fi.power_pos_sum / n) : json(nullptr);
      f["voltage_sq_mean"] =
          fi.voltage_n ? num(fi.voltage_sq_sum / static_cast<double>(fi.voltage_n)) : num(0.0);
      forces[s.actuator_names[i]] = f;
    }
    for (const auto& f : s.filtered) {
      if (!filtered.contains(f.filter)) filtered[f.filter] = json::object(), fstats[f.filter] = json::object();
      filtered[f.filter][f.output] = f.n ? num(std::sqrt(f.sum_sq / static_cast<double>(f.n))) : json(nullptr);
      fstats[f.filter][f.output] = filtered_json(f, s.rate_hz);
    }
    out["final_s"] = s.final_s;
    out["outputs"] = outputs;
    out["forces"] = forces;
    out["filtered"] = filtered;
    out["filtered_stats"] = fstats;
  }
  return out.dump();
}

}  // namespace damperctl::sim
