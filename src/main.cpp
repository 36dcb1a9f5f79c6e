// piezoflag: the command line. Each subcommand is a small struct that declares its options
// (add) and runs (execute). One try/catch: bad input exits 2, a solver that gave up exits 3
// (its partial results are kept and marked), anything else exits 1.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>

#include <unistd.h>

#include "analyze_command.hpp"
#include "cli_numbers.hpp"
#include "bench/bench_fluid.hpp"
#include "bench/bench_fsi.hpp"
#include "bench/bench_rectifier.hpp"
#include "bench/bench_structure.hpp"
#include "config.hpp"
#include "converge/converge_command.hpp"
#include "piezoflag/errors.hpp"
#include "design_command.hpp"
#include "drivers/run_case.hpp"
#include "output/hdf5_errors.hpp"
#include "sweep/sweep_runner.hpp"
#include "util/provenance.hpp"
#include "util/stop_request.hpp"
#include "validation/cases.hpp"
#include "validation/fluid_cases.hpp"

using namespace piezoflag;
using cli::above_up_to;
using cli::in_open_range;
using cli::in_range;
using cli::non_negative;
using cli::positive;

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

/// Prints the run's summary.json (path, then content) on stdout.
void print_summary(const std::filesystem::path& dir) {
  const auto summary = dir / "summary.json";
  std::ifstream in(summary);
  fmt::print("{}\n{}", summary.string(), std::string(std::istreambuf_iterator<char>(in), {}));
}

/// `run CASE [--out DIR] [--set k=v ...]` or `run --restart DIR [--set run.t_end=T]`.
struct RunCommand {
  CLI::App* cmd = nullptr;
  std::string case_file, out_dir, restart_dir;
  std::vector<std::string> overrides;
  bool quiet = false, overwrite = false;
  double stop_at = -1;

  void add(CLI::App& app) {
    cmd = app.add_subcommand("run", "run one case and write its run directory");
    auto* case_opt = cmd->add_option("case", case_file, "case file (TOML)");
    auto* restart_opt = cmd->add_option(
        "--restart", restart_dir,
        "continue the flow-structure run in DIR from its checkpoint.h5 (only --set "
        "run.t_end=... may go with it); with --out NEW: a branch, a new run that starts from "
        "that checkpoint with --set circuit.beta / circuit.omega0 / run.t_end changed");
    case_opt->excludes(restart_opt);
    cmd->add_option("--stop-at", stop_at,
                    "stop at the first checkpoint at or after this time, as an interruption "
                    "would (exit 3); for scheduled jobs and tests")
        ->check(non_negative());
    cmd->add_option("--out", out_dir, "run directory (default: [run] out)");
    cmd->add_option("--set", overrides, "override a key: section.key=value (repeatable)");
    cmd->add_flag("-q,--quiet", quiet, "no progress lines on stderr");
    cmd->add_flag("--overwrite", overwrite,
                  "replace the run already in the run directory (complete or partial); "
                  "without it such a directory is refused (exit 2)");
  }

  int execute() const {
    install_stop_handlers(); // SIGTERM / SIGINT: stop at a step boundary, exit 3
    if (!restart_dir.empty()) return restart();
    if (case_file.empty()) throw InputError("run: give a case file, or --restart DIR");
    Params p = load_case(case_file, overrides);
    if (!out_dir.empty()) p.run.out = out_dir;
    const int rc = run_case(p, p.run.out, !quiet, stop_at, overwrite);
    if (p.has_flag) analyze_after_run(p.run.out, quiet);
    print_summary(p.run.out);
    return rc;
  }

  /// The value of --set run.t_end=T with --restart: a finite number > 0 (the restart then
  /// checks it against the checkpoint's time).
  static double restart_t_end(const std::string& text) {
    char* end = nullptr;
    const double t = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(t) || t <= 0)
      throw InputError(fmt::format("--set run.t_end={} with --restart: allowed run.t_end > 0, "
                                   "a finite number",
                                   text));
    return t;
  }

  int restart() const {
    if (!out_dir.empty()) return branch();
    double t_end = -1;
    for (const std::string& o : overrides) {
      if (o.rfind("run.t_end=", 0) != 0)
        throw InputError(fmt::format("--set {} with --restart: only run.t_end may change "
                                     "when a run continues (give --out NEW_DIR to branch "
                                     "with another circuit.beta or circuit.omega0)",
                                     o));
      t_end = restart_t_end(o.substr(10));
    }
    const int rc = restart_case(restart_dir, !quiet, t_end, stop_at);
    analyze_after_run(restart_dir, quiet);
    print_summary(restart_dir);
    return rc;
  }

  /// `run --restart SRC --out NEW [--set circuit.omega0=W ...]`: a parameter continuation.
  int branch() const {
    const int rc = branch_case(restart_dir, out_dir, overrides, !quiet, stop_at, overwrite);
    analyze_after_run(out_dir, quiet);
    print_summary(out_dir);
    return rc;
  }
};

