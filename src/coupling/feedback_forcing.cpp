#include "feedback_forcing.hpp"

#include <cmath>
#include <stdexcept>

#include "piezoflag/errors.hpp"

namespace piezoflag {

FeedbackForcing::FeedbackForcing(double a, double b, std::size_t n, bool fixed_points)
    : a_(a), b_(b), fixed_(fixed_points), fx_(n, 0.0), fy_(n, 0.0), ux_(n, 0.0), uy_(n, 0.0),
      ex_(n, 0.0), ey_(n, 0.0) {}

/// M = I - c dt R with R(k, l) = G_kl w_l (G symmetric): scaled by W^(1/2) it is the
/// symmetric positive definite I + |c| dt W^(1/2) G W^(1/2).
void FeedbackForcing::factor(const FluidModel& flow, const IbPoints& p, double dt, int comp) {
  const std::size_t n = p.size();
  flow.ib_response(p.x, p.y, p.w, comp, response_);
  const double kappa = -(a_ * dt + b_) * dt;
  Eigen::MatrixXd M(n, n);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t l = 0; l < n; ++l)
      M(k, l) = (k == l ? 1.0 : 0.0) + kappa * response_[k * n + l] * std::sqrt(p.w[k] / p.w[l]);
  llt_[comp].compute(M);
  if (llt_[comp].info() != Eigen::Success)
    throw SolverError("immersed boundary: the feedback system is not positive definite", 0.0);
}

void FeedbackForcing::spread_step_force(FluidModel& flow, const IbPoints& p, double dt) {
  solve_step_force(flow, p, dt);
  spread(flow, p);
}

void FeedbackForcing::spread(FluidModel& flow, const IbPoints& p) const {
  flow.spread_force_weighted(p.x, p.y, fx_, fy_, p.w);
}

void FeedbackForcing::solve_step_force(const FluidModel& flow, const IbPoints& p, double dt) {
  const std::size_t n = p.size();
  if (!fixed_ || std::abs(dt - factored_dt_) > 1e-14 * dt) {
    factor(flow, p, dt, 0);
    factor(flow, p, dt, 1);
    factored_dt_ = dt;
  }
  std::vector<double> u0(n), v0(n);
  flow.interpolate_velocity(p.x, p.y, u0, v0);
  const double c = a_ * dt + b_;
  for (int comp = 0; comp < 2; ++comp) {
    const std::vector<double>& U = comp == 0 ? u0 : v0;
    const std::vector<double>& V = comp == 0 ? p.vx : p.vy;
    const std::vector<double>& D = comp == 0 ? p.dx : p.dy;
    const std::vector<double>& E = comp == 0 ? ex_ : ey_;
    Eigen::VectorXd r(n);
    for (std::size_t k = 0; k < n; ++k)
      r[k] = std::sqrt(p.w[k]) * (c * U[k] + a_ * (E[k] - D[k]) - b_ * V[k]);
    const Eigen::VectorXd z = llt_[comp].solve(r);
    std::vector<double>& F = comp == 0 ? fx_ : fy_;
    for (std::size_t k = 0; k < n; ++k)
      F[k] = z[k] / std::sqrt(p.w[k]);
  }
}

void FeedbackForcing::finish_step(const FluidModel& flow, const IbPoints& p, double dt) {
  flow.interpolate_velocity(p.x, p.y, ux_, uy_);
  slip_ = 0, slip_point_ = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    ex_[k] += dt * ux_[k] - p.dx[k];
    ey_[k] += dt * uy_[k] - p.dy[k];
    const double s = std::hypot(ux_[k] - p.vx[k], uy_[k] - p.vy[k]);
    if (!(s <= slip_)) slip_ = s, slip_point_ = k; // NaN lands here and sticks
  }
}

void FeedbackForcing::save(const std::string& prefix,
                           std::map<std::string, std::vector<double>>& into) const {
  into[prefix + "ex"] = ex_, into[prefix + "ey"] = ey_;
  into[prefix + "fx"] = fx_, into[prefix + "fy"] = fy_;
  into[prefix + "ux"] = ux_, into[prefix + "uy"] = uy_;
  into[prefix + "slip"] = {slip_};
}

void FeedbackForcing::restore(const std::string& prefix,
                              const std::map<std::string, std::vector<double>>& from) {
  const auto take = [&](const char* name, std::vector<double>& v) {
    const auto it = from.find(prefix + name);
    if (it == from.end() || it->second.size() != v.size())
      throw std::runtime_error("checkpoint: feedback state '" + prefix + name +
                               "' is missing or of the wrong size");
    v = it->second;
  };
  take("ex", ex_), take("ey", ey_), take("fx", fx_), take("fy", fy_), take("ux", ux_),
      take("uy", uy_);
  std::vector<double> s(1);
  take("slip", s);
  slip_ = s[0];
  factored_dt_ = -1; // refactor: the same matrix, the same factors
}

std::array<double, 2> FeedbackForcing::body_force(const IbPoints& p) const {
  double sx = 0, sy = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    sx -= fx_[k] * p.w[k], sy -= fy_[k] * p.w[k];
  return {sx, sy};
}

} // namespace piezoflag
