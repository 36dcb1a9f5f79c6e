#include "fsi_driver.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdlib>
#include <fstream>
#include <numbers>

#include "analysis/time_series.hpp"
#include "beam.hpp"
#include "coupling/feedback_forcing.hpp"
#include "initial_shape.hpp"
#include "ida_integrator.hpp"
#include "integrator.hpp"
#include "output/fields_h5.hpp"
#include "output/summary_json.hpp"
#include "output/timeseries_csv.hpp"
#include "piezoflag/errors.hpp"
#include "config.hpp"
#include "run_directory.hpp"
#include "run_driver.hpp"

namespace piezoflag {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The load the structure feels over one fluid step [t0, t0 + dt]: the fluid's feedback
/// force per node from the last step (F0), extrapolated with the slope dF.
struct StepLoad {
  double t0 = 0;
  std::vector<Vec2> F0, dF, X0;
};

/// One flag: its beam (with the feedback load), integrator and Lagrangian points.
struct CoupledFlag {
  FlagParams params;
  Vec2 offset;
  std::shared_ptr<StepLoad> load;
  std::unique_ptr<Beam> beam;
  std::unique_ptr<IdaIntegrator> integ;
  std::unique_ptr<FeedbackForcing> forcing;
  IbPoints points;
  std::vector<Vec2> F_prev, F_now; ///< the fluid's force on the nodes after the last two steps
  double dt_prev = 0;
  BeamKinematics kin;
  /// The integrator's state at the step's start, for the passes of the force iteration.
  struct Start {
    std::vector<double> y, yp;
    double w_in = 0, w_r = 0, w_damp = 0;
  } start;
};

struct RigidBody {
  BodyParams params;
  std::unique_ptr<FeedbackForcing> forcing;
  IbPoints points;
};

/// Points of a cylinder at spacing ~ body_spacing h, each weighted by its arc length.
IbPoints cylinder_points(const BodyParams& b, double h, double spacing) {
  const double r = 0.5 * b.diameter;
  const int n = std::max(8, static_cast<int>(std::ceil(std::numbers::pi * b.diameter /
                                                       (spacing * h))));
  IbPoints p;
  for (int k = 0; k < n; ++k) {
    const double th = 2 * std::numbers::pi * k / n;
    p.x.push_back(b.center[0] + r * std::cos(th));
    p.y.push_back(b.center[1] + r * std::sin(th));
  }
  p.vx.assign(n, 0.0), p.vy.assign(n, 0.0), p.dx.assign(n, 0.0), p.dy.assign(n, 0.0);
  p.w.assign(n, std::numbers::pi * b.diameter / n);
  return p;
}

/// The points stay in place; while the body spins their target velocity is the rigid
/// rotation's, and its integral over the step stands in for the displacement.
void set_body_motion(RigidBody& b, double t1, double dt) {
  const double w = t1 <= b.params.rotation_until + 1e-12 ? b.params.rotation_rate : 0.0;
  IbPoints& p = b.points;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.vx[k] = -w * (p.y[k] - b.params.center[1]);
    p.vy[k] = w * (p.x[k] - b.params.center[0]);
    p.dx[k] = dt * p.vx[k], p.dy[k] = dt * p.vy[k];
  }
}

BeamLoad step_load(std::shared_ptr<StepLoad> L) {
  return [L](double t, const std::vector<Vec2>& X, const std::vector<Vec2>&,
             std::vector<Vec2>& F) {
    const double tau = t - L->t0;
    F.resize(X.size());
    for (std::size_t k = 0; k < X.size(); ++k)
      F[k] = L->F0[k] + tau * L->dF[k];
  };
}

/// Fills the flag's points (flow frame) from its kinematics; dX from the step's start.
void flag_points(CoupledFlag& f) {
  const std::size_t n = f.kin.X.size();
  IbPoints& p = f.points;
  p.x.resize(n), p.y.resize(n), p.vx.resize(n), p.vy.resize(n), p.dx.resize(n), p.dy.resize(n);
  p.w.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 X = f.kin.X[k] + f.offset;
    p.x[k] = X.x(), p.y[k] = X.y();
    p.vx[k] = f.kin.V[k].x(), p.vy[k] = f.kin.V[k].y();
    const Vec2 d = f.kin.X[k] - f.load->X0[k];
    p.dx[k] = d.x(), p.dy[k] = d.y();
    p.w[k] = f.beam->node_weight(static_cast<int>(k));
  }
}

CoupledFlag::Start save_start(const IdaIntegrator& in) {
  return {in.state(), in.state_derivative(), in.w_in(), in.w_r(), in.w_damp()};
}

void advance_flag(CoupledFlag& f, double t1) {
  f.integ->advance_to(t1);
  f.beam->evaluate(t1, f.integ->state().data(), f.kin);
  flag_points(f);
}

struct IterationResult {
  int passes = 1;
  double residual = 0; ///< |F(g) - g| / |F(g)| of the accepted pass
  bool converged = false;
};

