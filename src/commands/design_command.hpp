#pragma once
/// \file design_command.hpp
/// `piezoflag design`: the paper's inductor guideline (analysis/inductor_design.hpp) for a
/// load given non-dimensionally (--beta, --omega-s) or in SI units (--resistance,
/// --capacitance, --length, --speed), as text or JSON, and optionally checked against
/// simulations of a case (--verify CASE.toml): the case at omega0 = 0 (RC) and at a few
/// omega0 around the recommendation, each a normal run directory.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "analysis/inductor_design.hpp"

namespace piezoflag {

/// The command line of `design`; an option not given is empty.
struct DesignOptions {
  std::optional<double> beta;         ///< non-dimensional load
  std::optional<double> omega_s;      ///< non-dimensional mechanical frequency (units U/L)
  std::optional<double> omega_s_si;   ///< the same in rad/s (dimensional form only)
  std::optional<double> resistance;   ///< ohm
  std::optional<double> capacitance;  ///< F, the patch pair's total capacitance
  std::optional<double> length;       ///< m, the flag length
  std::optional<double> speed;        ///< m/s, the free-stream speed
  bool json = false;                  ///< print one JSON object instead of text
  std::string verify_case;            ///< case file to verify against (empty: no runs)
  std::optional<std::string> out;     ///< --verify: parent of the run directories
  std::optional<int> points;          ///< --verify: inductor runs besides RC (default 7)
  std::vector<std::string> overrides; ///< --verify: --set section.key=value for every run
  bool quiet = false;                 ///< --verify: no progress lines on stderr
  /// --interface: "rlc" (the paper's inductor guideline), or the optimum DC load of a diode
  /// bridge with a storage capacitor alone ("rectifier"), with a parallel or series SSHI
  /// inversion ("sshi", "series_sshi") or the SECE power ("sece"): analysis::BridgeDesign.
  std::string interface = "rlc";
  std::optional<double> storage;      ///< --interface rectifier|sshi|series_sshi|sece: C_s / C_e (default 100)
  std::optional<double> inversion;    ///< --interface sshi|series_sshi: gamma (default: the case's, or 0.8)
};

/// `design --interface rectifier|sshi|series_sshi|sece`: the recommended load R_L C_e U/L
/// (pi/(2 omega) for the bridge, pi/(omega (1 - gamma)) for SSHI, pi (1 - gamma)/(2 omega
/// (1 + gamma)) for series SSHI; none for SECE, whose power does
/// not depend on it) for the flag's frequency (--omega-s, or the case's heave frequency with
/// --verify), in ohm too with --omega-s-si and --capacitance; --verify CASE runs the case's
/// electrode of that load at loads around it (0.5..2 times, --points of them, default 5;
/// SECE about the bridge's optimum) and reports the DC power of each (mean over the run's
/// last quarter) beside the closed form's share. Returns the exit status.
int bridge_design_command(const DesignOptions& o);

/// Default parent directory of the --verify runs.
inline constexpr const char* kDefaultVerifyOut = "design_verify";
/// Default number of inductor runs of --verify.
inline constexpr int kDefaultVerifyPoints = 7;

/// The guideline's answer with where its inputs came from.
struct DesignAnswer {
  analysis::InductorDesign design;
  std::string omega_s_source;            ///< "given", "given (rad/s)" or "measured"
  std::optional<analysis::CircuitSI> si; ///< the dimensional form, when given
};

/// Checks the options (throws InputError naming the option, its value and the allowed
/// range) and answers with the given beta and omega_s. Needs omega_s, so not for a
/// --verify that measures it (see verify_design).
DesignAnswer answer_design(const DesignOptions& o);

/// The answer as one JSON object: beta, omega_s, omega_s_source, critical_beta,
/// inductor_helps, omega0_min, omega0_max, omega0_opt, zeta_opt, ratio_opt, opt_in_band,
/// recommendation ("RLC" or "RC"), omega0_recommended; in the dimensional form also
/// resistance_ohm, capacitance_F, length_m, speed_m_s, time_scale_s, inductance_H (for
/// omega0_opt), inductance_min_H (for omega0_max) and inductance_max_H (for omega0_min).
nlohmann::json design_json(const DesignAnswer& a);

/// The answer as a short text with the formulas.
std::string design_text(const DesignAnswer& a);

/// One simulated circuit of --verify.
struct VerifyRun {
  double omega0 = 0; ///< 0 = RC
  std::filesystem::path dir;
  std::string status;       ///< summary.json "status"
  double cp = 0;            ///< summary.json "Cp" (0 when absent)
  double omega = 0;         ///< summary.json "omega": the flag's frequency in that run
  bool recommended = false; ///< the guideline's recommendation (omega0_opt, or RC)
};

/// What --verify found.
struct VerifyResult {
  DesignAnswer answer;
  std::filesystem::path out;
  std::filesystem::path omega_s_dir; ///< the alpha = 0 run, when omega_s was measured
  std::vector<VerifyRun> runs;       ///< RC first, then increasing omega0
  std::size_t best = 0;              ///< index of the largest Cp among complete runs
  std::size_t recommended = 0;       ///< index of the recommended run
  double cp_ratio() const;           ///< Cp(recommended) / Cp(best) (0 when Cp(best) = 0)
};

/// The omega0 of the inductor runs: `points` values log-spaced over [0.5, 2] omega0_opt,
/// clipped to [0.25, 10] omega_s, plus omega0_opt itself when not among them (an even
/// `points`), increasing.
std::vector<double> verify_omega0_values(const analysis::InductorDesign& d, int points);

/// Runs the case of o.verify_case (RC and the inductor runs, and an alpha = 0 run for
/// omega_s when --omega-s is not given) under o.out, reads each summary.json and writes
/// <out>/design.json (design_json plus "verify"). beta is the case's circuit.beta unless
/// given, and must agree with it. Throws InputError on bad options or a case without a
/// circuit.
VerifyResult verify_design(const DesignOptions& o);

/// design_json of the result plus "verify": omega_s_source, runs [{omega0, zeta, Cp, omega,
/// status, dir, recommended}], best {omega0, Cp}, cp_recommended, cp_recommended_over_best.
nlohmann::json verify_json(const VerifyResult& r);

/// The --verify table and how close the recommendation came.
std::string verify_text(const VerifyResult& r);

/// `piezoflag design`: prints the answer (and runs --verify); returns the exit status.
int design_command(const DesignOptions& o);

} // namespace piezoflag
