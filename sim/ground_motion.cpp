#include "ground_motion.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace damperctl::sim {

std::vector<double> parse_ground_record(const std::string& text, const std::string& source, double to_si) {
  std::vector<double> values;
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    for (char& c : line)
      if (c == ',' || c == '\r' || c == '\t') c = ' ';
    std::istringstream items(line);
    std::string item;
    while (items >> item) {
      errno = 0;
      char* stop = nullptr;
      const double v = std::strtod(item.c_str(), &stop);
      if (*stop != '\0' || errno == ERANGE || !std::isfinite(v))
        throw RecordFileError("record file '" + source + "': line " + std::to_string(line_no) + ": '" + item +
                              "' is not a finite number");
      values.push_back(v * to_si);
    }
  }
  if (values.size() < 2)
    throw RecordFileError("record file '" + source + "': " + std::to_string(values.size()) +
                          " values, a record needs at least 2");
  return values;
}

std::vector<double> read_ground_record(const std::string& path, double to_si) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RecordFileError("record file '" + path + "': cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_ground_record(text.str(), path, to_si);
}

EarthquakeRoad::EarthquakeRoad(std::vector<double> record, double record_dt_s, double time_scale)
    : record_(std::move(record)) {
  if (!(record_dt_s > 0.0) || !std::isfinite(record_dt_s)) throw std::invalid_argument("record dt must be > 0");
  if (!(time_scale > 0.0) || !std::isfinite(time_scale)) throw std::invalid_argument("time scale must be > 0");
  if (record_.size() < 2) throw std::invalid_argument("a ground record needs at least 2 samples");
  inv_step_ = 1.0 / (record_dt_s * time_scale);
  scaled_length_ = static_cast<double>(record_.size() - 1) * record_dt_s * time_scale;
}

double EarthquakeRoad::ground_acceleration(double t) const {
  const double u = t * inv_step_;  // [samples]
  if (!(u >= 0.0)) return 0.0;
  const double last = static_cast<double>(record_.size() - 1);
  if (u >= last) return u == last ? record_.back() : 0.0;
  const std::size_t i = static_cast<std::size_t>(u);
  const double w = u - static_cast<double>(i);
  return record_[i] + w * (record_[i + 1] - record_[i]);
}

double EarthquakeRoad::peak_abs() const {
  double m = 0.0;
  for (double v : record_) m = std::fmax(m, std::fabs(v));
  return m;
}

}  // namespace damperctl::sim
