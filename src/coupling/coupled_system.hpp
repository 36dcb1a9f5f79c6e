#pragma once
/// \file coupled_system.hpp
/// Flags and rigid bodies in a fluid, coupled by the immersed boundary (docs/theory.md
/// "Coupling"): one object that owns the fluid, each flag's beam and integrator, each
/// body's points, the feedback state of eq. 3.8 and the cost clocks. It knows nothing of
/// files, case parsing or drivers: a driver builds it, calls step() until it is done,
/// samples it and saves or restores it at checkpoints.
///
/// One coupled step, of the size the fluid chooses (its CFL number):
///   1. the fluid steps without the body force (u~);
///   2. each flag is advanced by its integrator over the step with its own substeps, under
///      the fluid's force of the last step (held, or extrapolated linearly);
///   3. the feedback force of eq. 3.8 at the step's end is solved implicitly on the fluid
///      side from u~ and the bodies' new positions and velocities (iterate(): optionally
///      again with the flags re-advanced under the step's own force until it settles),
///      spread, and added to the flow as a projected impulse;
///   4. the fluid velocity at the bodies updates the integral of eq. 3.8 and the slip.
/// Both sides feel the same force (lagged by one step on the structure's side unless
/// iterated), so the energy the flow gives the flag is the energy the flow loses.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "piezoflag/checkpoint.hpp"
#include "piezoflag/errors.hpp"
#include "piezoflag/fluid_model.hpp"
#include "piezoflag/params.hpp"
#include "piezoflag/results.hpp"

namespace piezoflag {

/// The slip |U - V| at a body point exceeded coupling.max_slip: the run has diverged. The
/// system's state is the diverged one (complete, so it can be sampled for a post-mortem).
class CouplingDiverged : public SolverError {
public:
  using SolverError::SolverError;
};

/// What the coupled steps cost, by part, and how the force iteration went.
struct CouplingCost {
  long fluid_steps = 0;
  double fluid_seconds = 0, structure_seconds = 0, forcing_seconds = 0;
  /// OpenMP threads per fluid step on average, in this process (fluid/thread_governor.hpp).
  double fluid_threads_mean = 1;
  /// The largest |coupling.feedback_a| dt^2 a flag met, and when (this process's steps):
  /// the stability edge the case file cannot tell in advance when the flow starts at
  /// rest (config/run_budget.hpp).
  double max_feedback_dt2 = 0, max_feedback_dt2_at = 0;
  long steps_above_feedback_edge = 0; ///< steps with |a| dt^2 above kFeedbackStabilityEdge
  /// Passes of the structure–force iteration over all steps (1 per step when lagged),
  /// steps that ended at coupling.max_iterations above iteration_tol, and the worst
  /// accepted residual.
  long passes = 0, unconverged_steps = 0;
  double max_iteration_residual = 0;
};

/// timeseries.csv columns of a coupled case: t, fluid_dt, cfl, slip; per flag the structure
/// columns (flag 2 on prefixed "flag2_"), its force fx, fy and its integrator's step count;
/// per body cd, cl ("body2_"...).
std::vector<std::string> coupled_columns(const Params& p);

/// "name" for the first flag or body, "flag2_name" (prefix "flag") for the second...
std::string prefixed_column(const std::string& prefix, std::size_t k, const std::string& name);

class CoupledSystem {
public:
  /// Builds the flags and bodies of `p` in `fluid` (which must be at its initial state) and
  /// puts them at t = 0. The case's geometry must already be checked
  /// (validate_coupled_geometry).
  CoupledSystem(const Params& p, std::unique_ptr<FluidModel> fluid);
  ~CoupledSystem();
  CoupledSystem(const CoupledSystem&) = delete;
  CoupledSystem& operator=(const CoupledSystem&) = delete;

  /// One coupled step (the fluid's step size). Throws SolverError when the fluid blows up,
  /// a flag's integrator gives up, or the slip exceeds coupling.max_slip (the state is
  /// then the diverged one, still valid to sample).
  void step();

  double time() const;
  /// The last step's size.
  double dt() const;
  /// max |U - V| over all body points after the last step.
  double slip() const { return slip_; }

  /// The sample row of the current state, in the order of coupled_columns().
  std::vector<double> row() const;
  /// The beam snapshot of flag m in the flow's frame.
  FieldSnapshot flag_snapshot(std::size_t m) const;
  /// The first flag's structure sample (flow frame; works and dissipations included).
  Sample flag_sample(std::size_t m) const;
  /// Tip position of flag m in the flow's frame.
  std::array<double, 2> tip(std::size_t m) const;
  /// Drag coefficient of body k (by its diameter and the inflow speed).
  double body_cd(std::size_t k) const;
  SolverStats flag_stats(std::size_t m) const;
  std::size_t flag_count() const;
  std::size_t body_count() const;

  const CouplingCost& cost() const { return cost_; }
  FluidModel& fluid() { return *fluid_; }
  const FluidModel& fluid() const { return *fluid_; }
  /// Hands the fluid over (its state at the end, for probes and summaries).
  std::unique_ptr<FluidModel> release_fluid();

  /// The whole state at time() as named arrays. Each flag's integrator is restarted at
  /// its own state here, as restore() does, so that a run that passes a checkpoint and
  /// one that resumes from it continue identically.
  Checkpoint save();
  /// Continues from a checkpoint of the same case; std::runtime_error naming an array
  /// that is missing or has the wrong size.
  void restore(const Checkpoint& c);

  /// Message of a diverged run: the body point with the largest slip, time and step.
  std::string divergence_message() const;

private:
  struct Flag;
  struct Body;
  void advance_flags_lagged(double t0, double t1);
  void solve_step_forces(double t1, double dt);
  void iterate_step_force(double t0, double t1);
  struct ForceResidual {
    std::vector<double> g, r, w;
    double relative = 0;
  };
  ForceResidual force_residual(double dt) const;
  void update_aitken_factor(const ForceResidual& prev, const ForceResidual& now);
  void repeat_step_under(const ForceResidual& res, double t0, double t1);
  void finish_step(double dt);

  Params p_;
  std::unique_ptr<FluidModel> fluid_;
  std::vector<Flag> flags_;
  std::vector<Body> bodies_;
  double slip_ = 0;
  /// Aitken's relaxation factor of the force iteration, carried from step to step.
  double aitken_factor_ = 1.0;
  CouplingCost cost_;
};

} // namespace piezoflag
