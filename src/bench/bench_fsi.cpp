#include "bench/bench_fsi.hpp"

#include "config/run_budget.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>

#include "analysis/convergence.hpp"
#include "analysis/time_series.hpp"
#include "drivers/fsi_driver.hpp"
#include "piezoflag/errors.hpp"
#include "util/stopwatch.hpp"
#include "validation/fsi_cases.hpp"

namespace piezoflag {

namespace {

constexpr double kPaperDt = 2e-4;
/// The observed orders a Richardson reference is taken from (accuracy_reference).
constexpr double kMinPlausibleOrder = 0.5, kMaxPlausibleOrder = 4.0;

struct Window {
  double omega = 0, p2p = 0, cp = 0, steps_per_time = 0, substeps = 0, wall_per_time = 0;
  double passes = 1; ///< structure passes per fluid step (the force iteration)
  int periods = 0;
};

/// The quantities of the work–precision tables.
struct Column {
  const char* name;
  double Window::*field;
};
constexpr Column kColumns[] = {{"omega", &Window::omega}, {"p2p", &Window::p2p}, {"Cp", &Window::cp}};

/// Continues from the checkpoint over [t_c, t_c + window] and measures the window alone.
Window measure(Params p, const Checkpoint& c, double window, double fixed_dt, double cfl) {
  p.run.t_end = c.t + window;
  p.fluid.ns.dt = fixed_dt;
  p.fluid.ns.cfl = cfl;
  FsiControl ctl;
  ctl.resume = &c;
  const long steps0 = static_cast<long>(c.at("coupling", 5)[0]);
  const double sub0 = c.at("flag0/stats", 6)[0];
  const auto it0 = c.arrays.find("iterations");
  const double passes0 = it0 != c.arrays.end() && !it0->second.empty() ? it0->second[0] : 0.0;
  const Stopwatch watch;
  const FsiOutput out = simulate_fsi(p, nullptr, true, &ctl);
  const double wall = watch.seconds();
  if (out.status != "complete") throw std::runtime_error("bench fsi: " + out.reason);
  const std::vector<double> t = out.series("t"), y = out.series("tip_y"), wr = out.series("w_r");
  if (t.size() < 3)
    throw InputError(fmt::format("bench fsi: a window of {:g} holds {} sample(s); give --window "
                                 "of at least one flutter period (about 8.3)",
                                 window, t.size()));
  const WindowRates rates = window_rates(t, y, wr);
  Window r;
  r.p2p = analysis::periodic_stats(t, y, 0.0).p2p;
  r.periods = rates.half_periods;
  r.omega = rates.omega;
  r.cp = rates.cp;
  const double span = t.back() - c.t;
  const long steps = out.cost.fluid_steps - steps0;
  r.steps_per_time = steps / span;
  r.substeps = (out.flag_stats.steps - sub0) / std::max<long>(1, steps);
  r.passes = (out.cost.passes - passes0) / std::max<long>(1, steps);
  r.wall_per_time = wall / span;
  return r;
}

/// The work–precision table: each window's cost beside its error against the reference
/// of each quantity (accuracy_reference), so that a setting's accuracy bought per second
/// can be read off as in `bench structure`.
void print_work_precision(const FsiBenchOptions& opt, const std::vector<Window>& ours,
                          const std::vector<std::string>& labels, const Window* ref) {
  const std::size_t n_plain = opt.cfl.size(); // the iterated window is not on the CFL axis
  const auto& cols = kColumns;
  std::vector<AccuracyReference> refs;
  for (const Column& c : cols) {
    std::vector<double> v;
    for (std::size_t k = 0; k < n_plain; ++k)
      v.push_back(ours[k].*c.field);
    refs.push_back(accuracy_reference(opt.cfl, v,
                                      ref ? std::optional<double>(ref->*c.field) : std::nullopt));
  }
  fmt::print("\nwork-precision: error of each setting against\n");
  for (std::size_t q = 0; q < refs.size(); ++q)
    fmt::print("  {:<6} {:.7g} ({})\n", cols[q].name, refs[q].value, refs[q].source);
  fmt::print("{:<16} {:>14} {:>12} {:>11} {:>11} {:>11}\n", "setting", "wall s/period",
             "steps/time", "err omega", "err p2p", "err Cp");
  const auto line = [&](const std::string& label, const Window& w) {
    fmt::print("{:<16} {:>14.4g} {:>12.4g}", label,
               w.omega > 0 ? w.wall_per_time * 2 * std::numbers::pi / w.omega : 0.0,
               w.steps_per_time);
    for (std::size_t q = 0; q < refs.size(); ++q)
      fmt::print(" {:>10.3f}%",
                 refs[q].value != 0 ? 100 * (w.*cols[q].field - refs[q].value) / refs[q].value : 0.0);
    fmt::print("\n");
  };
  for (std::size_t k = 0; k < ours.size(); ++k)
    line(labels[k], ours[k]);
  if (ref) line("dt 2e-4", *ref);
}

} // namespace

namespace {

/// The (x, value) pairs sorted by x, one per x.
std::vector<std::pair<double, double>> sorted_points(const std::vector<double>& x,
                                                     const std::vector<double>& values) {
  std::vector<std::pair<double, double>> pts;
  for (std::size_t k = 0; k < x.size() && k < values.size(); ++k)
    pts.emplace_back(x[k], values[k]);
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end(),
                        [](const auto& a, const auto& b) { return a.first == b.first; }),
            pts.end());
  return pts;
}

