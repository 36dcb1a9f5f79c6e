// piezoflag: the command line. One try/catch: bad input exits 2, a solver that gave up
// exits 3 (its partial results are kept and marked), anything else exits 1.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fstream>
#include <iterator>

#include "analyze_command.hpp"
#include "bench/bench_fluid.hpp"
#include "bench/bench_fsi.hpp"
#include "bench/bench_structure.hpp"
#include "config.hpp"
#include "piezoflag/errors.hpp"
#include "design_command.hpp"
#include "drivers/run_case.hpp"
#include "sweep/sweep_runner.hpp"
#include "validation/cases.hpp"
#include "validation/fluid_cases.hpp"

using namespace piezoflag;

namespace {

/// The comparison table of one validation case; returns the exit status.
int print_validation(const validation::Report& rep) {
  fmt::print("validate {}: {}\n\n{:<32} {:>15} {:>15} {:>10} {:>10}  result\n", rep.name,
             rep.description, "quantity", "measured", "reference", "error", "tolerance");
  for (const auto& r : rep.rows)
    fmt::print("{:<32} {:>15.9g} {:>15.9g} {:>10.3g} {:>10.3g}  {}\n", r.quantity, r.measured,
               r.reference, r.error, r.tolerance, r.pass() ? "PASS" : "FAIL");
  fmt::print("\n{}\n", rep.pass() ? "PASS" : "FAIL");
  return rep.pass() ? 0 : 1;
}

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

/// The analysis at the end of a flag run (analysis.json, mode and omega into summary.json).
/// A run's results stand without it, so a failure here is a warning, not an error.
void analyze_after_run(const std::filesystem::path& dir, bool quiet) {
  try {
    analyze_run(dir);
  } catch (const std::exception& e) {
    fmt::print(stderr, "warning: analysis of {} failed: {}\n", dir.string(), e.what());
    return;
  }
  if (!quiet) fmt::print(stderr, "analysis: {}\n", (dir / "analysis.json").string());
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"piezoflag: piezoelectric flag energy harvesters (structure, circuit, flow)"};
  app.require_subcommand(1);

  std::string case_file, out_dir;
  std::vector<std::string> overrides;
  bool quiet = false;
  auto* run = app.add_subcommand("run", "run one case and write its run directory");
  std::string restart_dir;
  double stop_at = -1;
  auto* case_opt = run->add_option("case", case_file, "case file (TOML)");
  auto* restart_opt = run->add_option(
      "--restart", restart_dir,
      "continue the flow-structure run in DIR from its checkpoint.h5 (only --set "
      "run.t_end=... may go with it)");
  case_opt->excludes(restart_opt);
  run->add_option("--stop-at", stop_at,
                  "stop at the first checkpoint at or after this time, as an interruption "
                  "would (exit 3); for scheduled jobs and tests");
  run->add_option("--out", out_dir, "run directory (default: [run] out)");
  run->add_option("--set", overrides, "override a key: section.key=value (repeatable)");
  run->add_flag("-q,--quiet", quiet, "no progress lines on stderr");

  std::string vname;
  int vre = 100, vcells = 0;
  auto* validate =
      app.add_subcommand("validate", "named validation cases: table, PASS/FAIL, exit 1 on FAIL");
  validate
      ->add_option(
          "name", vname,
          "one of: " +
              [] {
                std::string s;
                for (const auto& n : validation::validation_names())
                  s += (s.empty() ? "" : ", ") + n;
                return s;
              }())
      ->required();
  validate
      ->add_option("--re", vre,
                   "cavity: Reynolds number (100 or 1000, Ghia's tables); cylinder: 100 or 200")
      ->check(CLI::IsMember({100, 200, 1000}));
  validate
      ->add_option("--cells", vcells,
                   "cavity: cells per side (default 128); cylinder: cells per diameter "
                   "(default 40)")
      ->check(CLI::Range(8, 2048));