/// The paper's steps iii–v within one fluid step: the fluid's forceless velocity u~ is
/// fixed, so each pass re-advances the flags from the step's start under a load g held
/// over the step, solves the feedback force F(g) at the step's end from the new positions
/// and velocities, and relaxes g towards it by Aitken's rule (Küttler & Wall 2008) until
/// |F(g) - g| <= iteration_tol |F(g)| (norms weighted by arc length, over all flags). Pass
/// 1 (done by the caller) is the uncoupled step: its g is the lagged force at t1. The
/// converged step is implicit in the force: the structure and the fluid feel the same
/// F^{n+1} over the step. `omega` carries the relaxation factor from step to step.
IterationResult iterate_step_force(std::vector<CoupledFlag>& flags, const FlowSolver& flow,
                                   double t0, double t1, const CouplingParams& cp,
                                   double& omega, FsiOutput& out) {
  const double dt = t1 - t0;
  std::vector<double> g, r, r_prev, w;
  const auto gather = [&] {
    g.clear(), r.clear(), w.clear();
    for (CoupledFlag& f : flags) {
      const StepLoad& L = *f.load;
      for (std::size_t k = 0; k < L.F0.size(); ++k) {
        const Vec2 gk = L.F0[k] + dt * L.dF[k];
        g.push_back(gk.x()), g.push_back(gk.y());
        r.push_back(f.forcing->fx()[k] - gk.x()), r.push_back(f.forcing->fy()[k] - gk.y());
        w.push_back(f.points.w[k]), w.push_back(f.points.w[k]);
      }
    }
  };
  const auto dot = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      s += w[i] * a[i] * b[i];
    return s;
  };
  gather();
  IterationResult res;
  omega = std::clamp(std::abs(omega), 0.05, 1.0);
  for (;;) {
    std::vector<double> F(g.size());
    for (std::size_t i = 0; i < g.size(); ++i)
      F[i] = g[i] + r[i];
    res.residual = std::sqrt(dot(r, r)) / std::max(std::sqrt(dot(F, F)), 1e-300);
    if (res.residual <= cp.iteration_tol) {
      res.converged = true;
      break;
    }
    if (res.passes >= cp.max_iterations) break;
    if (!r_prev.empty()) {
      std::vector<double> dr(r.size());
      for (std::size_t i = 0; i < r.size(); ++i)
        dr[i] = r[i] - r_prev[i];
      const double dd = dot(dr, dr);
      if (dd > 0) omega = -omega * dot(r_prev, dr) / dd;
    }
    auto c0 = Clock::now();
    std::size_t i = 0;
    for (CoupledFlag& f : flags) {
      StepLoad& L = *f.load;
      for (std::size_t k = 0; k < L.F0.size(); ++k, i += 2) {
        L.F0[k] = Vec2(g[i] + omega * r[i], g[i + 1] + omega * r[i + 1]);
        L.dF[k] = Vec2::Zero();
      }
      f.integ->restart(t0, f.start.y, f.start.yp, f.start.w_in, f.start.w_r, f.start.w_damp,
                       f.integ->stats());
      advance_flag(f, t1);
    }
    out.structure_seconds += since(c0);
    c0 = Clock::now();
    for (CoupledFlag& f : flags)
      f.forcing->solve_step_force(flow, f.points, dt);
    out.forcing_seconds += since(c0);
    r_prev = r;
    gather();
    ++res.passes;
  }
  return res;
}

/// Where and when a run diverged: the body point with the largest slip.
std::string diverged_message(const std::vector<CoupledFlag>& flags,
                             const std::vector<RigidBody>& bodies, double t, long step,
                             double limit) {
  std::string where;
  double worst = -1;
  for (std::size_t m = 0; m < flags.size(); ++m) {
    const FeedbackForcing& F = *flags[m].forcing;
    if (!(F.slip() <= worst)) {
      const std::size_t k = F.slip_point();
      worst = F.slip();
      where = fmt::format("flag {} node {} (s = {:.4g}, x = {:.4g}, y = {:.4g})",
                          m + 1, k, double(k) / flags[m].params.n_segments,
                          flags[m].points.x[k], flags[m].points.y[k]);
    }
  }
  for (std::size_t m = 0; m < bodies.size(); ++m) {
    const FeedbackForcing& F = *bodies[m].forcing;
    if (!(F.slip() <= worst)) {
      const std::size_t k = F.slip_point();
      worst = F.slip();
      where = fmt::format("body {} point {} (x = {:.4g}, y = {:.4g})", m + 1, k,
                          bodies[m].points.x[k], bodies[m].points.y[k]);
    }
  }
  return fmt::format("the flow-structure coupling diverged at t = {:.6g} (fluid step {}): the "
                     "slip |U - V| = {:.3g} at {} exceeds coupling.max_slip = {:g}; the output "
                     "up to here is valid (its last row is the diverged state)",
                     t, step, worst, where, limit);
}

std::string prefixed(const std::string& prefix, std::size_t k, const std::string& name) {
  return k == 0 ? name : fmt::format("{}{}_{}", prefix, k + 1, name);
}

bool inside(const std::array<double, 4>& box, double x, double y, double margin) {
  return box[0] + margin <= x && x <= box[1] - margin && box[2] + margin <= y &&
         y <= box[3] - margin;
}

std::string box_text(const std::array<double, 4>& b) {
  return fmt::format("[{:.6g}, {:.6g}] x [{:.6g}, {:.6g}]", b[0], b[1], b[2], b[3]);
}

} // namespace

int FsiOutput::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return static_cast<int>(k);
  return -1;
}

