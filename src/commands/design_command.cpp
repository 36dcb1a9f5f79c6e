// `piezoflag design`: the inductor guideline as text or JSON, and --verify by simulation.
#include "commands/design_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <fstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "commands/analyze_command.hpp"
#include "output/summary_json.hpp"
#include "config.hpp"
#include "piezoflag/errors.hpp"
#include "drivers/run_case.hpp"
#include "drivers/structure_driver.hpp"
#include <CLI/CLI.hpp>
#include "commands/cli_numbers.hpp"
#include "commands/command.hpp"

namespace piezoflag {

namespace {

using analysis::CircuitSI;
using analysis::InductorDesign;

/// Largest --points: each is a full run, and 64 already resolves a Cp peak finely.
constexpr int kMaxVerifyPoints = 64;
/// Inductor runs stay below this multiple of omega_s: far above it the circuit only
/// shorts the patches (the paper's fig. 10: Cp -> 0) and makes the run stiff.
constexpr double kMaxVerifyRatio = 10.0;
/// --beta and the case's circuit.beta count as equal to this relative difference (a value
/// typed with fewer digits than the case's is still a disagreement worth reporting).
constexpr double kBetaAgreement = 1e-9;

void require_positive(const std::optional<double>& v, const char* option, const char* unit) {
  if (v && !(std::isfinite(*v) && *v > 0.0))
    throw InputError(
        fmt::format("--{} = {} is out of range: allowed --{} > 0{}", option, *v, option, unit));
}

bool has_si(const DesignOptions& o) { return o.resistance || o.capacitance || o.length || o.speed; }

/// The checks that do not depend on a case file.
void check_options(const DesignOptions& o) {
  require_positive(o.beta, "beta", "");
  require_positive(o.omega_s, "omega-s", " (units U/L)");
  require_positive(o.omega_s_si, "omega-s-si", " (rad/s)");
  require_positive(o.resistance, "resistance", " (ohm)");
  require_positive(o.capacitance, "capacitance", " (F)");
  require_positive(o.length, "length", " (m)");
  require_positive(o.speed, "speed", " (m/s)");
  if (o.beta && has_si(o))
    throw InputError(fmt::format(
        "--beta = {} with --resistance/--capacitance/--length/--speed: these are two forms "
        "of the same load; give --beta B, or all four SI values",
        *o.beta));
  if (has_si(o)) {
    std::string missing;
    for (const auto& [v, name] : {std::pair{o.resistance, "--resistance"},
                                  {o.capacitance, "--capacitance"},
                                  {o.length, "--length"},
                                  {o.speed, "--speed"}})
      if (!v) missing += fmt::format("{}{}", missing.empty() ? "" : ", ", name);
    if (!missing.empty())
      throw InputError(fmt::format("the dimensional form needs all of --resistance "
                                   "--capacitance --length --speed; missing {}",
                                   missing));
  }
  if (o.omega_s && o.omega_s_si)
    throw InputError(fmt::format("--omega-s = {} and --omega-s-si = {}: give one of them",
                                 *o.omega_s, *o.omega_s_si));
  if (o.omega_s_si && !has_si(o))
    throw InputError(fmt::format("--omega-s-si = {} (rad/s) needs the dimensional form "
                                 "(--length and --speed make it non-dimensional)",
                                 *o.omega_s_si));
  if (o.points && (*o.points < 1 || *o.points > kMaxVerifyPoints))
    throw InputError(fmt::format("--points = {} is out of range: allowed 1 <= --points <= {}",
                                 *o.points, kMaxVerifyPoints));
  if (o.verify_case.empty()) {
    const char* stray = o.out                  ? "--out"
                        : o.points             ? "--points"
                        : !o.overrides.empty() ? "--set"
                                               : nullptr;
    if (stray) throw InputError(fmt::format("{} applies only with --verify CASE.toml", stray));
    if (!o.beta && !has_si(o))
      throw InputError("design needs the load: --beta B (> 0), or --resistance R "
                       "--capacitance C --length L --speed U (SI, all > 0)");
    if (!o.omega_s && !o.omega_s_si)
      throw InputError("design needs --omega-s W (> 0, the pure mechanical flag's frequency "
                       "in units U/L; --omega-s-si in rad/s), or --verify CASE.toml to "
                       "measure it");
  }
}

std::optional<CircuitSI> si_of(const DesignOptions& o) {
  if (!has_si(o)) return std::nullopt;
  return CircuitSI{*o.resistance, *o.capacitance, *o.length, *o.speed};
}

/// The load the options give (--beta or the SI values), if any.
std::optional<double> given_beta(const DesignOptions& o) {
  if (o.beta) return o.beta;
  if (const auto si = si_of(o)) return analysis::beta_from_si(*si);
  return std::nullopt;
}

/// omega_s from --omega-s or --omega-s-si, with its source, if given.
std::optional<std::pair<double, std::string>> given_omega_s(const DesignOptions& o) {
  if (o.omega_s) return std::pair{*o.omega_s, std::string("given")};
  if (o.omega_s_si)
    return std::pair{*o.omega_s_si * si_of(o)->time_scale(), std::string("given (rad/s)")};
  return std::nullopt;
}

DesignAnswer make_answer(const DesignOptions& o, double beta, double omega_s, std::string source) {
  return {analysis::design_inductor(beta, omega_s), std::move(source), si_of(o)};
}

/// JSON has no infinity: the RC circuit's zeta is null.
nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

nlohmann::json read_summary(const std::filesystem::path& dir) {
  const auto s = output::read_json_object(dir / "summary.json");
  if (!s) throw std::runtime_error(fmt::format("cannot read {}", (dir / "summary.json").string()));
  return *s;
}

/// One run of the case with extra overrides, into dir; returns its summary.json.
nlohmann::json run_with(const DesignOptions& o, std::vector<std::string> extra,
                        const std::filesystem::path& dir) {
  std::vector<std::string> ov = o.overrides;
  ov.insert(ov.end(), extra.begin(), extra.end());
  const Params p = load_case(o.verify_case, ov);
  run_case(p, dir, !o.quiet); // a partial run (exit 3) is reported by its status
  // As `piezoflag run` does: the analysis (steady window, spectral omega) into summary.json.
  try {
    analyze_run(dir);
  } catch (const std::exception& e) {
    if (!o.quiet) fmt::print(stderr, "warning: analysis of {} failed: {}\n", dir.string(), e.what());
  }
  return read_summary(dir);
}

/// omega_s measured as the dominant frequency of the case without coupling (alpha = 0),
/// the "pure mechanical flag" of the paper's (4.6).
double measure_omega_s(const DesignOptions& o, const std::filesystem::path& dir) {
  const nlohmann::json s = run_with(o, {"circuit.alpha=0"}, dir);
  const double omega = s.value("omega", 0.0);
  const std::string status = s.value("status", std::string("?"));
  if (!(omega > 0.0) || status != "complete")
    throw std::runtime_error(fmt::format(
        "measuring omega_s: the case with circuit.alpha = 0 ({}) gave omega = {} (status "
        "{}): no oscillation to measure; give --omega-s",
        dir.string(), omega, status));
  return omega;
}

std::string run_dir_name(double omega0) { return fmt::format("omega0_{:.5g}", omega0); }

} // namespace

// ---------------------------------------------------------------- the guideline

DesignAnswer answer_design(const DesignOptions& o) {
  check_options(o);
  if (!o.verify_case.empty())
    throw InputError("answer_design: with --verify the answer comes from verify_design");
  const auto w = given_omega_s(o);
  return make_answer(o, *given_beta(o), w->first, w->second);
}

nlohmann::json design_json(const DesignAnswer& a) {
  const InductorDesign& d = a.design;
  nlohmann::json j;
  j["beta"] = d.beta;
  j["omega_s"] = d.omega_s;
  j["omega_s_source"] = a.omega_s_source;
  j["critical_beta"] = analysis::kCriticalLoad / d.omega_s;
  j["inductor_helps"] = d.inductor_helps;
  j["omega0_min"] = d.band.omega0_min;
  j["omega0_max"] = d.band.omega0_max;
  j["omega0_opt"] = d.omega0_opt;
  j["zeta_opt"] = d.zeta_opt;
  j["ratio_opt"] = d.ratio_opt;
  j["opt_in_band"] = d.opt_in_band;
  j["recommendation"] = d.inductor_helps ? "RLC" : "RC";
  j["omega0_recommended"] = d.omega0_recommended();
  if (a.si) {
    const CircuitSI& c = *a.si;
    j["resistance_ohm"] = c.resistance;
    j["capacitance_F"] = c.capacitance;
    j["length_m"] = c.length;
    j["speed_m_s"] = c.speed;
    j["time_scale_s"] = c.time_scale();
    // a larger omega0 is a smaller inductance: the band's ends swap
    const std::pair<const char*, double> inductances[] = {
        {"inductance_H", d.omega0_opt},
        {"inductance_min_H", d.band.omega0_max},
        {"inductance_max_H", d.band.omega0_min}};
    for (const auto& [key, omega0] : inductances) {
      const double henry = omega0 > 0 && std::isfinite(omega0)
                               ? analysis::inductance_for(omega0, c)
                               : std::numeric_limits<double>::quiet_NaN();
      // No null in the answer: an inductance that is not a number is left out, and said.
      if (std::isfinite(henry))
        j[key] = henry;
      else
        j["notes"].push_back(fmt::format("{} left out: omega0 = {} gives no finite inductance",
                                         key, omega0));
    }
  }
  return j;
}

std::string design_text(const DesignAnswer& a) {
  const InductorDesign& d = a.design;
  const double bw = d.beta * d.omega_s;
  std::string s = fmt::format("piezoflag design: beta = {:.6g}, omega_s = {:.6g} ({})\n", d.beta,
                              d.omega_s, a.omega_s_source);
  if (a.si)
    s += fmt::format("  beta = R C U / L = {:g} ohm * {:g} F * {:g} m/s / {:g} m; time unit "
                     "L/U = {:.6g} s\n",
                     a.si->resistance, a.si->capacitance, a.si->speed, a.si->length,
                     a.si->time_scale());
  s += fmt::format("  (4.7) beta omega_s = {:.4g} {} (sqrt 2 - 1)/2 = 0.2071: {}\n", bw,
                   d.inductor_helps ? ">" : "<=",
                   d.inductor_helps ? "an inductor helps" : "an inductor does not help");
  s += fmt::format("  (4.6) band 1/(2 beta) = {:.4g} < omega0 < (1 + sqrt 2) omega_s = {:.4g}{}\n",
                   d.band.omega0_min, d.band.omega0_max, d.band.empty() ? "  (empty)" : "");
  s += fmt::format("  (4.5) optimum with omega = omega_s (an estimate: in flutter omega < "
                   "omega_s):\n        omega0 = omega_s sqrt(1 + 1/(beta omega_s)) = {:.4g}, "
                   "omega0/omega_s = {:.4g},\n        zeta = 1/(2 beta omega0) = {:.4g} ({}, {} "
                   "the band)\n",
                   d.omega0_opt, d.ratio_opt, d.zeta_opt,
                   d.zeta_opt < 1 ? "underdamped" : "overdamped",
                   d.opt_in_band ? "inside" : "outside");
  if (d.inductor_helps) {
    s += fmt::format("  recommendation: RLC, omega0 = {:.4g}", d.omega0_opt);
    if (a.si)
      s += fmt::format(
          "\n        L_ind = (L/(U omega0))^2 / C = {:.4g} H (band {:.4g} H .. {:.4g} H)",
          analysis::inductance_for(d.omega0_opt, *a.si),
          analysis::inductance_for(d.band.omega0_max, *a.si),
          analysis::inductance_for(d.band.omega0_min, *a.si));
    s += "\n";
  } else {
    s += fmt::format("  recommendation: RC (omega0 = 0, no inductor): the load is too small; "
                     "an inductor needs beta > {:.4g}\n",
                     analysis::kCriticalLoad / d.omega_s);
  }
  return s;
}

// ---------------------------------------------------------------- --verify

double VerifyResult::cp_ratio() const {
  const double best_cp = runs.at(best).cp;
  return best_cp > 0.0 ? runs.at(recommended).cp / best_cp : 0.0;
}

std::vector<double> verify_omega0_values(const InductorDesign& d, int points) {
  if (points < 1) throw std::invalid_argument("verify_omega0_values: points must be >= 1");
  // omega0_opt >= omega_s, so 0.5 omega0_opt never falls below the paper's "close to RC"
  // omega0/omega = 0.1; only the upper end needs a bound (it binds only when beta omega_s
  // < 1/24, where the inductor does not help anyway).
  const double hi = std::min(2.0 * d.omega0_opt, kMaxVerifyRatio * d.omega_s);
  const double lo = std::min(0.5 * d.omega0_opt, 0.25 * hi);
  std::vector<double> w;
  if (points == 1) {
    w.push_back(std::min(d.omega0_opt, hi));
  } else {
    for (int i = 0; i < points; ++i)
      w.push_back(lo * std::pow(hi / lo, double(i) / (points - 1)));
    // an odd count has omega0_opt in the middle (up to rounding: snap it exactly)
    if (points % 2 == 1 && hi == 2.0 * d.omega0_opt) w[points / 2] = d.omega0_opt;
  }
  const bool have_opt = std::find(w.begin(), w.end(), d.omega0_opt) != w.end();
  if (d.inductor_helps && !have_opt) w.push_back(d.omega0_opt);
  std::sort(w.begin(), w.end());
  return w;
}

VerifyResult verify_design(const DesignOptions& o) {
  check_options(o);
  if (o.verify_case.empty()) throw InputError("verify_design: no --verify case given");
  const Params p = load_case(o.verify_case, o.overrides);
  if (!p.has_flag || !p.circuit.active())
    throw InputError(fmt::format("--verify {}: circuit.alpha = {} is out of range: allowed "
                                 "circuit.alpha > 0 (a flag with a circuit to design)",
                                 o.verify_case, p.circuit.alpha));
  double beta = p.circuit.beta;
  if (const auto b = given_beta(o)) {
    if (std::abs(*b - beta) > kBetaAgreement * beta)
      throw InputError(fmt::format("--beta = {} (given{}) disagrees with the case's "
                                   "circuit.beta = {}: give the same value, leave it out, or "
                                   "--set circuit.beta={}",
                                   *b, o.beta ? "" : " as R C U / L", beta, *b));
  }

  VerifyResult r;
  r.out = o.out.value_or(kDefaultVerifyOut);
  std::filesystem::create_directories(r.out);
  double omega_s = 0.0;
  std::string source;
  if (const auto w = given_omega_s(o)) {
    std::tie(omega_s, source) = *w;
  } else {
    r.omega_s_dir = r.out / "omega_s_alpha0";
    omega_s = measure_omega_s(o, r.omega_s_dir);
    source = "measured";
  }
  r.answer = make_answer(o, beta, omega_s, source);
  const InductorDesign& d = r.answer.design;

  std::vector<double> omega0s{0.0};
  for (double w : verify_omega0_values(d, o.points.value_or(kDefaultVerifyPoints)))
    omega0s.push_back(w);
  const double recommended = d.omega0_recommended();
  for (double w0 : omega0s) {
    VerifyRun run;
    run.omega0 = w0;
    run.dir = r.out / run_dir_name(w0);
    const nlohmann::json s = run_with(o, {fmt::format("circuit.omega0={}", w0)}, run.dir);
    run.status = s.value("status", std::string("?"));
    run.cp = s.value("Cp", 0.0);
    run.omega = s.value("omega", 0.0);
    run.recommended = w0 == recommended;
    r.runs.push_back(run);
  }
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    if (r.runs[i].recommended) r.recommended = i;
    const bool usable = r.runs[i].status == "complete";
    if (usable && (r.runs[r.best].status != "complete" || r.runs[i].cp > r.runs[r.best].cp))
      r.best = i;
  }
  std::ofstream(r.out / "design.json") << verify_json(r).dump(2) << "\n";
  return r;
}

