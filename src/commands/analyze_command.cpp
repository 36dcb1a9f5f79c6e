#include "commands/analyze_command.hpp"

#include <fstream>

#include "config.hpp"
#include "output/run_lock.hpp"
#include "output/summary_json.hpp"
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include "commands/cli_numbers.hpp"
#include "commands/command.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag {

nlohmann::json analyze_run(const std::filesystem::path& dir, const postprocess::AnalyzeOptions& opt) {
  // Checked before the case is parsed, so that a directory that is no run directory at
  // all says so rather than "cannot open case file".
  postprocess::check_run_directory(dir);
  // Not while a run (or another analysis) writes the directory: its files would change
  // under the analysis, and analysis.json would describe data that is not there yet.
  const output::RunDirectoryLock lock(dir, "analyze");
  // A summary that still says "run in progress" with no one writing: the run was killed.
  output::resolve_interrupted(dir, true);
  const Params p = load_case((dir / "config.toml").string());
  // A branch's record before its switch belongs to its source's case: the window is found
  // after the switch.
  postprocess::AnalyzeOptions o = opt;
  if (const auto s = output::read_json_object(dir / "summary.json");
      s && s->contains("branched_at") && (*s)["branched_at"].is_number())
    o.after = (*s)["branched_at"].get<double>();
  return postprocess::analyze_run_output(dir, p, o);
}

} // namespace piezoflag

// ---------------------------------------------------------------- the command line

namespace piezoflag::commands {

namespace {

/// The analysis in a few lines (analysis.json has it all).
void print_analysis(const nlohmann::json& j) {
  auto num = [&](const char* k) {
    return j.contains(k) && j[k].is_number() ? fmt::format("{:.6g}", j[k].get<double>())
                                             : std::string("-");
  };
  fmt::print("analysis of {}\n", j["run"].get<std::string>());
  fmt::print("  window      [{:.6g}, {:.6g}], {} periods ({})\n", j["window"][0].get<double>(),
             j["window"][1].get<double>(), j["periods"].get<int>(),
             j["window_how"].get<std::string>());
  fmt::print("  mode        {}\n", j["mode"].get<std::string>());
  fmt::print("  omega       {} (crossings {}, FFT bin {})\n", num("omega"), num("omega_crossings"),
             num("omega_bin_width"));
  fmt::print("  amplitude   {} (peak to peak), mean deflection {}\n", num("amplitude"),
             num("mean_deflection"));
  fmt::print("  Cp          {} +- {} (standard error over periods)\n", num("cp"), num("cp_stderr"));
  if (j.contains("dmd_info")) {
    const auto& d = j["dmd_info"];
    fmt::print("  DMD         rank {}, {} snapshots, reconstruction error {:.3g}\n",
               d["rank"].get<int>(), d["snapshots"].get<int>(),
               d["reconstruction_error"].get<double>());
    int shown = 0;
    for (const auto& m : j["dmd"]) {
      if (shown++ == 4) break;
      fmt::print("     mode: frequency {:.5g}, growth {:.3g}, amplitude {:.4g}, Cp_j {:.4g}\n",
                 m["frequency"].get<double>(), m["growth_rate"].get<double>(),
                 m["amplitude"].get<double>(), m["cp"].get<double>());
    }
  }
  for (const auto& n : j["notes"])
    fmt::print("  note: {}\n", n.get<std::string>());
}

/// `analyze RUN_DIR [--from T] [--flag K] [--dmd-rank R] [--json]`.
struct AnalyzeCommand final : Command {
  CLI::App* cmd = nullptr;
  bool chosen() const override { return static_cast<bool>(*cmd); }
  std::string dir;
  double from = -1;
  postprocess::AnalyzeOptions opt;
  bool json = false;

  void add(CLI::App& app) override {
    cmd = app.add_subcommand(
        "analyze", "frequency, amplitude, Cp, response mode, local energy and DMD of a run "
                   "directory (writes analysis.json and CSVs there)");
    cmd->add_option("run_dir", dir, "run directory")->required();
    cmd->add_option("--from", from, "start of the analysis window (default: detected)")
        ->check(non_negative());
    cmd->add_option("--flag", opt.flag, "which flag of a multi-flag run (0-based)")
        ->check(in_range(0, 1000));
    cmd->add_option("--dmd-rank", opt.dmd_rank, "DMD truncation rank (0 = automatic)")
        ->check(in_range(0, 100000));
    cmd->add_flag("--json", json, "print analysis.json instead of the summary lines");
  }
  int execute() override {
    if (from >= 0) opt.from = from;
    const nlohmann::json j = analyze_run(dir, opt);
    if (json)
      fmt::print("{}\n", j.dump(2));
    else
      print_analysis(j);
    return 0;
  }
};

} // namespace

std::unique_ptr<Command> make_analyze_command() { return std::make_unique<AnalyzeCommand>(); }

} // namespace piezoflag::commands
