#include "road.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>

#include <unsupported/Eigen/FFT>

#include "ground_motion.hpp"
#include "rng.hpp"

namespace damperctl::sim {

HumpRoad::HumpRoad(double speed_mps, double height_m, double length_m, double start_s)
    : speed_(speed_mps), height_(height_m), length_(length_m), start_m_(speed_mps * start_s) {
  if (!(length_m > 0.0)) throw std::invalid_argument("hump length must be > 0");
}

void HumpRoad::sample(double t, double offset_m, double& r, double& r_dot) const {
  const double u = (speed_ * t - offset_m - start_m_) / length_;  // [-] position over the hump
  if (u < 0.0 || u > 1.0) {
    r = 0.0;
    r_dot = 0.0;
    return;
  }
  const double w = 2.0 * M_PI * u;
  r = 0.5 * height_ * (1.0 - std::cos(w));
  r_dot = 0.5 * height_ * (2.0 * M_PI / length_) * speed_ * std::sin(w);
}

SineRoad::SineRoad(double speed_mps, double amplitude_m, double frequency_hz)
    : speed_(speed_mps), amplitude_(amplitude_m), omega_(2.0 * M_PI * frequency_hz) {}

void SineRoad::sample(double t, double offset_m, double& r, double& r_dot) const {
  const double tau = speed_ > 0.0 ? t - offset_m / speed_ : t;  // [s] time since this input started
  if (tau < 0.0) {
    r = 0.0;
    r_dot = 0.0;
    return;
  }
  r = amplitude_ * std::sin(omega_ * tau);
  r_dot = amplitude_ * omega_ * std::cos(omega_ * tau);
}

double iso8608_gd_n0(char iso_class) {
  if (iso_class < 'A' || iso_class > 'H')
    throw std::invalid_argument(std::string("ISO 8608 class must be A..H, got '") + iso_class + "'");
  return 16e-6 * std::pow(4.0, iso_class - 'A');
}

IsoRoad::IsoRoad(double speed_mps, char iso_class, double n_min, double n_max, std::uint64_t seed,
                 double length_needed_m, double fade_in_m)
    : speed_(speed_mps), fade_in_m_(fade_in_m) {
  if (!(fade_in_m >= 0.0)) throw std::invalid_argument("ISO fade-in length must be >= 0");
  const double gd0 = iso8608_gd_n0(iso_class);
  if (!(n_min > 0.0) || !(n_max > n_min))
    throw std::invalid_argument("ISO band needs 0 < n_min < n_max [cycles/m]");
  ds_ = 1.0 / (kPointsPerShortestWave * n_max);
  const double length_m = std::fmax(length_needed_m, kMinWavesOfLongest / n_min);
  n_grid_ = 4;  // power of two (fast real FFT), at least 4
  while (static_cast<double>(n_grid_) * ds_ < length_m && n_grid_ < kMaxGridPoints) n_grid_ *= 2;

  const double dn = frequency_step();
  const std::size_t half = n_grid_ / 2;
  first_index_ = static_cast<std::size_t>(std::ceil(n_min / dn - 1e-9));
  if (first_index_ < 1) first_index_ = 1;
  std::size_t last_index = static_cast<std::size_t>(std::floor(n_max / dn + 1e-9));
  if (last_index >= half) last_index = half - 1;  // strictly below Nyquist: real cosine bins only
  if (last_index < first_index_)
    throw std::invalid_argument("ISO band [n_min, n_max] holds no frequency of the road grid");

  Xoshiro256 rng(seed, kStreamRoad);
  std::vector<std::complex<double>> spectrum(half + 1), slope_spectrum(half + 1);
  for (std::size_t i = first_index_; i <= last_index; ++i) {
    const double n = static_cast<double>(i) * dn;
    const double gd = gd0 * (kIsoN0 / n) * (kIsoN0 / n);   // G_d(n) = G_d(n0) (n/n0)^-2
    const double amplitude = std::sqrt(2.0 * gd * dn);
    const double phase = 2.0 * M_PI * rng.uniform01();
    amplitude_.push_back(amplitude);
    phase_.push_back(phase);
    // Unscaled inverse real FFT of the half spectrum: x_k = sum_i 2 Re(X_i e^{j 2 pi i k / N}),
    // so X_i = A_i / 2 e^{j phi_i} gives A_i cos(2 pi n_i s_k + phi_i).
    spectrum[i] = std::polar(0.5 * amplitude, phase);
    slope_spectrum[i] = spectrum[i] * std::complex<double>(0.0, 2.0 * M_PI * n);
  }

  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::Unscaled);
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<double> profile(n_grid_), slope(n_grid_);
  fft.inv(profile.data(), spectrum.data(), static_cast<Eigen::DenseIndex>(n_grid_));
  fft.inv(slope.data(), slope_spectrum.data(), static_cast<Eigen::DenseIndex>(n_grid_));