/// `validate NAME [--re R] [--cells N]`.
struct ValidateCommand {
  CLI::App* cmd = nullptr;
  std::string name;
  int re = 100, cells = 0;

  void add(CLI::App& app) {
    cmd = app.add_subcommand("validate",
                             "named validation cases: table, PASS/FAIL, exit 1 on FAIL");
    std::string names;
    for (const auto& n : validation::validation_names())
      names += (names.empty() ? "" : ", ") + n;
    cmd->add_option("name", name, "one of: " + names)->required();
    cmd->add_option("--re", re,
                    "cavity: Reynolds number (100 or 1000, Ghia's tables); cylinder: 100 or 200")
        ->check(in_range(1, 1e6));
    cmd->add_option("--cells", cells,
                    "cavity: cells per side (default 128); cylinder: cells per diameter "
                    "(default 40 at Re 100, 80 at Re 200)")
        ->check(in_range(8, 2048));
  }
  int execute() const {
    check_reynolds_number();
    return print_validation(validation::run_validation(name, re, cells));
  }
  /// --re names a published table: only the Reynolds numbers a case has data for.
  void check_reynolds_number() const {
    const std::map<std::string, std::vector<int>> tables = {{"cavity", {100, 1000}},
                                                            {"cylinder", {100, 200}}};
    const auto it = tables.find(name);
    const bool given = cmd->count("--re") > 0;
    if (it == tables.end()) {
      if (given) throw InputError(fmt::format("validate {}: --re applies to cavity and cylinder only", name));
      return;
    }
    if (std::find(it->second.begin(), it->second.end(), re) == it->second.end())
      throw InputError(fmt::format("validate {} --re {}: allowed values {} (the published tables)",
                                   name, re, fmt::join(it->second, ", ")));
  }
};

/// `bench structure | fsi | fluid | rectifier`.
struct BenchCommand {
  CLI::App *structure = nullptr, *fsi = nullptr, *fluid = nullptr, *rectifier = nullptr;
  StructureBenchOptions structure_opt;
  FsiBenchOptions fsi_opt;
  FluidBenchOptions fluid_opt;
  RectifierBenchOptions rectifier_opt;

