#include "bench_structure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>

#include "model/analytic.hpp"
#include "piezoflag/errors.hpp"
#include "drivers/structure_driver.hpp"

namespace piezoflag {

namespace {

/// The pinned–pinned free vibration of the paper's A.2.2.
Params pinned_case(int n, double t_end) {
  Params p;
  p.run.t_end = t_end;
  p.run.sample_dt = 0.005;
  p.flag.n_segments = n;
  p.flag.ends = Ends::PinnedPinned;
  p.flag.mass_ratio = p.flag.stiffness = 1.0;
  p.flag.initial = {ShapeKind::Sine, 1e-3, 0.0};
  p.circuit = {0.3, 1.0, 10.0};
  return p;
}

struct Point {
  std::string method;
  double setting = 0;
  double err_semi = 0, err_cont = 0; ///< max |y_mid - exact| / a
  double cpu = 0;
  long steps = 0, jacs = 0;
  std::string status;
};

Point measure(const Params& p, const std::string& method, double setting) {
  const double a = p.flag.initial.amplitude;
  const analytic::LinearBeam lb{p.flag.mass_ratio, p.flag.stiffness, p.circuit.alpha,
                                p.circuit.beta, p.circuit.omega0};
  const analytic::PinnedMode semi(lb, a, analytic::central_difference_lambda(p.flag.n_segments));
  const analytic::PinnedMode cont(lb, a, M_PI * M_PI);
  const RunOutput out = simulate(p);
  Point pt;
  pt.method = method;
  pt.setting = setting;
  for (const Sample& s : out.samples) {
    pt.err_semi = std::max(pt.err_semi, std::abs(s.mid_y - semi.y_amp(s.t)) / a);
    pt.err_cont = std::max(pt.err_cont, std::abs(s.mid_y - cont.y_amp(s.t)) / a);
  }
  pt.cpu = out.stats.cpu_seconds;
  pt.steps = out.stats.steps;
  pt.jacs = out.stats.jacobian_evals;
  pt.status = out.status;
  return pt;
}

/// CPU time at error `target`, log-log interpolated between the two points that bracket
/// it, or extrapolated along the two nearest (flagged) when none do.
double cpu_at_error(std::vector<Point> pts, double target, bool& extrapolated) {
  std::erase_if(pts, [](const Point& p) { return p.status != "complete" || p.err_semi <= 0; });
  if (pts.size() < 2) throw std::runtime_error("bench: fewer than two usable points");
  std::sort(pts.begin(), pts.end(), [](auto& a, auto& b) { return a.err_semi > b.err_semi; });
  std::size_t i = 0;
  while (i + 2 < pts.size() && pts[i + 1].err_semi > target)
    ++i;
  const Point &p0 = pts[i], &p1 = pts[i + 1];
  extrapolated = !(p0.err_semi >= target && p1.err_semi <= target);
  const double u =
      (std::log(target) - std::log(p0.err_semi)) / (std::log(p1.err_semi) - std::log(p0.err_semi));
  return std::exp(std::log(p0.cpu) + u * (std::log(p1.cpu) - std::log(p0.cpu)));
}

} // namespace

int bench_structure(const StructureBenchOptions& opt) {
  namespace fs = std::filesystem;
  fs::create_directories(opt.out);
  const double target = 1e-4;
  std::vector<Point> ida, fixed;
  fmt::print(
      "bench structure: pinned-pinned free vibration (paper A.2.2), N = {}, t in [0, {}],\n"
      "  alpha = 0.3, omega0 = 10, beta = K* = m* = 1, y(s,0) = 1e-3 sin(pi s).\n"
      "  err = max |y_mid - exact| / a; 'semi' = exact solution of the semi-discrete linear\n"
      "  system (time-integration error), 'cont' = exact continuous solution (total error).\n\n",
      opt.n_segments, opt.t_end);
  fmt::print("{:<11} {:>9} {:>11} {:>11} {:>9} {:>9} {:>6}\n", "method", "setting", "err_semi",
             "err_cont", "cpu_s", "steps", "jacs");
  auto show = [](const Point& p) {
    fmt::print("{:<11} {:>9.1e} {:>11.3e} {:>11.3e} {:>9.3f} {:>9} {:>6}{}\n", p.method, p.setting,
               p.err_semi, p.err_cont, p.cpu, p.steps, p.jacs,
               p.status == "complete" ? "" : "  (" + p.status + ")");
    std::fflush(stdout);
  };
  for (double rtol : opt.rtols) {
    Params p = pinned_case(opt.n_segments, opt.t_end);
    p.solver.method = Method::Ida;
    p.solver.rtol = rtol;
    p.solver.atol = 1e-3 * rtol; // y ~ 1e-3: keep the absolute floor below the relative one
    ida.push_back(measure(p, "ida", rtol));
    show(ida.back());
  }
  for (double dt : opt.dts) {
    Params p = pinned_case(opt.n_segments, opt.t_end);
    p.solver.method = Method::FixedStep;
    p.solver.dt = dt;
    fixed.push_back(measure(p, "fixed_step", dt));
    show(fixed.back());
  }
  {
    std::ofstream csv(opt.out / "work_precision.csv");
    csv << "method,setting,err_semi,err_cont,cpu_s,steps,jacobian_evals,status\n";
    for (const auto* v : {&ida, &fixed})
      for (const Point& p : *v)
        csv << fmt::format("{},{},{},{},{},{},{},{}\n", p.method, p.setting, p.err_semi, p.err_cont,
                           p.cpu, p.steps, p.jacs, p.status);
  }
  bool ex_ida = false, ex_fixed = false;
  const double c_ida = cpu_at_error(ida, target, ex_ida);
  const double c_fixed = cpu_at_error(fixed, target, ex_fixed);
  fmt::print("\ncpu at err_semi = {:g}: ida {:.3g} s{}, fixed_step {:.3g} s{}\n", target, c_ida,
             ex_ida ? " (extrapolated)" : "", c_fixed,
             ex_fixed ? " (extrapolated along the measured first-order slope)" : "");
  if (opt.plot) {
    const std::string cmd =
        fmt::format("/usr/bin/python3 '{}/plot_work_precision.py' '{}'", PIEZOFLAG_SCRIPTS_DIR,
                    (opt.out / "work_precision.csv").string());
    if (std::system(cmd.c_str()) != 0)
      fmt::print(stderr, "note: the plot was not made (needs /usr/bin/python3 with matplotlib)\n");
  }
  // A ratio with no extrapolation: the most accurate fixed-step run against the cheapest
  // IDA run that is at least as accurate.
  const auto best_fixed = std::min_element(
      fixed.begin(), fixed.end(), [](auto& a, auto& b) { return a.err_semi < b.err_semi; });
  double cheapest = -1;
  for (const Point& p : ida)
    if (p.status == "complete" && p.err_semi <= best_fixed->err_semi &&
        (cheapest < 0 || p.cpu < cheapest))
      cheapest = p.cpu;
  if (cheapest > 0)
    fmt::print("measured lower bound (no extrapolation): fixed_step dt = {:g} (err {:.3g}) takes "
               "{:.3g} s, IDA is as accurate in {:.3g} s: ratio >= {:.3g}\n",
               best_fixed->setting, best_fixed->err_semi, best_fixed->cpu, cheapest,
               best_fixed->cpu / cheapest);
  fmt::print("speedup_at_equal_error {:.4g}\n", c_fixed / c_ida);
  return 0;
}

} // namespace piezoflag
