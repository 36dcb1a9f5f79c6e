#include "coupling/coupled_system.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "structure/beam.hpp"
#include "coupling/feedback_forcing.hpp"
#include "coupling/sheet_points.hpp"
#include "structure/initial_shape.hpp"
#include "structure/integrator.hpp"
#include "piezoflag/errors.hpp"
#include "util/stopwatch.hpp"

namespace piezoflag {

namespace {

/// The load a flag feels over one fluid step [t0, t0 + dt]: the fluid's feedback force per
/// node from the last step (F0), extrapolated with the slope dF. Shared by the flag's beam
/// (which calls it at its substeps) and the coupling (which sets it before each advance).
struct StepLoad {
  double t0 = 0;
  std::vector<Vec2> F0, dF, X0;
};

BeamLoad step_load(std::shared_ptr<StepLoad> load) {
  return [load](double t, const std::vector<Vec2>& X, const std::vector<Vec2>&,
                std::vector<Vec2>& F) {
    const double tau = t - load->t0;
    F.resize(X.size());
    for (std::size_t k = 0; k < X.size(); ++k)
      F[k] = load->F0[k] + tau * load->dF[k];
  };
}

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

/// The largest count a checkpoint may hold (2^53: every whole number up to it is a double).
constexpr double kMaxCount = 9007199254740992.0;

/// Whether a checkpoint's value can be a count: a whole number in [0, kMaxCount] (one
/// outside would be undefined as a long).
bool is_count(double x) { return x >= 0 && x <= kMaxCount && x == std::floor(x); }

SolverStats stats_from(const std::vector<double>& v) {
  SolverStats s;
  s.steps = long(v[0]), s.residual_evals = long(v[1]), s.jacobian_evals = long(v[2]);
  s.nonlinear_iters = long(v[3]), s.nonlinear_conv_fails = long(v[4]);
  s.error_test_fails = long(v[5]);
  return s;
}

/// Weighted inner products of the force iteration (arc length per component).
double weighted_dot(const std::vector<double>& w, const std::vector<double>& a,
                    const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    s += w[i] * a[i] * b[i];
  return s;
}

} // namespace

/// One flag: its beam (with the feedback load), integrator and Lagrangian points.
struct CoupledSystem::Flag {
  FlagParams params;
  Vec2 offset;
  std::shared_ptr<StepLoad> load;
  std::unique_ptr<Beam> beam;
  std::unique_ptr<StructureIntegrator> integ;
  std::unique_ptr<FeedbackForcing> forcing;
  IbPoints points;
  std::vector<Vec2> F_prev, F_now; ///< the fluid's force on the nodes after the last two steps
  double dt_prev = 0;
  BeamKinematics kin;
  /// The integrator's state at the step's start, for the passes of the force iteration
  /// (the diode bridges' modes with it: a pass may switch them).
  struct Start {
    std::vector<double> y, yp;
    double w_in = 0, w_r = 0, w_damp = 0;
    std::vector<int> modes;
  } start;

  /// The Lagrangian points on the beam (the nodes, or held back from the edges).
  std::unique_ptr<SheetPoints> sheet;
  std::vector<Vec2> node_loads() const { return sheet->to_nodes(forcing->fx(), forcing->fy()); }

