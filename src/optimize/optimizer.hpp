#pragma once
/// \file optimizer.hpp
/// `piezoflag optimize OPT.toml`: Bayesian optimization of a run's result (Cp by default)
/// over case keys, each evaluation a run of the sweep runner, so that its batches run as
/// sweeps do (-j locally; MPI and job arrays with --no-run).
///
/// OUT holds optimize.toml (a copy of the file), evaluations.toml (every evaluation so far
/// as a list-mode sweep: run it with `piezoflag sweep` to spread a round over MPI ranks or
/// array tasks), evaluations/ (that sweep's directory: case_NNNN per evaluation, sweep.csv),
/// optimize.json (the state: each evaluation's round, point and expected improvement; at
/// the end the report) and, when done, optimize.csv (every evaluation with the model's
/// value beside it) and surrogate.csv (the model's mean and sd over the first two searched
/// keys, for scripts/plot_optimize.py).
///
/// The loop: a Latin-hypercube start of `initial` points from rest; then rounds of `batch`
/// points of largest expected improvement (bayes_opt.hpp), each started from the nearest
/// evaluation that stopped settled (a branch restart, where every searched key is one a
/// branch may change), until `evaluations` have run. An unsettled run counts with the
/// difference of its two settle windows as its noise; a failed one is left out of the
/// model. With the circuit searched, one more run checks the paper's inductor guideline
/// at the optimum's beta. Resuming: the evaluations on disk are kept, the sweep runner
/// skips those complete, and the next round is proposed from them.

#include <cstdint>
#include <filesystem>
#include <string>

namespace piezoflag::optimize {

struct OptimizeOptions {
  std::string out;      ///< replaces [optimize] out when not empty
  int jobs = 0;         ///< replaces [optimize] jobs when > 0
  /// Write the next round into OUT/evaluations.toml and stop (exit 0), for a round run
  /// elsewhere (`mpirun piezoflag sweep OUT/evaluations.toml`, array tasks with --shard);
  /// the next call reads its results and goes on.
  bool no_run = false;
  /// Validate the file and the case at every corner of the box, print the start's
  /// points, run and write nothing.
  bool dry_run = false;
  /// The executable each run uses.
  std::filesystem::path exe = "/proc/self/exe";
};

/// Returns 0 when the budget has run and the report is written (or, with no_run, the next
/// round is written), 1 when every evaluation failed; throws InputError (exit 2) on a bad
/// file, a case that does not validate at the corners of the searched box, or an OUT that
/// holds another study's evaluations.
int optimize_command(const std::filesystem::path& file, const OptimizeOptions& opt);

} // namespace piezoflag::optimize