/// Richardson from the three smallest x when they converge monotonically with a plausible
/// order (or do not change at all); nothing otherwise.
std::optional<AccuracyReference> richardson_reference(
    const std::vector<std::pair<double, double>>& pts, const std::string& axis) {
  if (pts.size() < 3) return std::nullopt;
  const analysis::ConvergenceEstimate e = analysis::three_level_estimate(
      pts[0].first, pts[0].second, pts[1].first, pts[1].second, pts[2].first, pts[2].second);
  // An order far from the scheme's (a CFL-controlled step and the grid are first or
  // second order) means the three are not in the asymptotic range, and r^p - 1 near 0
  // would throw the extrapolation far off: measured, Cp with p = 0.03 in the CFL put it
  // 4.5 % from every setting.
  const bool plausible = e.order && *e.order >= kMinPlausibleOrder && *e.order <= kMaxPlausibleOrder;
  if (e.kind == analysis::ConvergenceKind::Monotone && e.extrapolated && plausible)
    return AccuracyReference{*e.extrapolated,
                             fmt::format("Richardson in {}, p = {:.2f}", axis, e.order.value_or(0)),
                             e.band};
  if (e.kind == analysis::ConvergenceKind::Exact)
    return AccuracyReference{pts[0].second, "Richardson in " + axis, 0.0};
  return std::nullopt;
}

} // namespace

WindowRates window_rates(const std::vector<double>& t, const std::vector<double>& y,
                         const std::vector<double>& w_r) {
  // Crossings of the mean both ways: a window of about one period has too few upward
  // crossings alone.
  const analysis::PeriodicStats st = analysis::periodic_stats(t, y, 0.0);
  std::vector<double> cross;
  for (std::size_t k = 1; k < t.size(); ++k)
    if ((y[k - 1] - st.mean) * (y[k] - st.mean) < 0)
      cross.push_back(t[k - 1] + (t[k] - t[k - 1]) * (st.mean - y[k - 1]) / (y[k] - y[k - 1]));
  // Whole periods: the two halves of a flutter about an offset mean differ, so an odd
  // count biased omega (measured: 0.7128 over 3 half periods against 0.7272 over 4 to 18
  // on the same run).
  if (cross.size() >= 4 && cross.size() % 2 == 0) cross.pop_back();
  WindowRates r;
  if (cross.size() < 2) return r;
  r.half_periods = static_cast<int>(cross.size()) - 1;
  r.omega = std::numbers::pi * r.half_periods / (cross.back() - cross.front());
  r.cp = analysis::window_average_rate(t, w_r, cross.front(), cross.back());
  return r;
}

AccuracyReference accuracy_reference(const std::vector<double>& cfl,
                                     const std::vector<double>& values,
                                     std::optional<double> reference_run) {
  const auto pts = sorted_points(cfl, values);
  if (auto r = richardson_reference(pts, "the CFL")) return *r;
  if (reference_run) return {*reference_run, "dt 2e-4", std::nullopt};
  if (pts.empty()) return {0.0, "finest setting", std::nullopt};
  return {pts.front().second, "finest setting", std::nullopt};
}

