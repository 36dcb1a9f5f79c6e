#include "drivers/fsi_driver.hpp"

#include <fmt/format.h>
#include <cmath>

#include "config.hpp"
#include "config/case_binding.hpp"
#include "config/geometry_checks.hpp"
#include "config/run_budget.hpp"
#include "drivers/run_directory.hpp"
#include "output/checkpoint_h5.hpp"
#include "output/fields_h5.hpp"
#include "output/run_reader.hpp"
#include "output/summary_json.hpp"
#include "output/timeseries_csv.hpp"
#include "piezoflag/errors.hpp"
#include "util/output_schedule.hpp"
#include "util/progress.hpp"
#include "util/provenance.hpp"
#include "util/stopwatch.hpp"

namespace piezoflag {

namespace {

/// The feedback's stability edge as the run met it, when the warning before the run could
/// not say it (a flow that starts at rest has no step to judge in advance). A few steps
/// above it do not make a runaway: the first steps of a uniform start are as long as the
/// free stream allows (the Huang flag's first: |a| dt^2 = 11) until the flow past the flag
/// shortens them; so it takes kEdgeSteps of them.
constexpr long kEdgeSteps = 20;

std::string running_edge_warning(const Params& p, const CouplingCost& cost,
                                 const std::vector<std::string>& before) {
  if (cost.steps_above_feedback_edge < kEdgeSteps) return {};
  for (const std::string& w : before)
    if (w.find("coupling.feedback_a") != std::string::npos) return {};
  const double dt = std::sqrt(cost.max_feedback_dt2 / std::abs(p.coupling.feedback_a));
  return fmt::format(
      "stability edge met during the run: |coupling.feedback_a| dt^2 was above {:g} in {} of "
      "{} fluid steps, at most {:.3g} at t = {:.4g} (fluid step {:.3g}); the feedback has run "
      "away on soft flags there: lower |coupling.feedback_a|, fluid.cfl or set fluid.dt",
      kFeedbackEdge, cost.steps_above_feedback_edge, cost.fluid_steps, cost.max_feedback_dt2,
      cost.max_feedback_dt2_at, dt);
}

/// The first flag's Sample from its columns of a row (columns 4.. in sample order).
Sample sample_from_row(const std::vector<double>& r) {
  Sample s;
  double* f[] = {&s.tip_x, &s.tip_y,  &s.mid_y, &s.mid_v, &s.power,          &s.e_mech,
                 &s.e_elec, &s.w_in, &s.w_r,   &s.constraint_err, &s.w_damp};
  s.t = r[0];
  for (std::size_t k = 0; k < std::size(f); ++k)
    *f[k] = r[4 + k];
  return s;
}

/// When the coupled run writes: samples, field snapshots (the grid with every
/// grid_field_every-th and the last) and checkpoints, each on its own interval.
struct CoupledSchedule {
  OutputSchedule samples, fields, checkpoints;
  int grid_every;
  explicit CoupledSchedule(const Params& p)
      : samples(p.run.sample_dt, p.run.t_end), fields(p.run.field_dt, p.run.t_end),
        checkpoints(p.coupling.checkpoint_dt, p.run.t_end),
        grid_every(p.run.grid_field_every) {}
  void save(Checkpoint& c) const {
    c.arrays["schedule"] = {double(samples.index()), double(fields.index()),
                            double(checkpoints.index())};
  }
  void restore(const Checkpoint& c) {
    const std::vector<double>& k = c.at("schedule", 3);
    samples.set_index(long(k[0])), fields.set_index(long(k[1]));
    checkpoints.set_index(long(k[2]));
  }
};

/// The loop around a CoupledSystem: steps, samples, checkpoints, progress.
class CoupledRun {
public:
  CoupledRun(const Params& p, std::unique_ptr<FluidModel> fluid, const FsiSink* sink)
      : p_(p), system_(p, std::move(fluid)), schedule_(p), sink_(sink) {
    out_.columns = coupled_columns(p);
  }

