#include "validation/fluid_cases.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "piezoflag/errors.hpp"
#include "validation/ghia.hpp"

namespace piezoflag::validation {

namespace {
constexpr double kPi = std::numbers::pi;

/// A fluid scene on a rectangle with the same kind of boundary on opposite sides.
Params fluid_scene(std::array<double, 2> xr, int nx, std::array<double, 2> yr, int ny) {
  Params p;
  p.has_flag = false;
  p.fluid.model = FluidModelKind::NavierStokes;
  auto& ns = p.fluid.ns;
  ns.x = GridAxisParams{xr, nx, xr, 0.0};
  ns.y = GridAxisParams{yr, ny, yr, 0.0};
  p.run.sample_dt = 1.0;
  p.run.field_dt = 0.0;
  return p;
}

double order(double coarse, double fine, double ratio = 2.0) {
  return std::log(coarse / fine) / std::log(ratio);
}

Row order_row(std::string what, double coarse, double fine) {
  const double q = order(coarse, fine);
  // Second order observed to within 0.2 (the bound is >= 1.8).
  return {std::move(what), q, 2.0, q >= 1.8 ? 0.0 : 1.8 - q, 0.0};
}
} // namespace

// ------------------------------------------------------------------ cavity

Params cavity_case(int re, int n) {
  Params p = fluid_scene({0, 1}, n, {0, 1}, n);
  auto& ns = p.fluid.ns;
  ns.re = re;
  ns.initial = FluidInit::Rest;
  ns.boundary = {BoundaryKind::NoSlip, BoundaryKind::NoSlip, BoundaryKind::NoSlip,
                 BoundaryKind::NoSlip};
  ns.boundary.top_speed = 1.0;
  ns.steady_tol = 1e-5;
  p.run.t_end = re <= 100 ? 40.0 : 120.0;
  return p;
}

Report cavity_report(int re, int n) {
  const GhiaTables& ref = ghia1982(re); // throws for a Re without tables
  const Params p = cavity_case(re, n);
  const FlowRunOutput out = simulate_flow(p);
  Report rep;
  rep.name = fmt::format("cavity --re {}", re);
  rep.description = fmt::format(
      "lid-driven cavity, uniform {0} x {0} grid, steady state (t = {1:.4g}{2}) vs Ghia, Ghia & "
      "Shin (1982) Tables I-II; deviations over the lid speed",
      n, out.solver->time(), out.steady ? ", steady" : ", NOT steady");
  if (out.status != "complete") throw SolverError(out.reason, out.solver->time());
  const FluidModel& f = *out.solver;
  const auto u_at = [&](double y) { return f.probe(0.5, y)[0]; };
  const auto v_at = [&](double x) { return f.probe(x, 0.5)[1]; };
  const WorstDeviation du = worst_deviation(ref.u_vertical, u_at);
  const WorstDeviation dv = worst_deviation(ref.v_horizontal, v_at);
  const auto at = [](const CentrelineProfile& pr, double c) {
    for (std::size_t k = 0; k < pr.coord.size(); ++k)
      if (pr.coord[k] == c) return pr.value[k];
    return 0.0;
  };
  // The bound: within 2% of the lid speed at every tabulated point.
  rep.rows.push_back({fmt::format("u(0.5, {:.4f}) worst of 17", du.coord), u_at(du.coord),
                      at(ref.u_vertical, du.coord), du.deviation, 0.02});
  rep.rows.push_back({fmt::format("v({:.4f}, 0.5) worst of 17", dv.coord), v_at(dv.coord),
                      at(ref.v_horizontal, dv.coord), dv.deviation, 0.02});
  rep.rows.push_back(
      {"steady: max |du/dt|", f.diagnostics().max_change, 0.0, out.steady ? 0.0 : 1.0, 0.0});
  // Round-off of the projection: a few hundred ulps of U / h.
  const double bound = 1e-12 * n;
  rep.rows.push_back({"max |div u| (bound 1e-12 U/h)", f.diagnostics().max_divergence, 0.0,
                      f.diagnostics().max_divergence, bound});
  return rep;
}

// ------------------------------------------------------------------ Taylor–Green

Params taylor_green_case(int n, double dt, double t_end, double re) {
  Params p = fluid_scene({0, 2 * kPi}, n, {0, 2 * kPi}, n);
  auto& ns = p.fluid.ns;
  ns.re = re;
  ns.dt = dt;
  ns.initial = FluidInit::TaylorGreen;
  ns.boundary = {BoundaryKind::Periodic, BoundaryKind::Periodic, BoundaryKind::Periodic,
                 BoundaryKind::Periodic};
  p.run.t_end = t_end;
  p.run.sample_dt = t_end;
  return p;
}

TaylorGreenErrors taylor_green_errors(int n, double dt, double t_end, double re) {
  const Params p = taylor_green_case(n, dt, t_end, re);
  const FlowRunOutput out = simulate_flow(p);
  if (out.status != "complete") throw SolverError(out.reason, out.solver->time());
  const FluidModel& f = *out.solver;
  const double h = 2 * kPi / n, t = f.time();
  // sin x cos y is an eigenvector of the MAC Laplacian with eigenvalue
  // 2 * (-(2 - 2 cos h) / h^2): one second difference per direction.
  const double lambda_h = -2 * (2 - 2 * std::cos(h)) / (h * h);
  const double exact = std::exp(-2 * t / re), discrete = std::exp(lambda_h * t / re);
  TaylorGreenErrors e;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = i * h, y = (j + 0.5) * h; // u's own points: exact, no interpolation
      const double u = f.probe(x, y)[0], shape = std::sin(x) * std::cos(y);
      e.exact = std::max(e.exact, std::abs(u - shape * exact));
      e.discrete = std::max(e.discrete, std::abs(u - shape * discrete));
    }
  e.exact /= exact, e.discrete /= exact;
  e.max_divergence = f.diagnostics().max_divergence;
  return e;
}

