#include "validation/fsi_cases.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "piezoflag/errors.hpp"

namespace piezoflag::validation {

namespace {
/// Fewest cells along an axis that meet the stretching bound (tries, as the grid would),
/// searched in steps of `step`.
int cells_for(GridAxisParams axis, Params& p, bool x_axis, int step = 4) {
  const int uniform = static_cast<int>(std::ceil((axis.uniform[1] - axis.uniform[0]) / axis.spacing));
  for (int n = uniform + 8;; n += step) {
    axis.cells = n;
    (x_axis ? p.fluid.ns.x : p.fluid.ns.y) = axis;
    try {
      make_fluid_model(p.fluid);
      return n;
    } catch (const InputError&) {
      if (n > 20 * uniform) throw;
    }
  }
}

/// Distance of x outside [lo, hi] (0 inside).
double outside(double x, double lo, double hi) { return std::max({lo - x, x - hi, 0.0}); }
} // namespace

Params cylinder_case(double re, int cells_per_diameter, double t_end) {
  Params p;
  p.has_flag = false;
  p.fluid.model = FluidModelKind::NavierStokes;
  auto& ns = p.fluid.ns;
  ns.re = re;
  ns.boundary = {BoundaryKind::Inflow, BoundaryKind::Outflow, BoundaryKind::FreeSlip,
                 BoundaryKind::FreeSlip};
  const double h = 1.0 / cells_per_diameter;
  // The inflow 20 D upstream: at 10 D it raised St by 1.2% and Cd by 1.8% (D/20), and put
  // St and C_L just above the published spread at D/40; 30 D changes St by 0.1% more.
  GridAxisParams x{{-20, 30}, 0, {-1, 3}, h}, y{{-15, 15}, 0, {-1.5, 1.5}, h};
  // Each axis is searched with the other coarse and uniform, so that the trials are cheap.
  const GridAxisParams coarse_x{{-20, 30}, 50, {-20, 30}, 0.0};
  const GridAxisParams coarse_y{{-15, 15}, 30, {-15, 15}, 0.0};
  ns.y = coarse_y;
  x.cells = cells_for(x, p, true);
  ns.x = coarse_x;
  y.cells = cells_for(y, p, false);
  ns.x = x, ns.y = y;
  BodyParams body;
  body.center = {0, 0};
  body.diameter = 1.0;
  body.rotation_rate = 1.0;
  body.rotation_until = 2.0;
  p.bodies = {body};
  p.run.t_end = t_end;
  p.run.sample_dt = 0.05;
  p.run.field_dt = 0;
  return p;
}

CylinderForces cylinder_forces(const Params& p) {
  const FsiOutput out = simulate_fsi(p);
  CylinderForces r;
  r.status = out.status;
  if (out.status != "complete") throw SolverError("cylinder run: " + out.reason, 0.0);
  const nlohmann::json s = summarize_fsi(p, out);
  const auto& b = s["bodies"][0];
  r.cd_mean = b["cd_mean"];
  r.cl_amplitude = b["cl_amplitude"];
  r.strouhal = b["strouhal"];
  r.periods = b["periods_analysed"];
  const std::vector<double> slip = out.series("slip");
  const std::size_t half = slip.size() / 2;
  r.max_slip = *std::max_element(slip.begin() + half, slip.end());
  return r;
}

const char* cylinder_sources() {
  return "Braza, Chassaing & Ha Minh 1986 (JFM 165); Liu, Zheng & Sung 1998 (JCP 139); Lai & "
         "Peskin 2000 (JCP 160, Re 100); Kim, Kim & Choi 2001 (JCP 171, Re 100); Linnick & "
         "Fasel 2005 (JCP 204)";
}

const CylinderReference& cylinder_reference(int re) {
  // Re 100: Cd 1.364 / 1.350 / 1.447 / 1.33 / 1.34, C_L amplitude 0.25 / 0.339 / 0.323 /
  // 0.32 / 0.333, St 0.160 / 0.164 / 0.165 / 0.165 / 0.166 (sources in that order).
  static const CylinderReference re100{1.33, 1.45, 0.25, 0.34, 0.160, 0.166};
  // Re 200: Cd 1.40 / 1.31 / 1.34, C_L 0.75 / 0.69 / 0.69, St 0.20 / 0.192 / 0.197
  // (Braza, Liu, Linnick & Fasel).
  static const CylinderReference re200{1.31, 1.40, 0.69, 0.75, 0.192, 0.200};
  if (re == 100) return re100;
  if (re == 200) return re200;
  throw InputError(fmt::format("validate cylinder --re {}: published data are for Re = 100 and "
                               "200 only",
                               re));
}

Report cylinder_report(int re, int cells_per_diameter, double t_end, double allowance) {
  const CylinderReference& ref = cylinder_reference(re);
  const Params p = cylinder_case(re, cells_per_diameter, t_end);
  const CylinderForces f = cylinder_forces(p);
  Report rep;
  rep.name = fmt::format("cylinder --re {}", re);
  rep.description = fmt::format(
      "fixed cylinder, Re = {}, h = D/{}, t in [0, {:g}], statistics over the last half ({} "
      "shedding periods), against the published spread [{}]; error = distance outside the "
      "spread, tolerance = {:g} x its width",
      re, cells_per_diameter, t_end, f.periods, cylinder_sources(), allowance);
  const auto row = [&](const char* what, double m, double lo, double hi) {
    rep.rows.push_back({fmt::format("{} (spread {:.3f}..{:.3f})", what, lo, hi), m,
                        0.5 * (lo + hi), outside(m, lo, hi), allowance * (hi - lo)});
  };
  row("mean drag coefficient", f.cd_mean, ref.cd_lo, ref.cd_hi);
  row("lift coefficient amplitude", f.cl_amplitude, ref.cl_lo, ref.cl_hi);
  row("Strouhal number", f.strouhal, ref.st_lo, ref.st_hi);
  rep.rows.push_back({"max slip |U - V| (last half, bound 1e-2)", f.max_slip, 0.0, f.max_slip, 1e-2});
  return rep;
}

Params piezo_flag_case(double stiffness, double alpha, double beta, double omega0, double h,
                       int n_segments, double t_end) {
  Params p;
  p.has_flag = true;
  p.flag.n_segments = n_segments;
  p.flag.mass_ratio = 1.0;
  p.flag.stiffness = stiffness;
  p.flag.orientation = Orientation::Inverted;
  p.flag.initial.shape = ShapeKind::Loaded;
  // A small kick: the capacitor starts discharged (v = 0) at the initial curvature, so an
  // open circuit (large beta) remembers the initial shape as a rest shape, alpha^2/(1 +
  // alpha^2) of it, until the charge leaks away on a time ~ beta (1 + alpha^2).
  p.flag.initial.amplitude = 0.005;
  p.circuit = {alpha, beta, omega0};
  p.fluid.model = FluidModelKind::NavierStokes;
  auto& ns = p.fluid.ns;
  ns.re = 200;
  // At the paper's spacing, the paper's grid (the navier_stokes defaults, 500 x 400);
  // otherwise the fewest cells that keep the stretching ratio <= 1.1.
  if (std::abs(h - NavierStokesParams{}.x.spacing) > 1e-12) {
    GridAxisParams x{{-8, 20}, 0, {-0.5, 2.5}, h}, y{{-10, 10}, 0, {-1.2, 1.2}, h};
    const GridAxisParams coarse_x{{-8, 20}, 40, {-8, 20}, 0.0};
    const GridAxisParams coarse_y{{-10, 10}, 30, {-10, 10}, 0.0};
    ns.y = coarse_y;
    x.cells = cells_for(x, p, true);
    ns.x = coarse_x;
    y.cells = cells_for(y, p, false);
    ns.x = x, ns.y = y;
  }
  p.run.t_end = t_end;
  p.run.sample_dt = 0.01;
  p.run.field_dt = 0;
  return p;
}

void use_fitted_grid(Params& p, double h) {
  auto& ns = p.fluid.ns;
  GridAxisParams x{{-8, 20}, 0, {-0.3, 1.8}, h}, y{{-10, 10}, 0, {-1.0, 1.0}, h};
  const GridAxisParams coarse_x{{-8, 20}, 40, {-8, 20}, 0.0};
  const GridAxisParams coarse_y{{-10, 10}, 30, {-10, 10}, 0.0};
  ns.y = coarse_y;
  x.cells = cells_for(x, p, true, 1);
  ns.x = coarse_x;
  y.cells = cells_for(y, p, false, 1);
  // An even count across the centred y range: the grids of the recorded studies (375 x 356
  // at h = 0.0078). It once made the pressure solve's half-size transforms possible (17.5
  // ms per fluid step against 25.3 ms with 355 cells); odd counts are mirrored now too.
  if (y.cells % 2 != 0) ++y.cells;
  ns.x = x, ns.y = y;
  p.coupling.kernel = "bspline3";
  p.flag.n_segments = std::max(4, static_cast<int>(std::lround(1.0 / h)));
}

void use_retracted_grid(Params& p, double h) {
  use_fitted_grid(p, h);
  p.coupling.edge_retraction = kFittedEdgeRetraction;
}

Report flag_modes_report(double h, int n_segments, double t_end) {
  struct Point {
    double k, beta;
    const char* expected;
  };
  // The paper's section 4.1 text on figure 5's RC column (omega0 = 0): beta = 0.01 is
  // near short circuit, beta = 100 near open circuit.
  const std::vector<Point> points{{0.1, 0.01, "large-deflection"},
                                  {0.1, 100, "symmetric-flutter"},
                                  {0.25, 0.01, "symmetric-flutter"},
                                  {0.25, 0.3, "symmetric-flutter"},
                                  {0.25, 100, "small-deflection"},
                                  {0.4, 0.01, "symmetric-flutter"},
                                  {0.4, 100, "straight"}};
  Report rep;
  rep.name = "flag-modes";
  rep.description = fmt::format(
      "inverted piezoelectric flag, Re 200, m* = 1, alpha = 0.9, omega0 = 0, h = {:g}, N = {}, "
      "t in [0, {:g}]: the response mode (summary.json's rule, over the last half) against the "
      "mode the paper's section 4.1 gives for that point of its figure 5 (error 1 = other mode); "
      "measured = tip amplitude p2p, reference = omega",
      h, n_segments, t_end);
  for (const Point& pt : points) {
    const Params p = piezo_flag_case(pt.k, 0.9, pt.beta, 0.0, h, n_segments, t_end);
    const FsiOutput out = simulate_fsi(p);
    const nlohmann::json s = summarize_fsi(p, out);
    const std::string mode = out.status == "complete" && s.contains("response_mode")
                                 ? s["response_mode"].get<std::string>()
                                 : std::string("failed: ") + out.reason.substr(0, 60);
    rep.rows.push_back({fmt::format("K* = {}, beta = {}: {} (paper {})", pt.k, pt.beta, mode,
                                    pt.expected),
                        s.value("tip_amplitude_p2p", 0.0), s.value("omega", 0.0),
                        mode == pt.expected ? 0.0 : 1.0, 0.0});
  }
  return rep;
}

Report plain_flags_report(double h, int n_segments, double t_end) {
  struct Point {
    double re, k;
    const char* expected;
    const char* source;
  };
  // The paper's figure 5 column beta = 0.01 is, in its words, "the short-circuit case (or,
  // equivalently, the case without piezoelectric effect, i.e. alpha = 0)"; its figure 13b
  // (appendix A.1) is the plain flag at Re 250 in self-sustained flutter, which it matches
  // to Kim et al. 2013, Ryu et al. 2015 and Huang, Wei & Lu 2018.
  const std::vector<Point> points{
      {200, 0.1, "large-deflection", "paper fig. 5a, beta = 0.01"},
      {200, 0.25, "symmetric-flutter", "paper fig. 5b, beta = 0.01"},
      {200, 0.4, "symmetric-flutter", "paper fig. 5c, beta = 0.01"},
      {250, 0.25, "symmetric-flutter", "paper fig. 13b"}};
  Report rep;
  rep.name = "plain-flags";
  rep.description = fmt::format(
      "inverted flag without piezoelectric coupling (alpha = 0), m* = 1, h = {:g}, N = {}, "
      "feedback a = -2e4 (a = -2e5 diverges on this grid: docs/validation.md, \"Stability limit of "
      "the gain a\"), t in [0, {:g}]: the response mode against the paper's (error 1 = other "
      "mode); measured = tip amplitude p2p, reference = omega",
      h, n_segments, t_end);
  for (const Point& pt : points) {
    Params p = piezo_flag_case(pt.k, 0.0, 1.0, 0.0, h, n_segments, t_end);
    p.fluid.ns.re = pt.re;
    p.coupling.feedback_a = -2e4;
    const FsiOutput out = simulate_fsi(p);
    const nlohmann::json s = summarize_fsi(p, out);
    const std::string mode = out.status == "complete" && s.contains("response_mode")
                                 ? s["response_mode"].get<std::string>()
                                 : std::string("failed: ") + out.reason.substr(0, 60);
    rep.rows.push_back({fmt::format("Re {:g}, K* = {}: {} ({}: {})", pt.re, pt.k, mode,
                                    pt.source, pt.expected),
                        s.value("tip_amplitude_p2p", 0.0), s.value("omega", 0.0),
                        mode == pt.expected ? 0.0 : 1.0, 0.0});
  }
  return rep;
}

} // namespace piezoflag::validation