  void add(CLI::App& app) {
    auto* bench = app.add_subcommand("bench", "benchmarks that print measured ratios");
    bench->require_subcommand(1);
    add_structure(*bench);
    add_fsi(*bench);
    add_fluid(*bench);
    add_rectifier(*bench);
  }
  void add_rectifier(CLI::App& bench) {
    RectifierBenchOptions& o = rectifier_opt;
    rectifier = bench.add_subcommand(
        "rectifier", "a diode bridge with its storage capacitor against the RC circuit of the "
                     "same scene, side by side: steps, evaluations, wall time, ratios");
    rectifier->add_option("--t-end", o.t_end, "the heave scene's run time")
        ->check(in_range(0.1, 1000.0));
    rectifier->add_option("--n-segments", o.n_segments, "the heave scene's N")
        ->check(in_range(4, 2000));
    rectifier->add_option("--repeat", o.repeat, "alternating runs; the best wall time")
        ->check(in_range(1, 100));
    rectifier->add_flag("--flow", o.flow, "also the section 4 flag in a flow (coarse grid)");
    rectifier->add_option("--flow-t-end", o.flow_t_end, "the flow scene's run time")
        ->check(in_range(0.05, 100.0));
  }
  void add_structure(CLI::App& bench) {
    StructureBenchOptions& o = structure_opt;
    structure = bench.add_subcommand(
        "structure", "IDA vs the paper's fixed-step scheme, pinned-pinned beam (paper A.2.2)");
    structure->add_option("--out", o.out, "directory for the table and the plot");
    structure->add_option("--n-segments", o.n_segments, "N")->check(in_range(4, 100000));
    structure->add_option("--rtol", o.rtols, "IDA relative tolerances")
        ->check(in_open_range(0, 1));
    structure->add_option("--dt", o.dts, "fixed-step time steps")->check(positive());
    structure->add_option("--t-end", o.t_end, "end time")->check(positive());
    structure->add_flag("!--no-plot", o.plot, "skip the matplotlib plot");
  }
  void add_fsi(CLI::App& bench) {
    FsiBenchOptions& o = fsi_opt;
    fsi = bench.add_subcommand(
        "fsi", "the paper's piezoelectric inverted flag at its resolution: cost per flutter "
               "period, and (--reference) accuracy against the paper's dt");
    fsi->add_option("--spinup", o.spinup, "time to the saturated flutter")->check(positive());
    fsi->add_option("--window", o.window, "measuring window (>= one period, ~8.3)")
        ->check(positive());
    fsi->add_flag("--reference", o.reference, "also run the window at dt = 2e-4");
    fsi->add_option("--spacing", o.h, "grid spacing near the flag")
        ->check(in_range(0.004, 0.1));
    fsi->add_option("--n-segments", o.n_segments, "N")->check(in_range(10, 2000));
    fsi->add_option("--cfl", o.cfl, "fluid CFL numbers of our windows (the spin-up: the first)")
        ->check(in_range(0.05, 1.0));
    fsi->add_option("--iterations", o.iterations,
                    "also a window at the last CFL with coupling.max_iterations = N")
        ->check(in_range(2, 100));
    fsi->add_option("--grids", o.grids,
                    "grid settings paper:H, fitted:H or retracted:H (each its own spin-up and "
                    "window at the "
                    "first --cfl): the work-precision table in h")
        ->check(CLI::Validator(
            [](std::string& s) {
              try {
                parse_grid_setting(s);
                return std::string();
              } catch (const InputError& e) {
                return std::string(e.what());
              }
            },
            "paper:H|fitted:H|retracted:H"));
  }
  void add_fluid(CLI::App& bench) {
    FluidBenchOptions& o = fluid_opt;
    fluid = bench.add_subcommand(
        "fluid",
        "ms per step of the empty freestream on the 500 x 400 flag grid, per linear solver");
    fluid->add_option("--steps", o.steps, "timed steps per solver")->check(in_range(1, 100000));
    fluid->add_option("--solvers", o.solvers, "fdm, cholmod, factored");
    fluid->add_option("--cells", o.nx, "cells in x (uniform grid when not 500)")
        ->check(in_range(16, 20000));
    fluid->add_option("--cells-y", o.ny, "cells in y")->check(in_range(16, 20000));
  }
  /// The fixed-step runs take t_end / dt steps each: at most kMaxSteps (a few minutes).
  void check_step_budget() const {
    constexpr double kMaxSteps = 1e7;
    for (const double dt : structure_opt.dts)
      if (structure_opt.t_end / dt > kMaxSteps)
        throw InputError(fmt::format("bench structure --dt {:g} with --t-end {:g}: {:.3g} steps; "
                                     "allowed at most {:g} (raise --dt or lower --t-end)",
                                     dt, structure_opt.t_end, structure_opt.t_end / dt,
                                     kMaxSteps));
  }
  bool chosen() const { return *structure || *fsi || *fluid || *rectifier; }
  int execute() const {
    if (*structure) {
      check_step_budget();
      return bench_structure(structure_opt);
    }
    if (*fsi) return bench_fsi(fsi_opt);
    if (*rectifier) return bench_rectifier(rectifier_opt);
    return bench_fluid(fluid_opt);
  }
};

/// `analyze RUN_DIR [--from T] [--flag K] [--dmd-rank R] [--json]`.
struct AnalyzeCommand {
  CLI::App* cmd = nullptr;
  std::string dir;
  double from = -1;
  postprocess::AnalyzeOptions opt;
  bool json = false;

  void add(CLI::App& app) {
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
  int execute() {
    if (from >= 0) opt.from = from;
    const nlohmann::json j = analyze_run(dir, opt);
    if (json)
      fmt::print("{}\n", j.dump(2));
    else
      print_analysis(j);
    return 0;
  }
};

/// `design --beta B --omega-s W | --resistance ... [--verify CASE]`.
struct DesignCommand {
  CLI::App* cmd = nullptr;
  DesignOptions opt;

