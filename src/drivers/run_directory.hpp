#pragma once
/// \file run_directory.hpp
/// The start of every run directory (DESIGN.md §6), shared by the structure and the
/// fluid-scene drivers.

#include <filesystem>

#include "piezoflag/params.hpp"

namespace piezoflag {

/// Creates `dir`, writes config.toml (the resolved case) and a summary.json that says
/// "partial" / "run in progress", so that a killed run never looks complete.
/// Throws InputError naming the directory if it cannot be created.
void begin_run_directory(const Params& p, const std::filesystem::path& dir);

} // namespace piezoflag