double translating_taylor_green_difference(int n, double dt_coarse, double dt_fine, double t_end,
                                           double re) {
  // u = U0 + sin(x - U0 t) cos(y - V0 t) e^{-2t/Re}, v = V0 - cos(..) sin(..) e^{-2t/Re} is an
  // exact solution whose convection is not balanced by the pressure: AB2 is at work.
  const double u0 = 1.0, v0 = 0.5;
  const auto run = [&](double dt) {
    Params p = taylor_green_case(n, dt, t_end, re);
    auto f = make_fluid_model(p.fluid);
    f->set_velocity([&](double x, double y) {
      return std::array<double, 2>{u0 + std::sin(x) * std::cos(y), v0 - std::cos(x) * std::sin(y)};
    });
    while (f->time() < t_end * (1 - 1e-12)) {
      f->limit_next_step_to(t_end);
      f->step();
    }
    return f->snapshot();
  };
  const GridSnapshot a = run(dt_coarse), b = run(dt_fine);
  double d = 0;
  for (std::size_t k = 0; k < a.u.size(); ++k)
    d = std::max({d, std::abs(a.u[k] - b.u[k]), std::abs(a.v[k] - b.v[k])});
  return d;
}

Report taylor_green_report() {
  Report rep;
  rep.name = "taylor-green";
  rep.description = "Taylor-Green vortex, Re = 100, periodic [0, 2 pi]^2, t = 1: observed "
                    "orders (space vs the exact decay at dt = 1e-3; time vs the semi-discrete "
                    "decay at n = 32; the vortex translating at (1, 0.5), time vs dt/16)";
  const double re = 100, t_end = 1.0;
  std::vector<double> es, et;
  for (int n : {16, 32, 64})
    es.push_back(taylor_green_errors(n, 1e-3, t_end, re).exact);
  double div = 0;
  for (double dt : {0.1, 0.05, 0.025}) {
    const TaylorGreenErrors e = taylor_green_errors(32, dt, t_end, re);
    et.push_back(e.discrete);
    div = std::max(div, e.max_divergence);
  }
  rep.rows.push_back({"space error n = 16", es[0], 0, 0, 1});
  rep.rows.push_back({"space error n = 64", es[2], 0, 0, 1});
  rep.rows.push_back(order_row("space order 16 -> 32", es[0], es[1]));
  rep.rows.push_back(order_row("space order 32 -> 64", es[1], es[2]));
  rep.rows.push_back({"time error dt = 0.1", et[0], 0, 0, 1});
  rep.rows.push_back({"time error dt = 0.025", et[2], 0, 0, 1});
  rep.rows.push_back(order_row("time order 0.1 -> 0.05", et[0], et[1]));
  rep.rows.push_back(order_row("time order 0.05 -> 0.025", et[1], et[2]));
  // Translating vortex: time error by comparison with dt / 16 on the same grid (the
  // reference's own error is 1/256 of the finest's).
  std::vector<double> ec;
  for (double dt : {0.04, 0.02, 0.01})
    ec.push_back(translating_taylor_green_difference(32, dt, dt / 16, 1.0, re));
  rep.rows.push_back({"translating: time error dt = 0.04", ec[0], 0, 0, 1});
  rep.rows.push_back(order_row("translating: time order 0.04 -> 0.02", ec[0], ec[1]));
  rep.rows.push_back(order_row("translating: time order 0.02 -> 0.01", ec[1], ec[2]));
  rep.rows.push_back({"max |div u| (bound 1e-12 U/h)", div, 0, div, 1e-12 * 32 / (2 * kPi)});
  return rep;
}

