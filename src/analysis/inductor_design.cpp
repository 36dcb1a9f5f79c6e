// The paper's inductor guideline (eqs 4.4-4.7); the derivations are in the header.
#include "analysis/inductor_design.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace piezoflag::analysis {

namespace {

void require_positive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(what) + " must be finite and > 0, got " +
                                std::to_string(v));
}

} // namespace

double damping_ratio(double beta, double omega0) {
  require_positive(beta, "beta");
  if (omega0 < 0.0 || !std::isfinite(omega0))
    throw std::invalid_argument("omega0 must be finite and >= 0, got " + std::to_string(omega0));
  if (omega0 == 0.0) return std::numeric_limits<double>::infinity();
  return 1.0 / (2.0 * beta * omega0);
}

double optimal_ratio_underdamped(double zeta) { return std::hypot(1.0, zeta) + zeta; }

double optimal_ratio_overdamped(double zeta) {
  // sqrt(1 + z^2) - z cancels for large z; its reciprocal form does not.
  return 1.0 / (std::hypot(1.0, zeta) + zeta);
}

double optimal_omega0(double beta, double omega) {
  require_positive(beta, "beta");
  require_positive(omega, "omega");
  return omega * std::sqrt(1.0 + 1.0 / (beta * omega));
}

InductorBand inductor_band(double beta, double omega_s) {
  require_positive(beta, "beta");
  require_positive(omega_s, "omega_s");
  return {1.0 / (2.0 * beta), kMaxOptimalRatio * omega_s};
}

InductorDesign design_inductor(double beta, double omega_s) {
  InductorDesign d;
  d.beta = beta;
  d.omega_s = omega_s;
  d.band = inductor_band(beta, omega_s);
  // The band's non-emptiness is the criterion (4.7) itself; deciding on the band keeps
  // the answer and the printed band consistent even at the last bit.
  d.inductor_helps = !d.band.empty();
  d.omega0_opt = optimal_omega0(beta, omega_s);
  d.zeta_opt = damping_ratio(beta, d.omega0_opt);
  d.ratio_opt = d.omega0_opt / omega_s;
  d.opt_in_band = d.band.omega0_min < d.omega0_opt && d.omega0_opt < d.band.omega0_max;
  return d;
}

double beta_from_si(const CircuitSI& c) {
  require_positive(c.resistance, "resistance");
  require_positive(c.capacitance, "capacitance");
  require_positive(c.length, "length");
  require_positive(c.speed, "speed");
  return c.resistance * c.capacitance * c.speed / c.length;
}

double inductance_for(double omega0, const CircuitSI& c) {
  require_positive(omega0, "omega0");
  require_positive(c.capacitance, "capacitance");
  require_positive(c.length, "length");
  require_positive(c.speed, "speed");
  const double w = omega0 / c.time_scale(); // rad/s
  return 1.0 / (w * w * c.capacitance);
}

double omega0_for(double inductance, const CircuitSI& c) {
  require_positive(inductance, "inductance");
  require_positive(c.capacitance, "capacitance");
  require_positive(c.length, "length");
  require_positive(c.speed, "speed");
  return c.time_scale() / std::sqrt(inductance * c.capacitance);
}

} // namespace piezoflag::analysis

namespace piezoflag::analysis {

namespace {
constexpr double kPiRect = 3.14159265358979323846;
} // namespace

namespace {
/// The SSHI formulas' gamma of an interface: -1 for the standard bridge.
double inversion_of(const std::string& interface, double inversion) {
  if (interface == "rectifier") return -1.0;
  if (interface == "sshi" || interface == "series_sshi") {
    if (!(inversion >= 0 && inversion < 1))
      throw std::invalid_argument("bridge_design: " + interface + " needs 0 <= inversion < 1");
    return inversion;
  }
  throw std::invalid_argument("bridge_design: interface must be rectifier, sshi, series_sshi or sece");
}
/// R_L C_e omega at the optimum: pi / (1 - gamma) for the parallel formulas (the standard
/// bridge at gamma = -1), pi (1 - gamma) / (2 (1 + gamma)) for series SSHI.
double optimum_load_omega(const std::string& interface, double inversion) {
  const double g = inversion_of(interface, inversion);
  return interface == "series_sshi" ? kPiRect * (1.0 - g) / (2.0 * (1.0 + g)) : kPiRect / (1.0 - g);
}
} // namespace

BridgeDesign bridge_design(const std::string& interface, double omega, double storage,
                           double inversion) {
  if (!(omega > 0) || !(storage > 0) || !std::isfinite(omega) || !std::isfinite(storage))
    throw std::invalid_argument("bridge_design: need omega > 0 and storage > 0");
  BridgeDesign d;
  d.interface = interface;
  d.omega = omega;
  d.storage = storage;
  if (interface == "sece") {
    d.gain = 4.0;
    return d;
  }
  const double g = inversion_of(interface, inversion);
  const bool series = interface == "series_sshi";
  d.inversion = interface == "rectifier" ? 0.0 : g;
  d.load_beta_opt = optimum_load_omega(interface, inversion) / omega;
  d.ripple = kPiRect / (omega * d.load_beta_opt * storage); // pi / (omega R_L C_s)
  d.gain = series ? (1.0 + g) / (1.0 - g) : 2.0 / (1.0 - g);
  return d;
}

double bridge_power_fraction(const std::string& interface, double r) {
  if (interface == "sece") {
    if (!(r > 0)) throw std::invalid_argument("bridge_power_fraction: need r > 0");
    return 1.0;
  }
  inversion_of(interface, 0.0);
  if (!(r > 0)) throw std::invalid_argument("bridge_power_fraction: need r > 0");
  return 4.0 * r / ((1.0 + r) * (1.0 + r));
}

double bridge_resistance_si(const std::string& interface, double omega_si, double capacitance,
                            double inversion) {
  if (!(omega_si > 0) || !(capacitance > 0))
    throw std::invalid_argument("bridge_resistance_si: need omega > 0 and capacitance > 0");
  return optimum_load_omega(interface, inversion) / (omega_si * capacitance);
}

} // namespace piezoflag::analysis
