// Tests of the inductor guideline (src/analysis/inductor_design.*) and of the `design`
// command (src/commands/design_command.*): the branches of (4.5) at hand-computed zeta, the derived
// constants 2.414 and 0.2071, the self-consistent optimum against a bracketed root finder,
// the band (4.6), the SI round trip, the JSON, bad input, and --verify on a tiny case.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include "analysis/inductor_design.hpp"
#include "commands/design_command.hpp"
#include "piezoflag/errors.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

using namespace piezoflag;
using namespace piezoflag::analysis;
namespace fs = std::filesystem;
using piezoflag::testing::read_json;
using piezoflag::testing::TempDir;

namespace {

const double sqrt2 = std::sqrt(2.0);

/// (4.5) exactly as printed: 1 / sqrt(1 + 2 z^2 + sign 2 z sqrt(1 + z^2)).
double printed_pi(double z, int sign) {
  return 1.0 / std::sqrt(1.0 + 2.0 * z * z + sign * 2.0 * z * std::sqrt(1.0 + z * z));
}

/// Bisection to the last bit of a root of f bracketed by f(lo) < 0 < f(hi): needs no
/// derivative, cannot leave the bracket, and is independent of the closed form tested.
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  REQUIRE(f(lo) < 0.0);
  REQUIRE(f(hi) > 0.0);
  for (int i = 0; i < 200 && hi - lo > 0.0; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The message of the InputError that answer_design throws for these options.
std::string input_error(const DesignOptions& o) {
  try {
    answer_design(o);
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("no InputError");
  return {};
}

} // namespace

TEST_SUITE("design" * piezoflag::testing::validation) {

  TEST_CASE("(4.5): both branches at Pythagorean zeta, and the printed form") {
    // sqrt(1 + z^2) is rational at z = 3/4, 4/3, 5/12 (triples 3-4-5, 5-12-13), so
    // Pi_-(z) = sqrt(1 + z^2) + z and Pi_+ = sqrt(1 + z^2) - z are known exactly.
    struct Row {
      double z, minus, plus;
    };
    for (const Row& r : {Row{0.0, 1.0, 1.0}, Row{0.75, 2.0, 0.5}, Row{4.0 / 3.0, 3.0, 1.0 / 3.0},
                         Row{5.0 / 12.0, 1.5, 2.0 / 3.0}}) {
      CHECK(optimal_ratio_underdamped(r.z) == doctest::Approx(r.minus).epsilon(1e-15));
      CHECK(optimal_ratio_overdamped(r.z) == doctest::Approx(r.plus).epsilon(1e-15));
    }
    // 1 + 2z^2 -+ 2z sqrt(1+z^2) = (sqrt(1+z^2) -+ z)^2: the simplified branches equal the
    // printed (4.5). The minus sign of the printed form cancels like 1/z^2 for large z, so
    // compare up to z = 3 where it keeps ~1e-13.
    for (double z = 0.0; z <= 3.0; z += 0.125) {
      CHECK(optimal_ratio_underdamped(z) == doctest::Approx(printed_pi(z, -1)).epsilon(1e-12));
      CHECK(optimal_ratio_overdamped(z) == doctest::Approx(printed_pi(z, +1)).epsilon(1e-12));
      CHECK(optimal_ratio_underdamped(z) * optimal_ratio_overdamped(z) ==
            doctest::Approx(1.0).epsilon(1e-15));
    }
    // The overdamped branch keeps its digits where the difference form would not:
    // sqrt(1 + z^2) - z = 1/(2z) - 1/(8 z^3) + ... at z = 1e6.
    CHECK(optimal_ratio_overdamped(1e6) ==
          doctest::Approx(0.5e-6 - 0.125e-18).epsilon(1e-15).scale(0));
  }

  TEST_CASE("(4.5) solves the optimality condition (4.3) on both branches") {
    // (4.3): beta (omega0^2/omega^2 - 1)^2 = 1/(beta omega^2), with omega = omega0 / Pi(zeta)
    // and zeta = 1/(2 beta omega0). Checked from the condition itself, not from (4.4).
    for (double beta : {0.05, 0.3, 1.0, 4.0}) {
      for (double omega0 : {0.2, 1.0, 3.7}) {
        const double z = damping_ratio(beta, omega0);
        for (double pi : {optimal_ratio_underdamped(z), optimal_ratio_overdamped(z)}) {
          const double omega = omega0 / pi;
          const double lhs = beta * std::pow(pi * pi - 1.0, 2);
          const double rhs = 1.0 / (beta * omega * omega);
          CHECK(lhs == doctest::Approx(rhs).epsilon(1e-12));
        }
      }
    }
  }

  TEST_CASE("the constants 2.414 (max optimal ratio) and 0.2071 (critical load)") {
    // Pi_- increases with zeta, so on the underdamped side its maximum is at zeta = 1.
    for (double z = 0.0; z < 1.0; z += 0.01)
      CHECK(optimal_ratio_underdamped(z) < optimal_ratio_underdamped(z + 0.01));
    CHECK(optimal_ratio_underdamped(1.0) == doctest::Approx(1.0 + sqrt2).epsilon(1e-15));
    CHECK(std::abs(kMaxOptimalRatio - (1.0 + sqrt2)) < 1e-12);
    CHECK(std::abs(kMaxOptimalRatio - optimal_ratio_underdamped(1.0)) < 1e-12);
    // (4.6) is non-empty iff 1/(2 beta) < (1 + sqrt 2) omega_s, i.e. beta omega_s >
    // 1/(2 (1 + sqrt 2)) = (sqrt 2 - 1)/2.
    CHECK(std::abs(kCriticalLoad - 1.0 / (2.0 * (1.0 + sqrt2))) < 1e-12);
    CHECK(std::abs(kCriticalLoad - (sqrt2 - 1.0) / 2.0) < 1e-12);
    // ... and the band's emptiness flips there: bisect on beta for omega_s = 1 and 3.
    for (double omega_s : {1.0, 3.0}) {
      const double beta_c = bisect(
          [&](double b) { return inductor_band(b, omega_s).empty() ? -1.0 : 1.0; }, 0.01, 10.0);
      CHECK(std::abs(beta_c * omega_s - kCriticalLoad) < 1e-12);
    }
    // the paper's rounded values
    CHECK(std::round(kMaxOptimalRatio * 10) / 10 == doctest::Approx(2.4));
    CHECK(std::round(kCriticalLoad * 100) / 100 == doctest::Approx(0.21));
  }

  TEST_CASE("self-consistent optimum: closed form, root finder, residual, zeta_opt < 1 iff it "
            "helps") {
    for (double beta : {0.02, 0.1, 0.2, 0.35, 1.0, 3.0, 50.0}) {
      for (double omega : {0.3, 1.0, 2.5, 7.0}) {
        // beta omega is never within 1e-3 of the critical 0.2071 on this grid, so the
        // equivalences below are not decided by rounding
        REQUIRE(std::abs(beta * omega - kCriticalLoad) > 1e-3);
        const double w0 = optimal_omega0(beta, omega);
        const double residual = w0 - omega * optimal_ratio_underdamped(damping_ratio(beta, w0));
        CHECK(std::abs(residual) <= 1e-10 * w0);
        // the residual increases strictly in omega0 (-> -inf at 0+, -> +inf), so the root
        // bracketed in [1e-9 omega, (1 + 1/(beta omega)) omega] is unique, and the closed form
        // is it: squaring added no root
        const double root = bisect(
            [&](double x) { return x - omega * optimal_ratio_underdamped(damping_ratio(beta, x)); },
            1e-9 * omega, (1.0 + 1.0 / (beta * omega)) * omega);
        CHECK(w0 == doctest::Approx(root).epsilon(1e-13));
        CHECK(w0 == doctest::Approx(omega * std::sqrt(1.0 + 1.0 / (beta * omega))).epsilon(1e-15));

        const InductorDesign d = design_inductor(beta, omega);
        const bool helps = beta * omega > kCriticalLoad;
        CHECK(d.inductor_helps == helps);
        CHECK((d.zeta_opt < 1.0) == helps);
        CHECK(d.opt_in_band == helps);
        CHECK(d.omega0_opt == w0);
        CHECK(d.ratio_opt == doctest::Approx(w0 / omega).epsilon(1e-15));
        CHECK(d.omega0_recommended() == (helps ? w0 : 0.0));
      }
    }
  }

  TEST_CASE("the band (4.6) and two hand-worked designs") {
    const InductorBand b = inductor_band(0.5, 2.0);
    CHECK(b.omega0_min == doctest::Approx(1.0).epsilon(1e-15));
    CHECK(b.omega0_max == doctest::Approx(2.0 * (1.0 + sqrt2)).epsilon(1e-15));
    CHECK_FALSE(b.empty());

    // beta = omega_s = 1: omega0_opt = sqrt 2, zeta = 1/(2 sqrt 2), band (0.5, 2.414)
    const InductorDesign a = design_inductor(1.0, 1.0);
    CHECK(a.inductor_helps);
    CHECK(a.omega0_opt == doctest::Approx(sqrt2).epsilon(1e-15));
    CHECK(a.zeta_opt == doctest::Approx(1.0 / (2.0 * sqrt2)).epsilon(1e-15));
    CHECK(a.opt_in_band);

    // beta = 0.1, omega_s = 1 (below 0.2071): band (5, 2.414) empty; omega0_opt = sqrt 11,
    // zeta = 5/sqrt 11 > 1; RC recommended
    const InductorDesign r = design_inductor(0.1, 1.0);
    CHECK_FALSE(r.inductor_helps);
    CHECK(r.band.empty());
    CHECK(r.band.omega0_min == doctest::Approx(5.0).epsilon(1e-15));
    CHECK(r.omega0_opt == doctest::Approx(std::sqrt(11.0)).epsilon(1e-15));
    CHECK(r.zeta_opt == doctest::Approx(5.0 / std::sqrt(11.0)).epsilon(1e-15));
    CHECK(r.omega0_recommended() == 0.0);

    // just either side of the critical load
    CHECK(design_inductor(kCriticalLoad * (1 + 1e-9), 1.0).inductor_helps);
    CHECK_FALSE(design_inductor(kCriticalLoad * (1 - 1e-9), 1.0).inductor_helps);
    CHECK_THROWS_AS(design_inductor(0.0, 1.0), std::invalid_argument);
    CHECK_THROWS_AS(design_inductor(1.0, -1.0), std::invalid_argument);
  }

  TEST_CASE("dimensional form: beta = R C U/L, L_ind = (L/(U omega0))^2/C, round trips") {
    // R = 100 kohm, C = 50 nF, L = 0.1 m, U = 5 m/s: beta = 1e5 * 5e-8 * 5 / 0.1 = 0.25,
    // L/U = 0.02 s; omega0 = 2 is 100 rad/s, so L_ind = 1/(100^2 * 5e-8) = 2000 H.
    const CircuitSI c{1e5, 50e-9, 0.1, 5.0};
    CHECK(beta_from_si(c) == doctest::Approx(0.25).epsilon(1e-15));
    CHECK(inductance_for(2.0, c) == doctest::Approx(2000.0).epsilon(1e-14));
    // the paper's per-length groups (3.13) with c = C/L, gamma = 1/(R L), l = L_ind L
    const double cl = c.capacitance / c.length, gamma = 1.0 / (c.resistance * c.length);
    CHECK(beta_from_si(c) == doctest::Approx(cl * c.speed / (gamma * c.length)).epsilon(1e-15));
    const double l = 2000.0 * c.length;
    CHECK(c.length / (c.speed * std::sqrt(l * cl)) == doctest::Approx(2.0).epsilon(1e-14));
    for (double w0 : {0.01, 0.7, 2.0, 33.0}) {
      CHECK(omega0_for(inductance_for(w0, c), c) == doctest::Approx(w0).epsilon(1e-14));
    }
    for (double lind : {1e-3, 5.0, 2.5e4})
      CHECK(inductance_for(omega0_for(lind, c), c) == doctest::Approx(lind).epsilon(1e-14));
  }

  TEST_CASE("answer_design: JSON keys, the SI inductances and the text") {
    DesignOptions o;
    o.beta = 1.0;
    o.omega_s = 1.0;
    const nlohmann::json j = design_json(answer_design(o));
    for (const char* k : {"beta", "omega_s", "omega_s_source", "critical_beta", "inductor_helps",
                          "omega0_min", "omega0_max", "omega0_opt", "zeta_opt", "ratio_opt",
                          "opt_in_band", "recommendation", "omega0_recommended"})
      CHECK_MESSAGE(j.contains(k), k);
    CHECK(j["inductor_helps"].get<bool>());
    CHECK(j["recommendation"] == "RLC");
    CHECK(j["omega0_opt"].get<double>() == doctest::Approx(sqrt2).epsilon(1e-15));
    CHECK_FALSE(j.contains("inductance_H"));

    DesignOptions s;
    s.resistance = 1e5;
    s.capacitance = 50e-9;
    s.length = 0.1;
    s.speed = 5.0;
    s.omega_s_si = 250.0; // rad/s: 250 * 0.02 s = 5 in units U/L
    const DesignAnswer a = answer_design(s);
    CHECK(a.design.beta == doctest::Approx(0.25).epsilon(1e-15));
    CHECK(a.design.omega_s == doctest::Approx(5.0).epsilon(1e-15));
    const nlohmann::json js = design_json(a);
    for (const char* k : {"inductance_H", "inductance_min_H", "inductance_max_H", "time_scale_s",
                          "resistance_ohm", "capacitance_F", "length_m", "speed_m_s"})
      CHECK_MESSAGE(js.contains(k), k);
    const CircuitSI c = *a.si;
    CHECK(omega0_for(js["inductance_H"].get<double>(), c) ==
          doctest::Approx(js["omega0_opt"].get<double>()).epsilon(1e-14));
    // the smaller inductance is the larger omega0: the band's upper end
    CHECK(omega0_for(js["inductance_min_H"].get<double>(), c) ==
          doctest::Approx(js["omega0_max"].get<double>()).epsilon(1e-14));
    CHECK(omega0_for(js["inductance_max_H"].get<double>(), c) ==
          doctest::Approx(js["omega0_min"].get<double>()).epsilon(1e-14));
    CHECK(js["inductance_min_H"].get<double>() < js["inductance_H"].get<double>());
    CHECK(js["inductance_H"].get<double>() < js["inductance_max_H"].get<double>());

    const std::string text = design_text(answer_design(o));
    CHECK(text.find("an inductor helps") != std::string::npos);
    CHECK(text.find("omega0 = 1.414") != std::string::npos);
    o.beta = 0.1;
    CHECK(design_text(answer_design(o)).find("RC (omega0 = 0") != std::string::npos);
  }

  TEST_CASE("bad input names the option and the allowed range") {
    DesignOptions o;
    o.beta = -1.0;
    o.omega_s = 1.0;
    CHECK(input_error(o).find("--beta = -1 is out of range: allowed --beta > 0") !=
          std::string::npos);
    o.beta = 1.0;
    o.omega_s = 0.0;
    CHECK(input_error(o).find("--omega-s = 0 is out of range") != std::string::npos);
    o.omega_s.reset();
    CHECK(input_error(o).find("needs --omega-s") != std::string::npos);
    o.omega_s = 1.0;
    o.beta.reset();
    CHECK(input_error(o).find("needs the load") != std::string::npos);
    o.beta = 1.0;
    o.resistance = 10.0;
    CHECK(input_error(o).find("two forms") != std::string::npos);
    o.beta.reset();
    CHECK(input_error(o).find("missing --capacitance, --length, --speed") != std::string::npos);
    o.capacitance = -1e-9;
    o.length = 0.1;
    o.speed = 1.0;
    CHECK(
        input_error(o).find("--capacitance = -1e-09 is out of range: allowed --capacitance > 0") !=
        std::string::npos);
    DesignOptions p;
    p.beta = 1.0;
    p.omega_s = 1.0;
    p.points = 3;
    CHECK(input_error(p).find("--points applies only with --verify") != std::string::npos);
  }

  TEST_CASE("verify_omega0_values: log-spaced over [0.5, 2] omega0_opt, the optimum included") {
    const InductorDesign d = design_inductor(1.0, 1.0);
    const std::vector<double> w = verify_omega0_values(d, 7);
    REQUIRE(w.size() == 7);
    CHECK(w[3] == d.omega0_opt);
    CHECK(w.front() == doctest::Approx(0.5 * d.omega0_opt).epsilon(1e-15));
    CHECK(w.back() == doctest::Approx(2.0 * d.omega0_opt).epsilon(1e-15));
    for (std::size_t i = 1; i + 1 < w.size(); ++i)
      CHECK(w[i + 1] / w[i] == doctest::Approx(std::pow(4.0, 1.0 / 6.0)).epsilon(1e-14));
    const std::vector<double> even = verify_omega0_values(d, 4);
    CHECK(even.size() == 5);
    CHECK(std::count(even.begin(), even.end(), d.omega0_opt) == 1);
    CHECK(std::is_sorted(even.begin(), even.end()));
    // a tiny load: omega0_opt = sqrt(1 + 1000) omega_s, runs kept below 10 omega_s
    const std::vector<double> tiny = verify_omega0_values(design_inductor(1e-3, 1.0), 7);
    CHECK(tiny.back() == doctest::Approx(10.0).epsilon(1e-15));
    CHECK(tiny.size() == 7);
  }

  TEST_CASE("--verify on a tiny heaving cantilever: the runs exist and the table is theirs") {
    // heave_cantilever_rc at N = 20, t_end = 8 (the analysed second half holds two periods
    // of omega ~ 3.3): nine structure-only runs of ~0.5 s each here. beta = 1 from the
    // case; omega_s measured by the alpha = 0 run.
    TempDir tmp("design");
    DesignOptions o;
    o.verify_case = std::string(PIEZOFLAG_EXAMPLES_DIR) + "/heave_cantilever_rc.toml";
    o.overrides = {"run.t_end=8", "flag.n_segments=20", "run.field_dt=0"};
    o.out = (tmp.path / "v").string();
    o.quiet = true;
    const VerifyResult r = verify_design(o);

    const nlohmann::json mech = read_json(r.omega_s_dir / "summary.json");
    CHECK(r.answer.omega_s_source == "measured");
    CHECK(r.answer.design.omega_s == mech["omega"].get<double>());
    // the undamped clamp-driven flag mixes the forcing (3.3) and its first mode (~3.55)
    CHECK(r.answer.design.omega_s > 3.0);
    CHECK(r.answer.design.omega_s < 3.8);
    CHECK(r.answer.design.beta == 1.0);

    REQUIRE(r.runs.size() == 1 + kDefaultVerifyPoints);
    CHECK(r.runs.front().omega0 == 0.0);
    double max_cp = -1.0;
    std::size_t n_recommended = 0;
    for (const VerifyRun& run : r.runs) {
      const nlohmann::json s = read_json(run.dir / "summary.json");
      CHECK(fs::exists(run.dir / "config.toml"));
      CHECK(fs::exists(run.dir / "timeseries.csv"));
      CHECK(s["status"] == "complete");
      CHECK(run.cp == s["Cp"].get<double>());
      max_cp = std::max(max_cp, s["Cp"].get<double>());
      n_recommended += run.recommended;
    }
    CHECK(n_recommended == 1);
    CHECK(r.runs[r.recommended].omega0 == r.answer.design.omega0_recommended());
    CHECK(r.runs[r.best].cp == max_cp);
    CHECK(max_cp > 0.0);
    CHECK(r.cp_ratio() == doctest::Approx(r.runs[r.recommended].cp / max_cp).epsilon(1e-15));
    CHECK(r.cp_ratio() <= 1.0);

    const nlohmann::json j = read_json(fs::path(*o.out) / "design.json");
    CHECK(j["verify"]["best"]["Cp"].get<double>() == max_cp);
    CHECK(j["verify"]["runs"].size() == r.runs.size());
    CHECK(j["verify"]["runs"][0]["zeta"].is_null()); // RC: zeta = infinity
    CHECK(j["inductor_helps"].get<bool>() == r.answer.design.inductor_helps);
    CHECK(verify_text(r).find("<- best") != std::string::npos);
  }

  TEST_CASE("--verify: bad input before any run") {
    TempDir tmp("design");
    DesignOptions o;
    o.verify_case = std::string(PIEZOFLAG_EXAMPLES_DIR) + "/heave_cantilever_rc.toml";
    o.out = (tmp.path / "v").string();
    o.beta = 2.0; // the case has beta = 1
    o.quiet = true;
    CHECK_THROWS_WITH_AS(verify_design(o),
                         doctest::Contains("disagrees with the case's circuit.beta = 1"),
                         InputError);
    o.beta.reset();
    o.overrides = {"circuit.alpha=0"};
    CHECK_THROWS_WITH_AS(verify_design(o), doctest::Contains("allowed circuit.alpha > 0"),
                         InputError);
    CHECK_FALSE(fs::exists(tmp.path / "v"));
  }
}
