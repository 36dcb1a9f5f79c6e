#include "bench_rectifier.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "config.hpp"
#include "drivers/fsi_driver.hpp"
#include "drivers/structure_driver.hpp"
#include "piezoflag/errors.hpp"
#include "util/stopwatch.hpp"

namespace piezoflag {

namespace {

constexpr double kPi = std::numbers::pi;

/// The SSHI benchmark's inversion factor.
constexpr double kBenchInversion = 0.8;

ElectrodeLoad load_of(const std::string& interface) {
  if (interface == "rectifier") return ElectrodeLoad::Rectifier;
  if (interface == "sshi") return ElectrodeLoad::Sshi;
  if (interface == "sece") return ElectrodeLoad::Sece;
  if (interface == "series_sshi") return ElectrodeLoad::SeriesSshi;
  throw InputError(fmt::format("bench rectifier --interface {}: allowed rectifier, sshi, "
                               "series_sshi, sece",
                               interface));
}

/// The interface's optimum R_L C_e U/L at omega over the standard bridge's pi / (2 omega):
/// 2 / (1 - gamma) for SSHI, (1 - gamma) / (1 + gamma) for series SSHI, 1 for the bridge
/// and SECE (at the standard's load).
double load_over_standard(const std::string& interface) {
  if (interface == "sshi") return 2.0 / (1.0 - kBenchInversion);
  if (interface == "series_sshi") return (1.0 - kBenchInversion) / (1.0 + kBenchInversion);
  return 1.0;
}

/// A regular cantilever heaved at the clamp (m* = K* = 1, omega = 10) with one segment
/// electrode over the whole flag: a bridge charging C_s = 20 C_e across the optimum DC
/// load R_L C_e U/L = pi/(2 omega), or a resistor of that time constant (the scene of the
/// rectifier_cost test, docs/circuits.md).
Params heave_scene(const RectifierBenchOptions& o, bool rectifier) {
  Params p;
  const double w = 10.0;
  p.run.t_end = o.t_end;
  p.run.sample_dt = 2 * kPi / w / 32;
  p.flag.n_segments = o.n_segments;
  p.flag.ends = Ends::ClampedFree;
  p.flag.orientation = Orientation::Regular;
  p.flag.heave = {1e-3, w};
  p.flag.damping = 1e-4; // damps the top modes a start from rest excites
  p.solver.rtol = 1e-6;
  p.solver.atol = 1e-12;
  ElectrodeParams e;
  e.span = {0.0, 1.0};
  e.kind = ElectrodeKind::Segment;
  e.alpha = 0.3;
  e.beta = kPi / (2 * w);
  if (rectifier) {
    // Each interface at its optimum load, C_s for the standard bridge's ripple there
    // (docs/circuits.md: pi / (omega R_L C_s)); SECE at the standard's load.
    e.load = load_of(o.interface);
    e.load_beta = load_over_standard(o.interface) * kPi / (2 * w);
    e.storage = 20.0 * (kPi / (2 * w)) / e.load_beta;
    e.inversion = kBenchInversion;
    e.switching_time = o.switching_time;
  }
  p.circuit.electrodes = {e};
  return p;
}

/// The section 4 flag (Re 200, K* = 0.25, m* = 1) bent by 0.1 at the start, on the
/// coarse grid of the coupled tests (h = 0.02 near the flag, N = 80), one segment
/// electrode on the downstream half with the paper's alpha = 0.9: RC with beta = 0.3, or
/// a bridge with C_s = 5 C_e and R_L C_e U/L = 2.3 (pi / (2 omega) at the flutter's
/// omega ~ 0.7).
const char* kFlowScene = R"(
[run]
sample_dt = 0.01
[flag]
n_segments = 80
stiffness = 0.25
[flag.initial]
shape = "loaded"
amplitude = 0.1
[[electrode]]
span = [0.5, 1.0]
kind = "segment"
alpha = 0.9
beta = 0.3
[fluid]
model = "navier_stokes"
re = 200
[fluid.x]
range = [-3, 6]
cells = 210
uniform = [-0.5, 2.5]
spacing = 0.02
[fluid.y]
range = [-3, 3]
cells = 180
uniform = [-1.2, 1.2]
spacing = 0.02
)";

Params flow_scene(const RectifierBenchOptions& o, bool rectifier) {
  std::vector<std::string> set{fmt::format("run.t_end={}", o.flow_t_end)};
  if (rectifier) {
    // pi / (2 omega) at the flutter's omega ~ 0.7 for the bridge and SECE, scaled to each
    // SSHI's optimum, C_s for the same ripple.
    const double lb = 2.3 * load_over_standard(o.interface);
    set.insert(set.end(), {fmt::format("electrode.0.load=\"{}\"", o.interface),
                           fmt::format("electrode.0.storage={}", 5.0 * 2.3 / lb),
                           fmt::format("electrode.0.load_beta={}", lb),
                           fmt::format("electrode.0.inversion={}", kBenchInversion),
                           fmt::format("electrode.0.switching_time={}", o.switching_time)});
  }
  return parse_case(kFlowScene, "bench rectifier (flow scene)", set);
}

struct Measured {
  double wall = 1e300; ///< the best over the repeats
  SolverStats stats;   ///< the structure's integrator (the same every repeat)
  long fluid_steps = 0;
  double structure_seconds = 0;
};

void keep_best(Measured& m, double wall, const SolverStats& s) {
  m.stats = s;
  m.wall = std::min(m.wall, wall);
}

Measured run_heave(const Params& p) {
  const Stopwatch watch;
  const RunOutput out = simulate(p);
  if (out.status != "complete")
    throw std::runtime_error(fmt::format("bench rectifier: the heave scene did not complete: {}",
                                  out.reason));
  Measured m;
  keep_best(m, watch.seconds(), out.stats);
  return m;
}

Measured run_flow(const Params& p) {
  const Stopwatch watch;
  const FsiOutput out = simulate_fsi(p);
  if (out.status != "complete")
    throw std::runtime_error(fmt::format("bench rectifier: the flow scene did not complete: {}",
                                  out.reason));
  Measured m;
  keep_best(m, watch.seconds(), out.flag_stats);
  m.fluid_steps = out.cost.fluid_steps;
  m.structure_seconds = out.cost.structure_seconds;
  return m;
}

double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

void print_pair(const std::string& scene, const Measured& rc, const Measured& br, bool flow,
                const std::string& name_br) {
  fmt::print("{}\n", scene);
  fmt::print("  {:<10} {:>9} {:>9} {:>11} {:>9} {:>8}{}\n", "load", "wall_s", "steps",
             "residuals", "jacobians", "events", flow ? "  structure_s fluid_steps" : "");
  for (const auto& [name, m] : {std::pair{std::string("rc"), &rc}, std::pair{name_br, &br}}) {
    fmt::print("  {:<10} {:>9.3f} {:>9} {:>11} {:>9} {:>8}", name, m->wall, m->stats.steps,
               m->stats.residual_evals, m->stats.jacobian_evals, m->stats.events);
    if (flow) fmt::print("  {:>11.3f} {:>11}", m->structure_seconds, m->fluid_steps);
    fmt::print("\n");
  }
  fmt::print("  {:<10} {:>9.3f} {:>9.3f} {:>11.3f} {:>9.3f}", "ratio", ratio(br.wall, rc.wall),
             ratio(double(br.stats.steps), double(rc.stats.steps)),
             ratio(double(br.stats.residual_evals), double(rc.stats.residual_evals)),
             ratio(double(br.stats.jacobian_evals), double(rc.stats.jacobian_evals)));
  if (flow) fmt::print("  {:>9} {:>11.3f}", "", ratio(br.structure_seconds, rc.structure_seconds));
  fmt::print("\n");
}

} // namespace

