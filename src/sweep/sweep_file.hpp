#pragma once
/// \file sweep_file.hpp
/// Sweep files (`piezoflag sweep SWEEP.toml`): a base case, overrides applied to every
/// case, and the varied keys, expanded into the list of cases, each a list of `--set`
/// overrides of the base. Every case is validated (load_case) before anything runs.
///
///     [sweep]
///     base = "heave_cantilever_rc.toml"   # relative to the sweep file
///     out = "runs/sweep_heave"            # relative to the working directory
///     jobs = 2                            # local parallel jobs (default: the cores)
///     mode = "product"                    # "product" (default) | "list"
///     seed = "rest"                       # "rest" (default) | "neighbour" | "both"
///     [sweep.set]
///     "run.t_end" = 60.0
///     [sweep.vary]                        # product mode: the last key varies fastest
///     "circuit.omega0" = [0.0, 15.0]
///     "flag.heave.omega" = { from = 0.5, to = 30.0, count = 40, spacing = "log" }
///     # list mode instead: [[sweep.case]] tables of key = value, all with the same keys;
///     # seed_case = J in one makes it start from case J (J earlier; seed "neighbour" or
///     # "both"; in list mode the cases without one start from rest)

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "piezoflag/params.hpp"

namespace piezoflag::sweep {

/// How the cases are made: the Cartesian product of [sweep.vary], or [[sweep.case]] as listed.
enum class Mode { Product, List };

/// Where a case starts: from rest; from its settled neighbour's last checkpoint (a branch,
/// `run --restart SRC --out DIR --set ...`) where one exists; or both, each seeded case also
/// run from rest, so that the table shows where the two land on different states.
enum class Seed { Rest, Neighbour, Both };

/// Spacing of a range `{ from, to, count, spacing }`.
enum class Spacing { Linear, Log };

/// Most cases one sweep may expand to (a guard against a product that explodes).
inline constexpr std::size_t kMaxCases = 100000;

/// One case-file key and its value, as `--set` takes it.
struct Assignment {
  std::string key;   ///< "section.key" as in a case file, e.g. "flag.heave.omega"
  std::string value; ///< the value as TOML text, e.g. `3.3`, `"ida"`, `[1.0, 0.0]`
  /// The value for a table cell: a string without its quotes, anything else as TOML.
  std::string display;
  /// `key=value`, one `--set` override.
  std::string override_text() const { return key + "=" + value; }
};

/// One case of a sweep.
struct SweepCase {
  std::size_t index = 0;          ///< position in expansion order (directory case_NNNN)
  std::vector<Assignment> varied; ///< one per SweepSpec::varied_keys, in that order
  /// List mode, `seed_case = J` in its [[sweep.case]]: start from case J's settled state
  /// (J < index) instead of the neighbour the sweep would choose (seed "neighbour"/"both").
  std::optional<std::size_t> seed_case;
};

/// A parsed and expanded sweep file.
struct SweepSpec {
  std::filesystem::path file; ///< the sweep file as given
  std::string text;           ///< its text (copied to OUT/sweep.toml)
  std::filesystem::path base; ///< the base case, resolved against the sweep file's folder
  std::filesystem::path out;  ///< the sweep directory (default: the sweep file's stem)
  int jobs = 0;               ///< local parallel jobs; 0 = not given (the cores)
  Mode mode = Mode::Product;
  Seed seed = Seed::Rest;               ///< [sweep] seed
  std::vector<Assignment> set;          ///< [sweep.set], in file order
  std::vector<std::string> varied_keys; ///< in file order
  std::vector<SweepCase> cases;         ///< in expansion order

  /// The overrides that make case `c` from the base: [sweep.set] first, then its values.
  std::vector<std::string> overrides(const SweepCase& c) const;
};

/// The `count` values of a range from `from` to `to`, both ends included and exact:
/// linear: from + (to - from) i / (count - 1); log: from (to / from)^(i / (count - 1)).
/// count = 1 gives {from}. Throws InputError for count < 1, non-finite ends, or log
/// spacing with from <= 0 or to <= 0.
std::vector<double> range_values(double from, double to, int count, Spacing spacing);

/// Parse a sweep file's text and expand its cases; `file` stands for the file in messages
/// and anchors `base`. Throws InputError naming the file, the key and the value for: a TOML
/// syntax error, a key outside [sweep] or an unknown key in it, a missing base, a bad
/// mode, jobs or out, an empty list, a bad range (count < 1, unknown range key, from/to
/// not numbers or <= 0 with log spacing), a key that is not `section.key` or that is
/// both set and varied, `run.out` (the sweep sets it), product mode without [sweep.vary]
/// or with [[sweep.case]], list mode without [[sweep.case]] or with [sweep.vary], list
/// cases with different keys, and more than kMaxCases cases. Does not read the base case.
SweepSpec parse_sweep(std::string_view text, const std::filesystem::path& file);

/// parse_sweep on the file's contents; InputError if it cannot be read.
SweepSpec load_sweep(const std::filesystem::path& file);

/// Every case resolved against the base (load_case with its overrides), in index order.
/// The first case that does not validate throws InputError naming the sweep file, the
/// case and its values, followed by load_case's message (key, value, allowed range).
std::vector<Params> resolve_cases(const SweepSpec& spec);

/// The directory name of case `index` of `n_cases`: case_0007 (wider past 10000 cases).
std::string case_dir_name(std::size_t index, std::size_t n_cases);

/// One CSV field: quoted (with doubled quotes) when it holds a comma, quote or newline.
std::string csv_field(std::string_view text);

/// OUT/cases.csv: `case` (the index), then the varied keys; one row per case.
std::string cases_csv(const SweepSpec& spec);

} // namespace piezoflag::sweep