  FsiOutput run(const FsiControl* control, bool progress) {
    const Stopwatch wall;
    const double t_start = control && control->resume ? control->resume->t : 0.0;
    const double t_end = p_.run.t_end;
    ProgressReporter prog(progress, t_end, t_start);
    try {
      if (control && control->resume)
        resume(*control->resume, control->prior_rows);
      else
        emit(true, true);
      while (system_.time() < t_end * (1 - 1e-12)) {
        try {
          system_.step();
        } catch (const CouplingDiverged&) {
          emit(false, false); // the diverged state, for the post-mortem
          throw;
        }
        const double t1 = system_.time();
        const bool last = t1 >= t_end * (1 - 1e-12);
        sample_if_due(t1, last);
        if (checkpoint_if_due(t1, last, control)) break;
        prog.update(t1, [&] { return progress_details(); });
      }
    } catch (const SolverError& e) {
      out_.status = "partial";
      out_.reason = e.what();
    }
    if (system_.flag_count() > 0) out_.flag_stats = system_.flag_stats(0);
    out_.cost = system_.cost();
    out_.wall_seconds = wall.seconds();
    out_.flag_stats.wall_seconds = out_.wall_seconds;
    out_.flow = system_.release_fluid();
    return std::move(out_);
  }

private:
  /// One row; the first flag's sample; the flag's (and maybe the grid's) fields.
  void emit(bool field, bool grid) {
    const std::vector<double> row = system_.row();
    if (system_.flag_count() > 0) {
      out_.flag_samples.push_back(system_.flag_sample(0));
      if (field && sink_ && sink_->on_flag_field) sink_->on_flag_field(system_.flag_snapshot(0));
      if (field && sink_ && sink_->on_more_flag_field)
        for (std::size_t m = 1; m < system_.flag_count(); ++m)
          sink_->on_more_flag_field(m, system_.flag_snapshot(m));
    }
    if (field && grid && sink_ && sink_->on_grid_field)
      sink_->on_grid_field(system_.fluid().snapshot());
    out_.rows.push_back(row);
    if (sink_ && sink_->on_row) sink_->on_row(row);
  }

  void sample_if_due(double t1, bool last) {
    OutputSchedule& fields = schedule_.fields;
    const bool is_field = fields.is_due(t1) || last;
    if (!(schedule_.samples.is_due(t1) || last || is_field)) return;
    const int every = schedule_.grid_every;
    emit(is_field, last || (every > 0 && fields.index() % every == 0));
    schedule_.samples.pass(t1);
    fields.pass(t1);
  }

  /// Takes a checkpoint when one is due; true when the run stops there (--stop-at).
  bool checkpoint_if_due(double t1, bool last, const FsiControl* control) {
    OutputSchedule& ck = schedule_.checkpoints;
    if (!ck.is_due(t1) || last) return false;
    ck.pass(t1);
    Checkpoint c = system_.save();
    schedule_.save(c);
    if (sink_ && sink_->on_checkpoint) sink_->on_checkpoint(c);
    if (control && control->stop_at >= 0 && t1 >= control->stop_at - 1e-12) {
      out_.status = "partial";
      out_.reason = fmt::format("stopped at the checkpoint at t = {:.6g} (--stop-at {:g}): "
                                "continue with piezoflag run --restart DIR",
                                t1, control->stop_at);
      return true;
    }
    return false;
  }

  void resume(const Checkpoint& c, const std::vector<std::vector<double>>& prior_rows) {
    out_.rows = prior_rows;
    if (system_.flag_count() > 0)
      for (const auto& r : out_.rows)
        out_.flag_samples.push_back(sample_from_row(r));
    system_.restore(c);
    schedule_.restore(c);
  }

  std::string progress_details() const {
    std::string what;
    if (system_.flag_count() > 0) what += fmt::format(", tip y {:.4f}", system_.tip(0)[1]);
    if (system_.body_count() > 0) what += fmt::format(", cd {:.3f}", system_.body_cd(0));
    return fmt::format("{} fluid steps, dt {:.3g}, slip {:.2e}{}", system_.cost().fluid_steps,
                       system_.dt(), system_.slip(), what);
  }