int bench_rectifier(const RectifierBenchOptions& o) {
  if (o.repeat < 1) throw InputError(fmt::format("--repeat {}: allowed >= 1", o.repeat));
  load_of(o.interface); // a bad name fails before any run
  if (o.switching_time > 0 && o.interface == "rectifier")
    throw InputError(fmt::format("bench rectifier --switching-time {:g}: allowed with --interface "
                                 "sshi, series_sshi or sece (the plain bridge does not switch)",
                                 o.switching_time));
  if (o.switching_time == 0 && o.interface == "series_sshi")
    throw InputError("bench rectifier --interface series_sshi needs --switching-time T > 0 (its "
                     "switch is resolved only), e.g. 0.02");
  // The row's name, and the summary lines' key: "sshi_resolved" with an on-time.
  const std::string f = o.switching_time > 0 ? o.interface + "_resolved" : o.interface;
  // Alternating runs in one process: a machine that others share slows both alike.
  Measured rc, br;
  const Params p_rc = heave_scene(o, false), p_br = heave_scene(o, true);
  for (int k = 0; k < o.repeat; ++k) {
    const Measured a = run_heave(p_rc), b = run_heave(p_br);
    keep_best(rc, a.wall, a.stats);
    keep_best(br, b.wall, b.stats);
  }
  print_pair(fmt::format("forced heave: cantilever, omega = 10, N = {}, t = {:g}, segment on "
                         "[0, 1], alpha = 0.3; RC beta = pi/20 | {} C_s = {:.4g} C_e, "
                         "R_L C_e U/L = {:.4g}{} (best of {})",
                         o.n_segments, o.t_end, f, p_br.circuit.electrodes[0].storage,
                         p_br.circuit.electrodes[0].load_beta,
                         (o.interface == "sshi" || o.interface == "series_sshi"
                              ? fmt::format(", gamma = {:g}", kBenchInversion)
                              : "") +
                             (o.switching_time > 0 ? fmt::format(", on-time {:g}", o.switching_time) : ""),
                         o.repeat),
             rc, br, false, f);
  if (o.flow) {
    const Params q = flow_scene(o, true);
    const Measured a = run_flow(flow_scene(o, false)), b = run_flow(q);
    print_pair(fmt::format("flow: the section 4 flag (Re 200, K* = 0.25), h = 0.02, N = 80, "
                           "t = {:g}, segment on [0.5, 1], alpha = 0.9; RC beta = 0.3 | {} "
                           "C_s = {:.4g} C_e, R_L C_e U/L = {:.4g}",
                           o.flow_t_end, f, q.circuit.electrodes[0].storage,
                           q.circuit.electrodes[0].load_beta),
               a, b, true, f);
    fmt::print("flow_{}_over_rc_wall {:.4g}\n", f, ratio(b.wall, a.wall));
  }
  fmt::print("{}_over_rc_residuals {:.4g}\n", f,
             ratio(double(br.stats.residual_evals), double(rc.stats.residual_evals)));
  return 0;
}

} // namespace piezoflag