AccuracyReference grid_reference(const std::vector<double>& h, const std::vector<double>& values) {
  const auto pts = sorted_points(h, values);
  if (auto r = richardson_reference(pts, "h")) return *r;
  if (pts.empty()) return {0.0, "finest setting", std::nullopt};
  return {pts.front().second, "finest setting", std::nullopt};
}

namespace {
/// One number of a grid setting, or nothing when the text is not all of one.
std::optional<double> whole_number(const std::string& text) {
  std::size_t used = 0;
  try {
    const double x = std::stod(text, &used);
    if (used == text.size()) return x;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}
} // namespace

GridSetting parse_grid_setting(const std::string& spec) {
  const auto bad = [&](const std::string& why) {
    return InputError(fmt::format("bench fsi --grids: '{}': {}; expected paper:H, fitted:H or "
                                  "retracted:H "
                                  "with H, the spacing near the flag, in [0.004, 0.1], and "
                                  "optionally :S, the outer grid's stretching bound in (1, 1.25]",
                                  spec, why));
  };
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos) throw bad("no ':'");
  GridSetting g;
  g.family = spec.substr(0, colon);
  if (g.family != "paper" && g.family != "fitted" && g.family != "retracted")
    throw bad("unknown family '" + g.family + "'");
  const std::size_t second = spec.find(':', colon + 1);
  const std::string number = spec.substr(colon + 1, second == std::string::npos ? std::string::npos
                                                                                : second - colon - 1);
  const std::optional<double> h = whole_number(number);
  if (!h) throw bad("'" + number + "' is not a number");
  g.h = *h;
  if (!(g.h >= 0.004 && g.h <= 0.1)) throw bad("the spacing is out of range");
  if (second != std::string::npos) {
    const std::string text = spec.substr(second + 1);
    const std::optional<double> stretch = whole_number(text);
    if (!stretch) throw bad("'" + text + "' is not a number");
    if (!(*stretch > 1.0 && *stretch <= 1.25)) throw bad("the stretching bound is out of range");
    g.max_stretch = *stretch;
  }
  return g;
}

std::string GridSetting::label() const {
  return max_stretch == NavierStokesParams{}.max_stretch
             ? family
             : fmt::format("{}:{:g}", family, max_stretch);
}

