#include "flow_driver.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>

#include "config.hpp"
#include "output/fields_h5.hpp"
#include "output/line_probe_csv.hpp"
#include "output/summary_json.hpp"
#include "output/timeseries_csv.hpp"
#include "piezoflag/errors.hpp"
#include "run_directory.hpp"

namespace piezoflag {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

FlowSample sample_of(const FlowSolver& f) {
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
  const auto wall0 = Clock::now();
  out.solver = make_flow_solver(p.fluid);
  FlowSolver& f = *out.solver;
  const double t_end = p.run.t_end, tol = p.fluid.ns.steady_tol;
  const bool fields_on = p.run.field_dt > 0;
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
  long ks = 1, kf = 1;
  auto last_print = Clock::now();
  try {
    while (f.time() < t_end * (1 - 1e-12)) {
      f.limit_next_step_to(t_end);
      f.step();
      const bool last = f.time() >= t_end * (1 - 1e-12);
      const bool steady = tol > 0 && f.steps() > 1 && f.max_change() < tol;
      if (f.time() >= ks * p.run.sample_dt - 1e-12 || last || steady) {
        emit_sample();
        while (ks * p.run.sample_dt <= f.time() + 1e-12)
          ++ks;
      }
      if ((fields_on && f.time() >= kf * p.run.field_dt - 1e-12) || last || steady) {
        emit_field();
        if (fields_on)
          while (kf * p.run.field_dt <= f.time() + 1e-12)
            ++kf;
      }
      if (progress && Clock::now() - last_print > std::chrono::seconds(2)) {
        last_print = Clock::now();
        const double el = since(wall0), frac = f.time() / t_end;
        fmt::print(stderr,
                   "  t = {:.4g} / {:.4g} ({:.0f}%), {} steps, dt {:.3g}, CFL {:.2f}, "
                   "max|du/dt| {:.2e}, {:.1f} s elapsed, ~{:.0f} s left\n",
                   f.time(), t_end, 100 * frac, f.steps(), f.dt(), f.diagnostics().cfl,
                   f.diagnostics().max_change, el, frac > 0 ? el * (1 - frac) / frac : 0.0);
      }
      if (steady) {
        out.steady = true;
        break;
      }
    }
  } catch (const SolverError& e) {
    out.status = "partial";
    out.reason = e.what();
  }
  out.wall_seconds = since(wall0);
  return out;
}

nlohmann::json summarize_flow(const Params& p, const FlowRunOutput& out) {
  const FlowSolver& f = *out.solver;
  const FlowTimings tm = f.timings();
  const FlowGridInfo g = f.grid();
  const FlowDiagnostics d = f.diagnostics();
  const double per = f.steps() > 0 ? 1e3 / f.steps() : 0.0;
  nlohmann::json j;
  j["status"] = out.status;
  if (!out.reason.empty()) j["reason"] = out.reason;
  j["t_reached"] = f.time();
  j["t_end"] = p.run.t_end;
  j["steady"] = out.steady;
  j["fluid"] = {{"model", to_string(p.fluid.model)},
                {"re", p.fluid.ns.re},
                {"grid", {g.nx, g.ny}},
                {"spacing", g.h},
                {"uniform_box", g.uniform_box},
                {"domain", g.domain},
                {"max_stretch_ratio", {g.ratio_x, g.ratio_y}},
                {"kinetic_energy", d.kinetic_energy},
                {"max_divergence", d.max_divergence},
                {"max_change", d.max_change},
                {"cfl", d.cfl}};
  j["solver"] = {{"linear_solver", f.linear_solver()},
                 {"steps", f.steps()},
                 {"dt_last", f.dt()},
                 {"ms_per_step", tm.total() * per},
                 {"ms_per_step_by_phase",
                  {{"convection", tm.convection * per},
                   {"diffusion_solve", tm.diffusion * per},
                   {"pressure_solve", tm.pressure * per},
                   {"rest", tm.rest * per}}},
                 {"wall_seconds", out.wall_seconds}};
  j["wall_time"] = out.wall_seconds;
  return j;
}

int run_flow_case(const Params& p, const std::filesystem::path& dir, bool progress) {
  namespace fs = std::filesystem;
  // Building the solver first checks the grid, so that bad input writes nothing.
  make_flow_solver(p.fluid);
  begin_run_directory(p, dir);
  output::TimeSeriesCsv csv(dir / "timeseries.csv", flow_sample_columns());
  output::FieldsH5 fields = output::FieldsH5::without_beam(dir / "fields.h5");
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
