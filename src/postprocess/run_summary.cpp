#include "postprocess/run_summary.hpp"
#include "util/provenance.hpp"

#include <algorithm>
#include <numbers>
#include <span>

#include <fmt/format.h>

#include "analysis/energy_balance.hpp"
#include "analysis/flag_summary.hpp"
#include "analysis/time_series.hpp"

namespace piezoflag::postprocess {

int CoupledRecord::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return static_cast<int>(k);
  return -1;
}

std::vector<double> CoupledRecord::series(const std::string& name) const {
  const int c = column(name);
  std::vector<double> s;
  if (c < 0) return s;
  for (const auto& r : rows)
    s.push_back(r[c]);
  return s;
}

static nlohmann::json energy_balance_json(std::span<const Sample> samples) {
  const analysis::EnergyDefect d = analysis::energy_defect(samples);
  const auto per_harvested = d.relative_to_harvested();
  return {{"defect_max", d.max_abs},
          {"defect_final", d.final},
          {"energy_scale", d.energy_scale},
          {"harvested", d.harvested},
          {"defect_relative_to_scale", d.relative_to_scale()},
          {"defect_relative_to_harvested",
           per_harvested ? nlohmann::json(*per_harvested) : nlohmann::json(nullptr)},
          {"warn_above_harvested_fraction", analysis::kEnergyDefectWarnFraction}};
}

void add_energy_balance(nlohmann::json& j, std::span<const Sample> samples,
                        const std::string& who) {
  const nlohmann::json e = energy_balance_json(samples);
  j[who.empty() ? "energy_balance" : "energy_balance_" + who] = e;
  const analysis::EnergyDefect d = analysis::energy_defect(samples);
  if (!analysis::energy_defect_is_large(d)) return;
  const std::string w = fmt::format(
      "{}energy balance: the defect {:.3g} is {:.3g} % of the harvested energy {:.3g} (warned "
      "above {:g} %): tighten the structure's tolerance (solver.rtol, coupling.rtol)",
      who.empty() ? "" : who + ": ", d.max_abs, 100 * *d.relative_to_harvested(), d.harvested,
      100 * analysis::kEnergyDefectWarnFraction);
  fmt::print(stderr, "warning: {}\n", w);
  if (!j.contains("warnings")) j["warnings"] = nlohmann::json::array();
  j["warnings"].push_back(w);
}

nlohmann::json flag_summary(const Params& p, const std::vector<Sample>& samples,
                            const SolverStats& stats, const std::string& status,
                            const std::string& reason) {
  std::vector<double> t, tip, wr;
  double cmax = 0.0;
  for (const Sample& s : samples) {
    t.push_back(s.t);
    tip.push_back(s.tip_y);
    wr.push_back(s.w_r);
    cmax = std::max(cmax, s.constraint_err);
  }
  nlohmann::json j;
  j["status"] = status;
  if (!reason.empty()) j["reason"] = reason;
  j["t_reached"] = t.empty() ? 0.0 : t.back();
  j["t_end"] = p.run.t_end;
  if (t.size() >= 4) {
    const analysis::FlagSummaryStats st = analysis::flag_summary_stats(
        t, tip, wr, p.flag.position[1], p.flag.heave.active());
    j["omega"] = st.omega;
    j["periods_analysed"] = st.periods;
    j["analysis_window"] = {st.t_begin, st.t_end};
    j["tip_amplitude_p2p"] = st.tip_p2p;
    j["tip_mean_y"] = st.tip_mean_y;
    j["Cp"] = st.cp;
    j["response_mode"] = st.mode;
    j["omega_method"] = st.omega_method;
    j["settling"] = st.settling;
    if (!st.settling_reason.empty()) j["settling_reason"] = st.settling_reason;
  }
  j["max_constraint_err"] = cmax;
  add_energy_balance(j, samples, "");
  j["provenance"] = provenance();
  const SolverStats& s = stats;
  j["solver"] = {
      {"method", to_string(p.solver.method)},   {"steps", s.steps},
      {"residual_evals", s.residual_evals},     {"jacobian_evals", s.jacobian_evals},
      {"nonlinear_iters", s.nonlinear_iters},   {"nonlinear_conv_fails", s.nonlinear_conv_fails},
      {"error_test_fails", s.error_test_fails}, {"cpu_seconds", s.cpu_seconds},
      {"wall_seconds", s.wall_seconds}};
  if (s.recoveries > 0) j["solver"]["recoveries"] = s.recoveries; // IDA restarted after a failure
  if (s.events > 0) j["solver"]["events"] = s.events; // diode-bridge switchings ([[electrode]])
  j["wall_time"] = s.wall_seconds;
  return j;
}