nlohmann::json verify_json(const VerifyResult& r) {
  nlohmann::json j = design_json(r.answer);
  nlohmann::json v;
  v["out"] = r.out.string();
  v["omega_s_source"] = r.answer.omega_s_source;
  if (!r.omega_s_dir.empty()) v["omega_s_run"] = r.omega_s_dir.string();
  v["runs"] = nlohmann::json::array();
  for (const VerifyRun& run : r.runs)
    v["runs"].push_back(
        {{"omega0", run.omega0},
         {"zeta", finite_or_null(analysis::damping_ratio(r.answer.design.beta, run.omega0))},
         {"Cp", run.cp},
         {"omega", run.omega},
         {"status", run.status},
         {"dir", run.dir.string()},
         {"recommended", run.recommended}});
  const VerifyRun& best = r.runs.at(r.best);
  v["best"] = {{"omega0", best.omega0}, {"Cp", best.cp}};
  v["cp_recommended"] = r.runs.at(r.recommended).cp;
  v["cp_recommended_over_best"] = r.cp_ratio();
  j["verify"] = v;
  return j;
}

std::string verify_text(const VerifyResult& r) {
  const InductorDesign& d = r.answer.design;
  std::string s =
      fmt::format("\nverify: runs under {}; omega_s = {:.6g} {}\n", r.out.string(), d.omega_s,
                  r.omega_s_dir.empty() ? std::string("(given)")
                                        : "(measured: omega of " + r.omega_s_dir.string() + ")");
  s += fmt::format("  {:>10} {:>14} {:>9} {:>12} {:>9}  {}\n", "omega0", "omega0/omega_s", "zeta",
                   "Cp", "omega", "status");
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    const VerifyRun& run = r.runs[i];
    const double z = analysis::damping_ratio(d.beta, run.omega0);
    std::string note = run.status;
    if (run.recommended) note += "  <- recommended";
    if (i == r.best) note += "  <- best";
    s += fmt::format("  {:>10} {:>14.4g} {:>9} {:>12.5g} {:>9.4g}  {}\n",
                     run.omega0 == 0 ? std::string("0 (RC)") : fmt::format("{:.4g}", run.omega0),
                     run.omega0 / d.omega_s,
                     std::isfinite(z) ? fmt::format("{:.4g}", z) : std::string("inf"), run.cp,
                     run.omega, note);
  }
  const VerifyRun& best = r.runs.at(r.best);
  s += fmt::format("  Cp(recommended) / max Cp = {:.4g}; the best run has omega0 = {:.4g}{}\n",
                   r.cp_ratio(), best.omega0, best.omega0 == 0 ? " (RC)" : "");
  s += fmt::format("  (written: {})\n", (r.out / "design.json").string());
  return s;
}