  /// Fills the points (flow frame) from the kinematics; dX from the step's start.
  void update_points() {
    const std::size_t n = kin.X.size();
    IbPoints& p = points;
    p.x.resize(n), p.y.resize(n), p.vx.resize(n), p.vy.resize(n), p.dx.resize(n),
        p.dy.resize(n);
    p.w.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 X = sheet->at_point(kin.X, k) + offset;
      p.x[k] = X.x(), p.y[k] = X.y();
      const Vec2 V = sheet->at_point(kin.V, k);
      p.vx[k] = V.x(), p.vy[k] = V.y();
      const Vec2 d = sheet->at_point(kin.X, k) - sheet->at_point(load->X0, k);
      p.dx[k] = d.x(), p.dy[k] = d.y();
      p.w[k] = sheet->weight(k);
    }
  }
  void advance_to(double t1) {
    integ->advance_to(t1);
    beam->evaluate(t1, integ->state().data(), kin);
    update_points();
  }
  void save_start() {
    start = {integ->state(), integ->state_derivative(), integ->w_in(), integ->w_r(),
             integ->w_damp(), beam->bridge_modes()};
  }
  void rewind_to_start(double t0) {
    beam->set_bridge_modes(start.modes); // before the restart: it sets the roots' directions
    integ->restart(t0, start.y, start.yp, start.w_in, start.w_r, start.w_damp, integ->stats());
  }
  /// Restarts the integrator at its own state (see CoupledSystem::save); returns (y, y').
  std::pair<std::vector<double>, std::vector<double>> restart_here(double t) {
    std::vector<double> y = integ->state(), yp = integ->state_derivative();
    integ->restart(t, y, yp, integ->w_in(), integ->w_r(), integ->w_damp(), integ->stats());
    return {std::move(y), std::move(yp)};
  }
};

/// A rigid body held in place (or spun briefly) by its feedback force.
struct CoupledSystem::Body {
  BodyParams params;
  std::unique_ptr<FeedbackForcing> forcing;
  IbPoints points;

  /// The points stay in place; while the body spins their target velocity is the rigid
  /// rotation's, and its integral over the step stands in for the displacement.
  void set_motion(double t1, double dt) {
    const double w = t1 <= params.rotation_until + 1e-12 ? params.rotation_rate : 0.0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      points.vx[k] = -w * (points.y[k] - params.center[1]);
      points.vy[k] = w * (points.x[k] - params.center[0]);
      points.dx[k] = dt * points.vx[k], points.dy[k] = dt * points.vy[k];
    }
  }
};

std::string prefixed_column(const std::string& prefix, std::size_t k, const std::string& name) {
  return k == 0 ? name : fmt::format("{}{}_{}", prefix, k + 1, name);
}

std::vector<std::string> coupled_columns(const Params& p) {
  std::vector<std::string> c{"t", "fluid_dt", "cfl", "slip"};
  for (std::size_t m = 0; m < all_flags(p).size(); ++m) {
    for (std::size_t k = 1; k < sample_columns().size(); ++k)
      c.push_back(prefixed_column("flag", m, sample_columns()[k]));
    c.push_back(prefixed_column("flag", m, "fx"));
    c.push_back(prefixed_column("flag", m, "fy"));
    c.push_back(prefixed_column("flag", m, "structure_steps"));
    // [[electrode]]: the per-electrode columns of a structure run (Beam::electrode_columns).
    for (const std::string& e : Beam(all_flags(p)[m], p.circuit).electrode_columns())
      c.push_back(prefixed_column("flag", m, e));
  }
  for (std::size_t k = 0; k < p.bodies.size(); ++k) {
    c.push_back(prefixed_column("body", k, "cd"));
    c.push_back(prefixed_column("body", k, "cl"));
  }
  return c;
}