  void add(CLI::App& app) {
    cmd = app.add_subcommand(
        "design", "the paper's inductor guideline (eqs 4.4-4.7): does an inductor help this "
                  "load, and which one; --verify CASE checks it by simulation");
    // optional<>: an option not given stays empty, so the command can tell the forms apart
    const auto into = [](auto& dst) { return [&dst](const auto& v) { dst = v; }; };
    // The magnitudes are bounded so that the guideline's products and quotients of them
    // stay far from overflow (1e100^3 is finite).
    const auto magnitude = [] { return in_range(1e-100, 1e100); };
    cmd->add_option_function<double>("--beta", into(opt.beta), "load beta = R C U / L (> 0)")
        ->check(in_range(1e-6, 1e6)); // as circuit.beta
    cmd->add_option_function<double>(
           "--omega-s", into(opt.omega_s),
           "frequency of the pure mechanical flag (alpha = 0), units U/L (> 0)")
        ->check(above_up_to(0, 1e4)); // as the case's frequencies
    cmd->add_option_function<double>("--omega-s-si", into(opt.omega_s_si),
                                     "the same in rad/s (dimensional form)")
        ->check(magnitude());
    cmd->add_option_function<double>("--resistance", into(opt.resistance), "R (ohm)")
        ->check(magnitude());
    cmd->add_option_function<double>("--capacitance", into(opt.capacitance),
                                     "C, the patch pair's total capacitance (F)")
        ->check(magnitude());
    cmd->add_option_function<double>("--length", into(opt.length), "L, flag length (m)")
        ->check(magnitude());
    cmd->add_option_function<double>("--speed", into(opt.speed), "U, flow speed (m/s)")
        ->check(magnitude());
    cmd->add_flag("--json", opt.json, "print one JSON object");
    cmd->add_option("--verify", opt.verify_case,
                    "run CASE.toml at omega0 = 0 (RC) and around the recommendation");
    cmd->add_option_function<std::string>("--out", into(opt.out),
                                          "--verify: parent of the run directories "
                                          "(default design_verify)");
    cmd->add_option_function<int>("--points", into(opt.points),
                                  "--verify: inductor runs (default 7)")
        ->check(in_range(1, 1000));
    cmd->add_option("--set", opt.overrides, "--verify: override a key of every run");
    cmd->add_flag("-q,--quiet", opt.quiet, "--verify: no progress lines on stderr");
    cmd->add_option("--interface", opt.interface,
                    "rlc (default: the inductor guideline) or rectifier (the optimum DC load "
                    "of a diode bridge and storage capacitor, docs/circuits.md)");
    cmd->add_option_function<double>("--storage", into(opt.storage),
                                     "--interface rectifier: C_s / C_e (default 100)")
        ->check(in_range(1e-6, 1e6));
  }
  int execute() const {
    check_derived_load();
    return design_command(opt);
  }
  /// The non-dimensional load and frequency the dimensional form makes (beta = R C U / L,
  /// omega_s = omega_s_si L / U) must be finite and within the case keys' ranges
  /// (circuit.beta in [1e-6, 1e6]): each input within its own range can still overflow.
  void check_derived_load() const {
    if (opt.resistance && opt.capacitance && opt.length && opt.speed) {
      const double beta = *opt.resistance * *opt.capacitance * *opt.speed / *opt.length;
      if (!(beta >= 1e-6 && beta <= 1e6))
        throw InputError(fmt::format(
            "--resistance {:g} --capacitance {:g} --speed {:g} --length {:g} give beta = R C U / "
            "L = {:g}; allowed 1e-6 <= beta <= 1e6 (as circuit.beta)",
            *opt.resistance, *opt.capacitance, *opt.speed, *opt.length, beta));
      if (opt.omega_s_si) {
        const double w = *opt.omega_s_si * *opt.length / *opt.speed;
        if (!(w > 0 && w <= 1e4))
          throw InputError(fmt::format("--omega-s-si {:g} gives omega_s = {:g} (units U/L); "
                                       "allowed 0 < omega_s <= 1e4",
                                       *opt.omega_s_si, w));
      }
    }
  }
};

/// `sweep FILE [--out DIR] [-j N] [--dry-run] [--case I | --shard K/N | --collect]`.
struct SweepCommand {
  CLI::App* cmd = nullptr;
  std::string file;
  sweep::SweepOptions opt;

  void add(CLI::App& app) {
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
  int execute() const {
    std::error_code ec;
    if (!opt.out.empty() && std::filesystem::exists(opt.out, ec) &&
        !std::filesystem::is_directory(opt.out, ec))
      throw InputError(fmt::format("sweep --out {}: it is a file, not a directory", opt.out));
    return sweep::sweep_command(file, opt);
  }
};

/// `converge CASE [--out DIR] [-j N] [--spacings h1,h2,h3 | --vary KEY=v1,v2,v3] [--set K=V]`.
struct ConvergeCommand {
  CLI::App* cmd = nullptr;
  std::string file;
  converge::ConvergeOptions opt;

