#pragma once
/// \file run_budget.hpp
/// What a run will cost, estimated from its case before it starts, and the budgets it is
/// held to (run.max_steps, run.max_output_gb): a case whose t_end / dt or whose output is
/// beyond them is refused at read time with the numbers, instead of running for ever or
/// filling the disk (docs/reliability.md "Budgets").

#include <string>
#include <vector>

#include "piezoflag/params.hpp"

namespace piezoflag {

struct RunEstimate {
  /// Fluid steps (0 without a fluid): t_end / fluid.dt, or with the CFL rule
  /// t_end U / (cfl h), U the flow's speed scale at t = 0 and h the finest cell (a lower
  /// bound: the flow may speed up); 0 when the flow starts at rest with no moving wall.
  double fluid_steps = 0;
  /// How the fluid step was found, naming the keys ("fluid.dt = 1e-300").
  std::string fluid_dt_how;
  /// fixed_step structure steps (0 with IDA: its steps adapt; solver.max_steps holds them).
  double structure_steps = 0;
  double rows = 0;         ///< rows of timeseries.csv: t_end / sample_dt + 1
  double columns = 0;      ///< its columns (estimated from the flags and bodies)
  double snapshots = 0;    ///< field snapshots of fields.h5 (t_end / field_dt + 2)
  double grid_snapshots = 0; ///< those with the grid fields
  double grid_cells = 0;   ///< cells of the fluid grid
  double output_bytes = 0; ///< timeseries.csv + fields.h5
};

RunEstimate estimate_run(const Params& p);

/// The memory a flow run takes per grid cell, measured (docs/reliability.md "Budgets"):
/// the fields, the operators' and the solvers' factors.
constexpr double kGridBytesPerCell = 250;

/// Throws InputError when the case's estimate exceeds run.max_steps or run.max_output_gb,
/// when its grid needs more memory than the machine has (kGridBytesPerCell per cell),
/// or when a fixed_step structure run's solver.dt is above run.sample_dt or run.t_end (its
/// samples would repeat one state); the message names the keys and the numbers.
void check_run_budget(const Params& p);

/// Feedback-coupling stability, judged from the case alone (docs/reliability.md
/// "Stability edge"): the integral gain against the fluid step, kFeedbackEdge < |a| dt^2,
/// and each flag's segment length ds = 1/N against the finest grid cell h, outside
/// [kDsOverHMin, kDsOverHMax], and each SSHI or SECE electrode switched instantaneously
/// (switching_time = 0: its jumps ring the flag's top modes). One message per finding,
/// naming the keys and the numbers;
/// empty for a case without a navier_stokes fluid and a flag. Warns, never refuses: the
/// edge is measured on soft flags and is not sharp.
std::vector<std::string> stability_warnings(const Params& p);

/// |a| dt^2 above this warns (params.hpp kFeedbackStabilityEdge: the coupled run counts
/// its steps above it too).
constexpr double kFeedbackEdge = kFeedbackStabilityEdge;
/// The immersed-boundary rule of thumb ds ~ h: a flag point spacing below h/2 makes
/// neighbouring points' kernels overlap so much that the feedback system is nearly
/// singular; above 2 h the fluid leaks between the points.
constexpr double kDsOverHMin = 0.5, kDsOverHMax = 2.0;
/// The step a CFL-stepped flow settles to is cfl h / (s U): with a flag in the stream the
/// CFL rate |u|/h + |v|/h peaks at s ~ 3.7 U (measured: dt 0.0024 at CFL 0.8, h 0.011;
/// 0.00425 at h 0.02). The first step, cfl h / U, is longer but lasts only while the flow starts.
constexpr double kFlagFlowRateFactor = 3.7;

} // namespace piezoflag