CoupledSystem::CoupledSystem(const Params& p, std::unique_ptr<FluidModel> fluid)
    : p_(p), fluid_(std::move(fluid)) {
  const CouplingParams& coupling = p_.coupling;
  fluid_->set_delta_kernel(delta_kernel_from_name(coupling.kernel));
  const double h = fluid_->grid().h;
  for (const BodyParams& b : p_.bodies) {
    Body r;
    r.params = b;
    r.points = cylinder_points(b, h, coupling.body_spacing);
    r.forcing = std::make_unique<FeedbackForcing>(coupling.feedback_a, coupling.feedback_b,
                                                  r.points.size(), true);
    bodies_.push_back(std::move(r));
  }
  const std::vector<FlagParams> flag_list = all_flags(p_);
  flags_.resize(flag_list.size());
  for (std::size_t m = 0; m < flag_list.size(); ++m) {
    Flag& f = flags_[m];
    f.params = flag_list[m];
    f.offset = Vec2(f.params.position[0], f.params.position[1]);
    f.load = std::make_shared<StepLoad>();
    f.beam = std::make_unique<Beam>(f.params, p_.circuit, step_load(f.load));
    const int nn = f.params.n_segments + 1;
    std::vector<Vec2> X = initial_positions(*f.beam, f.params.initial);
    std::vector<Vec2> V(nn, Vec2::Zero());
    f.load->F0.assign(nn, Vec2::Zero()), f.load->dF.assign(nn, Vec2::Zero());
    f.load->X0 = X;
    std::vector<double> y0, yp0;
    f.beam->consistent_state(0.0, X, V, {}, {}, y0, yp0);
    SolverParams sp = p_.solver;
    sp.rtol = coupling.rtol, sp.atol = coupling.atol;
    // The last fluid step may end past t_end (steps are not shortened): allow for it.
    f.integ = make_integrator(*f.beam, sp, 2 * p_.run.t_end + 1.0);
    f.integ->set_stop_at_targets(true);
    f.integ->initialize(0.0, y0, yp0);
    f.beam->evaluate(0.0, f.integ->state().data(), f.kin);
    f.F_now.assign(nn, Vec2::Zero()), f.F_prev = f.F_now;
    // Both edges alike: the smoothing reaches past either; the held edge barely moves,
    // so there its retraction hardly matters.
    const double delta = coupling.edge_retraction * h;
    f.sheet = std::make_unique<SheetPoints>(f.params.n_segments, f.beam->ds(), delta, delta);
    f.update_points();
    f.forcing = std::make_unique<FeedbackForcing>(coupling.feedback_a, coupling.feedback_b, nn,
                                                  false);
  }
}

CoupledSystem::~CoupledSystem() = default;

double CoupledSystem::time() const { return fluid_->time(); }
double CoupledSystem::dt() const { return fluid_->dt(); }
std::size_t CoupledSystem::flag_count() const { return flags_.size(); }
std::size_t CoupledSystem::body_count() const { return bodies_.size(); }
SolverStats CoupledSystem::flag_stats(std::size_t m) const { return flags_[m].integ->stats(); }
std::unique_ptr<FluidModel> CoupledSystem::release_fluid() { return std::move(fluid_); }

void CoupledSystem::step() {
  const double t0 = fluid_->time();
  // No step is shortened to land on t_end: the implicit feedback's force depends on the
  // step through its integral part, and a sliver of a step would jolt the structure.
  fluid_->clear_force();
  {
    PhaseTimer timer(cost_.fluid_seconds);
    fluid_->step();
  }
  cost_.fluid_threads_mean = fluid_->timings().mean_threads;
  const double t1 = fluid_->time(), dt = t1 - t0;
  if (const double a_dt2 = std::abs(p_.coupling.feedback_a) * dt * dt; !flags_.empty()) {
    if (a_dt2 > cost_.max_feedback_dt2)
      cost_.max_feedback_dt2 = a_dt2, cost_.max_feedback_dt2_at = t1;
    if (a_dt2 > kFeedbackStabilityEdge) ++cost_.steps_above_feedback_edge;
  }
  advance_flags_lagged(t0, t1);
  solve_step_forces(t1, dt);
  if (p_.coupling.max_iterations > 1 && !flags_.empty())
    iterate_step_force(t0, t1);
  else
    ++cost_.passes;
  for (Flag& f : flags_)
    f.forcing->spread(*fluid_, f.points);
  {
    PhaseTimer timer(cost_.fluid_seconds);
    fluid_->apply_force_impulse();
  }
  finish_step(dt);
  ++cost_.fluid_steps;
  if (!(slip_ <= p_.coupling.max_slip)) throw CouplingDiverged(divergence_message(), t1);
}

