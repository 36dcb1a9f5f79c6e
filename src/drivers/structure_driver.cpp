#include "drivers/structure_driver.hpp"

#include <fmt/format.h>

#include <ctime>
#include <optional>

#include "drivers/run_directory.hpp"
#include "structure/initial_shape.hpp"
#include "structure/integrator.hpp"
#include "output/fields_h5.hpp"
#include "postprocess/run_summary.hpp"
#include "output/summary_json.hpp"
#include "output/timeseries_csv.hpp"
#include "piezoflag/errors.hpp"
#include "util/output_schedule.hpp"
#include "util/progress.hpp"
#include "util/stopwatch.hpp"
#include "model/harmonic_state.hpp"

namespace piezoflag {

namespace {

/// The default initial state: [flag.initial] at rest relative to the held end.
InitialState default_state(const Beam& beam, const Params& p) {
  InitialState s;
  s.X = initial_positions(beam, p.flag.initial);
  double pos, vel, acc;
  beam.held_motion(held_node(beam), 1, 0.0, pos, vel, acc);
  s.V.assign(s.X.size(), Vec2(0.0, vel)); // rigid translation with the heaving clamp
  return s;
}

} // namespace

RunOutput simulate(const Params& p, const InitialState* init, const RunSink* sink, bool progress) {
  Beam beam(p.flag, p.circuit);
  RunOutput out;
  out.n_segments = p.flag.n_segments;

  InitialState s0 = default_state(beam, p);
  if (init) {
    if (!init->X.empty()) s0.X = init->X;
    if (!init->V.empty()) s0.V = init->V;
    s0.volt = init->volt;
    s0.phi = init->phi;
  }
  std::vector<double> y0, yp0;
  beam.consistent_state(0.0, s0.X, s0.V, s0.volt, s0.phi, y0, yp0);
  auto integ = make_integrator(beam, p.solver, p.run.t_end);

  const Stopwatch wall;
  const std::clock_t cpu0 = std::clock();
  BeamKinematics kin;
  auto emit = [&](bool field) {
    const auto& y = integ->state();
    beam.evaluate(integ->time(), y.data(), kin);
    Sample smp = beam.diagnostics(kin, y.data());
    smp.w_in = integ->w_in();
    smp.w_r = integ->w_r();
    smp.w_damp = integ->w_damp();
    if (beam.layout().electrodes) smp.extra = beam.electrode_values(kin, y.data());
    out.samples.push_back(smp);
    if (sink && sink->on_sample) sink->on_sample(smp);
    if (field && sink && sink->on_field) sink->on_field(beam.snapshot(kin, y.data()));
  };

  ProgressReporter prog(progress, p.run.t_end);
  const double t_end = p.run.t_end;
  // The integrator steps to every due time exactly (it interpolates its own steps).
  OutputSchedule samples(p.run.sample_dt, t_end), fields(p.run.field_dt, t_end);
  try {
    integ->initialize(0.0, y0, yp0);
    emit(true);
    while (integ->time() < t_end) {
      const double t_next = std::min(samples.due_time(), fields.due_time());
      integ->advance_to(t_next);
      const bool is_sample = samples.is_at(t_next);
      const bool is_field = fields.is_at(t_next) && (fields.active() || t_next >= t_end);
      if (is_sample || is_field || t_next >= t_end) emit(is_field || t_next >= t_end);
      if (is_sample) samples.pass(t_next);
      if (fields.is_at(t_next)) fields.pass(t_next);
      prog.update(integ->time(), [&] { return fmt::format("{} steps", integ->stats().steps); });
    }
  } catch (const SolverError& e) {
    out.status = "partial";
    out.reason = e.what();
  }
  out.stats = integ->stats();
  out.stats.cpu_seconds = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  out.stats.wall_seconds = wall.seconds();
  return out;
}

nlohmann::json summarize(const Params& p, const RunOutput& out) {
  return postprocess::flag_summary(p, out.samples, out.stats, out.status, out.reason);
}

int run_structure_case(const Params& p, const std::filesystem::path& dir, bool progress) {
  begin_run_directory(p, dir);
  // [[electrode]] adds its per-electrode columns after the standard ones.
  std::vector<std::string> columns = sample_columns();
  for (const std::string& c : Beam(p.flag, p.circuit).electrode_columns())
    columns.push_back(c);
  output::TimeSeriesCsv csv(dir / "timeseries.csv", columns);
  output::FieldsH5 fields = output::FieldsH5::for_beam(dir / "fields.h5", p.flag.n_segments,
                                                              p.run.field_compression);
  RunSink sink;
  sink.on_sample = [&](const Sample& s) {
    std::vector<double> row = sample_values(s);
    row.insert(row.end(), s.extra.begin(), s.extra.end());
    csv.append(row);
  };
  sink.on_field = [&](const FieldSnapshot& f) { fields.append(f); };

  if (progress)
    fmt::print(stderr, "piezoflag run: {} segments, t_end = {:g}, method {}, out {}\n",
               p.flag.n_segments, p.run.t_end, to_string(p.solver.method), dir.string());
  // A harmonic start is the linear theory's steady state (model/harmonic_state.hpp).
  std::optional<InitialState> start;
  if (p.flag.heave.active() && p.flag.heave.start == HeaveStart::Harmonic)
    start = model::harmonic_heave_state(p);
  const RunOutput out = simulate(p, start ? &*start : nullptr, &sink, progress);
  csv.flush();
  nlohmann::json summary = summarize(p, out);
  if (out.status == "complete")
    fields.mark_complete();
  else
    fields.set_attribute("reason", out.reason);
  output::write_json_atomically(dir / "summary.json", summary);
  return out.status == "complete" ? 0 : 3;
}

} // namespace piezoflag
