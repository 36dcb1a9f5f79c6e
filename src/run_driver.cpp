#include "run_driver.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <fmt/format.h>
#include <fstream>
#include <optional>

#include "analysis/response_mode.hpp"
#include "analysis/time_series.hpp"
#include "config.hpp"
#include "run_directory.hpp"
#include "coupling/fsi_driver.hpp"
#include "flow_driver.hpp"
#include "initial_shape.hpp"
#include "integrator.hpp"
#include "model/harmonic_state.hpp"
#include "output/fields_h5.hpp"
#include "output/summary_json.hpp"
#include "output/timeseries_csv.hpp"
#include "piezoflag/errors.hpp"
#include "piezoflag/fluid_model.hpp"

namespace piezoflag {

namespace {

using Clock = std::chrono::steady_clock;

/// The default initial state: [flag.initial] at rest relative to the held end.
InitialState default_state(const Beam& beam, const Params& p) {
  InitialState s;
  s.X = initial_positions(beam, p.flag.initial);
  double pos, vel, acc;
  beam.held_motion(held_node(beam), 1, 0.0, pos, vel, acc);
  s.V.assign(s.X.size(), Vec2(0.0, vel)); // rigid translation with the heaving clamp
  return s;
}

/// Prints "t = ... / t_end" on stderr at most every 2 s.
class Progress {
public:
  Progress(bool on, double t_end) : on_(on), t_end_(t_end), start_(Clock::now()), last_(start_) {}
  void update(double t, long steps) {
    if (!on_) return;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double frac = t / t_end_;
    fmt::print(stderr,
               "  t = {:.4g} / {:.4g} ({:.0f}%), {} steps, {:.1f} s elapsed, ~{:.0f} s left\n", t,
               t_end_, 100 * frac, steps, el, frac > 0 ? el * (1 - frac) / frac : 0.0);
  }

private:
  bool on_;
  double t_end_;
  Clock::time_point start_, last_;
};

/// The k-th multiple of dt, clamped to t_end (avoids drift from repeated additions).
double grid_time(long k, double dt, double t_end) { return std::min(t_end, k * dt); }

} // namespace

RunOutput simulate(const Params& p, const InitialState* init, const RunSink* sink, bool progress) {
  auto fluid = make_fluid_model(p.fluid);
  if (fluid->exerts_load())
    throw InputError(fmt::format("fluid.model = \"{}\" needs the coupling driver, which this "
                                 "build does not have yet",
                                 p.fluid.model));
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

  const auto wall0 = Clock::now();
  const std::clock_t cpu0 = std::clock();
  BeamKinematics kin;
  auto emit = [&](bool field) {
    const auto& y = integ->state();
    beam.evaluate(integ->time(), y.data(), kin);
    Sample smp = beam.diagnostics(kin, y.data());
    smp.w_in = integ->w_in();
    smp.w_r = integ->w_r();
    smp.w_damp = integ->w_damp();
    out.samples.push_back(smp);
    if (sink && sink->on_sample) sink->on_sample(smp);
    if (field && sink && sink->on_field) sink->on_field(beam.snapshot(kin, y.data()));
  };

  Progress prog(progress, p.run.t_end);
  const double t_end = p.run.t_end;
  const bool fields_on = p.run.field_dt > 0;
  long ks = 1, kf = 1;
  try {
    integ->initialize(0.0, y0, yp0);
    emit(true);
    while (integ->time() < t_end) {
      const double ts = grid_time(ks, p.run.sample_dt, t_end);
      const double tf = fields_on ? grid_time(kf, p.run.field_dt, t_end) : t_end;
      const double t_next = std::min(ts, tf);
      integ->advance_to(t_next);
      const bool is_sample = std::abs(t_next - ts) <= 1e-12 * t_end;
      const bool is_field =
          std::abs(t_next - tf) <= 1e-12 * t_end && (fields_on || t_next >= t_end);
      if (is_sample || is_field || t_next >= t_end) emit(is_field || t_next >= t_end);
      if (is_sample) ++ks;
      if (fields_on && std::abs(t_next - tf) <= 1e-12 * t_end) ++kf;
      prog.update(integ->time(), integ->stats().steps);
    }
  } catch (const SolverError& e) {
    out.status = "partial";
    out.reason = e.what();
  }
  out.stats = integ->stats();
  out.stats.cpu_seconds = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  out.stats.wall_seconds = std::chrono::duration<double>(Clock::now() - wall0).count();
  return out;
}

nlohmann::json summarize(const Params& p, const RunOutput& out) {
  std::vector<double> t, tip, wr;
  double cmax = 0.0;
  for (const Sample& s : out.samples) {
    t.push_back(s.t);
    tip.push_back(s.tip_y);
    wr.push_back(s.w_r);
    cmax = std::max(cmax, s.constraint_err);
  }
  nlohmann::json j;
  j["status"] = out.status;
  if (!out.reason.empty()) j["reason"] = out.reason;
  j["t_reached"] = t.empty() ? 0.0 : t.back();
  j["t_end"] = p.run.t_end;
  if (t.size() >= 4) {
    const analysis::PeriodicStats st = analysis::periodic_stats(t, tip);
    const bool periodic = st.periods >= 1;
    const double ta = periodic ? st.t_begin : t[t.size() / 2];
    const double tb = periodic ? st.t_end : t.back();
    j["omega"] = st.omega;
    j["periods_analysed"] = st.periods;
    j["analysis_window"] = {ta, tb};
    j["tip_amplitude_p2p"] = st.p2p;
    j["tip_mean_y"] = st.mean;
    j["Cp"] = tb > ta ? analysis::window_average_rate(t, wr, ta, tb) : 0.0;
    // The mode map is for flow-induced motion; a heaving clamp's response is just forced.
    // This is the quick rule over the last half; `analyze` (run at the end of `run`)
    // replaces it with the one over the detected steady window.
    analysis::ModeInputs mi;
    mi.periods = st.periods;
    mi.p2p = st.p2p;
    mi.mean = st.mean - p.flag.position[1];
    mi.period_spread = st.period_spread;
    j["response_mode"] = p.flag.heave.active() ? std::string("forced") : analysis::classify_mode(mi);
  }
  j["max_constraint_err"] = cmax;
  const SolverStats& s = out.stats;
  j["solver"] = {
      {"method", to_string(p.solver.method)},   {"steps", s.steps},
      {"residual_evals", s.residual_evals},     {"jacobian_evals", s.jacobian_evals},
      {"nonlinear_iters", s.nonlinear_iters},   {"nonlinear_conv_fails", s.nonlinear_conv_fails},
      {"error_test_fails", s.error_test_fails}, {"cpu_seconds", s.cpu_seconds},
      {"wall_seconds", s.wall_seconds}};
  j["wall_time"] = s.wall_seconds;
  return j;
}

int run_case(const Params& p, const std::filesystem::path& dir, bool progress) {
  namespace fs = std::filesystem;
  if (is_fsi_case(p)) return run_fsi_case(p, dir, progress);
  if (!p.has_flag) return run_flow_case(p, dir, progress);
  make_fluid_model(p.fluid); // reject a bad model before anything is written
  begin_run_directory(p, dir);
  output::TimeSeriesCsv csv(dir / "timeseries.csv", sample_columns());
  const int N = p.flag.n_segments;
  std::vector<double> s_nodes(N + 1), s_mid(N);
  for (int k = 0; k <= N; ++k)
    s_nodes[k] = double(k) / N;
  for (int k = 0; k < N; ++k)
    s_mid[k] = (k + 0.5) / N;
  output::FieldsH5 fields(dir / "fields.h5", s_nodes, s_mid);
  RunSink sink;
  sink.on_sample = [&](const Sample& s) { csv.append(sample_values(s)); };
  sink.on_field = [&](const FieldSnapshot& f) { fields.append(f); };

  if (progress)
    fmt::print(stderr, "piezoflag run: {} segments, t_end = {:g}, method {}, out {}\n", N,
               p.run.t_end, to_string(p.solver.method), dir.string());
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
