#pragma once
/// \file structure_driver.hpp
/// A structure-only run (fluid.model = "none"): build the beam and its circuit, step time
/// with the chosen integrator, hand samples and snapshots to a sink, summarize.
/// `run_structure_case` writes the run directory; `simulate` is the same loop in memory
/// for tests and benchmarks.

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "structure/beam.hpp"
#include "model/initial_state.hpp"
#include "piezoflag/params.hpp"
#include "piezoflag/results.hpp"

namespace piezoflag {

/// Receives what a run produces, in time order.
struct RunSink {
  std::function<void(const Sample&)> on_sample;
  std::function<void(const FieldSnapshot&)> on_field;
};

struct RunOutput {
  std::vector<Sample> samples;
  SolverStats stats;
  std::string status = "complete"; ///< "complete" or "partial"
  std::string reason;              ///< why partial
  int n_segments = 0;
};

/// Integrate the case in memory. A solver failure ends the run early with status
/// "partial" and the reason; it does not throw.
RunOutput simulate(const Params& p, const InitialState* init = nullptr,
                   const RunSink* sink = nullptr, bool progress = false);

/// Summary of a run (summary.json): Cp, frequency, amplitude, response mode, cost, status.
nlohmann::json summarize(const Params& p, const RunOutput& out);

/// Runs the case and writes its run directory. Returns the exit status: 0 complete, 3 partial.
int run_structure_case(const Params& p, const std::filesystem::path& out_dir,
                       bool progress = true);

} // namespace piezoflag
