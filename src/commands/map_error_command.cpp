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

/// One map at one resolution: its directory, its cases (the sweep file it ran, as copied
/// into it) and its grid spacing.
struct MapLevel {
  fs::path dir;
  sweep::SweepSpec spec;
  double h = 0;
};

/// Reads a sweep directory as a level: its sweep.toml's cases, and h = fluid.x.spacing of
/// its first case with a config.toml (every case of a map shares the grid). InputError
/// naming the directory otherwise.
MapLevel read_level(const fs::path& dir) {
  MapLevel lv;
  lv.dir = dir;
  try {
    lv.spec = sweep::parse_sweep(
        output::read_regular_file(dir / "sweep.toml", output::kMaxSmallFileBytes),
        dir / "sweep.toml");
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("map-error: {} is no sweep directory ({})", dir.string(),
                                 e.what()));
  }
  const std::size_t n = lv.spec.cases.size();
  for (std::size_t i = 0; i < n; ++i) {
    const fs::path config = dir / sweep::case_dir_name(i, n) / "config.toml";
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

std::string cell(const json& e, const char* key) {
  if (!e.contains(key) || e[key].is_null()) return "";
  if (e[key].is_string()) return sweep::csv_field(e[key].get<std::string>());
  return fmt::format("{}", e[key].get<double>());
}

/// The table: per case, its values, then per quantity the finest level's value, the
/// extrapolated value, the band, the finest level's sampling error, the order and a note.
std::string map_error_csv(const std::vector<MapLevel>& levels, std::optional<double> order) {
  const sweep::SweepSpec& spec = levels.front().spec;
  std::vector<std::string> cols{"case"};
  for (const std::string& k : spec.varied_keys)
    cols.push_back(sweep::csv_field(k));
  const char* quantities[] = {"omega", "tip_p2p", "Cp"};
  for (const char* q : quantities)
    for (const char* k : {"finest", "extrapolated", "band", "sampling_error", "order", "note"})
      cols.push_back(fmt::format("{}_{}", q, k));
  cols.emplace_back("modes");
  std::string out = fmt::format("{}\n", fmt::join(cols, ","));
  std::vector<converge::Level> lv;
  for (const MapLevel& m : levels)
    lv.push_back({m.h, {}});
  const std::size_t n = spec.cases.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<json> results;
    std::vector<std::string> modes;
    for (const MapLevel& m : levels) {
      results.push_back(converge::level_results(m.dir / sweep::case_dir_name(i, n)));
      modes.push_back(results.back().value("mode", ""));
    }
    const json q = converge::estimate_quantities(lv, results, order);
    std::vector<std::string> row{fmt::format("{}", i)};
    for (const sweep::Assignment& a : spec.cases[i].varied)
      row.push_back(sweep::csv_field(a.display));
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
      if (sweep::cases_csv(levels[k].spec) != sweep::cases_csv(levels[0].spec))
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
    fmt::print(stderr, "map-error: {} points on {} grids (h = {}): {}\n",
               levels.front().spec.cases.size(),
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