// ------------------------------------------------------------------ channel

Params channel_case(int ny, bool stretched) {
  Params p = fluid_scene({0, 1}, 8, {0, 1}, ny);
  auto& ns = p.fluid.ns;
  ns.re = 10;
  ns.body_force = {0.8, 0.0}; // centre speed G Re / 8 = 1
  ns.initial = FluidInit::Rest;
  ns.boundary = {BoundaryKind::Periodic, BoundaryKind::Periodic, BoundaryKind::NoSlip,
                 BoundaryKind::NoSlip};
  if (stretched) {
    // A uniform core with cells growing towards both walls: the non-uniform operator at work.
    ns.y.uniform = {0.4, 0.6};
    ns.y.spacing = 0.2 / (ny / 4);
    ns.max_stretch = 1.25;
  }
  ns.steady_tol = 1e-9;
  p.run.t_end = 60.0;
  return p;
}

double channel_error(int ny, bool stretched) {
  const Params p = channel_case(ny, stretched);
  const FlowRunOutput out = simulate_flow(p);
  if (out.status != "complete") throw SolverError(out.reason, out.solver->time());
  const auto g = out.solver->snapshot();
  const double G = p.fluid.ns.body_force[0], re = p.fluid.ns.re;
  double e = 0;
  for (std::size_t j = 0; j < g.yc.size(); ++j) {
    const double y = g.yc[j], exact = 0.5 * G * re * y * (1 - y);
    e = std::max(e, std::abs(g.u[j * g.xc.size()] - exact));
  }
  return e / (G * re / 8);
}

Report channel_report() {
  Report rep;
  rep.name = "channel";
  rep.description = "plane Poiseuille flow, Re = 10, steady state vs u = G Re y (1 - y) / 2; "
                    "uniform and wall-stretched grids";
  const double u16 = channel_error(16, false), u32 = channel_error(32, false);
  const double s16 = channel_error(16, true), s32 = channel_error(32, true);
  // On a uniform grid the interior stencil is exact for a parabola; what is left is the
  // mirror ghost at the walls, which sets u_ghost = -u_0 for a profile whose wall slope
  // makes that off by O(h^2): the error is h^2 u_centre (measured), so 1.1 h^2 bounds it.
  rep.rows.push_back({"uniform ny = 32: max error / h^2", u32 * 32 * 32, 1.0, u32 * 32 * 32, 1.1});
  rep.rows.push_back(order_row("uniform order 16 -> 32", u16, u32));
  // Stretched towards the walls (ratio <= 1.25): first-order local truncation, but the
  // observed global order stays near 2; bound by 2 h_wall^2 at the coarsest wall cell.
  rep.rows.push_back({"stretched ny = 32: max error", s32, 0, s32, 5e-3});
  rep.rows.push_back(order_row("stretched order 16 -> 32", s16, s32));
  return rep;
}

Report run_fluid_validation(const std::string& name, int re, int cells) {
  if (name == "cavity") return cavity_report(re, cells > 0 ? cells : 128);
  if (name == "taylor-green") return taylor_green_report();
  if (name == "channel") return channel_report();
  throw InputError(fmt::format("no fluid validation case '{}'", name));
}

} // namespace piezoflag::validation
