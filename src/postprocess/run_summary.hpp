#pragma once
/// \file run_summary.hpp
/// summary.json of each kind of run (docs/user-guide.md "The run directory"): status, the flag's
/// Cp, frequency, amplitude and response mode over the last part of the run (the quick rule;
/// `analyze`, run at the end of `run`, replaces mode and omega by its steady-window values), each
/// body's force coefficients, and what the run cost.

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/settle.hpp"
#include "coupling/coupled_system.hpp"
#include "piezoflag/fluid_model.hpp"
#include "piezoflag/params.hpp"
#include "piezoflag/results.hpp"

namespace piezoflag::postprocess {

/// A flag's samples and its integrator's cost (a structure-only run, or the first flag of
/// a coupled one).
/// `status` is "complete" or "partial", `reason` says why partial.
nlohmann::json flag_summary(const Params& p, const std::vector<Sample>& samples,
                            const SolverStats& stats, const std::string& status,
                            const std::string& reason);

/// The energy-balance defect of a flag's samples (analysis/energy_balance.hpp) as
/// summary.json states it, under "energy_balance" (who empty) or "energy_balance_WHO"; when
/// it is large against the harvested energy, a line in j["warnings"], also printed on stderr.
void add_energy_balance(nlohmann::json& j, std::span<const Sample> samples,
                        const std::string& who);

/// A fluid scene: the flow's integral measures, grid and cost by phase.
nlohmann::json flow_summary(const Params& p, const FluidModel& fluid, const std::string& status,
                            const std::string& reason, bool steady, double wall_seconds);

/// What a coupled run recorded, in memory.
struct CoupledRecord {
  std::vector<std::string> columns;      ///< timeseries.csv header
  std::vector<std::vector<double>> rows; ///< one per sample
  std::vector<Sample> flag_samples;      ///< the first flag's rows (for its summary)
  SolverStats flag_stats;                ///< the first flag's integrator
  CouplingCost cost;
  std::string status = "complete"; ///< or "partial"
  std::string reason;              ///< why partial
  double wall_seconds = 0;
  /// run.until = "settled": the verdict the run stopped on (or its last, at the cap); the
  /// summary judges the whole record itself otherwise.
  std::optional<analysis::SettleVerdict> settle;
  /// A branch: the switch time, after which alone the settle test judges the record (the
  /// rows before it are the source's, of another case). -inf: the whole record.
  double settle_after = -INFINITY;
  /// Column index by name (-1 if absent).
  int column(const std::string& name) const;
  /// One column over all rows (empty if absent).
  std::vector<double> series(const std::string& name) const;
};

/// The settle test's options of a case (run.settle_periods, run.settle_tolerance).
analysis::SettleOptions settle_options(const Params& p);

/// The first flag's settle verdict on a coupled record (analysis::judge_settled), on the
/// samples after `after` only.
analysis::SettleVerdict judge_record(const Params& p, const std::vector<Sample>& samples,
                                     double after = -INFINITY);

/// summary.json's "settle": the verdict, its state and reason, the two windows compared
/// (span "window"; "earlier", "later" with their statistics and standard errors), the
/// options, and "stopped_early" (the run stopped on it before run.t_end).
nlohmann::json settle_json(const analysis::SettleVerdict& v, const analysis::SettleOptions& o,
                           bool stopped_early);

/// A coupled run: the first flag's summary, each body's mean cd, lift amplitude and
/// Strouhal number over the second half, the grid, the coupling's settings and its cost.
nlohmann::json coupled_summary(const Params& p, const CoupledRecord& record,
                               const FluidModel& fluid);

} // namespace piezoflag::postprocess