nlohmann::json flow_summary(const Params& p, const FluidModel& f, const std::string& status,
                            const std::string& reason, bool steady, double wall_seconds) {
  const FlowTimings tm = f.timings();
  const FlowGridInfo g = f.grid();
  const FlowDiagnostics d = f.diagnostics();
  const double per = f.steps() > 0 ? 1e3 / f.steps() : 0.0;
  nlohmann::json j;
  j["status"] = status;
  if (!reason.empty()) j["reason"] = reason;
  j["t_reached"] = f.time();
  j["t_end"] = p.run.t_end;
  j["steady"] = steady;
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
                 {"mean_threads", tm.mean_threads},
                 {"ms_per_step_by_phase",
                  {{"convection", tm.convection * per},
                   {"diffusion_solve", tm.diffusion * per},
                   {"pressure_solve", tm.pressure * per},
                   {"rest", tm.rest * per}}},
                 {"wall_seconds", wall_seconds}};
  j["wall_time"] = wall_seconds;
  j["provenance"] = provenance();
  return j;
}

namespace {
// Flag m's energy columns of a coupled record as samples (only what the balance reads).
std::vector<Sample> flag_rows(const CoupledRecord& out, std::size_t m) {
  const int t = out.column("t"), em = out.column(prefixed_column("flag", m, "e_mech")),
            ee = out.column(prefixed_column("flag", m, "e_elec")),
            wi = out.column(prefixed_column("flag", m, "w_in")),
            wr = out.column(prefixed_column("flag", m, "w_r")),
            wd = out.column(prefixed_column("flag", m, "w_damp"));
  std::vector<Sample> s;
  if (std::min({t, em, ee, wi, wr, wd}) < 0) return s;
  for (const auto& r : out.rows) {
    Sample x;
    x.t = r[t], x.e_mech = r[em], x.e_elec = r[ee], x.w_in = r[wi], x.w_r = r[wr],
    x.w_damp = r[wd];
    s.push_back(x);
  }
  return s;
}
} // namespace

analysis::SettleOptions settle_options(const Params& p) {
  analysis::SettleOptions o;
  o.periods = p.run.settle_periods;
  o.tolerance = p.run.settle_tolerance;
  return o;
}

analysis::SettleVerdict judge_record(const Params& p, const std::vector<Sample>& samples,
                                     double after) {
  std::vector<double> t, tip, wr;
  t.reserve(samples.size()), tip.reserve(samples.size()), wr.reserve(samples.size());
  for (const Sample& s : samples) {
    if (!(s.t > after)) continue;
    t.push_back(s.t);
    tip.push_back(s.tip_y);
    wr.push_back(s.w_r);
  }
  return analysis::judge_settled(t, tip, wr, p.flag.position[1], settle_options(p));
}

namespace {
nlohmann::json window_json(const analysis::WindowStats& w) {
  return {{"window", {w.t_begin, w.t_end}}, {"cycles", w.cycles},
          {"omega", w.omega},               {"omega_stderr", w.omega_se},
          {"tip_amplitude_p2p", w.p2p},     {"p2p_stderr", w.p2p_se},
          {"tip_mean_y", w.mean},           {"mean_stderr", w.mean_se},
          {"Cp", w.cp},                     {"cp_stderr", w.cp_se},
          {"mode", w.mode}};
}
} // namespace

nlohmann::json settle_json(const analysis::SettleVerdict& v, const analysis::SettleOptions& o,
                           bool stopped_early) {
  nlohmann::json j{{"verdict", v.settled ? "settled" : "not settled"},
                   {"state", v.state},
                   {"reason", v.reason},
                   {"periods", o.periods},
                   {"tolerance", o.tolerance},
                   {"z", o.z},
                   {"stopped_early", stopped_early}};
  if (!v.state.empty()) {
    j["window"] = {v.t_begin(), v.t_end()};
    j["earlier"] = window_json(v.earlier);
    j["later"] = window_json(v.later);
  }
  return j;
}