// ---------------------------------------------------------------- rectifier interface

namespace {

struct LoadRun {
  double r = 0, load_beta = 0, vdc = 0, power = 0, theory_fraction = 0;
  std::string status;
  long events = 0;
};

/// The index of the case's one electrode with the design's interface as its load
/// (InputError otherwise).
std::size_t bridge_electrode(const Params& p, const std::string& interface,
                             const std::string& file) {
  std::vector<std::size_t> found;
  for (std::size_t e = 0; e < p.circuit.electrodes.size(); ++e)
    if (p.circuit.electrodes[e].has_bridge() &&
        to_string(p.circuit.electrodes[e].load) == interface)
      found.push_back(e);
  if (found.size() != 1)
    throw InputError(fmt::format("--verify {}: design --interface {} needs exactly one "
                                 "[[electrode]] with load = \"{}\" (found {})",
                                 file, interface, interface, found.size()));
  return found.front();
}

/// Mean of per-electrode column `col` (offset in Sample::extra) over the last quarter.
double late_mean(const RunOutput& out, std::size_t col) {
  if (out.samples.empty()) return 0.0;
  const double t0 = 0.75 * out.samples.back().t;
  double sum = 0.0;
  int n = 0;
  for (const Sample& s : out.samples)
    if (s.t >= t0 && col < s.extra.size()) {
      sum += s.extra[col];
      ++n;
    }
  return n > 0 ? sum / n : 0.0;
}

} // namespace