  r0_ = profile[0];
  nodes_.resize(n_grid_ + 1);
  for (std::size_t k = 0; k < n_grid_; ++k) nodes_[k] = {profile[k] - r0_, slope[k]};
  nodes_[n_grid_] = nodes_[0];
}

void IsoRoad::profile(double s, double& r, double& slope) const {
  double u = s / ds_;
  const double n = static_cast<double>(n_grid_);
  if (u >= n) u = std::fmod(u, n);
  std::size_t i = static_cast<std::size_t>(u);
  if (i >= n_grid_) i = n_grid_ - 1;  // guards rounding at the wrap
  const double x = u - static_cast<double>(i);
  const Node& a = nodes_[i];
  const Node& b = nodes_[i + 1];
  // Cubic Hermite on (r, dr/ds) at both nodes.
  const double x2 = x * x, x3 = x2 * x;
  const double h00 = 2 * x3 - 3 * x2 + 1, h10 = x3 - 2 * x2 + x;
  const double h01 = -2 * x3 + 3 * x2, h11 = x3 - x2;
  r = h00 * a.r + h10 * ds_ * a.slope + h01 * b.r + h11 * ds_ * b.slope;
  const double d00 = 6 * x2 - 6 * x, d10 = 3 * x2 - 4 * x + 1, d11 = 3 * x2 - 2 * x;
  slope = (d00 * (a.r - b.r)) / ds_ + d10 * a.slope + d11 * b.slope;
}

void IsoRoad::sample(double t, double offset_m, double& r, double& r_dot) const {
  const double s = speed_ * t - offset_m;
  if (s < 0.0) {
    r = 0.0;
    r_dot = 0.0;
    return;
  }
  double slope;
  profile(s, r, slope);
  if (s < fade_in_m_) {
    // w(s) = (1 - cos(pi s / L)) / 2: r and dr/ds both start from 0.
    const double a = M_PI / fade_in_m_;
    const double w = 0.5 * (1.0 - std::cos(a * s)), dw = 0.5 * a * std::sin(a * s);
    slope = dw * r + w * slope;
    r *= w;
  }
  r_dot = speed_ * slope;
}

double IsoRoad::direct_sum(double s) const {
  const double dn = frequency_step();
  double sum = 0.0;
  for (std::size_t k = 0; k < amplitude_.size(); ++k) {
    const double n = static_cast<double>(first_index_ + k) * dn;
    sum += amplitude_[k] * std::cos(2.0 * M_PI * n * s + phase_[k]);
  }
  return sum - r0_;
}

double IsoRoad::band_variance() const {
  double v = 0.0;
  for (double a : amplitude_) v += 0.5 * a * a;
  return v;
}

bool parse_road_kind(const std::string& s, RoadKind& kind) {
  if (s == "hump") kind = RoadKind::hump;
  else if (s == "sine") kind = RoadKind::sine;
  else if (s == "iso") kind = RoadKind::iso;
  else if (s == "earthquake") kind = RoadKind::earthquake;
  else if (s == "flat") kind = RoadKind::flat;
  else return false;
  return true;
}

std::unique_ptr<Road> make_road(const RoadConfig& c) {
  switch (c.kind) {
    case RoadKind::hump:
      return std::make_unique<HumpRoad>(c.speed_mps, c.hump_height_m, c.hump_length_m, c.hump_start_s);
    case RoadKind::sine:
      return std::make_unique<SineRoad>(c.speed_mps, c.sine_amplitude_m, c.sine_frequency_hz);
    case RoadKind::iso:
      if (!(c.speed_mps > 0.0)) throw std::invalid_argument("the iso road needs a speed > 0");
      // +1 m: the last sub-step may look a little past the end of the drive.
      return std::make_unique<IsoRoad>(c.speed_mps, c.iso_class, c.iso_n_min, c.iso_n_max, c.seed,
                                       c.speed_mps * c.duration_s + 1.0, c.iso_fade_in_m);
    case RoadKind::flat:
      return std::make_unique<FlatRoad>();
    case RoadKind::earthquake:
      return std::make_unique<EarthquakeRoad>(
          read_ground_record(c.record_path, c.record_in_g ? kStandardGravity : 1.0), c.record_dt_s,
          c.time_scale);
  }
  throw std::invalid_argument("unknown road kind");
}

}  // namespace damperctl::sim