  void add(CLI::App& app) {
    cmd = app.add_subcommand(
        "converge", "run a case at three or more resolutions (a resumable sweep) and report "
                    "the observed order, the Richardson value and the GCI band of each result");
    cmd->add_option("case_file", file, "case file (TOML)")->required();
    cmd->add_option("--out", opt.out, "study directory (default: converge_<case stem>)");
    cmd->add_option("-j,--jobs", opt.jobs, "parallel runs (default: the cores)")
        ->check(in_range(1, 1024));
    cmd->add_option("--spacings", opt.spacings,
                    "grid spacings h (default: the case's h, h/sqrt2, h/2); cells, "
                    "flag.n_segments and a fixed fluid.dt follow")
        ->delimiter(',')
        ->check(positive());
    cmd->add_option("--vary", opt.vary,
                    "KEY=v1,v2,v3: refine one key instead (e.g. flag.n_segments, "
                    "coupling.rtol, fluid.cfl; counts are taken as h = 1/value)");
    cmd->add_option("--set", opt.set, "KEY=VALUE override of every level (repeatable)");
    cmd->add_flag("!--no-plot", opt.plot, "skip scripts/plot_converge.py");
  }
  int execute() const { return converge::converge_command(file, opt); }
};

/// `keys`: the case-file key reference (docs/case-keys.md) from the parser's schema.
struct KeysCommand {
  CLI::App* cmd = nullptr;
  void add(CLI::App& app) {
    cmd = app.add_subcommand("keys",
                             "print the case-file key reference (docs/case-keys.md) as Markdown");
  }
  int execute() const {
    fmt::print("{}", case_key_reference_markdown());
    return 0;
  }
};

/// The misspelt subcommand of a command that requires one, with the choices ("" when
/// the words are known): CLI11 would only say "A subcommand is required".
std::string unknown_subcommand(CLI::App& app, int argc, char** argv) {
  CLI::App* level = &app;
  std::string path = "piezoflag";
  for (int i = 1; i < argc && level->get_require_subcommand_min() > 0; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return {}; // an option: CLI11 reports on it
    CLI::App* next = nullptr;
    std::vector<std::string> names;
    for (CLI::App* sub : level->get_subcommands([](CLI::App*) { return true; })) {
      names.push_back(sub->get_name());
      if (sub->check_name(word)) next = sub;
    }
    if (!next)
      return fmt::format("{}: unknown subcommand '{}'; one of: {}", path, word,
                         fmt::join(names, ", "));
    level = next;
    path += " " + word;
  }
  return {};
}

/// OpenMP threads that wait for work spin on their core (libgomp: about 300000 spins
/// before they sleep). On a machine where another process wants that core, the spinning
/// thread and the one doing the work take turns, and a 2-thread run was 15x slower than on
/// an idle machine. So unless the user chose a wait policy, the program asks for passive
/// waiting (threads sleep at once). libgomp reads its environment when it is loaded,
/// before main, so the setting takes effect by executing the program again with it; if
/// that fails the run goes on as it is. How many threads the fluid uses is then measured
/// as it runs (fluid/thread_governor.hpp; docs/reliability.md "Shared machines").
void share_the_machine(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (::setenv("OMP_WAIT_POLICY", "passive", 1) == 0) ::execv("/proc/self/exe", argv);
}

} // namespace

int main(int argc, char** argv) {
  share_the_machine(argv);
  output::silence_hdf5_errors(); // HDF5 failures reach the user as our messages only
  report_file_size_limits();
  CLI::App app{"piezoflag: piezoelectric flag energy harvesters (structure, circuit, flow)"};
  app.set_version_flag("--version", version_line(), "print the version and git describe");
  app.require_subcommand(1);
  RunCommand run;
  ValidateCommand validate;
  BenchCommand bench;
  AnalyzeCommand analyze;
  DesignCommand design;
  SweepCommand sweep;
  KeysCommand keys;
  ConvergeCommand converge;
  run.add(app);
  validate.add(app);
  bench.add(app);
  analyze.add(app);
  design.add(app);
  sweep.add(app);
  keys.add(app);
  converge.add(app);

  if (const std::string unknown = unknown_subcommand(app, argc, argv); !unknown.empty()) {
    fmt::print(stderr, "error: {}\n", unknown);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    if (*run.cmd) return run.execute();
    if (*sweep.cmd) return sweep.execute();
    if (bench.chosen()) return bench.execute();
    if (*design.cmd) return design.execute();
    if (*analyze.cmd) return analyze.execute();
    if (*validate.cmd) return validate.execute();
    if (*keys.cmd) return keys.execute();
    if (*converge.cmd) return converge.execute();
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const SolverError& e) {
    fmt::print(stderr, "solver error: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    // After a failed write (a full disk, a file size limit) HDF5 1.10 crashes in its own
    // termination (H5F__close_cb from H5close at exit): every file of the run is closed
    // by now, so leave without the library's exit handlers.
    std::fflush(nullptr);
    std::_Exit(1);
  }
  return 0;
}
