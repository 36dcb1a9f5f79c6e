#pragma once
/// \file optimize_file.hpp
/// Optimization files (`piezoflag optimize OPT.toml`): a base case, overrides applied to
/// every evaluation, and the keys searched with their bounds and scales.
///
///     [optimize]
///     base = "inverted_piezo_flag_re200_fitted.toml"  # relative to this file
///     out = "runs/optimize_fig12"          # relative to the working directory
///     objective = "cp"                     # a result column of sweep.csv
///     goal = "max"                         # "max" (default) | "min"
///     evaluations = 16                     # the budget of runs, the initial design included
///     initial = 6                          # space-filling start (default 2 d + 2)
///     batch = 2                            # evaluations per round, run in parallel
///     jobs = 2                             # local parallel runs (default: batch)
///     seed = 1                             # of the random numbers (reproducible)
///     start = "nearest"                    # "nearest" (default) | "rest" | "both"
///     guideline = true                     # also run the paper's inductor guideline
///     omega_s = 0.8                        # the guideline's omega_s (default: measured omega)
///     [optimize.set]                       # as [sweep.set]
///     "run.until" = "settled"
///     [optimize.vary]                      # each key: bounds and scale
///     "circuit.beta" = { min = 0.1, max = 30.0, scale = "log" }
///     "circuit.omega0" = { min = 0.25, max = 3.0 }
///     [optimize.si]                        # optional: the answer in ohms and henries
///     capacitance = 1e-8                   # the patches' total capacitance C (F)
///     length = 0.1                         # the flag's length L (m)
///     speed = 2.0                          # the free stream U (m/s)

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace piezoflag::optimize {

enum class Scale { Linear, Log };
/// Where an evaluation starts: from the nearest settled run; from rest; or both (each
/// seeded point also run from rest, to see where the two land on different states).
enum class Start { Nearest, Rest, Both };

/// One searched key.
struct Dimension {
  std::string key; ///< "section.key"
  double min = 0, max = 1;
  Scale scale = Scale::Linear;
  /// The key's value at unit-cube coordinate u in [0, 1].
  double value(double u) const;
  /// The unit-cube coordinate of a value (inverse of value()).
  double unit(double v) const;
};

/// The dimensional data that turn beta and omega0 into ohms and henries.
struct SiData {
  double capacitance = 0; ///< F
  double length = 0;      ///< m
  double speed = 0;       ///< m/s
};

/// Whether `key` is an electrode's DC load, electrode.K.load_beta (its guideline is the
/// standard rectifier's load).
bool is_rectifier_load(const std::string& key);

struct OptimizeSpec {
  std::filesystem::path file;
  std::string text;
  std::filesystem::path base; ///< resolved against the file's folder
  std::filesystem::path out;
  std::string objective = "cp";
  bool maximize = true;
  std::size_t evaluations = 16;
  std::size_t initial = 0; ///< 0 = not given (2 d + 2, at most evaluations)
  std::size_t batch = 0;   ///< 0 = not given (jobs, else 2)
  int jobs = 0;            ///< 0 = not given (batch)
  std::uint64_t seed = 1;
  Start start = Start::Nearest;
  bool guideline = true;
  std::optional<double> omega_s;
  std::optional<SiData> si;
  /// [optimize.set] as a TOML table's text (the body of [sweep.set] of each round).
  std::string set_toml;
  std::vector<Dimension> dims;

  std::size_t initial_count() const;
  std::size_t batch_size() const;
  int job_count() const;
  /// Whether a guideline applies: the paper's inductor rule (circuit.omega0 searched) or
  /// the standard rectifier's load pi/(2 omega) (an electrode's load_beta searched).
  bool guideline_applies() const;
  /// The settings whose change makes earlier evaluations another study's (for resuming).
  std::string settings_text() const;
};

/// Upper bound of `evaluations`: each is a run, and a surrogate of more points than this
/// costs more to fit than it saves.
inline constexpr std::size_t kMaxEvaluations = 500;

/// Parse an optimization file's text; `file` stands for it in messages and anchors base.
/// InputError naming the file, the key and the allowed values for: a TOML syntax error, an
/// unknown key, a missing base, no [optimize.vary], a bound that is not a number, min >= max,
/// log scale with min <= 0, circuit.omega0 with min <= 0 (0 is the RC circuit, not the
/// limit of a large inductor), evaluations outside [1, kMaxEvaluations], initial or batch
/// of 0 or above evaluations, a bad goal, start, seed or si value, and a key both set and
/// searched. Does not read the base case.
OptimizeSpec parse_optimize(std::string_view text, const std::filesystem::path& file);

/// parse_optimize on the file's contents; InputError if it cannot be read.
OptimizeSpec load_optimize(const std::filesystem::path& file);

} // namespace piezoflag::optimize