/// Step 2: each flag over [t0, t1] under the last step's force (held or extrapolated).
void CoupledSystem::advance_flags_lagged(double t0, double t1) {
  PhaseTimer timer(cost_.structure_seconds);
  const bool iterate = p_.coupling.max_iterations > 1;
  for (Flag& f : flags_) {
    if (iterate) f.save_start();
    StepLoad& load = *f.load;
    load.t0 = t0;
    load.X0 = f.kin.X;
    load.F0 = f.F_now;
    for (std::size_t k = 0; k < load.dF.size(); ++k)
      load.dF[k] = p_.coupling.extrapolation == 1 && f.dt_prev > 0
                       ? Vec2((f.F_now[k] - f.F_prev[k]) / f.dt_prev)
                       : Vec2::Zero();
    f.advance_to(t1);
  }
}

/// Step 3: the bodies' forces (solved and spread at once) and the flags' (solved only:
/// the iteration may solve them again before they are spread).
void CoupledSystem::solve_step_forces(double t1, double dt) {
  PhaseTimer timer(cost_.forcing_seconds);
  for (Body& b : bodies_)
    b.set_motion(t1, dt);
  for (Body& b : bodies_)
    b.forcing->spread_step_force(*fluid_, b.points, dt);
  for (Flag& f : flags_)
    f.forcing->solve_step_force(*fluid_, f.points, dt);
}

/// The paper's steps iii–v within one fluid step: the fluid's forceless velocity u~ is
/// fixed, so each pass re-advances the flags from the step's start under a load g held
/// over the step, solves the feedback force F(g) at the step's end from the new positions
/// and velocities, and relaxes g towards it by Aitken's rule (Küttler & Wall 2008) until
/// |F(g) - g| <= iteration_tol |F(g)| (norms weighted by arc length, over all flags). Pass
/// 1 (advance_flags_lagged) is the uncoupled step: its g is the lagged force at t1. The
/// converged step is implicit in the force: the structure and the fluid feel the same
/// F^{n+1} over the step.
void CoupledSystem::iterate_step_force(double t0, double t1) {
  const CouplingParams& coupling = p_.coupling;
  ForceResidual res = force_residual(t1 - t0), prev;
  int passes = 1;
  bool converged = false;
  aitken_factor_ = std::clamp(std::abs(aitken_factor_), 0.05, 1.0);
  for (;;) {
    if (res.relative <= coupling.iteration_tol) {
      converged = true;
      break;
    }
    if (passes >= coupling.max_iterations) break;
    if (!prev.r.empty()) update_aitken_factor(prev, res);
    repeat_step_under(res, t0, t1);
    prev = std::move(res);
    res = force_residual(t1 - t0);
    ++passes;
  }
  cost_.passes += passes;
  cost_.max_iteration_residual = std::max(cost_.max_iteration_residual, res.relative);
  if (!converged) ++cost_.unconverged_steps;
}

/// g, the load the flags were advanced under (at the step's end), r = F(g) - g with F the
/// feedback force just solved, the arc-length weights, and |r| / |F|.
CoupledSystem::ForceResidual CoupledSystem::force_residual(double dt) const {
  ForceResidual res;
  for (const Flag& f : flags_) {
    const StepLoad& load = *f.load;
    const std::vector<Vec2> Fk = f.node_loads();
    for (std::size_t k = 0; k < load.F0.size(); ++k) {
      const Vec2 gk = load.F0[k] + dt * load.dF[k];
      const double wk = f.beam->node_weight(static_cast<int>(k));
      res.g.push_back(gk.x()), res.g.push_back(gk.y());
      res.r.push_back(Fk[k].x() - gk.x()), res.r.push_back(Fk[k].y() - gk.y());
      res.w.push_back(wk), res.w.push_back(wk);
    }
  }
  std::vector<double> F(res.g.size());
  for (std::size_t i = 0; i < F.size(); ++i)
    F[i] = res.g[i] + res.r[i];
  res.relative = std::sqrt(weighted_dot(res.w, res.r, res.r)) /
                 std::max(std::sqrt(weighted_dot(res.w, F, F)), 1e-300);
  return res;
}

