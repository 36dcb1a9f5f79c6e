#include "analysis/settle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "analysis/cycles.hpp"
#include "analysis/response_mode.hpp"
#include "analysis/time_series.hpp"

namespace piezoflag::analysis {

namespace {

/// Mean and standard error (std / sqrt(n)) of values.
struct MeanSe {
  double mean = 0, se = 0;
};
MeanSe mean_se(const std::vector<double>& v) {
  MeanSe r;
  for (double x : v)
    r.mean += x;
  r.mean /= double(v.size());
  if (v.size() < 2) return r;
  double var = 0;
  for (double x : v)
    var += (x - r.mean) * (x - r.mean);
  r.se = std::sqrt(var / double(v.size() - 1) / double(v.size()));
  return r;
}

/// Per-cycle period, p2p, mean and Cp of cycles [first, first + n).
struct CycleValues {
  std::vector<double> period, p2p, mean, cp;
};
CycleValues values_of(std::span<const double> t, std::span<const double> w_r,
                      const std::vector<Cycle>& cyc, std::size_t first, std::size_t n) {
  CycleValues v;
  for (std::size_t k = first; k < first + n; ++k) {
    v.period.push_back(cyc[k].period());
    v.p2p.push_back(cyc[k].p2p);
    v.mean.push_back(cyc[k].mean);
    v.cp.push_back(window_average_rate(t, w_r, cyc[k].t0, cyc[k].t1));
  }
  return v;
}

/// The statistics of cycles [first, first + n) of `cyc`.
WindowStats cycle_window(std::span<const double> t, std::span<const double> y,
                         std::span<const double> w_r, const std::vector<Cycle>& cyc,
                         std::size_t first, std::size_t n, double rest_y) {
  WindowStats w;
  w.t_begin = cyc[first].t0;
  w.t_end = cyc[first + n - 1].t1;
  w.cycles = int(n);
  const CycleValues v = values_of(t, w_r, cyc, first, n);
  const std::vector<double>& period = v.period;
  const MeanSe T = mean_se(period), P = mean_se(v.p2p), M = mean_se(v.mean), C = mean_se(v.cp);
  w.omega = 2 * std::numbers::pi / T.mean;
  w.omega_se = w.omega * T.se / T.mean;
  w.p2p = P.mean, w.p2p_se = P.se;
  w.mean = M.mean, w.mean_se = M.se;
  // The window's Cp is its work over its span (cycles weighted by their length); the
  // spread of the cycles' rates gives its error.
  w.cp = window_average_rate(t, w_r, w.t_begin, w.t_end);
  w.cp_se = C.se;
  double lo, hi;
  window_extrema(t, y, w.t_begin, w.t_end, lo, hi);
  double spread = 0;
  for (double p : period)
    spread += (p - T.mean) * (p - T.mean);
  ModeInputs mi;
  mi.periods = int(n);
  mi.p2p = hi - lo;
  mi.mean = w.mean - rest_y;
  mi.period_spread = std::sqrt(spread / double(n)) / T.mean;
  w.mode = classify_mode(mi);
  return w;
}

/// A still tip's window [a, b]: its mean, p2p and Cp, no standard errors.
WindowStats still_window(std::span<const double> t, std::span<const double> y,
                         std::span<const double> w_r, double a, double b, double rest_y) {
  WindowStats w;
  w.t_begin = a, w.t_end = b;
  double lo, hi;
  window_extrema(t, y, a, b, lo, hi);
  w.p2p = hi - lo;
  w.mean = trapezoid_mean(t, y, a, b);
  w.cp = window_average_rate(t, w_r, a, b);
  ModeInputs mi;
  mi.p2p = w.p2p;
  mi.mean = w.mean - rest_y;
  w.mode = classify_mode(mi);
  return w;
}

/// One compared quantity: the windows' values, the standard error of their difference and
/// the scale the tolerance is relative to.
struct Compared {
  const char* name;
  double a, b, se, scale;
};

/// The standard error of the difference of the means of the two halves of `v` (2 n
/// values), from the cycle-to-cycle scatter measured by successive differences (sigma^2 =
/// mean of (v[k+1] - v[k])^2 / 2): a smooth drift (a transient's approach, a slow wander)
/// is what the test looks for, and it hardly enters successive differences, whereas the
/// scatter of an irregular state's cycles does in full.
double drift_free_se(const std::vector<double>& v) {
  const std::size_t m = v.size();
  if (m < 4) return 0;
  double ss = 0;
  for (std::size_t k = 1; k < m; ++k)
    ss += (v[k] - v[k - 1]) * (v[k] - v[k - 1]);
  const double sigma = std::sqrt(ss / (2.0 * double(m - 1)));
  return sigma * std::sqrt(2.0 / (0.5 * double(m)));
}

/// "" when every quantity agrees within max(tolerance scale, z se); else the first that
/// does not, with its numbers.
std::string first_disagreement(const std::vector<Compared>& qs, const SettleOptions& opt) {
  for (const Compared& q : qs) {
    const double se = q.se;
    const double allowed = std::max(opt.tolerance * q.scale, opt.z * se);
    if (!(std::abs(q.b - q.a) <= allowed))
      return fmt::format("{} {:.6g} then {:.6g} (difference {:.3g}, allowed {:.3g}: the larger "
                         "of {:g} x {:.4g} and {:g} standard errors {:.3g})",
                         q.name, q.a, q.b, q.b - q.a, allowed, opt.tolerance, q.scale, opt.z, se);
  }
  return {};
}

void check_inputs(std::span<const double> t, std::span<const double> y,
                  std::span<const double> w_r, const SettleOptions& opt) {
  if (t.size() != y.size() || t.size() != w_r.size())
    throw std::invalid_argument("judge_settled: t, tip_y and w_r must have the same size");
  if (!(opt.periods >= 2 && opt.tolerance > 0 && opt.tolerance < 1 && opt.z >= 0 &&
        opt.irregular_factor >= 1 && opt.still_span > 0))
    throw std::invalid_argument(fmt::format(
        "judge_settled: periods {} (>= 2), tolerance {} (0..1), z {} (>= 0), irregular_factor "
        "{} (>= 1), still_span {} (> 0)",
        opt.periods, opt.tolerance, opt.z, opt.irregular_factor, opt.still_span));
}

/// The verdict on a still tip: two windows of still_span at the record's end.
SettleVerdict judge_still(std::span<const double> t, std::span<const double> y,
                          std::span<const double> w_r, double rest_y, const SettleOptions& opt) {
  SettleVerdict v;
  const double b = t.back(), m = b - opt.still_span, a = m - opt.still_span;
  v.earlier = still_window(t, y, w_r, a, m, rest_y);
  v.later = still_window(t, y, w_r, m, b, rest_y);
  v.state = "still";
  // The mean relative to itself (what tells a still state on a map), but not below the
  // straight threshold, where the numerical asymmetry of the grid sits; the p2p (a quiver)
  // in flag lengths. A still flag's Cp is its quiver's, orders below any flutter's: not
  // compared.
  const double straight = ModeThresholds{}.straight;
  std::string why = first_disagreement(
      {{"tip mean", v.earlier.mean, v.later.mean, 0,
        std::max(std::abs(v.later.mean - rest_y), straight)},
       {"tip p2p", v.earlier.p2p, v.later.p2p, 0, 1.0}},
      opt);
  if (why.empty() && v.earlier.mode != v.later.mode)
    why = fmt::format("the mode changed ({} then {})", v.earlier.mode, v.later.mode);
  v.settled = why.empty();
  v.reason = v.settled
                 ? fmt::format("still: the tip's mean (relative) and p2p (in flag lengths) of "
                               "[{:.4g}, {:.4g}] and [{:.4g}, {:.4g}] agree within {:g}",
                               a, m, m, b, opt.tolerance)
                 : "still, not settled: " + why;
  return v;
}

/// The two windows of n cycles at the end of `cyc` into v, and the quantities they compare.
std::vector<Compared> compared_windows(std::span<const double> t, std::span<const double> y,
                                       std::span<const double> w_r,
                                       const std::vector<Cycle>& cyc, std::size_t n,
                                       double rest_y, SettleVerdict& v) {
  v.earlier = cycle_window(t, y, w_r, cyc, cyc.size() - 2 * n, n, rest_y);
  v.later = cycle_window(t, y, w_r, cyc, cyc.size() - n, n, rest_y);
  const WindowStats &a = v.earlier, &b = v.later;
  const CycleValues cv = values_of(t, w_r, cyc, cyc.size() - 2 * n, 2 * n);
  // omega's error from the periods' (relative errors are alike for small ones).
  const double period = 2 * std::numbers::pi / b.omega;
  std::vector<Compared> qs = {
      {"omega", a.omega, b.omega, b.omega * drift_free_se(cv.period) / period, b.omega},
      {"tip p2p", a.p2p, b.p2p, drift_free_se(cv.p2p), b.p2p},
      {"tip mean", a.mean, b.mean, drift_free_se(cv.mean), b.p2p}};
  if (a.cp != 0 || b.cp != 0)
    qs.push_back({"Cp", a.cp, b.cp, drift_free_se(cv.cp), std::abs(b.cp)});
  return qs;
}

/// Whether the later window's own cycles scatter more than the tolerance allows: z times
/// the standard error of its omega, p2p or Cp above the tolerance (a transient behind the
/// window does not count: it is the window's own cycles).
bool too_noisy(const WindowStats& b, const SettleOptions& opt) {
  return opt.z * b.omega_se > opt.tolerance * b.omega ||
         opt.z * b.p2p_se > opt.tolerance * b.p2p ||
         opt.z * b.cp_se > opt.tolerance * std::abs(b.cp);
}

/// The two-window comparison at the record's end, once.
SettleVerdict compare_windows(std::span<const double> t, std::span<const double> y,
                              std::span<const double> w_r, double rest_y,
                              const SettleOptions& opt) {
  SettleVerdict v;
  if (t.size() < 4 || !(t.back() - t.front() >= 3 * opt.still_span)) {
    v.reason = fmt::format("the record ({:.4g} time units) is shorter than {:g}",
                           t.empty() ? 0.0 : t.back() - t.front(), 3 * opt.still_span);
    return v;
  }
  // Still or moving, by the last two still windows' range of the tip.
  double lo, hi;
  window_extrema(t, y, t.back() - 2 * opt.still_span, t.back(), lo, hi);
  if (hi - lo < ModeThresholds{}.flutter_p2p) return judge_still(t, y, w_r, rest_y, opt);

  // Cycles at the crossings of the last third's mean (the late state's centre).
  const double t_late = t.back() - (t.back() - t.front()) / 3;
  const double level = trapezoid_mean(t, y, t_late, t.back());
  window_extrema(t, y, t_late, t.back(), lo, hi);
  const std::vector<Cycle> cyc =
      cycles_of(t, y, level_crossings(t, y, level, kDefaultHysteresis * (hi - lo)));
  std::size_t n = std::size_t(opt.periods);
  if (cyc.size() < 2 * n) {
    v.reason = fmt::format("{} whole cycles so far; the test compares two windows of {}",
                           cyc.size(), n);
    return v;
  }
  // Irregular or not, judged over the longer span an irregular state's windows cover (a
  // few cycles' period spread says little): its windows are then that much longer, and
  // their own modes, which flicker between irregular and flutter on so few cycles, are
  // the state's.
  const std::size_t n_irr = n * std::size_t(opt.irregular_factor);
  bool irregular = false;
  if (cyc.size() >= 2 * n_irr)
    irregular = cycle_window(t, y, w_r, cyc, cyc.size() - 2 * n_irr, 2 * n_irr, rest_y).mode ==
                "irregular";
  if (irregular) n = n_irr;
  std::vector<Compared> qs = compared_windows(t, y, w_r, cyc, n, rest_y, v);
  // A state whose cycles scatter by more than the tolerance allows (a flutter modulated
  // over more cycles than a window holds: its period spread passes for periodic) is judged
  // on the longer windows too: N of its cycles do not pin its value to the tolerance.
  if (!irregular && n < n_irr && too_noisy(v.later, opt)) {
    if (cyc.size() < 2 * n_irr) {
      v.state = "periodic";
      v.reason = fmt::format("periodic, not settled: its cycles scatter more than the tolerance "
                             "allows (omega {:.4g} +- {:.2g}, Cp {:.4g} +- {:.2g} over {} "
                             "cycles), so it is judged on two windows of {}: {} cycles so far",
                             v.later.omega, v.later.omega_se, v.later.cp, v.later.cp_se, n,
                             n_irr, cyc.size());
      return v;
    }
    n = n_irr;
    qs = compared_windows(t, y, w_r, cyc, n, rest_y, v);
  }
  if (irregular) v.earlier.mode = v.later.mode = "irregular";
  v.state = v.later.mode == "irregular" ? "irregular" : "periodic";
  const WindowStats &a = v.earlier, &b = v.later;
  const bool has_cp = a.cp != 0 || b.cp != 0;
  std::string why = first_disagreement(qs, opt);
  if (why.empty() && a.mode != b.mode)
    why = fmt::format("the mode changed ({} then {})", a.mode, b.mode);
  v.settled = why.empty();
  v.reason = v.settled ? fmt::format("{}: omega, tip p2p, tip mean{} of two windows of {} "
                                     "cycles ([{:.4g}, {:.4g}], [{:.4g}, {:.4g}]) agree "
                                     "within {:g} or {:g} standard errors",
                                     v.state, has_cp ? " and Cp" : "", n, a.t_begin, a.t_end,
                                     b.t_begin, b.t_end, opt.tolerance, opt.z)
                       : fmt::format("{}, not settled: {}", v.state, why);
  return v;
}

/// The record cut at time `end` (the samples up to it).
std::size_t samples_until(std::span<const double> t, double end) {
  return std::size_t(std::upper_bound(t.begin(), t.end(), end) - t.begin());
}

} // namespace

SettleVerdict judge_settled(std::span<const double> t, std::span<const double> y,
                            std::span<const double> w_r, double rest_y,
                            const SettleOptions& opt) {
  check_inputs(t, y, w_r, opt);
  SettleVerdict v = compare_windows(t, y, w_r, rest_y, opt);
  if (!v.settled) return v;
  // The windows must have agreed for the whole later window, not at one moment: a state
  // that wanders slowly (or passes through a match on its way) makes two windows agree at
  // times. Checked with the record cut at the start of each of the later window's cycles
  // (a still tip's: at a quarter, half and three quarters of it).
  const WindowStats later = v.later;
  const int cuts = v.state == "still" ? 3 : later.cycles;
  for (int k = 1; k <= cuts; ++k) {
    const double end = v.state == "still"
                           ? later.t_end - k * (later.t_end - later.t_begin) / 4
                           : later.t_end - k * (later.t_end - later.t_begin) / later.cycles;
    const std::size_t m = samples_until(t, end);
    if (m < 4) break;
    const SettleVerdict past =
        compare_windows(t.first(m), y.first(m), w_r.first(m), rest_y, opt);
    if (!past.settled) {
      v.settled = false;
      v.reason = fmt::format("{}, not settled: the windows agree now but did not at t = {:.4g} "
                             "(they must for the whole later window, [{:.4g}, {:.4g}]): {}",
                             v.state, end, later.t_begin, later.t_end, past.reason);
      return v;
    }
  }
  return v;
}

} // namespace piezoflag::analysis