namespace {

/// Spins the case up to its checkpoint at `spinup` (the run stops there); p keeps the
/// checkpoint interval, so that the windows resume the same case.
Checkpoint spin_up(Params& p, double spinup) {
  p.run.t_end = 2 * spinup; // never reached: the run stops at its first checkpoint
  p.coupling.checkpoint_dt = spinup;
  check_run_budget(p); // a spin-up of 1e12 is refused with the step budget's numbers
  Checkpoint ck;
  bool have = false;
  FsiSink sink;
  sink.on_checkpoint = [&](const Checkpoint& c) { ck = c, have = true; };
  FsiControl ctl;
  ctl.stop_at = 0.0;
  simulate_fsi(p, &sink, true, &ctl);
  if (!have) throw std::runtime_error("bench fsi: the spin-up wrote no checkpoint");
  return ck;
}

/// The section 4 case on one grid setting of --grids.
Params grid_case(const GridSetting& g) {
  constexpr double kPaperH = 0.011;
  constexpr int kPaperN = 150;
  const int n_paper = std::max(10, static_cast<int>(std::lround(kPaperN * kPaperH / g.h)));
  Params p = validation::piezo_flag_case(0.25, 0.9, 0.3, 0.0, g.h, n_paper, 1.0);
  // The examples' kick (inverted_piezo_flag_re200.toml and its fitted twin), so that a
  // setting's numbers are the example's at that grid.
  p.flag.initial.amplitude = 0.01;
  p.fluid.ns.max_stretch = g.max_stretch;
  if (g.family == "fitted") validation::use_fitted_grid(p, g.h);
  if (g.family == "retracted") validation::use_retracted_grid(p, g.h);
  return p;
}

struct GridRun {
  GridSetting grid;
  int nx = 0, ny = 0, n = 0;
  Window w;
  double cpu_per_time = 0, spinup_wall = 0;
};

/// One setting of --grids: its own spin-up, then the window, both at the first CFL.
GridRun run_grid_setting(const std::string& spec, const FsiBenchOptions& opt) {
  GridRun r;
  r.grid = parse_grid_setting(spec);
  Params p = grid_case(r.grid);
  p.fluid.ns.cfl = opt.cfl.front();
  r.nx = p.fluid.ns.x.cells, r.ny = p.fluid.ns.y.cells, r.n = p.flag.n_segments;
  fmt::print("{} h = {:g}: {} x {} cells, N = {}, kernel {}, CFL {:g}\n", r.grid.label(), r.grid.h,
             r.nx, r.ny, r.n, p.coupling.kernel, opt.cfl.front());
  std::fflush(stdout);
  const Stopwatch watch;
  const Checkpoint ck = spin_up(p, opt.spinup);
  r.spinup_wall = watch.seconds();
  const std::clock_t cpu0 = std::clock();
  r.w = measure(p, ck, opt.window, 0.0, opt.cfl.front());
  r.cpu_per_time = (std::clock() - cpu0) / static_cast<double>(CLOCKS_PER_SEC) / opt.window;
  fmt::print("  spin-up {:.0f} s; window: omega {:.5g}, p2p {:.5g}, Cp {:.5g}, "
             "{:.3g} wall s per time unit\n",
             r.spinup_wall, r.w.omega, r.w.p2p, r.w.cp, r.w.wall_per_time);
  std::fflush(stdout);
  return r;
}

/// Per quantity, each family's grid estimate (printed) and the common reference: the
/// Richardson value with the narrowest band, since a work–precision table needs one target
/// for all settings; else the finest setting of all.
std::vector<AccuracyReference> grid_references(const std::vector<GridRun>& runs) {
  std::vector<std::string> families;
  for (const GridRun& r : runs)
    if (std::find(families.begin(), families.end(), r.grid.label()) == families.end())
      families.push_back(r.grid.label());
  fmt::print("\ngrid convergence per family (the three finest spacings)\n");
  std::vector<AccuracyReference> refs;
  for (const Column& c : kColumns) {
    std::optional<AccuracyReference> best;
    for (const std::string& f : families) {
      std::vector<double> h, v;
      for (const GridRun& r : runs)
        if (r.grid.label() == f) h.push_back(r.grid.h), v.push_back(r.w.*c.field);
      const AccuracyReference e = grid_reference(h, v);
      fmt::print("  {:<6} {:<7} {:.7g} ({}{})\n", c.name, f, e.value, e.source,
                 e.band ? fmt::format(", band {:.2g} = {:.2f}%", *e.band,
                                      100 * *e.band / std::abs(e.value))
                        : std::string());
      if (e.band && (!best || !best->band || *e.band < *best->band))
        best = AccuracyReference{e.value, f + ", " + e.source, e.band};
    }
    if (!best) {
      const auto finest = std::min_element(runs.begin(), runs.end(), [](const auto& a, const auto& b) {
        return a.grid.h < b.grid.h;
      });
      best = AccuracyReference{finest->w.*c.field, "finest setting", std::nullopt};
    }
    refs.push_back(*best);
  }
  return refs;
}

void print_grid_table(const std::vector<GridRun>& runs, const std::vector<AccuracyReference>& refs) {
  fmt::print("\nwork-precision over grids: error of each setting against\n");
  for (std::size_t q = 0; q < refs.size(); ++q)
    fmt::print("  {:<6} {:.7g} ({})\n", kColumns[q].name, refs[q].value, refs[q].source);
  fmt::print("{:<16} {:>10} {:>5} {:>14} {:>13} {:>11} {:>11} {:>11} {:>11}\n", "setting", "cells",
             "N", "wall s/period", "cpu s/period", "steps/time", "err omega", "err p2p", "err Cp");
  for (const GridRun& r : runs) {
    const double period = r.w.omega > 0 ? 2 * std::numbers::pi / r.w.omega : 0.0;
    fmt::print("{:<16} {:>10} {:>5} {:>14.4g} {:>13.4g} {:>11.4g}",
               fmt::format("{} {:g}", r.grid.label(), r.grid.h), fmt::format("{}x{}", r.nx, r.ny),
               r.n, r.w.wall_per_time * period, r.cpu_per_time * period, r.w.steps_per_time);
    for (std::size_t q = 0; q < refs.size(); ++q)
      fmt::print(" {:>10.3f}%", refs[q].value != 0
                                    ? 100 * (r.w.*kColumns[q].field - refs[q].value) / refs[q].value
                                    : 0.0);
    fmt::print("\n");
  }
}

/// `bench fsi --grids`: every setting's own spin-up and window, then the grid
/// work–precision table.
int bench_fsi_grids(const FsiBenchOptions& opt) {
  std::vector<GridRun> runs;
  for (const std::string& spec : opt.grids)
    runs.push_back(run_grid_setting(spec, opt));
  print_grid_table(runs, grid_references(runs));
  return 0;
}

} // namespace