std::vector<double> FsiOutput::series(const std::string& name) const {
  const int c = column(name);
  std::vector<double> s;
  if (c < 0) return s;
  for (const auto& r : rows)
    s.push_back(r[c]);
  return s;
}

std::vector<std::string> fsi_columns(const Params& p) {
  std::vector<std::string> c{"t", "fluid_dt", "cfl", "slip"};
  for (std::size_t m = 0; m < all_flags(p).size(); ++m) {
    for (std::size_t k = 1; k < sample_columns().size(); ++k)
      c.push_back(prefixed("flag", m, sample_columns()[k]));
    c.push_back(prefixed("flag", m, "fx"));
    c.push_back(prefixed("flag", m, "fy"));
    c.push_back(prefixed("flag", m, "structure_steps"));
  }
  for (std::size_t k = 0; k < p.bodies.size(); ++k) {
    c.push_back(prefixed("body", k, "cd"));
    c.push_back(prefixed("body", k, "cl"));
  }
  return c;
}

bool is_fsi_case(const Params& p) {
  return p.fluid.model == FluidModelKind::NavierStokes && (p.has_flag || !p.bodies.empty());
}

void check_fsi_geometry(const Params& p) {
  auto flow = make_flow_solver(p.fluid);
  const FlowGridInfo g = flow->grid();
  const double margin = 2 * g.h;
  const auto& box = g.uniform_box;
  for (std::size_t k = 0; k < p.bodies.size(); ++k) {
    const BodyParams& b = p.bodies[k];
    const double r = 0.5 * b.diameter;
    if (!inside(box, b.center[0] - r, b.center[1] - r, margin) ||
        !inside(box, b.center[0] + r, b.center[1] + r, margin))
      throw InputError(fmt::format(
          "body[{}] (center = [{}, {}], diameter = {}) is not inside the uniform block {} less "
          "2 h = {:.4g} (the delta function needs uniform cells): move it or enlarge "
          "fluid.x.uniform / fluid.y.uniform",
          k, b.center[0], b.center[1], b.diameter, box_text(box), margin));
    if (r < 2 * g.h)
      throw InputError(fmt::format("body[{}].diameter = {} is below 4 h = {:.4g}: the grid cannot "
                                   "resolve it (refine fluid.x.spacing / fluid.y.spacing)",
                                   k, b.diameter, 4 * g.h));
    for (std::size_t l = 0; l < k; ++l) {
      const BodyParams& o = p.bodies[l];
      const double d = std::hypot(b.center[0] - o.center[0], b.center[1] - o.center[1]);
      if (d < r + 0.5 * o.diameter + 4 * g.h)
        throw InputError(fmt::format(
            "body[{}] and body[{}] overlap or lie within 4 h = {:.4g} of each other (centres "
            "{:.4g} apart, radii {} and {}): their delta functions would share cells",
            l, k, 4 * g.h, d, 0.5 * o.diameter, r));
    }
  }
  const std::vector<FlagParams> flag_list = all_flags(p);
  for (std::size_t m = 0; m < flag_list.size(); ++m) {
    const FlagParams& f = flag_list[m];
    const std::string key = all_flags(p).size() > 1 ? fmt::format("flag[{}]", m) : "flag";
    // The rest shape, and the disc of radius L around the held end that it can sweep.
    const double x0 = f.position[0], y0 = f.position[1];
    const double hx = x0 + (f.orientation == Orientation::Inverted ? 1.0 : 0.0);
    const auto& dom = g.domain;
    if (!inside(box, x0, y0, margin) || !inside(box, x0 + 1.0, y0, margin))
      throw InputError(fmt::format(
          "{}.position = [{}, {}] puts the flag (length 1 along x) outside the uniform block "
          "{} less 2 h = {:.4g}: move it or enlarge fluid.x.uniform / fluid.y.uniform",
          key, x0, y0, box_text(box), margin));
    if (!inside(dom, hx - 1.0, y0 - 1.0, 0.0) || !inside(dom, hx + 1.0, y0 + 1.0, 0.0))
      throw InputError(fmt::format(
          "{}: the flag (length 1, held at x = {}) can reach 1 from its held end, beyond the "
          "domain {}: the flag is too long for this domain; enlarge fluid.x.range / "
          "fluid.y.range",
          key, hx, box_text(dom)));
    for (std::size_t k = 0; k < p.bodies.size(); ++k) {
      const BodyParams& b = p.bodies[k];
      // Distance from the centre to the rest segment.
      const double cx = std::clamp(b.center[0], x0, x0 + 1.0);
      const double d = std::hypot(b.center[0] - cx, b.center[1] - y0);
      if (d < 0.5 * b.diameter + 4 * g.h)
        throw InputError(fmt::format("{} and body[{}] overlap (or lie within 4 h = {:.4g}): the "
                                     "flag passes {:.4g} from the centre, the radius is {}",
                                     key, k, 4 * g.h, d, 0.5 * b.diameter));
    }
    for (std::size_t l = 0; l < m; ++l)
      if (std::abs(flag_list[l].position[1] - y0) < 4 * g.h &&
          std::abs(flag_list[l].position[0] - x0) < 1.0 + 4 * g.h)
        throw InputError(fmt::format("flag[{}] and flag[{}] overlap at rest", l, m));
  }
  if (p.solver.method != Method::Ida && p.has_flag)
    throw InputError("solver.method = \"fixed_step\" cannot be coupled to the navier_stokes fluid: "
                     "the structure's substeps follow the fluid step, which needs \"ida\"");
}

