#pragma once
/// \file fixed_step_integrator.hpp
/// The reference paper's fully implicit constant-step scheme (its eqs. 3.16–3.18), on the
/// same spatial discretization as the IDA path so that the two differ only in time:
///   (1/m*)(X^{n+1} - 2X^n + X^{n-1})/dt^2 = F(X^{n+1}, sigma^{n+1/2}, Q^{n+1})/w + ...,
///   g(X^{n+1}) = 0  (the position constraint that the paper's tension equation 3.18
///                    linearizes, imposed exactly),
///   (Q^{n+1} - Q^n)/dt + v^{n+1}/beta + omega0^2 phi^{n+1} = 0,  phi^{n+1} = phi^n + dt v^{n+1},
/// whose second difference is exactly the paper's 3.17. First order in dt, numerically
/// dissipative. Each step is a Newton solve with the analytic Jacobian factored by KLU.

#include "integrator.hpp"
#include "sparse_pattern.hpp"
#include "sundials_raii.hpp"

namespace piezoflag {

class FixedStepIntegrator final : public StructureIntegrator {
public:
  FixedStepIntegrator(const Beam& beam, const SolverParams& p);

  void initialize(double t0, const std::vector<double>& y0,
                  const std::vector<double>& yp0) override;
  void restart(double t, const std::vector<double>& y, const std::vector<double>& yp,
               double w_in, double w_r, double w_damp, const SolverStats& before) override;
  /// The backward difference of the last step (the scheme's own velocity), or the y' of
  /// the last (re)start before any step.
  std::vector<double> state_derivative() const override;
  void advance_to(double t) override;
  /// Off (the default): steps of solver.dt from the start, targets between them are
  /// interpolated. On (the fluid coupling): each advance_to takes the fewest equal steps
  /// of at most solver.dt that land on the target; when that changes the step, the
  /// history X^{n-1} is moved along the last step's chord to the new step (first order,
  /// as the scheme).
  void set_stop_at_targets(bool on) override { stop_at_targets_ = on; }
  double time() const override { return t_out_; }
  const std::vector<double>& state() const override { return y_out_; }
  double w_in() const override { return w_in_out_; }
  double w_r() const override { return w_r_out_; }
  double w_damp() const override { return w_d_out_; }
  SolverStats stats() const override { return stats_; }
  std::string name() const override { return "fixed_step"; }

private:
  /// Puts the scheme at (t, y, y') with a second-order start of its history.
  void set_state(double t, const std::vector<double>& y0, const std::vector<double>& yp0);
  /// Changes the step to h, moving X^{n-1} along the chord X^n - X^{n-1}.
  void change_step(double h);
  void step();
  /// Residual and (optionally) Jacobian of one step's system in z = [X_free, sigma, Q].
  void system(const std::vector<double>& z, std::vector<double>& r, bool with_jacobian);
  /// The DAE-layout vector at t^{n+1} implied by z.
  void expand(const std::vector<double>& z, std::vector<double>& y) const;

  const Beam& beam_;
  SolverParams p_;
  int nz_ = 0, zs_ = 0, zq_ = 0; ///< size of z and offsets of sigma and Q in it
  sun::Context ctx_;
  sun::Matrix A_;
  sun::LinearSolver ls_;
  sun::Vector rhs_, dz_;
  SparsePattern pattern_;
  BeamKinematics kin_;
  double t_ = 0, dt_ = 0;
  std::vector<double> y_, y_prev_; ///< DAE-layout states at t^n and t^{n-1}
  std::vector<double> x_old_;      ///< X_free at t^{n-1}
  std::vector<double> y_work_;
  double w_in_ = 0, w_r_ = 0, w_in_prev_ = 0, w_r_prev_ = 0, w_d_ = 0, w_d_prev_ = 0;
  // Output at the requested time (linear interpolation between the bracketing steps).
  double t_out_ = 0, w_in_out_ = 0, w_r_out_ = 0, w_d_out_ = 0;
  std::vector<double> y_out_;
  std::vector<double> yp_start_; ///< y' of the last (re)start, until the first step
  bool stepped_since_start_ = false;
  bool stop_at_targets_ = false;
  SolverStats stats_;
};

} // namespace piezoflag
