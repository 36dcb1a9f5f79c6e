#include "fixed_step_integrator.hpp"

#include <cmath>
#include <stdexcept>
#include <fmt/format.h>

#include "piezoflag/errors.hpp"

namespace piezoflag {

FixedStepIntegrator::FixedStepIntegrator(const Beam& beam, const SolverParams& p)
    : beam_(beam), p_(p), pattern_(0) {
  const BeamLayout& L = beam.layout();
  // The scheme eliminates the voltages per curvature node; electrodes of finite length
  // (and their algebraic segment voltages) are integrated by IDA only.
  if (L.electrodes)
    throw std::invalid_argument("fixed_step: [[electrode]] circuits need solver.method = \"ida\"");
  zs_ = L.n_free;
  zq_ = zs_ + L.n_seg;
  nz_ = zq_ + (L.circuit ? L.n_curv : 0);
  pattern_ = SparsePattern(nz_);
  dt_ = p.dt;
}

void FixedStepIntegrator::set_state(double t0, const std::vector<double>& y0,
                                    const std::vector<double>& yp0) {
  const BeamLayout& L = beam_.layout();
  t_ = t_out_ = t0;
  y_ = y_prev_ = y_out_ = y0;
  yp_start_ = yp0;
  stepped_since_start_ = false;
  // Second-order start: X^{-1} = X^0 - dt V^0 + dt^2/2 A^0.
  x_old_.resize(L.n_free);
  for (int f = 0; f < L.n_free; ++f)
    x_old_[f] = y0[L.x + f] - dt_ * y0[L.v + f] + 0.5 * dt_ * dt_ * yp0[L.v + f];
}

void FixedStepIntegrator::initialize(double t0, const std::vector<double>& y0,
                                     const std::vector<double>& yp0) {
  const BeamLayout& L = beam_.layout();
  set_state(t0, y0, yp0);
  w_in_ = w_r_ = w_in_prev_ = w_r_prev_ = w_in_out_ = w_r_out_ = 0.0;
  w_d_ = w_d_prev_ = w_d_out_ = 0.0;
  y_work_.assign(L.size, 0.0);

  std::vector<double> z(nz_), r(nz_);
  for (int f = 0; f < L.n_free; ++f)
    z[f] = y0[L.x + f];
  for (int j = 0; j < L.n_seg; ++j)
    z[zs_ + j] = y0[L.sigma + j];
  if (L.circuit)
    for (int i = 0; i < L.n_curv; ++i)
      z[zq_ + i] = y0[L.q + i];
  t_ += dt_; // the pattern is recorded at a representative point
  system(z, r, true);
  t_ -= dt_;
  A_ = sun::make_csc(pattern_, ctx_);
  rhs_ = sun::make_vector(nz_, ctx_);
  dz_ = sun::make_vector(nz_, ctx_);
  ls_ =
      sun::LinearSolver(sun::not_null(SUNLinSol_KLU(rhs_.get(), A_.get(), ctx_), "SUNLinSol_KLU"));
  if (SUNLinSolInitialize(ls_.get()) != 0) throw std::runtime_error("KLU initialization failed");
}

void FixedStepIntegrator::restart(double t, const std::vector<double>& y,
                                  const std::vector<double>& yp, double w_in, double w_r,
                                  double w_damp, const SolverStats& before) {
  if (!ls_) {
    initialize(t, y, yp);
  } else {
    dt_ = p_.dt;
    set_state(t, y, yp);
  }
  w_in_ = w_in_prev_ = w_in_out_ = w_in;
  w_r_ = w_r_prev_ = w_r_out_ = w_r;
  w_d_ = w_d_prev_ = w_d_out_ = w_damp;
  stats_ = before;
}

std::vector<double> FixedStepIntegrator::state_derivative() const {
  if (!stepped_since_start_) return yp_start_;
  std::vector<double> yp(y_.size());
  for (std::size_t i = 0; i < y_.size(); ++i)
    yp[i] = (y_[i] - y_prev_[i]) / dt_;
  return yp;
}

void FixedStepIntegrator::change_step(double h) {
  const BeamLayout& L = beam_.layout();
  const double r = h / dt_;
  for (int f = 0; f < L.n_free; ++f)
    x_old_[f] = y_[L.x + f] - r * (y_[L.x + f] - x_old_[f]);
  dt_ = h;
}

void FixedStepIntegrator::expand(const std::vector<double>& z, std::vector<double>& y) const {
  const BeamLayout& L = beam_.layout();
  y = y_;
  for (int f = 0; f < L.n_free; ++f) {
    y[L.x + f] = z[f];
    y[L.v + f] = (z[f] - y_[L.x + f]) / dt_;
  }
  for (int j = 0; j < L.n_seg; ++j) {
    y[L.sigma + j] = z[zs_ + j];
    y[L.mu + j] = 0.0;
  }
  if (L.circuit)
    for (int i = 0; i < L.n_curv; ++i)
      y[L.q + i] = z[zq_ + i];
}

void FixedStepIntegrator::system(const std::vector<double>& z, std::vector<double>& r,
                                 bool with_jacobian) {
  const BeamLayout& L = beam_.layout();
  const FlagParams& fl = beam_.flag();
  const CircuitParams& cc = beam_.circuit();
  const double t1 = t_ + dt_;
  expand(z, y_work_);
  beam_.evaluate(t1, y_work_.data(), kin_);
  ++stats_.residual_evals;
  const double inv_m = 1.0 / fl.mass_ratio, inv_dt2 = 1.0 / (dt_ * dt_);
  for (int k = 0; k <= beam_.n_segments(); ++k)
    for (int a = 0; a < 2; ++a) {
      const int f = beam_.free_index(k, a);
      if (f < 0) continue;
      const double acc = (z[f] - 2.0 * y_[L.x + f] + x_old_[f]) * inv_dt2;
      r[f] = inv_m * acc - kin_.force[k][a] / beam_.node_weight(k) -
             fl.froude * inv_m * fl.gravity_direction[a] + kin_.load[k][a];
    }
  for (int j = 0; j < L.n_seg; ++j)
    r[zs_ + j] = beam_.constraint_value(kin_, j);
  const double alpha_sqrt_k = cc.alpha * std::sqrt(fl.stiffness);
  const double omega0_sq = cc.omega0 * cc.omega0, inv_beta = 1.0 / cc.beta;
  if (L.circuit)
    for (int i = 0; i < L.n_curv; ++i) {
      const double phi_new = L.inductor ? y_[L.phi + i] + dt_ * kin_.volt[i] : 0.0;
      r[zq_ + i] = (z[zq_ + i] - y_[L.q + i]) / dt_ + kin_.volt[i] * inv_beta + omega0_sq * phi_new;
    }
  if (!with_jacobian) return;
  ++stats_.jacobian_evals;
  pattern_.begin();
  for (int f = 0; f < L.n_free; ++f)
    pattern_.add(f, f, inv_m * inv_dt2);
  beam_.push_force_jacobian(kin_, 0, 0, 0, 1.0 / dt_, zs_, zq_, pattern_);
  beam_.push_constraint_jacobian(kin_, zs_, 0, pattern_);
  if (L.circuit) {
    const double dv = inv_beta + omega0_sq * dt_; // d r_Q / d v
    for (int i = 0; i < L.n_curv; ++i) {
      pattern_.add(zq_ + i, zq_ + i, 1.0 / dt_ + dv);
      beam_.push_voltage_gradient(kin_, i, zq_ + i, 0, -alpha_sqrt_k * dv, pattern_);
    }
  }
  pattern_.end();
}

void FixedStepIntegrator::step() {
  const BeamLayout& L = beam_.layout();
  std::vector<double> z(nz_), r(nz_);
  // Predictor: linear extrapolation of X, previous tension and charge.
  for (int f = 0; f < L.n_free; ++f)
    z[f] = 2.0 * y_[L.x + f] - x_old_[f];
  for (int j = 0; j < L.n_seg; ++j)
    z[zs_ + j] = y_[L.sigma + j];
  if (L.circuit)
    for (int i = 0; i < L.n_curv; ++i)
      z[zq_ + i] = y_[L.q + i];
  bool converged = false;
  double last_err = 0.0;
  for (int it = 0; it < p_.newton_max_iter; ++it) {
    system(z, r, true);
    ++stats_.nonlinear_iters;
    sun::copy_into(pattern_, A_.get());
    if (SUNLinSolSetup(ls_.get(), A_.get()) != 0)
      throw SolverError(fmt::format("fixed_step: KLU factorization failed at t = {:.6g}", t_), t_);
    double* b = N_VGetArrayPointer(rhs_.get());
    for (int i = 0; i < nz_; ++i)
      b[i] = -r[i];
    if (SUNLinSolSolve(ls_.get(), A_.get(), dz_.get(), rhs_.get(), 0.0) != 0)
      throw SolverError(fmt::format("fixed_step: KLU solve failed at t = {:.6g}", t_), t_);
    const double* d = N_VGetArrayPointer(dz_.get());
    double err = 0.0;
    const double sigma_to_x = dt_ * dt_ * beam_.flag().mass_ratio / beam_.ds();
    for (int i = 0; i < nz_; ++i) {
      z[i] += d[i];
      // A tension update moves the nodes by about dt^2 m* d(sigma)/ds: judge it by that,
      // since the tension itself is only determined to round-off times 1/dt^2.
      const bool is_sigma = i >= zs_ && i < zq_;
      const double di = is_sigma ? sigma_to_x * std::abs(d[i]) : std::abs(d[i]);
      err = std::max(err, di / (1.0 + (is_sigma ? 0.0 : std::abs(z[i]))));
    }
    last_err = err;
    if (!std::isfinite(err)) break;
    if (err < p_.newton_tol) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    ++stats_.nonlinear_conv_fails;
    throw SolverError(fmt::format("fixed_step: Newton did not converge in {} iterations at "
                                  "t = {:.6g} (dt = {:g}): last update {:.3g} against "
                                  "solver.newton_tol {:g}{}; try a smaller solver.dt",
                                  p_.newton_max_iter, t_ + dt_, dt_, last_err, p_.newton_tol,
                                  std::isfinite(last_err) ? "" : " (the iterate is not finite)"),
                      t_);
  }
  // Accept: shift the history and accumulate the works with the step-end powers.
  x_old_.assign(y_.begin() + L.x, y_.begin() + L.x + L.n_free);
  y_prev_ = y_;
  std::vector<double> y_new;
  expand(z, y_new);
  beam_.evaluate(t_ + dt_, y_new.data(), kin_);
  if (L.inductor)
    for (int i = 0; i < L.n_curv; ++i)
      y_new[L.phi + i] = y_[L.phi + i] + dt_ * kin_.volt[i];
  w_in_prev_ = w_in_;
  w_r_prev_ = w_r_;
  w_d_prev_ = w_d_;
  w_in_ += dt_ * beam_.input_power(kin_);
  w_r_ += dt_ * beam_.resistor_power(kin_);
  w_d_ += dt_ * beam_.damping_power(kin_);
  y_ = std::move(y_new);
  t_ += dt_;
  stepped_since_start_ = true;
  ++stats_.steps;
}

void FixedStepIntegrator::advance_to(double t) {
  if (stop_at_targets_ && t > t_) {
    const double n = std::ceil((t - t_) / p_.dt - 1e-9);
    const double h = (t - t_) / std::max(1.0, n);
    if (h != dt_) change_step(h);
  }
  const double eps = 1e-9 * dt_;
  while (t_ < t - eps) {
    if (stats_.steps >= p_.max_steps)
      throw SolverError(fmt::format("the step budget solver.max_steps = {} is exhausted at "
                                    "t = {:.6g}",
                                    p_.max_steps, t_),
                        t_);
    step();
  }
  // Report the solution at t by linear interpolation within the last step.
  const double th = (t_ - t < eps) ? 1.0 : 1.0 - (t_ - t) / dt_;
  y_out_.resize(y_.size());
  for (std::size_t i = 0; i < y_.size(); ++i)
    y_out_[i] = y_prev_[i] + th * (y_[i] - y_prev_[i]);
  w_in_out_ = w_in_prev_ + th * (w_in_ - w_in_prev_);
  w_r_out_ = w_r_prev_ + th * (w_r_ - w_r_prev_);
  w_d_out_ = w_d_prev_ + th * (w_d_ - w_d_prev_);
  t_out_ = t;
}

} // namespace piezoflag