  auto* bench = app.add_subcommand("bench", "benchmarks that print measured ratios");
  bench->require_subcommand(1);
  StructureBenchOptions bopt;
  auto* bstruct = bench->add_subcommand(
      "structure", "IDA vs the paper's fixed-step scheme, pinned-pinned beam (paper A.2.2)");
  bstruct->add_option("--out", bopt.out, "directory for the table and the plot");
  bstruct->add_option("--n-segments", bopt.n_segments, "N")->check(CLI::Range(4, 100000));
  bstruct->add_option("--rtol", bopt.rtols, "IDA relative tolerances");
  bstruct->add_option("--dt", bopt.dts, "fixed-step time steps");
  bstruct->add_option("--t-end", bopt.t_end, "end time")->check(CLI::PositiveNumber);
  bstruct->add_flag("!--no-plot", bopt.plot, "skip the matplotlib plot");
  FsiBenchOptions sopt;
  auto* bfsi = bench->add_subcommand(
      "fsi", "the paper's piezoelectric inverted flag at its resolution: cost per flutter "
             "period, and (--reference) accuracy against the paper's dt");
  bfsi->add_option("--spinup", sopt.spinup, "time to the saturated flutter")->check(CLI::PositiveNumber);
  bfsi->add_option("--window", sopt.window, "measuring window (>= one period, ~8.3)")
      ->check(CLI::PositiveNumber);
  bfsi->add_flag("--reference", sopt.reference, "also run the window at dt = 2e-4");
  bfsi->add_option("--spacing", sopt.h, "grid spacing near the flag")->check(CLI::Range(0.004, 0.1));
  bfsi->add_option("--n-segments", sopt.n_segments, "N")->check(CLI::Range(10, 2000));
  bfsi->add_option("--cfl", sopt.cfl, "fluid CFL numbers of our windows (the spin-up: the first)")
      ->check(CLI::Range(0.05, 1.0));
  bfsi->add_option("--iterations", sopt.iterations,
                   "also a window at the last CFL with coupling.max_iterations = N")
      ->check(CLI::Range(2, 100));
  FluidBenchOptions fopt;
  auto* bfluid = bench->add_subcommand(
      "fluid", "ms per step of the empty freestream on the 500 x 400 flag grid, per linear solver");
  bfluid->add_option("--steps", fopt.steps, "timed steps per solver")->check(CLI::Range(1, 100000));
  bfluid->add_option("--solvers", fopt.solvers, "fdm, cholmod, factored");
  bfluid->add_option("--cells", fopt.nx, "cells in x (uniform grid when not 500)")->check(CLI::Range(16, 20000));
  bfluid->add_option("--cells-y", fopt.ny, "cells in y")->check(CLI::Range(16, 20000));

  // --- analyze ---
  std::string adir;
  double afrom = -1;
  analysis::AnalyzeOptions aopt;
  bool ajson = false;
  auto* analyze = app.add_subcommand(
      "analyze", "frequency, amplitude, Cp, response mode, local energy and DMD of a run "
                 "directory (writes analysis.json and CSVs there)");
  analyze->add_option("run_dir", adir, "run directory")->required();
  analyze->add_option("--from", afrom, "start of the analysis window (default: detected)");
  analyze->add_option("--flag", aopt.flag, "which flag of a multi-flag run (0-based)");
  analyze->add_option("--dmd-rank", aopt.dmd_rank, "DMD truncation rank (0 = automatic)");
  analyze->add_flag("--json", ajson, "print analysis.json instead of the summary lines");

