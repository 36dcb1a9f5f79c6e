// `piezoflag map-error SWEEP_DIR SWEEP_DIR [...]`: every point of a map stated with its
// discretisation error, from the same sweep run on two or more grids (converge's estimate,
// per point).
#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands/cli_numbers.hpp"
#include "commands/command.hpp"
#include "commands/converge_command.hpp"
#include "config.hpp"
#include "output/atomic_file.hpp"
#include "output/regular_file.hpp"
#include "piezoflag/errors.hpp"
#include "sweep/sweep_file.hpp"

namespace piezoflag::commands {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// One map at one resolution: its directory, cases.csv's text and its grid spacing.
struct MapLevel {
  fs::path dir;
  std::string cases;
  double h = 0;
  std::size_t n_cases = 0;
};

/// Reads a sweep directory as a level: its cases.csv, and h = fluid.x.spacing of its first
/// case with a config.toml (every case of a map shares the grid). InputError naming the
/// directory otherwise.
MapLevel read_level(const fs::path& dir) {
  MapLevel lv;
  lv.dir = dir;
  try {
    lv.cases = output::read_regular_file(dir / "cases.csv", output::kMaxSmallFileBytes);
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("map-error: {} is no sweep directory ({})", dir.string(),
                                 e.what()));
  }
  lv.n_cases = std::size_t(std::max<long>(0, long(std::count(lv.cases.begin(), lv.cases.end(), '\n')) - 1));
  for (std::size_t i = 0; i < lv.n_cases; ++i) {
    const fs::path config = dir / sweep::case_dir_name(i, lv.n_cases) / "config.toml";
    if (!fs::exists(config)) continue;
    const Params p = load_case(config.string());
    if (p.fluid.model != FluidModelKind::NavierStokes)
      throw InputError(fmt::format("map-error: {} is not a flow sweep: no grid to refine",
                                   dir.string()));
    lv.h = p.fluid.ns.x.spacing;
    return lv;
  }
  throw InputError(fmt::format("map-error: {} has no case that has run", dir.string()));
}

/// The first line of cases.csv (the header) and row i's cells, as text.
std::vector<std::string> csv_line(const std::string& text, std::size_t line) {
  std::size_t start = 0;
  for (std::size_t k = 0; k < line; ++k)
    start = text.find('\n', start) + 1;
  const std::string row = text.substr(start, text.find('\n', start) - start);
  std::vector<std::string> cells;
  std::size_t a = 0;
  for (std::size_t b; (b = row.find(',', a)) != std::string::npos; a = b + 1)
    cells.push_back(row.substr(a, b - a));
  cells.push_back(row.substr(a));
  return cells;
}

std::string cell(const json& e, const char* key) {
  if (!e.contains(key) || e[key].is_null()) return "";
  if (e[key].is_string()) return sweep::csv_field(e[key].get<std::string>());
  return fmt::format("{}", e[key].get<double>());
}

/// The table: per case, its values, then per quantity the finest level's value, the
/// extrapolated value, the band, the finest level's sampling error, the order and a note.
std::string map_error_csv(const std::vector<MapLevel>& levels, std::optional<double> order) {
  const std::vector<std::string> header = csv_line(levels.front().cases, 0);
  std::vector<std::string> cols(header.begin(), header.end());
  const char* quantities[] = {"omega", "tip_p2p", "Cp"};
  for (const char* q : quantities)
    for (const char* k : {"finest", "extrapolated", "band", "sampling_error", "order", "note"})
      cols.push_back(fmt::format("{}_{}", q, k));
  cols.emplace_back("modes");
  std::string out = fmt::format("{}\n", fmt::join(cols, ","));
  std::vector<converge::Level> lv;
  for (const MapLevel& m : levels)
    lv.push_back({m.h, {}});
  for (std::size_t i = 0; i < levels.front().n_cases; ++i) {
    std::vector<json> results;
    std::vector<std::string> modes;
    for (const MapLevel& m : levels) {
      results.push_back(converge::level_results(m.dir / sweep::case_dir_name(i, m.n_cases)));
      modes.push_back(results.back().value("mode", ""));
    }
    const json q = converge::estimate_quantities(lv, results, order);
    std::vector<std::string> row = csv_line(levels.front().cases, i + 1);
    for (const char* name : quantities)
      for (const char* k : {"finest", "extrapolated", "band", "sampling_error", "order", "note"})
        row.push_back(cell(q[name], k));
    row.push_back(sweep::csv_field(fmt::format("{}", fmt::join(modes, " / "))));
    out += fmt::format("{}\n", fmt::join(row, ","));
  }
  return out;
}

/// `map-error DIR DIR [...] [--order P] [--out FILE]`.
struct MapErrorCommand final : Command {
  CLI::App* cmd = nullptr;
  bool chosen() const override { return static_cast<bool>(*cmd); }
  std::vector<std::string> dirs;
  double order = 0;
  std::string out = "map_error.csv";

  void add(CLI::App& app) override {
    cmd = app.add_subcommand(
        "map-error", "every point of a map with its discretisation error: the same sweep run "
                     "on two or more grids (fluid.x.spacing), estimated per point as converge "
                     "does");
    cmd->add_option("sweep_dirs", dirs, "the sweep directories, one per grid (any order)")
        ->required()
        ->expected(2, 100);
    cmd->add_option("--order", order,
                    "with two grids: the order the family converges at (from a refinement "
                    "study, e.g. piezoflag converge); without it two grids give no estimate")
        ->check(above_up_to(0, 10));
    cmd->add_option("--out", out, "the table (CSV; default map_error.csv)");
  }

  int execute() override {
    std::vector<MapLevel> levels;
    for (const std::string& d : dirs)
      levels.push_back(read_level(d));
    std::sort(levels.begin(), levels.end(),
              [](const MapLevel& a, const MapLevel& b) { return a.h > b.h; }); // coarse first
    for (std::size_t k = 1; k < levels.size(); ++k) {
      if (levels[k].cases != levels[0].cases)
        throw InputError(fmt::format("map-error: {} and {} hold different cases (cases.csv): "
                                     "a map's levels must be the same sweep on other grids",
                                     levels[0].dir.string(), levels[k].dir.string()));
      if (levels[k].h == levels[k - 1].h)
        throw InputError(fmt::format("map-error: {} and {} have the same spacing h = {:g}",
                                     levels[k - 1].dir.string(), levels[k].dir.string(),
                                     levels[k].h));
    }
    if (levels.size() == 2 && !(order > 0))
      throw InputError("map-error: two grids need --order P (the family's order from a "
                       "refinement study), or give three grids for an observed order");
    output::write_text_atomically(
        out, map_error_csv(levels, order > 0 ? std::optional<double>(order) : std::nullopt));
    fmt::print(stderr, "map-error: {} points on {} grids (h = {}): {}\n", levels.front().n_cases,
               levels.size(), fmt::join([&] {
                 std::vector<double> h;
                 for (const MapLevel& m : levels)
                   h.push_back(m.h);
                 return h;
               }(), ", "),
               out);
    return 0;
  }
};

} // namespace

std::unique_ptr<Command> make_map_error_command() { return std::make_unique<MapErrorCommand>(); }

} // namespace piezoflag::commands