int bridge_design_command(const DesignOptions& o) {
  const std::string& iface = o.interface;
  for (const auto& [v, name] : {std::pair{o.beta, "--beta"}, {o.resistance, "--resistance"},
                                {o.length, "--length"}, {o.speed, "--speed"}})
    if (v)
      throw InputError(fmt::format("{} does not apply to --interface {} (its load is "
                                   "found, not given); allowed --omega-s, --omega-s-si with "
                                   "--capacitance, --storage, --inversion (sshi, series_sshi), --verify",
                                   name, iface));
  require_positive(o.omega_s, "omega-s", " (units U/L)");
  require_positive(o.omega_s_si, "omega-s-si", " (rad/s)");
  require_positive(o.capacitance, "capacitance", " (F)");
  require_positive(o.storage, "storage", " (C_s / C_e)");
  const bool sshi = iface == "sshi" || iface == "series_sshi";
  if (o.inversion && !sshi)
    throw InputError(fmt::format("--inversion applies to --interface sshi and series_sshi only "
                                 "(here {})",
                                 iface));
  if (o.inversion && !(*o.inversion >= 0 && *o.inversion < 1))
    throw InputError(fmt::format("--inversion = {:g} is out of range: allowed 0 <= --inversion "
                                 "< 1",
                                 *o.inversion));
  if (o.omega_s_si.has_value() != o.capacitance.has_value())
    throw InputError("--omega-s-si and --capacitance go together: the optimum resistance in "
                     "ohm needs the electrode's capacitance C_e");
  if (o.omega_s_si && iface == "sece")
    throw InputError("--omega-s-si does not apply to --interface sece: its power does not "
                     "depend on the load (no optimum resistance)");
  if (o.points && (*o.points < 1 || *o.points > kMaxVerifyPoints))
    throw InputError(fmt::format("--points = {} is out of range: allowed 1 <= --points <= {}",
                                 *o.points, kMaxVerifyPoints));
  Params p;
  std::size_t ek = 0;
  std::optional<double> omega = o.omega_s;
  if (!o.verify_case.empty()) {
    p = load_case(o.verify_case, o.overrides);
    ek = bridge_electrode(p, iface, o.verify_case);
    if (!omega && p.flag.heave.active()) omega = p.flag.heave.omega;
  }
  const double inversion =
      o.inversion ? *o.inversion
                  : (o.verify_case.empty() ? ElectrodeParams{}.inversion
                                           : p.circuit.electrodes[ek].inversion);
  if (!omega && o.omega_s_si && o.verify_case.empty()) { // the dimensional answer alone
    const double R = analysis::bridge_resistance_si(iface, *o.omega_s_si, *o.capacitance, inversion);
    nlohmann::json js{{"interface", iface}, {"resistance_ohm", R},
                      {"omega_si", *o.omega_s_si}, {"capacitance_F", *o.capacitance}};
    if (sshi) js["inversion"] = inversion;
    fmt::print("{}", o.json ? js.dump(2) + "\n"
                            : fmt::format("{} interface: optimum DC load R_L = {:.6g} ohm (omega "
                                          "= {:g} rad/s, C_e = {:g} F)\n",
                                          iface, R, *o.omega_s_si, *o.capacitance));
    return 0;
  }
  if (!omega)
    throw InputError(fmt::format("design --interface {} needs the flag's frequency: --omega-s W "
                                 "(units U/L), or --verify CASE with a heaving clamp "
                                 "(flag.heave.omega)",
                                 iface));
  const double storage =
      o.storage ? *o.storage
                : (o.verify_case.empty() ? 100.0 : p.circuit.electrodes[ek].storage);
  const analysis::BridgeDesign d = analysis::bridge_design(iface, *omega, storage, inversion);
  // SECE has no optimum: its loads are swept about the standard bridge's.
  const double reference =
      iface == "sece" ? analysis::bridge_design("rectifier", *omega, storage).load_beta_opt
                      : d.load_beta_opt;
  nlohmann::json j{{"interface", iface},  {"omega", d.omega}, {"storage", d.storage},
                   {"gain_over_rectifier", d.gain}};
  std::string text;
  if (iface == "rectifier") {
    j["load_beta_opt"] = d.load_beta_opt;
    j["ripple"] = d.ripple;
    text = fmt::format(
        "rectifier interface: ideal full-wave bridge, storage C_s = {:g} C_e, DC load R_L\n"
        "  V_dc = 2 R_L I0 / (pi + 2 omega C_e R_L), P = V_dc^2 / R_L\n"
        "  optimum  R_L C_e U/L = pi / (2 omega) = {:.6g}   (omega = {:g})\n"
        "  ripple   2 C_e / C_s = {:.3g} of V_dc peak to peak at the optimum\n",
        d.storage, d.load_beta_opt, d.omega, d.ripple);
  } else if (iface == "sshi") {
    j["load_beta_opt"] = d.load_beta_opt;
    j["ripple"] = d.ripple;
    j["inversion"] = d.inversion;
    text = fmt::format(
        "sshi interface (parallel SSHI): the bridge, storage C_s = {:g} C_e, DC load R_L, the\n"
        "  electrode's voltage inverted to -gamma V where each conduction ends (gamma = {:g})\n"
        "  V_dc = 2 R_L I0 / (pi + omega C_e R_L (1 - gamma)), P = V_dc^2 / R_L\n"
        "  optimum  R_L C_e U/L = pi / (omega (1 - gamma)) = {:.6g}   (omega = {:g})\n"
        "  gain     2 / (1 - gamma) = {:.4g} times the standard bridge's best power\n"
        "  ripple   (1 - gamma) C_e / C_s = {:.3g} of V_dc peak to peak at the optimum\n",
        d.storage, d.inversion, d.load_beta_opt, d.omega, d.gain, d.ripple);
  } else if (iface == "series_sshi") {
    j["load_beta_opt"] = d.load_beta_opt;
    j["ripple"] = d.ripple;
    j["inversion"] = d.inversion;
    text = fmt::format(
        "series_sshi interface (series SSHI): the bridge behind a switch and inductor closed at\n"
        "  each extremum of the voltage, storage C_s = {:g} C_e, DC load R_L (gamma = {:g})\n"
        "  V_dc = k V0 / (1 + k), k = 2 omega R_L C_e (1 + gamma) / (pi (1 - gamma)), V0 = I0 / (omega C_e)\n"
        "  optimum  R_L C_e U/L = pi (1 - gamma) / (2 omega (1 + gamma)) = {:.6g}   (omega = {:g})\n"
        "  gain     (1 + gamma) / (1 - gamma) = {:.4g} times the standard bridge's best power\n"
        "  ripple   2 (1 + gamma) C_e / ((1 - gamma) C_s) = {:.3g} of V_dc peak to peak at the optimum\n",
        d.storage, d.inversion, d.load_beta_opt, d.omega, d.gain, d.ripple);
  } else {
    text = fmt::format(
        "sece interface: the electrode emptied into C_s = {:g} C_e at each extremum of its\n"
        "  voltage (an ideal flyback), C_s feeding the DC load R_L\n"
        "  P = 2 I0^2 / (pi omega C_e), 4 times the standard bridge's best, whatever R_L: no\n"
        "  optimum; R_L sets V_dc = sqrt(P R_L)   (omega = {:g})\n",
        d.storage, d.omega);
  }
  if (o.omega_s_si) {
    const double R = analysis::bridge_resistance_si(iface, *o.omega_s_si, *o.capacitance, inversion);
    j["resistance_ohm"] = R;
    text += fmt::format("  R_L = {:.6g} ohm (omega = {:g} rad/s, C_e = {:g} F)\n", R,
                        *o.omega_s_si, *o.capacitance);
  }
  if (o.verify_case.empty()) {
    fmt::print("{}", o.json ? j.dump(2) + "\n" : text);
    return 0;
  }
  // Loads log-spaced over [0.5, 2] times the optimum (the optimum itself for an odd count).
  const int n = o.points.value_or(5);
  std::size_t col = 0; // e<k>_pdc: v, i, p per electrode, and 4 more per bridge before k
  for (std::size_t e = 0; e < ek; ++e) col += p.circuit.electrodes[e].has_bridge() ? 7 : 3;
  // The storage charges on R_L C_s = load_beta storage (units L/U): a run shorter than a
  // few of those averages a charge-up, not the steady DC power.
  const double tau = (n == 1 ? 1.0 : 2.0) * reference * storage;
  if (p.run.t_end < 4 * tau)
    fmt::print(stderr,
               "design: warning: run.t_end = {:g} is below 4 R_L C_s = {:.4g} of the largest "
               "load: its storage has not charged, and the mean DC power is a transient's; "
               "raise run.t_end (--set run.t_end=...)\n",
               p.run.t_end, 4 * tau);
  std::vector<LoadRun> runs;
  for (int i = 0; i < n; ++i) {
    LoadRun run;
    run.r = n == 1 ? 1.0 : std::pow(2.0, -1.0 + 2.0 * i / (n - 1));
    run.load_beta = run.r * reference;
    Params q = p;
    q.circuit.electrodes[ek].load_beta = run.load_beta;
    q.circuit.electrodes[ek].storage = storage;
    if (sshi) q.circuit.electrodes[ek].inversion = inversion;
    if (!o.quiet) fmt::print(stderr, "design: R_L/R_ref = {:.4g}\n", run.r);
    const RunOutput out = simulate(q, nullptr, nullptr, !o.quiet);
    run.status = out.status;
    run.events = out.stats.events;
    run.vdc = late_mean(out, col + 3);
    run.power = late_mean(out, col + 4);
    run.theory_fraction = analysis::bridge_power_fraction(iface, run.r);
    runs.push_back(run);
  }
  std::size_t best = 0;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].power > runs[best].power) best = i;
  text += fmt::format("verify {} (electrode {}): mean over the last quarter of each run\n"
                      "  {:>10} {:>12} {:>12} {:>12} {:>10} {:>8}\n",
                      o.verify_case, ek + 1, iface == "sece" ? "R_L/R_ref" : "R_L/R_opt", "load_beta", "V_dc", "P_dc",
                      "P/P_best", "theory");
  nlohmann::json jr = nlohmann::json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const LoadRun& r = runs[i];
    const double frac = runs[best].power > 0 ? r.power / runs[best].power : 0.0;
    text += fmt::format("  {:>10.4g} {:>12.5g} {:>12.5g} {:>12.5g} {:>10.4f} {:>8.4f}{}\n", r.r,
                        r.load_beta, r.vdc, r.power, frac, r.theory_fraction,
                        r.status == "complete" ? "" : "  (" + r.status + ")");
    jr.push_back({{"r", r.r}, {"load_beta", r.load_beta}, {"vdc", r.vdc}, {"power", r.power},
                  {"theory_fraction", r.theory_fraction}, {"status", r.status},
                  {"events", r.events}});
  }
  j["verify"] = {{"case", o.verify_case}, {"electrode", ek + 1}, {"runs", jr},
                 {"best_load_beta", runs[best].load_beta}};
  const std::filesystem::path dir = o.out.value_or(kDefaultVerifyOut);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "design.json") << j.dump(2) << "\n";
  fmt::print("{}", o.json ? j.dump(2) + "\n" : text);
  const bool all_complete = std::all_of(runs.begin(), runs.end(),
                                        [](const LoadRun& r) { return r.status == "complete"; });
  return all_complete ? 0 : 3;
}