namespace {
std::vector<double> flatten(const std::vector<Vec2>& v) {
  std::vector<double> out;
  for (const Vec2& x : v)
    out.push_back(x.x()), out.push_back(x.y());
  return out;
}
std::vector<Vec2> unflatten(const std::vector<double>& v) {
  std::vector<Vec2> out(v.size() / 2);
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = Vec2(v[2 * k], v[2 * k + 1]);
  return out;
}
std::vector<double> stats_values(const SolverStats& s) {
  return {double(s.steps),           double(s.residual_evals),       double(s.jacobian_evals),
          double(s.nonlinear_iters), double(s.nonlinear_conv_fails), double(s.error_test_fails)};
}
SolverStats stats_from(const std::vector<double>& v) {
  SolverStats s;
  s.steps = long(v[0]), s.residual_evals = long(v[1]), s.jacobian_evals = long(v[2]);
  s.nonlinear_iters = long(v[3]), s.nonlinear_conv_fails = long(v[4]);
  s.error_test_fails = long(v[5]);
  return s;
}
/// The first flag's Sample from its columns of a row (columns 4.. in sample order).
Sample sample_from_row(const std::vector<double>& r) {
  Sample s;
  double* f[] = {&s.tip_x, &s.tip_y,  &s.mid_y, &s.mid_v, &s.power,          &s.e_mech,
                 &s.e_elec, &s.w_in, &s.w_r,   &s.constraint_err, &s.w_damp};
  s.t = r[0];
  for (std::size_t k = 0; k < std::size(f); ++k)
    *f[k] = r[4 + k];
  return s;
}
} // namespace