  const Params& p_;
  CoupledSystem system_;
  CoupledSchedule schedule_;
  const FsiSink* sink_;
  FsiOutput out_;
};

} // namespace

std::vector<std::string> fsi_columns(const Params& p) { return coupled_columns(p); }

void check_fsi_geometry(const Params& p) {
  validate_coupled_geometry(p, make_fluid_model(p.fluid)->grid());
}

FsiOutput simulate_fsi(const Params& p, const FsiSink* sink, bool progress,
                       const FsiControl* control) {
  std::unique_ptr<FluidModel> fluid = control && control->make_fluid
                                          ? control->make_fluid(p.fluid)
                                          : make_fluid_model(p.fluid);
  validate_coupled_geometry(p, fluid->grid());
  CoupledRun run(p, std::move(fluid), sink);
  return run.run(control, progress);
}

nlohmann::json summarize_fsi(const Params& p, const FsiOutput& out) {
  return output::coupled_summary(p, out, *out.flow);
}

namespace {

/// The flags after the first (their /flags/m groups) and the bodies' outlines, so that
/// fields.xmf shows the whole scene beside the flow.
void add_scene_outlines(const Params& p, output::FieldsH5& fields) {
  for (const FlagParams& f : p.more_flags)
    fields.add_flag(f.n_segments);
  // 128 points: the chord error of the polygon is d/2 (1 - cos(pi/128)) ~ 1.5e-4 d, far
  // below a grid spacing.
  constexpr int kOutline = 128;
  for (const BodyParams& b : p.bodies) {
    std::vector<double> x(kOutline), y(kOutline);
    for (int i = 0; i < kOutline; ++i) {
      const double a = 2 * M_PI * i / kOutline;
      x[i] = b.center[0] + 0.5 * b.diameter * std::cos(a);
      y[i] = b.center[1] + 0.5 * b.diameter * std::sin(a);
    }
    fields.add_body(x, y);
  }
}

/// The run directory's writers around simulate_fsi, fresh or resumed at t_keep.
int write_fsi_run(const Params& p, const std::filesystem::path& dir, bool progress,
                  const FsiControl& control) {
  const bool resume = control.resume != nullptr;
  const double t_keep = resume ? control.resume->t : 0.0;
  const std::vector<std::string> columns = coupled_columns(p);
  output::TimeSeriesCsv csv =
      resume ? output::TimeSeriesCsv::resume(dir / "timeseries.csv", columns, t_keep)
             : output::TimeSeriesCsv(dir / "timeseries.csv", columns);
  output::FieldsH5 fields_file =
      resume ? output::FieldsH5::reopen(dir / "fields.h5", t_keep)
             : (p.has_flag ? output::FieldsH5::for_beam(dir / "fields.h5", p.flag.n_segments,
                                                        p.run.field_compression)
                           : output::FieldsH5::without_beam(dir / "fields.h5",
                                                            p.run.field_compression));
  output::FieldsH5* fields = &fields_file;
  if (!resume) add_scene_outlines(p, fields_file);
  bool grid_added = fields->has_grid();
  FsiSink sink;
  sink.on_row = [&](const std::vector<double>& r) { csv.append(r); };
  sink.on_flag_field = [&](const FieldSnapshot& f) { fields->append(f); };
  sink.on_more_flag_field = [&](std::size_t m, const FieldSnapshot& f) {
    fields->append_flag(m, f);
  };
  sink.on_grid_field = [&](const GridSnapshot& g) {
    if (!grid_added) fields->add_grid(g.xc, g.yc), grid_added = true;
    fields->append_grid(g);
  };
  // The rows and fields before a checkpoint are on disk before it names them.
  // Each checkpoint names its case, so a restart can refuse one of another case.
  const CaseBinding binding{resolved_toml(p), case_hash(p)};
  sink.on_checkpoint = [&](const Checkpoint& c) {
    csv.flush();
    write_checkpoint(dir / "checkpoint.h5", c, binding);
  };
  if (progress) {
    const auto& ns = p.fluid.ns;
    fmt::print(stderr,
               "piezoflag run: {} flag(s), {} body(ies) in a {} x {} flow, Re = {:g}, "
               "t_end = {:g}{}, out {}\n",
               all_flags(p).size(), p.bodies.size(), ns.x.cells, ns.y.cells, ns.re, p.run.t_end,
               resume ? fmt::format(", resumed at t = {:.6g}", t_keep) : "", dir.string());
  }
  // Said before the run (it may take hours to fail) and kept in summary.json.
  const std::vector<std::string> edge = stability_warnings(p);
  for (const std::string& w : edge)
    fmt::print(stderr, "piezoflag run: warning: {}\n", w);
  const FsiOutput out = simulate_fsi(p, &sink, progress, &control);
  csv.flush();
  if (out.cost.unconverged_steps > 0)
    fmt::print(stderr,
               "piezoflag run: warning: the structure-force iteration stopped at "
               "coupling.max_iterations = {} above coupling.iteration_tol = {:g} in {} of {} "
               "steps (worst residual {:.3g}); raise max_iterations or the tolerance\n",
               p.coupling.max_iterations, p.coupling.iteration_tol, out.cost.unconverged_steps,
               out.cost.fluid_steps, out.cost.max_iteration_residual);
  nlohmann::json summary = summarize_fsi(p, out);
  std::vector<std::string> warnings = edge;
  if (const std::string w = running_edge_warning(p, out.cost, edge); !w.empty()) {
    fmt::print(stderr, "piezoflag run: warning: {}\n", w);
    warnings.push_back(w);
  }
  for (const std::string& w : warnings) {
    if (!summary.contains("warnings")) summary["warnings"] = nlohmann::json::array();
    summary["warnings"].push_back(w);
  }
  if (resume) summary["restarted_at"] = t_keep;
  if (!control.branch.is_null()) {
    summary["branched_from"] = control.branch;
    summary["branched_at"] = control.branch.at("t");
  }
  if (out.status == "complete")
    fields->mark_complete();
  else
    fields->set_attribute("reason", out.reason);
  output::write_json_atomically(dir / "summary.json", summary);
  return out.status == "complete" ? 0 : 3;
}

/// Rows of timeseries.csv with t <= t_keep.
std::vector<std::vector<double>> rows_until(const std::filesystem::path& file, double t_keep) {
  const output::TimeSeriesTable table = output::TimeSeriesTable::read(file);
  const std::vector<double>& t = table.column("t");
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    if (t[i] > t_keep + 1e-12 * std::max(1.0, t_keep)) break;
    std::vector<double> r;
    for (const std::string& name : table.names())
      r.push_back(table.column(name)[i]);
    rows.push_back(std::move(r));
  }
  return rows;
}

} // namespace

int run_fsi_case(const Params& p, const std::filesystem::path& dir, bool progress,
                 double stop_at) {
  check_fsi_geometry(p); // bad input writes nothing
  if (stop_at >= 0 && p.coupling.checkpoint_dt <= 0)
    throw InputError("--stop-at needs checkpoints: set coupling.checkpoint_dt > 0");
  begin_run_directory(p, dir);
  std::filesystem::remove(dir / "checkpoint.h5");
  FsiControl control;
  control.stop_at = stop_at;
  return write_fsi_run(p, dir, progress, control);
}

int resume_fsi_case(const Params& p, const std::filesystem::path& dir, const Checkpoint& ckpt,
                    bool progress, double stop_at, const nlohmann::json& branch) {
  check_fsi_geometry(p);
  set_provenance_case(resolved_toml(p)); // begin_run_directory is not called on a resume
  FsiControl control;
  control.resume = &ckpt;
  try {
    control.prior_rows = rows_until(dir / "timeseries.csv", ckpt.t);
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("--restart {}: {}", dir.string(), e.what()));
  }
  control.stop_at = stop_at;
  control.branch = branch;
  return write_fsi_run(p, dir, progress, control);
}

} // namespace piezoflag
