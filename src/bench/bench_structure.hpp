#pragma once
/// \file bench_structure.hpp
/// `piezoflag bench structure`: work–precision of IDA against the paper's fixed-step
/// scheme on the pinned–pinned free vibration (paper A.2.2).

#include <filesystem>
#include <vector>

namespace piezoflag {

struct StructureBenchOptions {
  std::filesystem::path out = "bench_structure";
  int n_segments = 150;
  std::vector<double> rtols{1e-5, 1e-6, 1e-7, 1e-8, 1e-9};
  std::vector<double> dts{4e-3, 2e-3, 1e-3, 5e-4, 2e-4};
  double t_end = 20.0;
  bool plot = true;
};

/// Runs the benchmark, prints the table and the last line `speedup_at_equal_error <R>`.
int bench_structure(const StructureBenchOptions& opt);

} // namespace piezoflag