/// Aitken's rule: omega <- -omega (r_prev . (r - r_prev)) / |r - r_prev|^2.
void CoupledSystem::update_aitken_factor(const ForceResidual& prev, const ForceResidual& now) {
  std::vector<double> dr(now.r.size());
  for (std::size_t i = 0; i < dr.size(); ++i)
    dr[i] = now.r[i] - prev.r[i];
  const double dd = weighted_dot(now.w, dr, dr);
  if (dd > 0) aitken_factor_ = -aitken_factor_ * weighted_dot(now.w, prev.r, dr) / dd;
}

/// One more pass: the flags from the step's start under g + omega r held over the step,
/// then the feedback force for their new positions and velocities.
void CoupledSystem::repeat_step_under(const ForceResidual& res, double t0, double t1) {
  {
    PhaseTimer timer(cost_.structure_seconds);
    std::size_t i = 0;
    for (Flag& f : flags_) {
      StepLoad& load = *f.load;
      for (std::size_t k = 0; k < load.F0.size(); ++k, i += 2) {
        load.F0[k] = Vec2(res.g[i] + aitken_factor_ * res.r[i],
                          res.g[i + 1] + aitken_factor_ * res.r[i + 1]);
        load.dF[k] = Vec2::Zero();
      }
      f.rewind_to_start(t0);
      f.advance_to(t1);
    }
  }
  PhaseTimer timer(cost_.forcing_seconds);
  for (Flag& f : flags_)
    f.forcing->solve_step_force(*fluid_, f.points, t1 - t0);
}

/// Step 4: the fluid velocity at the points after the impulse, the integral state and the
/// slip; the flags keep this step's force for the next.
void CoupledSystem::finish_step(double dt) {
  PhaseTimer timer(cost_.forcing_seconds);
  slip_ = 0;
  for (Body& b : bodies_) {
    b.forcing->finish_step(*fluid_, b.points, dt);
    slip_ = std::max(slip_, b.forcing->slip());
  }
  for (Flag& f : flags_) {
    f.forcing->finish_step(*fluid_, f.points, dt);
    slip_ = std::max(slip_, f.forcing->slip());
    f.F_prev = f.F_now;
    f.F_now = f.node_loads();
    f.dt_prev = dt;
  }
}

Sample CoupledSystem::flag_sample(std::size_t m) const {
  const Flag& f = flags_[m];
  Sample s = f.beam->diagnostics(f.kin, f.integ->state().data());
  s.t = fluid_->time();
  s.tip_x += f.offset.x(), s.tip_y += f.offset.y(), s.mid_y += f.offset.y();
  s.w_in = f.integ->w_in(), s.w_r = f.integ->w_r(), s.w_damp = f.integ->w_damp();
  return s;
}

std::vector<double> CoupledSystem::row() const {
  std::vector<double> row{fluid_->time(), fluid_->dt(), fluid_->diagnostics().cfl, slip_};
  for (std::size_t m = 0; m < flags_.size(); ++m) {
    const Flag& f = flags_[m];
    const std::vector<double> v = sample_values(flag_sample(m));
    row.insert(row.end(), v.begin() + 1, v.end());
    const auto F = f.forcing->body_force(f.points);
    row.push_back(F[0]), row.push_back(F[1]);
    row.push_back(static_cast<double>(f.integ->stats().steps));
    if (f.beam->layout().electrodes) {
      const std::vector<double> e = f.beam->electrode_values(f.kin, f.integ->state().data());
      row.insert(row.end(), e.begin(), e.end());
    }
  }
  const double U = p_.fluid.ns.inflow_speed;
  for (const Body& b : bodies_) {
    const auto F = b.forcing->body_force(b.points);
    const double q = 0.5 * U * U * b.params.diameter;
    row.push_back(F[0] / q), row.push_back(F[1] / q);
  }
  return row;
}

