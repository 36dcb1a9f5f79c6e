// `piezoflag bench structure | fsi | fluid | rectifier`: benchmarks that print measured ratios.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands/cli_numbers.hpp"
#include "commands/command.hpp"
#include "piezoflag/errors.hpp"
#include "bench/bench_fluid.hpp"
#include "bench/bench_fsi.hpp"
#include "bench/bench_rectifier.hpp"
#include "bench/bench_structure.hpp"

namespace piezoflag::commands {

namespace {

/// `bench structure | fsi | fluid | rectifier`.
struct BenchCommand final : Command {
  CLI::App *structure = nullptr, *fsi = nullptr, *fluid = nullptr, *rectifier = nullptr;
  StructureBenchOptions structure_opt;
  FsiBenchOptions fsi_opt;
  FluidBenchOptions fluid_opt;
  RectifierBenchOptions rectifier_opt;

  void add(CLI::App& app) override {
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
    rectifier->add_option("--interface", o.interface,
                          "the bridge's interface against RC: rectifier (default), sshi "
                          "(gamma 0.8), series_sshi (gamma 0.8, needs --switching-time), "
                          "sece; each at its optimum load")
        ->check(CLI::IsMember({"rectifier", "sshi", "series_sshi", "sece"}));
    rectifier->add_option("--switching-time", o.switching_time,
                          "sshi, series_sshi, sece: the switch's on-time (default 0: the "
                          "instantaneous jump; > 0 resolves the switching loop)")
        ->check(in_range(0.0, 1.0));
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
  bool chosen() const override { return *structure || *fsi || *fluid || *rectifier; }
  int execute() override {
    if (*structure) {
      check_step_budget();
      return bench_structure(structure_opt);
    }
    if (*fsi) return bench_fsi(fsi_opt);
    if (*rectifier) return bench_rectifier(rectifier_opt);
    return bench_fluid(fluid_opt);
  }
};

} // namespace

std::unique_ptr<Command> make_bench_command() { return std::make_unique<BenchCommand>(); }

} // namespace piezoflag::commands