FsiOutput simulate_fsi(const Params& p, const FsiSink* sink, bool progress,
                       const FsiControl* control) {
  check_fsi_geometry(p);
  FsiOutput out;
  const auto wall0 = Clock::now();
  out.flow = make_flow_solver(p.fluid);
  FlowSolver& flow = *out.flow;
  const double h = flow.grid().h, U_inf = p.fluid.ns.inflow_speed;
  const CouplingParams& cp = p.coupling;

  std::vector<RigidBody> bodies;
  for (const BodyParams& b : p.bodies) {
    RigidBody r;
    r.params = b;
    r.points = cylinder_points(b, h, cp.body_spacing);
    r.forcing = std::make_unique<FeedbackForcing>(cp.feedback_a, cp.feedback_b, r.points.size(),
                                                  true);
    bodies.push_back(std::move(r));
  }

  const std::vector<FlagParams> flag_list = all_flags(p);
  std::vector<CoupledFlag> flags(flag_list.size());
  for (std::size_t m = 0; m < flag_list.size(); ++m) {
    CoupledFlag& f = flags[m];
    f.params = flag_list[m];
    f.offset = Vec2(f.params.position[0], f.params.position[1]);
    f.load = std::make_shared<StepLoad>();
    f.beam = std::make_unique<Beam>(f.params, p.circuit, step_load(f.load));
    const int nn = f.params.n_segments + 1;
    std::vector<Vec2> X = initial_positions(*f.beam, f.params.initial);
    std::vector<Vec2> V(nn, Vec2::Zero());
    f.load->F0.assign(nn, Vec2::Zero()), f.load->dF.assign(nn, Vec2::Zero());
    f.load->X0 = X;
    std::vector<double> y0, yp0;
    f.beam->consistent_state(0.0, X, V, {}, {}, y0, yp0);
    SolverParams sp = p.solver;
    sp.rtol = cp.rtol, sp.atol = cp.atol;
    // The last fluid step may end past t_end (steps are not shortened): allow for it.
    f.integ = std::make_unique<IdaIntegrator>(*f.beam, sp, 2 * p.run.t_end + 1.0);
    f.integ->set_stop_at_targets(true);
    f.integ->initialize(0.0, y0, yp0);
    f.beam->evaluate(0.0, f.integ->state().data(), f.kin);
    f.F_now.assign(nn, Vec2::Zero()), f.F_prev = f.F_now;
    flag_points(f);
    f.forcing = std::make_unique<FeedbackForcing>(cp.feedback_a, cp.feedback_b, nn, false);
  }

  out.columns = fsi_columns(p);

  double slip = 0;
  double omega_last = 1.0; // Aitken's factor, carried between steps
  auto emit = [&](bool field, bool grid) {
    std::vector<double> row{flow.time(), flow.dt(), flow.diagnostics().cfl, slip};
    for (std::size_t m = 0; m < flags.size(); ++m) {
      CoupledFlag& f = flags[m];
      const auto& y = f.integ->state();
      Sample s = f.beam->diagnostics(f.kin, y.data());
      s.t = flow.time();
      s.tip_x += f.offset.x(), s.tip_y += f.offset.y(), s.mid_y += f.offset.y();
      s.w_in = f.integ->w_in(), s.w_r = f.integ->w_r(), s.w_damp = f.integ->w_damp();
      const std::vector<double> v = sample_values(s);
      row.insert(row.end(), v.begin() + 1, v.end());
      const auto F = f.forcing->body_force(f.points);
      row.push_back(F[0]), row.push_back(F[1]);
      row.push_back(static_cast<double>(f.integ->stats().steps));
      if (m == 0) {
        out.flag_samples.push_back(s);
        if (field && sink && sink->on_flag_field) {
          FieldSnapshot snap = f.beam->snapshot(f.kin, y.data());
          snap.t = flow.time();
          for (auto& x : snap.x) x += f.offset.x();
          for (auto& yy : snap.y) yy += f.offset.y();
          sink->on_flag_field(snap);
        }
      }
    }
    for (RigidBody& b : bodies) {
      const auto F = b.forcing->body_force(b.points);
      const double q = 0.5 * U_inf * U_inf * b.params.diameter;
      row.push_back(F[0] / q), row.push_back(F[1] / q);
    }
    if (field && grid && sink && sink->on_grid_field) sink->on_grid_field(flow.snapshot());
    out.rows.push_back(row);
    if (sink && sink->on_row) sink->on_row(row);
  };

  const double t_end = p.run.t_end;
  const bool fields_on = p.run.field_dt > 0;
  long ks = 1, kf = 1, kc = 1;

  // A checkpoint restarts each flag's integrator at its own state (both in the run that
  // writes it and in one that resumes from it), so that the two continue identically.
  auto take_checkpoint = [&](double t) {
    Checkpoint c;
    c.t = t;
    for (auto& [name, values] : flow.save_state())
      c.arrays["flow/" + name] = values;
    for (std::size_t m = 0; m < flags.size(); ++m) {
      CoupledFlag& f = flags[m];
      const std::string pre = fmt::format("flag{}/", m);
      const std::vector<double> y = f.integ->state(), yp = f.integ->state_derivative();
      f.integ->restart(t, y, yp, f.integ->w_in(), f.integ->w_r(), f.integ->w_damp(),
                       f.integ->stats());
      c.arrays[pre + "y"] = y, c.arrays[pre + "yp"] = yp;
      c.arrays[pre + "works"] = {f.integ->w_in(), f.integ->w_r(), f.integ->w_damp()};
      c.arrays[pre + "stats"] = stats_values(f.integ->stats());
      c.arrays[pre + "F_now"] = flatten(f.F_now), c.arrays[pre + "F_prev"] = flatten(f.F_prev);
      c.arrays[pre + "dt_prev"] = {f.dt_prev};
      f.forcing->save(pre, c.arrays);
    }
    for (std::size_t k = 0; k < bodies.size(); ++k)
      bodies[k].forcing->save(fmt::format("body{}/", k), c.arrays);
    c.arrays["driver"] = {double(ks),         double(kf),          double(kc),
                          double(out.fluid_steps), slip,           out.fluid_seconds,
                          out.structure_seconds,   out.forcing_seconds};
    c.arrays["iterations"] = {double(out.iterations), double(out.unconverged_steps),
                              out.max_iteration_residual, omega_last};
    if (sink && sink->on_checkpoint) sink->on_checkpoint(c);
  };
  auto resume_from = [&](const Checkpoint& c) {
    FlowState fs;
    for (const auto& [key, values] : c.arrays)
      if (key.rfind("flow/", 0) == 0) fs[key.substr(5)] = values;
    flow.restore_state(fs);
    for (std::size_t m = 0; m < flags.size(); ++m) {
      CoupledFlag& f = flags[m];
      const std::string pre = fmt::format("flag{}/", m);
      const long n = f.beam->layout().size, nn = 2 * (f.params.n_segments + 1);
      const std::vector<double>& w = c.at(pre + "works", 3);
      f.integ->restart(c.t, c.at(pre + "y", n), c.at(pre + "yp", n), w[0], w[1], w[2],
                       stats_from(c.at(pre + "stats", 6)));
      f.F_now = unflatten(c.at(pre + "F_now", nn)), f.F_prev = unflatten(c.at(pre + "F_prev", nn));
      f.dt_prev = c.at(pre + "dt_prev", 1)[0];
      f.forcing->restore(pre, c.arrays);
      f.beam->evaluate(c.t, f.integ->state().data(), f.kin);
      f.load->X0 = f.kin.X;
      flag_points(f);
    }
    for (std::size_t k = 0; k < bodies.size(); ++k)
      bodies[k].forcing->restore(fmt::format("body{}/", k), c.arrays);
    const std::vector<double>& d = c.at("driver", 8);
    ks = long(d[0]), kf = long(d[1]), kc = long(d[2]), out.fluid_steps = long(d[3]);
    slip = d[4], out.fluid_seconds = d[5], out.structure_seconds = d[6];
    out.forcing_seconds = d[7];
    if (const auto it = c.arrays.find("iterations"); it != c.arrays.end() && it->second.size() == 4) {
      out.iterations = long(it->second[0]), out.unconverged_steps = long(it->second[1]);
      out.max_iteration_residual = it->second[2], omega_last = it->second[3];
    }
  };

  auto last_print = Clock::now();
  const double t_start = control && control->resume ? control->resume->t : 0.0;
  try {
    if (control && control->resume) {
      out.rows = control->prior_rows;
      if (!flags.empty())
        for (const auto& r : out.rows)
          out.flag_samples.push_back(sample_from_row(r));
      resume_from(*control->resume);
    } else {
      emit(true, true);
    }
    while (flow.time() < t_end * (1 - 1e-12)) {
      const double t0 = flow.time();
      // No step is shortened to land on t_end: the implicit feedback's force depends on the
      // step through its integral part, and a sliver of a step would jolt the structure.
      // The run ends at the first step at or past t_end.
      flow.clear_force();
      auto c0 = Clock::now();
      flow.step();
      out.fluid_seconds += since(c0);
      const double t1 = flow.time(), dt = t1 - t0;

      c0 = Clock::now();
      const bool iterate = cp.max_iterations > 1 && !flags.empty();
      for (CoupledFlag& f : flags) {
        if (iterate) f.start = save_start(*f.integ);
        StepLoad& L = *f.load;
        L.t0 = t0;
        L.X0 = f.kin.X;
        L.F0 = f.F_now;
        for (std::size_t k = 0; k < L.dF.size(); ++k)
          L.dF[k] = cp.extrapolation == 1 && f.dt_prev > 0
                        ? Vec2((f.F_now[k] - f.F_prev[k]) / f.dt_prev)
                        : Vec2::Zero();
        advance_flag(f, t1);
      }
      out.structure_seconds += since(c0);

      c0 = Clock::now();
      for (RigidBody& b : bodies)
        set_body_motion(b, t1, dt);
      for (RigidBody& b : bodies)
        b.forcing->spread_step_force(flow, b.points, dt);
      for (CoupledFlag& f : flags)
        f.forcing->solve_step_force(flow, f.points, dt);
      out.forcing_seconds += since(c0);
      if (iterate) {
        const IterationResult it = iterate_step_force(flags, flow, t0, t1, cp, omega_last, out);
        out.iterations += it.passes;
        out.max_iteration_residual = std::max(out.max_iteration_residual, it.residual);
        if (!it.converged) ++out.unconverged_steps;
      } else {
        ++out.iterations;
      }
      for (CoupledFlag& f : flags)
        f.forcing->spread(flow, f.points);
      c0 = Clock::now();
      flow.apply_force_impulse();
      out.fluid_seconds += since(c0);
      c0 = Clock::now();
      slip = 0;
      for (RigidBody& b : bodies) {
        b.forcing->finish_step(flow, b.points, dt);
        slip = std::max(slip, b.forcing->slip());
      }
      for (CoupledFlag& f : flags) {
        f.forcing->finish_step(flow, f.points, dt);
        slip = std::max(slip, f.forcing->slip());
        f.F_prev = f.F_now;
        for (std::size_t k = 0; k < f.F_now.size(); ++k)
          f.F_now[k] = Vec2(f.forcing->fx()[k], f.forcing->fy()[k]);
        f.dt_prev = dt;
      }
      out.forcing_seconds += since(c0);
      ++out.fluid_steps;
      if (!(slip <= cp.max_slip)) {
        emit(false, false); // the diverged state, for the post-mortem
        throw SolverError(diverged_message(flags, bodies, t1, out.fluid_steps, cp.max_slip), t1);
      }

      const bool last = t1 >= t_end * (1 - 1e-12);
      const bool is_field = (fields_on && t1 >= kf * p.run.field_dt - 1e-12) || last;
      if (t1 >= ks * p.run.sample_dt - 1e-12 || last || is_field) {
        // Field snapshot kf (1, 2, ...): the grid at every grid_field_every-th and the last.
        const int every = p.run.grid_field_every;
        emit(is_field, last || (every > 0 && kf % every == 0));
        while (ks * p.run.sample_dt <= t1 + 1e-12)
          ++ks;
        if (fields_on)
          while (kf * p.run.field_dt <= t1 + 1e-12)
            ++kf;
      }
      if (cp.checkpoint_dt > 0 && t1 >= kc * cp.checkpoint_dt - 1e-12 && !last) {
        while (kc * cp.checkpoint_dt <= t1 + 1e-12)
          ++kc;
        take_checkpoint(t1);
        if (control && control->stop_at >= 0 && t1 >= control->stop_at - 1e-12) {
          out.status = "partial";
          out.reason = fmt::format("stopped at the checkpoint at t = {:.6g} (--stop-at {:g}): "
                                   "continue with piezoflag run --restart DIR",
                                   t1, control->stop_at);
          break;
        }
      }
      if (progress && Clock::now() - last_print > std::chrono::seconds(2)) {
        last_print = Clock::now();
        // Fractions of what this run (maybe resumed) has to do.
        const double el = since(wall0), frac = (t1 - t_start) / std::max(1e-12, t_end - t_start);
        std::string what;
        if (!flags.empty())
          what += fmt::format(", tip y {:.4f}", flags[0].kin.X[flags[0].beam->tip_node()].y() +
                                                    flags[0].offset.y());
        if (!bodies.empty()) {
          const auto F = bodies[0].forcing->body_force(bodies[0].points);
          what += fmt::format(", cd {:.3f}", F[0] / (0.5 * U_inf * U_inf * bodies[0].params.diameter));
        }
        fmt::print(stderr,
                   "  t = {:.4g} / {:.4g} ({:.0f}%), {} fluid steps, dt {:.3g}, slip {:.2e}{}, "
                   "{:.1f} s elapsed, ~{:.0f} s left\n",
                   t1, t_end, 100 * frac, out.fluid_steps, dt, slip, what, el,
                   frac > 0 ? el * (1 - frac) / frac : 0.0);
      }
    }
  } catch (const SolverError& e) {
    out.status = "partial";
    out.reason = e.what();
  }
  if (!flags.empty()) out.flag_stats = flags[0].integ->stats();
  out.wall_seconds = since(wall0);
  out.flag_stats.wall_seconds = out.wall_seconds;
  return out;
}

