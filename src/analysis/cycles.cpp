#include "analysis/cycles.hpp"

#include <algorithm>
#include <cmath>

namespace piezoflag::analysis {

double trapezoid_mean(std::span<const double> t, std::span<const double> y, double a, double b) {
  auto at = [&](double tt) {
    const auto it = std::upper_bound(t.begin(), t.end(), tt);
    const std::size_t j = std::clamp<std::size_t>(std::size_t(it - t.begin()), 1, t.size() - 1);
    const double w = (tt - t[j - 1]) / (t[j] - t[j - 1]);
    return y[j - 1] + std::clamp(w, 0.0, 1.0) * (y[j] - y[j - 1]);
  };
  double acc = 0, prev_t = a, prev_y = at(a);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] <= a) continue;
    if (t[k] >= b) break;
    acc += 0.5 * (prev_y + y[k]) * (t[k] - prev_t);
    prev_t = t[k];
    prev_y = y[k];
  }
  acc += 0.5 * (prev_y + at(b)) * (b - prev_t);
  return acc / (b - a);
}

void window_extrema(std::span<const double> t, std::span<const double> y, double a, double b,
                    double& lo, double& hi) {
  lo = INFINITY;
  hi = -INFINITY;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= a && t[k] <= b) {
      lo = std::min(lo, y[k]);
      hi = std::max(hi, y[k]);
    }
}

std::vector<double> level_crossings(std::span<const double> t, std::span<const double> y,
                                    double level, double h) {
  std::vector<double> c;
  bool armed = false;
  double last_pass = NAN;
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (y[k - 1] < level && y[k] >= level)
      last_pass = t[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1]);
    if (y[k] < level - h) armed = true;
    if (armed && y[k] > level + h && std::isfinite(last_pass)) {
      c.push_back(last_pass);
      armed = false;
    }
  }
  return c;
}

std::vector<Cycle> cycles_of(std::span<const double> t, std::span<const double> y,
                             const std::vector<double>& crossings) {
  std::vector<Cycle> out;
  for (std::size_t k = 0; k + 1 < crossings.size(); ++k) {
    Cycle c;
    c.t0 = crossings[k];
    c.t1 = crossings[k + 1];
    double lo, hi;
    window_extrema(t, y, c.t0, c.t1, lo, hi);
    c.p2p = hi - lo;
    c.mean = trapezoid_mean(t, y, c.t0, c.t1);
    out.push_back(c);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

} // namespace piezoflag::analysis
