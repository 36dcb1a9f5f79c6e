#pragma once
/// \file analyze_command.hpp
/// `piezoflag analyze RUN_DIR` and the analysis at the end of `run`: the command layer's
/// side of postprocess/run_analysis.hpp, which is given the case rather than reading it.

#include <filesystem>
#include <nlohmann/json.hpp>

#include "postprocess/run_analysis.hpp"

namespace piezoflag {

/// Reads the run directory's config.toml (the resolved case, which reads back to the run's
/// Params bit for bit) and analyses the run: postprocess::analyze_run_output. Throws InputError
/// on a missing run directory, config.toml or timeseries.csv, a bad config.toml, or an
/// out-of-range option.
nlohmann::json analyze_run(const std::filesystem::path& dir,
                           const postprocess::AnalyzeOptions& opt = {});

} // namespace piezoflag