  DesignOptions dopt;
  auto* design = app.add_subcommand(
      "design", "the paper's inductor guideline (eqs 4.4-4.7): does an inductor help this "
                "load, and which one; --verify CASE checks it by simulation");
  // optional<>: an option not given stays empty, so the command can tell the forms apart
  const auto into = [](auto& dst) { return [&dst](const auto& v) { dst = v; }; };
  design->add_option_function<double>("--beta", into(dopt.beta), "load beta = R C U / L (> 0)");
  design->add_option_function<double>(
      "--omega-s", into(dopt.omega_s),
      "frequency of the pure mechanical flag (alpha = 0), units U/L (> 0)");
  design->add_option_function<double>("--omega-s-si", into(dopt.omega_s_si),
                                      "the same in rad/s (dimensional form)");
  design->add_option_function<double>("--resistance", into(dopt.resistance), "R (ohm)");
  design->add_option_function<double>("--capacitance", into(dopt.capacitance),
                                      "C, the patch pair's total capacitance (F)");
  design->add_option_function<double>("--length", into(dopt.length), "L, flag length (m)");
  design->add_option_function<double>("--speed", into(dopt.speed), "U, flow speed (m/s)");
  design->add_flag("--json", dopt.json, "print one JSON object");
  design->add_option("--verify", dopt.verify_case,
                     "run CASE.toml at omega0 = 0 (RC) and around the recommendation");
  design->add_option_function<std::string>("--out", into(dopt.out),
                                           "--verify: parent of the run directories "
                                           "(default design_verify)");
  design->add_option_function<int>("--points", into(dopt.points),
                                   "--verify: inductor runs (default 7)");
  design->add_option("--set", dopt.overrides, "--verify: override a key of every run");
  design->add_flag("-q,--quiet", dopt.quiet, "--verify: no progress lines on stderr");

  // --- sweep ---
  std::string sweep_file;
  sweep::SweepOptions swopt;
  auto* sweep_cmd = app.add_subcommand(
      "sweep", "run the cases of a sweep file (base case x varied keys) as parallel jobs; "
               "resumable; shares the cases over the ranks under mpirun; writes sweep.csv");
  sweep_cmd->add_option("sweep_file", sweep_file, "sweep file (TOML, [sweep] table)")->required();
  sweep_cmd->add_option("--out", swopt.out, "sweep directory (default: [sweep] out)");
  sweep_cmd->add_option("-j,--jobs", swopt.jobs, "local parallel jobs (default: [sweep] jobs, "
                                                 "else the cores)")
      ->check(CLI::Range(1, 1024));
  sweep_cmd->add_flag("--dry-run", swopt.dry_run,
                      "validate every case and print cases.csv; run and write nothing");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    if (*run && !restart_dir.empty()) {
      double t_end = -1;
      for (const std::string& o : overrides) {
        if (o.rfind("run.t_end=", 0) != 0)
          throw InputError(fmt::format("--set {} with --restart: only run.t_end may change "
                                       "when a run continues",
                                       o));
        t_end = std::stod(o.substr(10));
      }
      const int rc = restart_case(restart_dir, !quiet, t_end, stop_at);
      analyze_after_run(restart_dir, quiet);
      const auto summary = std::filesystem::path(restart_dir) / "summary.json";
      std::ifstream in(summary);
      fmt::print("{}\n{}", summary.string(), std::string(std::istreambuf_iterator<char>(in), {}));
      return rc;
    }
    if (*run) {
      if (case_file.empty()) throw InputError("run: give a case file, or --restart DIR");
      Params p = load_case(case_file, overrides);
      if (!out_dir.empty()) p.run.out = out_dir;
      const int rc = run_case(p, p.run.out, !quiet, stop_at);
      if (p.has_flag) analyze_after_run(p.run.out, quiet);
      const auto summary = std::filesystem::path(p.run.out) / "summary.json";
      std::ifstream in(summary);
      fmt::print("{}\n{}", summary.string(), std::string(std::istreambuf_iterator<char>(in), {}));
      return rc;
    }
    if (*sweep_cmd) return sweep::sweep_command(sweep_file, swopt);
    if (*bstruct) return bench_structure(bopt);
    if (*bfluid) return bench_fluid(fopt);
    if (*design) return design_command(dopt);
    if (*analyze) {
      if (afrom >= 0) aopt.from = afrom;
      const nlohmann::json j = analyze_run(adir, aopt);
      if (ajson)
        fmt::print("{}\n", j.dump(2));
      else
        print_analysis(j);
      return 0;
    }
    if (*bfsi) return bench_fsi(sopt);
    if (*validate) return print_validation(validation::run_validation(vname, vre, vcells));
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const SolverError& e) {
    fmt::print(stderr, "solver error: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return 0;
}
