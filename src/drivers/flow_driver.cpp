#include "drivers/flow_driver.hpp"

#include <fmt/format.h>

#include "drivers/run_directory.hpp"
#include "output/fields_h5.hpp"
#include "output/line_probe_csv.hpp"
#include "postprocess/run_summary.hpp"
#include "output/summary_json.hpp"
#include "output/timeseries_csv.hpp"
#include "piezoflag/errors.hpp"
#include "util/output_schedule.hpp"
#include "util/progress.hpp"
#include "util/stopwatch.hpp"

namespace piezoflag {

namespace {

FlowSample sample_of(const FluidModel& f) {
  const FlowDiagnostics d = f.diagnostics();
  return {f.time(), f.dt(), d.cfl, d.kinetic_energy, d.max_divergence, d.max_change};
}
} // namespace

const std::vector<std::string>& flow_sample_columns() {
  static const std::vector<std::string> names{
      "t", "dt", "cfl", "kinetic_energy", "max_divergence", "max_change"};
  return names;
}
std::vector<double> flow_sample_values(const FlowSample& s) {
  return {s.t, s.dt, s.cfl, s.kinetic_energy, s.max_divergence, s.max_change};
}

FlowRunOutput simulate_flow(const Params& p, const FlowSink* sink, bool progress) {
  FlowRunOutput out;
  const Stopwatch wall;
  out.solver = make_fluid_model(p.fluid);
  FluidModel& f = *out.solver;
  const double t_end = p.run.t_end, tol = p.fluid.ns.steady_tol;
  auto emit_sample = [&] {
    out.samples.push_back(sample_of(f));
    if (sink && sink->on_sample) sink->on_sample(out.samples.back());
  };
  auto emit_field = [&] {
    if (sink && sink->on_field) sink->on_field(f.snapshot());
  };
  emit_sample();
  emit_field();
  // Samples and snapshots are taken at the first step at or after each due time: the
  // flow's step follows its CFL number, and forcing steps onto output times would
  // refactor the Helmholtz solvers each time.
  OutputSchedule samples(p.run.sample_dt, t_end), fields(p.run.field_dt, t_end);
  ProgressReporter prog(progress, t_end);
  try {
    while (f.time() < t_end * (1 - 1e-12)) {
      f.limit_next_step_to(t_end);
      f.step();
      const bool last = f.time() >= t_end * (1 - 1e-12);
      const bool steady = tol > 0 && f.steps() > 1 && f.max_change() < tol;
      if (samples.is_due(f.time()) || last || steady) {
        emit_sample();
        samples.pass(f.time());
      }
      if (fields.is_due(f.time()) || last || steady) {
        emit_field();
        fields.pass(f.time());
      }
      prog.update(f.time(), [&] {
        const FlowDiagnostics d = f.diagnostics();
        return fmt::format("{} steps, dt {:.3g}, CFL {:.2f}, max|du/dt| {:.2e}", f.steps(),
                           f.dt(), d.cfl, d.max_change);
      });
      if (steady) {
        out.steady = true;
        break;
      }
    }
  } catch (const SolverError& e) {
    out.status = "partial";
    out.reason = e.what();
  }
  out.wall_seconds = wall.seconds();
  return out;
}

nlohmann::json summarize_flow(const Params& p, const FlowRunOutput& out) {
  return postprocess::flow_summary(p, *out.solver, out.status, out.reason, out.steady,
                              out.wall_seconds);
}

int run_flow_case(const Params& p, const std::filesystem::path& dir, bool progress) {
  // Building the solver first checks the grid, so that bad input writes nothing.
  make_fluid_model(p.fluid);
  begin_run_directory(p, dir);
  output::TimeSeriesCsv csv(dir / "timeseries.csv", flow_sample_columns());
  output::FieldsH5 fields = output::FieldsH5::without_beam(dir / "fields.h5", p.run.field_compression);
  bool grid_added = false;
  FlowSink sink;
  sink.on_sample = [&](const FlowSample& s) { csv.append(flow_sample_values(s)); };
  sink.on_field = [&](const GridSnapshot& g) {
    if (!grid_added) fields.add_grid(g.xc, g.yc), grid_added = true;
    fields.append_grid(g);
  };
  if (progress) {
    const auto& ns = p.fluid.ns;
    fmt::print(stderr,
               "piezoflag run: fluid scene, {} x {} cells, Re = {:g}, t_end = {:g}, out {}\n",
               ns.x.cells, ns.y.cells, ns.re, p.run.t_end, dir.string());
  }
  const FlowRunOutput out = simulate_flow(p, &sink, progress);
  csv.flush();
  if (out.status == "complete")
    for (const LineProbeParams& line : p.fluid.ns.lines)
      output::write_line_probe(dir, out.solver->sample_line(line));
  nlohmann::json summary = summarize_flow(p, out);
  if (out.status == "complete") {
    fields.mark_complete();
  } else {
    fields.set_attribute("reason", out.reason);
    summary["lines"] = "not written: the run did not reach t_end";
  }
  output::write_json_atomically(dir / "summary.json", summary);
  return out.status == "complete" ? 0 : 3;
}

} // namespace piezoflag