nlohmann::json summarize_fsi(const Params& p, const FsiOutput& out) {
  nlohmann::json j;
  j["status"] = out.status;
  if (!out.reason.empty()) j["reason"] = out.reason;
  const std::vector<double> t = out.series("t");
  j["t_reached"] = t.empty() ? 0.0 : t.back();
  j["t_end"] = p.run.t_end;
  if (p.has_flag) {
    RunOutput ro;
    ro.samples = out.flag_samples;
    ro.stats = out.flag_stats;
    ro.status = out.status;
    nlohmann::json f = summarize(p, ro);
    for (const char* k : {"omega", "periods_analysed", "analysis_window", "tip_amplitude_p2p",
                          "tip_mean_y", "Cp", "response_mode", "max_constraint_err"})
      if (f.contains(k)) j[k] = f[k];
    j["structure_solver"] = f["solver"];
    j["structure_substeps_per_fluid_step"] =
        out.fluid_steps > 0 ? double(out.flag_stats.steps) / out.fluid_steps : 0.0;
  }
  nlohmann::json bodies = nlohmann::json::array();
  for (std::size_t k = 0; k < p.bodies.size(); ++k) {
    const std::vector<double> cd = out.series(prefixed("body", k, "cd"));
    const std::vector<double> cl = out.series(prefixed("body", k, "cl"));
    nlohmann::json b{{"kind", to_string(p.bodies[k].kind)},
                     {"center", p.bodies[k].center},
                     {"diameter", p.bodies[k].diameter}};
    if (t.size() >= 8) {
      // The second half of the run: past the start-up transient.
      std::vector<double> th(t.begin() + t.size() / 2, t.end()),
          clh(cl.begin() + cl.size() / 2, cl.end()), cdh(cd.begin() + cd.size() / 2, cd.end());
      const analysis::PeriodicStats st = analysis::periodic_stats(th, clh);
      const bool periodic = st.periods >= 1;
      const double ta = periodic ? st.t_begin : th.front(), tb = periodic ? st.t_end : th.back();
      b["cd_mean"] = analysis::periodic_stats(th, cdh, 0.0).mean;
      b["cl_amplitude"] = 0.5 * st.p2p;
      b["strouhal"] = st.omega / (2 * std::numbers::pi) * p.bodies[k].diameter /
                      p.fluid.ns.inflow_speed;
      b["periods_analysed"] = st.periods;
      b["analysis_window"] = {ta, tb};
    }
    bodies.push_back(b);
  }
  if (!p.bodies.empty()) j["bodies"] = bodies;
  const FlowGridInfo g = out.flow->grid();
  const double steps = std::max<long>(1, out.fluid_steps);
  j["fluid"] = {{"re", p.fluid.ns.re},       {"grid", {g.nx, g.ny}},
                {"spacing", g.h},            {"uniform_box", g.uniform_box},
                {"domain", g.domain},        {"linear_solver", out.flow->linear_solver()}};
  j["coupling"] = {{"feedback_a", p.coupling.feedback_a},
                   {"feedback_b", p.coupling.feedback_b},
                   {"kernel", p.coupling.kernel},
                   {"extrapolation", p.coupling.extrapolation},
                   {"max_iterations", p.coupling.max_iterations},
                   {"iteration_tol", p.coupling.iteration_tol},
                   {"passes_per_step", out.iterations / steps},
                   {"unconverged_steps", out.unconverged_steps},
                   {"max_iteration_residual", out.max_iteration_residual}};
  j["cost"] = {{"fluid_steps", out.fluid_steps},
               {"fluid_steps_per_time_unit",
                t.empty() || t.back() <= 0 ? 0.0 : out.fluid_steps / t.back()},
               {"ms_per_step_fluid", 1e3 * out.fluid_seconds / steps},
               {"ms_per_step_structure", 1e3 * out.structure_seconds / steps},
               {"ms_per_step_forcing", 1e3 * out.forcing_seconds / steps},
               {"wall_seconds", out.wall_seconds}};
  j["wall_time"] = out.wall_seconds;
  return j;
}

