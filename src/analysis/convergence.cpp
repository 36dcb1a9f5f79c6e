#include "analysis/convergence.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace piezoflag::analysis {

std::string to_string(ConvergenceKind k) {
  switch (k) {
  case ConvergenceKind::Monotone: return "monotone";
  case ConvergenceKind::Oscillatory: return "oscillatory";
  case ConvergenceKind::Divergent: return "divergent";
  case ConvergenceKind::Exact: return "exact";
  }
  return "divergent";
}

namespace {

// Celik et al.'s fixed point for the order with unequal ratios; converges in a few steps
// for the ratios a study uses (1.1 .. 4).
double observed_order(double e21, double e32, double r21, double r32) {
  const double s = (e32 / e21) > 0 ? 1.0 : -1.0;
  const double lead = std::log(std::abs(e32 / e21));
  double p = std::abs(lead) / std::log(r21);
  for (int it = 0; it < 100; ++it) {
    const double num = std::pow(r21, p) - s, den = std::pow(r32, p) - s;
    const double q = (num > 0 && den > 0) ? std::log(num / den) : 0.0;
    const double next = std::abs(lead + q) / std::log(r21);
    if (std::abs(next - p) < 1e-12 * std::max(1.0, p)) return next;
    p = next;
  }
  return p;
}

} // namespace

ConvergenceEstimate three_level_estimate(double h1, double f1, double h2, double f2, double h3,
                                         double f3, double safety) {
  if (!(h1 > 0 && h1 < h2 && h2 < h3))
    throw std::invalid_argument("three_level_estimate: needs 0 < h1 < h2 < h3");
  ConvergenceEstimate est;
  const double e21 = f2 - f1, e32 = f3 - f2;
  const double r21 = h2 / h1, r32 = h3 / h2;
  const double size = std::max({std::abs(f1), std::abs(f2), std::abs(f3)});
  const double noise = 1e-14 * size;
  if (std::abs(e21) <= noise && std::abs(e32) <= noise) {
    est.kind = ConvergenceKind::Exact;
    est.extrapolated = f1;
    est.band = 0.0;
    est.gci_fine = 0.0;
    return est;
  }
  if (std::abs(e32) <= noise) { // the coarse pair agrees and the fine one does not
    est.kind = ConvergenceKind::Divergent;
    return est;
  }
  const double R = e21 / e32;
  est.ratio_of_differences = R;
  if (std::abs(R) >= std::log(r21) / std::log(r32)) {
    est.kind = ConvergenceKind::Divergent;
    return est;
  }
  if (std::abs(e21) <= noise) { // converged at the medium level already
    est.kind = ConvergenceKind::Monotone;
    est.extrapolated = f1;
    est.band = 0.0;
    est.gci_fine = 0.0;
    return est;
  }
  est.order = observed_order(e21, e32, r21, r32);
  if (R < 0) {
    est.kind = ConvergenceKind::Oscillatory;
    const double hi = std::max({f1, f2, f3}), lo = std::min({f1, f2, f3});
    est.band = safety * 0.5 * (hi - lo);
    return est;
  }
  est.kind = ConvergenceKind::Monotone;
  const double rp = std::pow(r21, *est.order);
  est.extrapolated = f1 + (f1 - f2) / (rp - 1);
  est.band = safety * std::abs(e21) / (rp - 1);
  if (f1 != 0) est.gci_fine = *est.band / std::abs(f1);
  return est;
}

ConvergenceEstimate two_level_estimate(double h1, double f1, double h2, double f2, double p) {
  if (!(h1 > 0 && h1 < h2) || !(p > 0) || !std::isfinite(f1) || !std::isfinite(f2))
    throw std::invalid_argument("two_level_estimate: need 0 < h1 < h2, p > 0 and finite values");
  ConvergenceEstimate est;
  est.kind = ConvergenceKind::Monotone;
  est.order = p;
  const double rp = std::pow(h2 / h1, p);
  est.extrapolated = f1 + (f1 - f2) / (rp - 1);
  est.band = kTwoGridSafetyFactor * std::abs(f2 - f1) / (rp - 1);
  if (f1 != 0) est.gci_fine = *est.band / std::abs(f1);
  return est;
}

} // namespace piezoflag::analysis