FieldSnapshot CoupledSystem::flag_snapshot(std::size_t m) const {
  const Flag& f = flags_[m];
  FieldSnapshot snap = f.beam->snapshot(f.kin, f.integ->state().data());
  snap.t = fluid_->time();
  for (auto& x : snap.x)
    x += f.offset.x();
  for (auto& y : snap.y)
    y += f.offset.y();
  return snap;
}

std::array<double, 2> CoupledSystem::tip(std::size_t m) const {
  const Flag& f = flags_[m];
  const Vec2 X = f.kin.X[f.beam->tip_node()] + f.offset;
  return {X.x(), X.y()};
}

double CoupledSystem::body_cd(std::size_t k) const {
  const Body& b = bodies_[k];
  const double U = p_.fluid.ns.inflow_speed;
  return b.forcing->body_force(b.points)[0] / (0.5 * U * U * b.params.diameter);
}

Checkpoint CoupledSystem::save() {
  Checkpoint c;
  const double t = fluid_->time();
  c.t = t;
  for (auto& [name, values] : fluid_->save_state())
    c.arrays["flow/" + name] = values;
  for (std::size_t m = 0; m < flags_.size(); ++m) {
    Flag& f = flags_[m];
    const std::string pre = fmt::format("flag{}/", m);
    auto [y, yp] = f.restart_here(t);
    c.arrays[pre + "y"] = std::move(y), c.arrays[pre + "yp"] = std::move(yp);
    c.arrays[pre + "works"] = {f.integ->w_in(), f.integ->w_r(), f.integ->w_damp()};
    c.arrays[pre + "stats"] = stats_values(f.integ->stats());
    c.arrays[pre + "F_now"] = flatten(f.F_now), c.arrays[pre + "F_prev"] = flatten(f.F_prev);
    c.arrays[pre + "dt_prev"] = {f.dt_prev};
    if (f.beam->n_roots() > 0) { // the bridges' modes: (y, y') alone do not say them
      const std::vector<int>& modes = f.beam->bridge_modes();
      c.arrays[pre + "bridge_modes"] = std::vector<double>(modes.begin(), modes.end());
    }
    f.forcing->save(pre, c.arrays);
  }
  for (std::size_t k = 0; k < bodies_.size(); ++k)
    bodies_[k].forcing->save(fmt::format("body{}/", k), c.arrays);
  c.arrays["coupling"] = {double(cost_.fluid_steps), slip_, cost_.fluid_seconds,
                          cost_.structure_seconds, cost_.forcing_seconds};
  c.arrays["iterations"] = {double(cost_.passes), double(cost_.unconverged_steps),
                            cost_.max_iteration_residual, aitken_factor_};
  c.arrays["feedback_edge"] = {double(cost_.steps_above_feedback_edge), cost_.max_feedback_dt2,
                               cost_.max_feedback_dt2_at};
  return c;
}