namespace {

/// The run directory's writers around simulate_fsi, fresh or resumed at t_keep.
int write_fsi_run(const Params& p, const std::filesystem::path& dir, bool progress,
                  const FsiControl& control) {
  const bool resume = control.resume != nullptr;
  const double t_keep = resume ? control.resume->t : 0.0;
  const std::vector<std::string> columns = fsi_columns(p);
  output::TimeSeriesCsv csv =
      resume ? output::TimeSeriesCsv::resume(dir / "timeseries.csv", columns, t_keep)
             : output::TimeSeriesCsv(dir / "timeseries.csv", columns);
  const int N = p.flag.n_segments;
  std::vector<double> s_nodes(N + 1), s_mid(N);
  for (int k = 0; k <= N; ++k)
    s_nodes[k] = double(k) / N;
  for (int k = 0; k < N; ++k)
    s_mid[k] = (k + 0.5) / N;
  output::FieldsH5 fields_file =
      resume ? output::FieldsH5::reopen(dir / "fields.h5", t_keep)
             : (p.has_flag ? output::FieldsH5(dir / "fields.h5", s_nodes, s_mid)
                           : output::FieldsH5::without_beam(dir / "fields.h5"));
  output::FieldsH5* fields = &fields_file;
  bool grid_added = fields->has_grid();
  FsiSink sink;
  sink.on_row = [&](const std::vector<double>& r) { csv.append(r); };
  sink.on_flag_field = [&](const FieldSnapshot& f) { fields->append(f); };
  sink.on_grid_field = [&](const GridSnapshot& g) {
    if (!grid_added) fields->add_grid(g.xc, g.yc), grid_added = true;
    fields->append_grid(g);
  };
  // The rows and fields before a checkpoint are on disk before it names them.
  sink.on_checkpoint = [&](const Checkpoint& c) {
    csv.flush();
    write_checkpoint(dir / "checkpoint.h5", c);
  };
  if (progress) {
    const auto& ns = p.fluid.ns;
    fmt::print(stderr,
               "piezoflag run: {} flag(s), {} body(ies) in a {} x {} flow, Re = {:g}, "
               "t_end = {:g}{}, out {}\n",
               all_flags(p).size(), p.bodies.size(), ns.x.cells, ns.y.cells, ns.re, p.run.t_end,
               resume ? fmt::format(", resumed at t = {:.6g}", t_keep) : "", dir.string());
  }
  const FsiOutput out = simulate_fsi(p, &sink, progress, &control);
  csv.flush();
  if (out.unconverged_steps > 0)
    fmt::print(stderr,
               "piezoflag run: warning: the structure-force iteration stopped at "
               "coupling.max_iterations = {} above coupling.iteration_tol = {:g} in {} of {} "
               "steps (worst residual {:.3g}); raise max_iterations or the tolerance\n",
               p.coupling.max_iterations, p.coupling.iteration_tol, out.unconverged_steps,
               out.fluid_steps, out.max_iteration_residual);
  nlohmann::json summary = summarize_fsi(p, out);
  if (resume) summary["restarted_at"] = t_keep;
  if (out.status == "complete")
    fields->mark_complete();
  else
    fields->set_attribute("reason", out.reason);
  output::write_json_atomically(dir / "summary.json", summary);
  return out.status == "complete" ? 0 : 3;
}

/// Rows of timeseries.csv with t <= t_keep (numbers only; the header is skipped).
std::vector<std::vector<double>> read_rows(const std::filesystem::path& file, double t_keep) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("cannot read '{}' to restart from", file.string()));
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    const char* c = line.c_str();
    while (*c) {
      char* end = nullptr;
      r.push_back(std::strtod(c, &end));
      c = *end == ',' ? end + 1 : end;
      if (end == c && *c) break;
    }
    if (r.empty() || r[0] > t_keep + 1e-12 * std::max(1.0, t_keep)) break;
    rows.push_back(std::move(r));
  }
  return rows;
}

} // namespace

