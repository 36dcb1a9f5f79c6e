#pragma once
/// \file flow_driver.hpp
/// A fluid scene without a flag: step the flow solver to t_end (or a steady state),
/// sample its integral measures, write grid snapshots and line probes.

#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "piezoflag/fluid_model.hpp"
#include "piezoflag/params.hpp"

namespace piezoflag {

/// One row of a fluid scene's timeseries.csv.
struct FlowSample {
  double t = 0, dt = 0, cfl = 0, kinetic_energy = 0, max_divergence = 0, max_change = 0;
};
const std::vector<std::string>& flow_sample_columns();
std::vector<double> flow_sample_values(const FlowSample& s);

struct FlowSink {
  std::function<void(const FlowSample&)> on_sample;
  std::function<void(const GridSnapshot&)> on_field;
};

struct FlowRunOutput {
  std::unique_ptr<FluidModel> solver; ///< the final state (for probes and tests)
  std::vector<FlowSample> samples;
  std::string status = "complete"; ///< "complete" or "partial"
  std::string reason;
  bool steady = false; ///< stopped early: max |du/dt| < steady_tol
  double wall_seconds = 0;
};

/// Integrates the flow of p.fluid over [0, t_end] in memory. A blow-up ends the run with
/// status "partial" and the reason (time, step, cell); it does not throw. Bad input
/// (an impossible grid) throws InputError before any step.
FlowRunOutput simulate_flow(const Params& p, const FlowSink* sink = nullptr, bool progress = false);

/// summary.json of a fluid scene: status, cost (steps, ms per step by phase), grid, flow.
nlohmann::json summarize_flow(const Params& p, const FlowRunOutput& out);

/// Writes the run directory of a fluid scene; returns 0 (complete) or 3 (partial).
int run_flow_case(const Params& p, const std::filesystem::path& dir, bool progress = true);

} // namespace piezoflag