int design_command(const DesignOptions& o) {
  if (o.interface == "rectifier" || o.interface == "sshi" || o.interface == "series_sshi" ||
      o.interface == "sece")
    return bridge_design_command(o);
  if (o.interface != "rlc")
    throw InputError(fmt::format("--interface = {} is not allowed: allowed rlc, rectifier, "
                                 "sshi, series_sshi, sece",
                                 o.interface));
  if (o.storage)
    throw InputError("--storage applies to --interface rectifier, sshi, series_sshi and sece only");
  if (o.inversion) throw InputError("--inversion applies to --interface sshi and series_sshi only");
  if (o.verify_case.empty()) {
    const DesignAnswer a = answer_design(o);
    fmt::print("{}", o.json ? design_json(a).dump(2) + "\n" : design_text(a));
    return 0;
  }
  const VerifyResult r = verify_design(o);
  fmt::print("{}", o.json ? verify_json(r).dump(2) + "\n" : design_text(r.answer) + verify_text(r));
  // a run that gave up keeps its partial results, as `run` does: exit 3
  const bool all_complete = std::all_of(r.runs.begin(), r.runs.end(),
                                        [](const VerifyRun& v) { return v.status == "complete"; });
  return all_complete ? 0 : 3;
}

} // namespace piezoflag