nlohmann::json coupled_summary(const Params& p, const CoupledRecord& out,
                               const FluidModel& fluid) {
  nlohmann::json j;
  j["status"] = out.status;
  if (!out.reason.empty()) j["reason"] = out.reason;
  const std::vector<double> t = out.series("t");
  j["t_reached"] = t.empty() ? 0.0 : t.back();
  j["t_end"] = p.run.t_end;
  if (p.has_flag) {
    nlohmann::json f = flag_summary(p, out.flag_samples, out.flag_stats, out.status, "");
    for (const char* k : {"omega", "periods_analysed", "analysis_window", "tip_amplitude_p2p",
                          "tip_mean_y", "Cp", "response_mode", "omega_method", "settling",
                          "settling_reason", "max_constraint_err",
                          "energy_balance", "warnings"})
      if (f.contains(k)) j[k] = f[k];
    // One verdict on whether the run has settled: the settle test's, on the whole record
    // (or the one the run stopped on).
    if (out.flag_samples.size() >= 4) {
      const analysis::SettleVerdict v =
          out.settle ? *out.settle : judge_record(p, out.flag_samples, out.settle_after);
      const bool early = out.settle && v.settled && !t.empty() && t.back() < p.run.t_end;
      j["settle"] = settle_json(v, settle_options(p), early);
      j["settling"] = v.settled ? "settled" : "not settled";
      j["settling_reason"] = v.reason;
    }
    // Every further flag's balance from its own columns (the first one's is above).
    for (std::size_t m = 1; m < all_flags(p).size(); ++m)
      add_energy_balance(j, flag_rows(out, m), fmt::format("flag{}", m + 1));
    j["structure_solver"] = f["solver"];
    j["structure_substeps_per_fluid_step"] =
        out.cost.fluid_steps > 0 ? double(out.flag_stats.steps) / out.cost.fluid_steps : 0.0;
  }
  nlohmann::json bodies = nlohmann::json::array();
  for (std::size_t k = 0; k < p.bodies.size(); ++k) {
    const std::vector<double> cd = out.series(prefixed_column("body", k, "cd"));
    const std::vector<double> cl = out.series(prefixed_column("body", k, "cl"));
    nlohmann::json b{{"kind", to_string(p.bodies[k].kind)},
                     {"center", p.bodies[k].center},
                     {"diameter", p.bodies[k].diameter}};
    if (t.size() >= 8) {
      // The second half of the run: past the start-up transient.
      std::vector<double> th(t.begin() + t.size() / 2, t.end()),
          clh(cl.begin() + cl.size() / 2, cl.end()), cdh(cd.begin() + cd.size() / 2, cd.end());
      const analysis::PeriodicStats st = analysis::periodic_stats(th, clh);
      const bool periodic = st.periods >= 1;
      const double ta = periodic ? st.t_begin : th.front(), tb = periodic ? st.t_end : th.back();
      b["cd_mean"] = analysis::periodic_stats(th, cdh, 0.0).mean;
      b["cl_amplitude"] = 0.5 * st.p2p;
      b["strouhal"] = st.omega / (2 * std::numbers::pi) * p.bodies[k].diameter /
                      p.fluid.ns.inflow_speed;
      b["periods_analysed"] = st.periods;
      b["analysis_window"] = {ta, tb};
    }
    bodies.push_back(b);
  }
  if (!p.bodies.empty()) j["bodies"] = bodies;
  const FlowGridInfo g = fluid.grid();
  const double steps = std::max<long>(1, out.cost.fluid_steps);
  j["fluid"] = {{"re", p.fluid.ns.re},       {"grid", {g.nx, g.ny}},
                {"spacing", g.h},            {"uniform_box", g.uniform_box},
                {"domain", g.domain},        {"linear_solver", fluid.linear_solver()}};
  j["coupling"] = {{"feedback_a", p.coupling.feedback_a},
                   {"feedback_b", p.coupling.feedback_b},
                   {"kernel", p.coupling.kernel},
                   {"extrapolation", p.coupling.extrapolation},
                   {"max_iterations", p.coupling.max_iterations},
                   {"iteration_tol", p.coupling.iteration_tol},
                   {"passes_per_step", out.cost.passes / steps},
                   {"unconverged_steps", out.cost.unconverged_steps},
                   {"max_iteration_residual", out.cost.max_iteration_residual}};
  j["cost"] = {{"fluid_steps", out.cost.fluid_steps},
               {"fluid_steps_per_time_unit",
                t.empty() || t.back() <= 0 ? 0.0 : out.cost.fluid_steps / t.back()},
               {"ms_per_step_fluid", 1e3 * out.cost.fluid_seconds / steps},
               {"mean_threads_fluid", out.cost.fluid_threads_mean},
               {"ms_per_step_structure", 1e3 * out.cost.structure_seconds / steps},
               {"ms_per_step_forcing", 1e3 * out.cost.forcing_seconds / steps},
               {"wall_seconds", out.wall_seconds}};
  // How the run met the feedback's stability edge, warned about or not: the record.
  j["feedback_edge"] = {{"steps_above", out.cost.steps_above_feedback_edge},
                        {"max_a_dt2", out.cost.max_feedback_dt2},
                        {"max_at", out.cost.max_feedback_dt2_at}};
  j["wall_time"] = out.wall_seconds;
  j["provenance"] = provenance();
  return j;
}

} // namespace piezoflag::postprocess