void CoupledSystem::restore(const Checkpoint& c) {
  FlowState fs;
  for (const auto& [key, values] : c.arrays)
    if (key.rfind("flow/", 0) == 0) fs[key.substr(5)] = values;
  fluid_->restore_state(fs);
  // The flow's own clock and the checkpoint's: one state at one time.
  if (!(std::abs(fluid_->time() - c.t) <= 1e-9 * std::max(1.0, std::abs(c.t))))
    throw std::runtime_error(fmt::format("checkpoint: its time t = {:.12g} is not its flow's "
                                         "(t = {:.12g})",
                                         c.t, fluid_->time()));
  for (std::size_t m = 0; m < flags_.size(); ++m) {
    Flag& f = flags_[m];
    const std::string pre = fmt::format("flag{}/", m);
    const long n = f.beam->layout().size, nn = 2 * (f.params.n_segments + 1);
    const std::vector<double>& w = c.at(pre + "works", 3);
    if (f.beam->n_roots() > 0) {
      const std::vector<double>& m =
          c.whole_numbers(pre + "bridge_modes", f.beam->bridge_modes().size(), -2, 2);
      f.beam->set_bridge_modes(std::vector<int>(m.begin(), m.end()));
    }
    f.integ->restart(c.t, c.at(pre + "y", n), c.at(pre + "yp", n), w[0], w[1], w[2],
                     stats_from(c.whole_numbers(pre + "stats", 6, 0, kMaxCount)));
    f.F_now = unflatten(c.at(pre + "F_now", nn)), f.F_prev = unflatten(c.at(pre + "F_prev", nn));
    f.dt_prev = c.at(pre + "dt_prev", 1)[0];
    f.forcing->restore(pre, c.arrays);
    f.beam->evaluate(c.t, f.integ->state().data(), f.kin);
    f.load->X0 = f.kin.X;
    f.update_points();
  }
  for (std::size_t k = 0; k < bodies_.size(); ++k)
    bodies_[k].forcing->restore(fmt::format("body{}/", k), c.arrays);
  const std::vector<double>& d = c.at("coupling", 5);
  if (!is_count(d[0]))
    throw std::runtime_error(fmt::format("checkpoint: 'coupling'[0] = {} is not a step count", d[0]));
  cost_.fluid_steps = long(d[0]), slip_ = d[1], cost_.fluid_seconds = d[2];
  cost_.structure_seconds = d[3], cost_.forcing_seconds = d[4];
  const std::vector<double>& it = c.at("iterations", 4);
  for (int k : {0, 1})
    if (!is_count(it[k]))
      throw std::runtime_error(
          fmt::format("checkpoint: 'iterations'[{}] = {} is not a count", k, it[k]));
  cost_.passes = long(it[0]), cost_.unconverged_steps = long(it[1]);
  cost_.max_iteration_residual = it[2], aitken_factor_ = it[3];
  // How the run met the feedback's edge so far, so that a restarted run warns as the
  // uninterrupted one would (a checkpoint of an earlier build has no record: from here on).
  if (c.arrays.count("feedback_edge")) {
    const std::vector<double>& e = c.at("feedback_edge", 3);
    if (!(is_count(e[0]) && e[1] >= 0))
      throw std::runtime_error(fmt::format("checkpoint: 'feedback_edge' = [{}, {}, {}] is not "
                                           "a step count and a gain",
                                           e[0], e[1], e[2]));
    cost_.steps_above_feedback_edge = long(e[0]);
    cost_.max_feedback_dt2 = e[1], cost_.max_feedback_dt2_at = e[2];
  }
}

std::string CoupledSystem::divergence_message() const {
  std::string where;
  double worst = -1;
  for (std::size_t m = 0; m < flags_.size(); ++m) {
    const FeedbackForcing& F = *flags_[m].forcing;
    if (!(F.slip() <= worst)) {
      const std::size_t k = F.slip_point();
      worst = F.slip();
      where = fmt::format("flag {} node {} (s = {:.4g}, x = {:.4g}, y = {:.4g})", m + 1, k,
                          double(k) / flags_[m].params.n_segments, flags_[m].points.x[k],
                          flags_[m].points.y[k]);
    }
  }
  for (std::size_t m = 0; m < bodies_.size(); ++m) {
    const FeedbackForcing& F = *bodies_[m].forcing;
    if (!(F.slip() <= worst)) {
      const std::size_t k = F.slip_point();
      worst = F.slip();
      where = fmt::format("body {} point {} (x = {:.4g}, y = {:.4g})", m + 1, k,
                          bodies_[m].points.x[k], bodies_[m].points.y[k]);
    }
  }
  return fmt::format("the flow-structure coupling diverged at t = {:.6g} (fluid step {}): the "
                     "slip |U - V| = {:.3g} at {} exceeds coupling.max_slip = {:g}; the output "
                     "up to here is valid (its last row is the diverged state)",
                     fluid_->time(), cost_.fluid_steps, worst, where, p_.coupling.max_slip);
}

} // namespace piezoflag
