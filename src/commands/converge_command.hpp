#pragma once
/// \file converge_command.hpp
/// `piezoflag converge CASE.toml`: one case at three or more resolutions refined together,
/// run as a sweep (sweep/sweep_runner.hpp: parallel, resumable, MPI), then for each result
/// (omega, tip p2p, mean deflection, Cp, Cp_1) the observed order, the Richardson value and
/// the GCI band from the three finest levels (analysis/convergence.hpp), each level's cost;
/// a table on stdout, DIR/converge.json, and the plot of scripts/plot_converge.py
/// (docs/convergence.md).
///
/// What is refined: `vary` (KEY=v1,v2,...: one key, its values) if given; else the grid
/// spacings `spacings` (or, by default, the case's spacing h0 times 1, 1/sqrt2, 1/2) with
/// the cells, flag.n_segments and a fixed fluid.dt scaled by h0/h (a CFL-controlled step
/// follows h by itself); a structure-only case by default refines flag.n_segments by
/// 1, sqrt2, 2.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <optional>

namespace piezoflag::converge {

struct ConvergeOptions {
  std::filesystem::path out;    ///< the study's directory (default: converge_<case stem>)
  int jobs = 0;                 ///< parallel runs (0: the sweep's default, the cores)
  std::vector<double> spacings; ///< grid spacings h (coupled or flow cases)
  std::string vary;             ///< KEY=v1,v2,... instead
  std::vector<std::string> set; ///< KEY=VALUE overrides of every level
  bool plot = true;             ///< run scripts/plot_converge.py afterwards
  std::filesystem::path exe = "/proc/self/exe";
};

/// One level of a study: its resolution h (larger = coarser) and its overrides.
struct Level {
  double h = 0;
  std::vector<std::pair<std::string, std::string>> assignments; ///< key, TOML value
};

/// The levels for a case and options, coarse to fine. Throws InputError (naming the option
/// and what is allowed) for fewer than 3 levels, repeated or non-positive resolutions, a
/// malformed --vary, or --spacings on a case without a fluid grid.
std::vector<Level> study_levels(const std::filesystem::path& case_file, const ConvergeOptions& opt,
                                std::string& refined);

/// converge.json's "quantities" from each level's results (level_results), levels coarse to
/// fine: per quantity its values and the three-level estimate of the three finest levels
/// that have it; with exactly two such levels and `assumed_order`, the two-level estimate
/// with that order (analysis::two_level_estimate). No estimate, with the reason in "note",
/// from a level that has not settled or from levels in different modes.
nlohmann::json estimate_quantities(const std::vector<Level>& levels,
                                   const std::vector<nlohmann::json>& results,
                                   std::optional<double> assumed_order = std::nullopt);

/// One run directory's results and cost, flattened (sweep::read_run_results, the first DMD
/// mode's cp as dmd1_cp, omega_stderr, status, steps, the energy defect).
nlohmann::json level_results(const std::filesystem::path& dir);

/// The command; returns the exit status (0, or the sweep's when a run did not complete).
int converge_command(const std::filesystem::path& case_file, const ConvergeOptions& opt);

} // namespace piezoflag::converge
