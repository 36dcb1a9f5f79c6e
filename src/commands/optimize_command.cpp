// `piezoflag optimize FILE`: the command line of an optimization (src/optimize/ runs it).
#include <filesystem>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands/cli_numbers.hpp"
#include "commands/command.hpp"
#include "optimize/optimizer.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag::commands {

namespace {

/// `optimize FILE [--out DIR] [-j N] [--no-run] [--dry-run]`.
struct OptimizeCommand final : Command {
  CLI::App* cmd = nullptr;
  bool chosen() const override { return static_cast<bool>(*cmd); }
  std::string file;
  optimize::OptimizeOptions opt;

  void add(CLI::App& app) override {
    cmd = app.add_subcommand(
        "optimize", "find the keys (e.g. circuit.beta, circuit.omega0) that maximize a run's "
                    "result (Cp by default) with few runs: Bayesian optimization over settled, "
                    "error-stated runs, each seeded from the nearest settled one; resumable");
    cmd->add_option("optimize_file", file, "optimization file (TOML, [optimize] table)")->required();
    cmd->add_option("--out", opt.out, "study directory (default: [optimize] out)");
    cmd->add_option("-j,--jobs", opt.jobs, "local parallel runs (default: [optimize] jobs, else batch)")
        ->check(in_range(1, 1024));
    cmd->add_flag("--no-run", opt.no_run,
                  "write the next round into OUT/evaluations.toml and stop: run it with "
                  "`piezoflag sweep` (mpirun, --shard), then call optimize again");
    cmd->add_flag("--dry-run", opt.dry_run,
                  "validate the file and the case at the box's corners, print the start's "
                  "points; run and write nothing");
  }
  int execute() override {
    std::error_code ec;
    if (!opt.out.empty() && std::filesystem::exists(opt.out, ec) &&
        !std::filesystem::is_directory(opt.out, ec))
      throw InputError(fmt::format("optimize --out {}: it is a file, not a directory", opt.out));
    return optimize::optimize_command(file, opt);
  }
};

} // namespace

std::unique_ptr<Command> make_optimize_command() { return std::make_unique<OptimizeCommand>(); }

} // namespace piezoflag::commands
