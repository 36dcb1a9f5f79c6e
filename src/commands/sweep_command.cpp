// `piezoflag sweep FILE`: the command line of a sweep (src/sweep/ runs it).
#include <filesystem>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands/cli_numbers.hpp"
#include "commands/command.hpp"
#include "piezoflag/errors.hpp"
#include "sweep/sweep_runner.hpp"

namespace piezoflag::commands {

namespace {

/// `sweep FILE [--out DIR] [-j N] [--dry-run] [--case I | --shard K/N | --collect]`.
struct SweepCommand final : Command {
  CLI::App* cmd = nullptr;
  bool chosen() const override { return static_cast<bool>(*cmd); }
  std::string file;
  sweep::SweepOptions opt;

  void add(CLI::App& app) override {
    cmd = app.add_subcommand(
        "sweep", "run the cases of a sweep file (base case x varied keys) as parallel jobs; "
                 "resumable; shares the cases over the ranks under mpirun; writes sweep.csv");
    cmd->add_option("sweep_file", file, "sweep file (TOML, [sweep] table)")->required();
    cmd->add_option("--out", opt.out, "sweep directory (default: [sweep] out)");
    cmd->add_option("-j,--jobs", opt.jobs,
                    "local parallel jobs (default: [sweep] jobs, else the cores)")
        ->check(in_range(1, 1024));
    cmd->add_flag("--dry-run", opt.dry_run,
                  "validate every case and print cases.csv; run and write nothing");
    // Range checks are the sweep's (it knows the number of cases): exit 2 with the range.
    // The sweep checks I against its number of cases; the sign is checked here, before
    // the file is read, so that a bad number is named whatever the file holds.
    cmd->add_option("--case", opt.case_index,
                    "run case I only (0-based; a job array's task); no sweep.csv")
        ->check(non_negative());
    cmd->add_option("--shard", opt.shard,
                    "run the cases i with i % N == K (K/N, 0 <= K < N); no sweep.csv");
    cmd->add_flag("--collect", opt.collect,
                  "run nothing: write sweep.csv from the finished cases, the others listed "
                  "as running, interrupted or pending");
  }
  int execute() override {
    std::error_code ec;
    if (!opt.out.empty() && std::filesystem::exists(opt.out, ec) &&
        !std::filesystem::is_directory(opt.out, ec))
      throw InputError(fmt::format("sweep --out {}: it is a file, not a directory", opt.out));
    return sweep::sweep_command(file, opt);
  }
};

} // namespace

std::unique_ptr<Command> make_sweep_command() { return std::make_unique<SweepCommand>(); }

} // namespace piezoflag::commands