int bench_fsi(const FsiBenchOptions& opt) {
  if (!opt.grids.empty()) return bench_fsi_grids(opt);
  Params p =
      validation::piezo_flag_case(0.25, 0.9, 0.3, 0.0, opt.h, opt.n_segments, 2 * opt.spinup);
  p.fluid.ns.cfl = opt.cfl.front();
  fmt::print("bench fsi: inverted piezoelectric flag, Re 200, m* 1, K* 0.25, alpha 0.9, beta 0.3, "
             "omega0 0; grid {} x {}, h = {:g} near the flag; N = {}; CFL {:g}\n",
             p.fluid.ns.x.cells, p.fluid.ns.y.cells, opt.h, opt.n_segments, opt.cfl.front());
  const Stopwatch watch;
  const Checkpoint ck = spin_up(p, opt.spinup);
  fmt::print("spin-up to t = {:.4g}: {:.0f} s wall\n", ck.t,
             watch.seconds());

  std::vector<Window> ours;
  std::vector<std::string> labels;
  for (double cfl : opt.cfl) {
    ours.push_back(measure(p, ck, opt.window, 0.0, cfl));
    labels.push_back(fmt::format("CFL {:g}", cfl));
  }
  const Window plain_last = ours.back();
  if (opt.iterations > 1) {
    Params q = p;
    q.coupling.max_iterations = opt.iterations;
    ours.push_back(measure(q, ck, opt.window, 0.0, opt.cfl.back()));
    labels.push_back(fmt::format("{:g} iterated", opt.cfl.back()));
  }
  Window ref;
  if (opt.reference) ref = measure(p, ck, opt.window, kPaperDt, 0.5);

  fmt::print("\nwindow t = {:.4g} .. {:.4g} ({} half period(s) measured at CFL {:g})\n", ck.t,
             ck.t + opt.window, ours.front().periods, opt.cfl.front());
  fmt::print("{:<36}", "");
  for (const std::string& l : labels)
    fmt::print(" {:>13}", l);
  if (opt.reference) fmt::print(" {:>13}", "dt 2e-4");
  fmt::print("\n");
  const auto row = [&](const char* what, double Window::*field, bool diff) {
    fmt::print("{:<36}", what);
    for (const Window& w : ours)
      fmt::print(" {:>13.5g}", w.*field);
    if (opt.reference) {
      fmt::print(" {:>13.5g}", ref.*field);
      if (diff)
        for (const Window& w : ours)
          fmt::print("  {:+.2f}%", 100 * (w.*field - ref.*field) / ref.*field);
    }
    fmt::print("\n");
  };
  row("flapping frequency omega", &Window::omega, true);
  row("tip amplitude (peak to peak)", &Window::p2p, true);
  row("Cp", &Window::cp, true);
  row("fluid steps per time unit", &Window::steps_per_time, false);
  row("structure substeps per fluid step", &Window::substeps, false);
  row("structure passes per fluid step", &Window::passes, false);
  row("wall seconds per time unit", &Window::wall_per_time, false);
  fmt::print("{:<36}", "wall seconds per flutter period");
  for (const Window& w : ours)
    fmt::print(" {:>13.5g}", w.omega > 0 ? w.wall_per_time * 2 * std::numbers::pi / w.omega : 0.0);
  fmt::print("\n");
  print_work_precision(opt, ours, labels, opt.reference ? &ref : nullptr);
  fmt::print("fluid_steps_ratio_vs_paper {:.3g}\n", 1.0 / kPaperDt / plain_last.steps_per_time);
  return 0;
}

} // namespace piezoflag