int run_fsi_case(const Params& p, const std::filesystem::path& dir, bool progress,
                 double stop_at) {
  check_fsi_geometry(p); // bad input writes nothing
  if (stop_at >= 0 && p.coupling.checkpoint_dt <= 0)
    throw InputError("--stop-at needs checkpoints: set coupling.checkpoint_dt > 0");
  begin_run_directory(p, dir);
  std::filesystem::remove(dir / "checkpoint.h5");
  FsiControl control;
  control.stop_at = stop_at;
  return write_fsi_run(p, dir, progress, control);
}

int restart_fsi_case(const std::filesystem::path& dir, bool progress, double t_end_override,
                     double stop_at) {
  if (!std::filesystem::is_directory(dir))
    throw InputError(fmt::format("--restart {}: no such run directory", dir.string()));
  Params p = load_case((dir / "config.toml").string());
  if (!is_fsi_case(p))
    throw InputError(fmt::format("--restart {}: only flow–structure runs (a navier_stokes "
                                 "fluid with a flag or a body) write checkpoints",
                                 dir.string()));
  Checkpoint ckpt;
  try {
    ckpt = read_checkpoint(dir / "checkpoint.h5");
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("--restart {}: {}", dir.string(), e.what()));
  }
  if (t_end_override > 0) {
    if (t_end_override <= ckpt.t)
      throw InputError(fmt::format("--set run.t_end = {} with --restart: allowed t_end > the "
                                   "checkpoint's t = {:.6g}",
                                   t_end_override, ckpt.t));
    p.run.t_end = t_end_override;
    std::ofstream(dir / "config.toml") << resolved_toml(p);
  }
  check_fsi_geometry(p);
  FsiControl control;
  control.resume = &ckpt;
  control.prior_rows = read_rows(dir / "timeseries.csv", ckpt.t);
  control.stop_at = stop_at;
  return write_fsi_run(p, dir, progress, control);
}

} // namespace piezoflag