// ---------------------------------------------------------------- the command line

namespace piezoflag::commands {

namespace {

/// `design --beta B --omega-s W | --resistance ... [--verify CASE]`.
struct DesignCommand final : Command {
  CLI::App* cmd = nullptr;
  bool chosen() const override { return static_cast<bool>(*cmd); }
  DesignOptions opt;

  void add(CLI::App& app) override {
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
                    "rlc (default: the inductor guideline), or the DC load of a diode bridge "
                    "and storage capacitor: rectifier (the bridge alone), sshi (parallel SSHI), "
                    "series_sshi (series SSHI), sece (synchronous charge extraction); "
                    "docs/circuits.md");
    cmd->add_option_function<double>("--storage", into(opt.storage),
                                     "--interface rectifier|sshi|series_sshi|sece: C_s / C_e "
                                     "(default 100)")
        ->check(in_range(1e-6, 1e6));
    cmd->add_option_function<double>("--inversion", into(opt.inversion),
                                     "--interface sshi|series_sshi: the inversion factor gamma, "
                                     "0 <= gamma < 1 "
                                     "(default: the --verify case's electrode's, else 0.8)");
  }
  int execute() override {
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

} // namespace

std::unique_ptr<Command> make_design_command() { return std::make_unique<DesignCommand>(); }

} // namespace piezoflag::commands
