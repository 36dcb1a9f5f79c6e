// `piezoflag analyze` (src/postprocess/run_analysis.hpp): the steady window on synthetic
// histories, and the whole analysis of a forced-heave run against the linear theory.
#include <cmath>
#include <doctest/doctest.h>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <vector>

#include "postprocess/run_analysis.hpp"
#include "commands/analyze_command.hpp"
#include "model/analytic.hpp"
#include "output/run_reader.hpp"
#include "piezoflag/errors.hpp"
#include "drivers/run_case.hpp"
#include "validation/cases.hpp"
#include "validation/measurements.hpp"

#include "test_helpers.hpp"

using namespace piezoflag;
using namespace piezoflag::analysis;
using namespace piezoflag::postprocess;
namespace fs = std::filesystem;
using piezoflag::testing::read_json;
using piezoflag::testing::TempDir;

namespace {

constexpr double kPi = std::numbers::pi;

struct History {
  std::vector<double> t, y;
};

template <class F> History sample(double t_end, double dt, F f) {
  History h;
  for (double t = 0; t <= t_end + 1e-12; t += dt) {
    h.t.push_back(t);
    h.y.push_back(f(t));
  }
  return h;
}

} // namespace

TEST_SUITE("run_analysis" * piezoflag::testing::validation) {
  TEST_CASE("the transient's end is found where the cycles settle") {
    // Amplitude 1 - e^{-t/8}: cycles settle to 5% once e^{-t/8} < ~0.05, i.e. t ~ 24.
    const History h = sample(150.0, 0.02, [](double t) {
      return (1 - std::exp(-t / 8)) * (std::sin(2 * t) + 0.2 * std::sin(6 * t + 0.4));
    });
    const SteadyWindow w = steady_window(h.t, h.y);
    INFO(w.how << ": [" << w.t_begin << ", " << w.t_end << "]");
    CHECK(w.detected);
    CHECK(w.t_begin > 18.0);
    CHECK(w.t_begin < 32.0);
    // Whole periods: the window spans an integer number of periods pi.
    CHECK((w.t_end - w.t_begin) / kPi == doctest::Approx(double(w.periods)).epsilon(1e-3));
    CHECK(w.periods >= 35);
    REQUIRE(w.crossings.size() == std::size_t(w.periods) + 1);
    CHECK(w.crossings.front() == w.t_begin);
    CHECK(w.crossings.back() == w.t_end);
  }

  TEST_CASE("a history that keeps growing is not called steady") {
    const History h =
        sample(100.0, 0.02, [](double t) { return std::exp(0.03 * t) * std::sin(2 * t); });
    const SteadyWindow w = steady_window(h.t, h.y);
    CHECK_FALSE(w.detected);
    CHECK(w.periods >= 1);
  }

  TEST_CASE("static histories and --from") {
    const History h = sample(40.0, 0.01, [](double t) { return 0.3 * (1 - std::exp(-t)); });
    const SteadyWindow w = steady_window(h.t, h.y);
    CHECK(w.periods == 0);
    CHECK(w.t_begin == doctest::Approx(30.0));
    const History g = sample(60.0, 0.01, [](double t) { return std::sin(2 * t); });
    const SteadyWindow f = steady_window(g.t, g.y, 10.0);
    CHECK(f.t_begin >= 10.0);
    CHECK(f.t_begin < 10.0 + kPi);
    CHECK(f.periods == int(std::floor((60.0 - f.t_begin) / kPi + 1e-9)));
    CHECK_THROWS_AS(steady_window(g.t, g.y, 61.0), std::invalid_argument);
  }

  TEST_CASE("a forced-heave run analysed against the linear theory (RC and RLC)") {
    for (double omega0 : {0.0, 2.5}) {
      // N = 100 beam, heave at 3.3 (near the first resonance 3.55), started in the linear
      // theory's harmonic state so the whole record is steady; 32 snapshots per period.
      const double omega = 3.3;
      Params p = validation::heave_case(omega, omega0, 100);
      p.flag.heave.start = HeaveStart::Harmonic;
      const double period = 2 * kPi / omega;
      p.run.t_end = 12 * period;
      p.run.field_dt = period / 32;
      TempDir dir("analyze");
      REQUIRE(run_case(p, dir.path, false) == 0);
      const nlohmann::json j = analyze_run(dir.path);
      const postprocess::AnalyzeOptions o;
      INFO("omega0 " << omega0 << ": " << j.dump(1));

      // Frequency: the forcing's, far inside the FFT bin (2 pi / (12 T) = 0.27).
      CHECK(j["omega"].get<double>() == doctest::Approx(omega).epsilon(1e-4));
      CHECK(j["periods"].get<int>() >= 10);
      // Amplitude and Cp against the continuous linear theory: the N = 40 beam's first
      // mode is 2.7e-3 low (tests `forced_heave`), which near resonance moves |y_tip| by
      // ~1%, and Cp ~ |y|^2 by ~2%: tolerances 3% and 5%.
      const auto lb = validation::linear_beam(p);
      const double A = p.flag.heave.amplitude;
      const double tip = A * std::abs(analytic::heave_tip_transfer(lb, omega));
      CHECK(j["amplitude"].get<double>() == doctest::Approx(2 * tip).epsilon(0.03));
      const double cp_exact = A * A * analytic::heave_mean_resistor_power(lb, omega);
      CHECK(j["cp"].get<double>() == doctest::Approx(cp_exact).epsilon(0.05));
      // A steady periodic state: the per-period Cp barely varies.
      CHECK(j["cp_stderr"].get<double>() < 1e-3 * j["cp"].get<double>());
      CHECK(std::abs(j["mean_deflection"].get<double>()) < 1e-3 * tip);
      const std::set<std::string> modes{"straight",          "small-deflection",
                                        "large-deflection",  "symmetric-flutter",
                                        "asymmetric-flutter", "irregular"};
      CHECK(modes.count(j["mode"].get<std::string>()) == 1);

      // DMD of the curvature (one delay: the heaved beam bends as a nearly standing wave):
      // the leading mode is the forcing and carries all the power. Its Cp_1 uses the
      // code's own trapezoid weights, so what is left is the snapshots' sampling of the
      // small free-mode residue of the harmonic start: 0.5%.
      REQUIRE(j["dmd"].size() >= 1);
      const auto& lead = j["dmd"][0];
      CHECK(lead["frequency"].get<double>() == doctest::Approx(omega).epsilon(1e-4));
      CHECK(std::abs(lead["growth_rate"].get<double>()) < 1e-3);
      CHECK(j["dmd_info"]["cp_leading_share"].get<double>() == doctest::Approx(1.0).epsilon(0.005));
      CHECK(j["dmd_info"]["reconstruction_error"].get<double>() < 1e-2);

      // The local energy integrates to Cp (eq. 3.14 is its integral over s).
      const output::TimeSeriesTable loc = output::TimeSeriesTable::read(dir.path / "analysis_local.csv");
      const auto& s = loc.column("s");
      const auto& e = loc.column("energy");
      double integral = 0;
      for (std::size_t k = 1; k < s.size(); ++k)
        integral += 0.5 * (e[k] + e[k - 1]) * (s[k] - s[k - 1]);
      CHECK(integral == doctest::Approx(j["cp"].get<double>()).epsilon(0.02));

      // The same mode and omega went into summary.json.
      const nlohmann::json sum = read_json(dir.path / "summary.json");
      CHECK(sum["response_mode"] == j["mode"]);
      CHECK(sum["omega"].get<double>() == j["omega"].get<double>());
      CHECK(sum["status"] == "complete");
      CHECK(fs::exists(dir.path / "analysis.json"));
      CHECK(fs::exists(dir.path / "analysis_dmd.csv"));
    }
  }

  TEST_CASE("bad input to analyze") {
    CHECK_THROWS_AS(analyze_run("/nonexistent/run/dir"), InputError);
    Params p = validation::heave_case(3.3, 0.0, 16);
    p.run.t_end = 4.0;
    TempDir dir("analyze_bad");
    REQUIRE(run_case(p, dir.path, false) == 0);
    AnalyzeOptions o;
    o.from = 100.0;
    CHECK_THROWS_AS(analyze_run(dir.path, o), InputError);
    o.from.reset();
    o.flag = 1;
    CHECK_THROWS_AS(analyze_run(dir.path, o), InputError);
    o.flag = 0;
    o.dmd_rank = -1;
    CHECK_THROWS_AS(analyze_run(dir.path, o), InputError);
    fs::remove(dir.path / "timeseries.csv");
    CHECK_THROWS_AS(analyze_run(dir.path), InputError);
  }
}

TEST_SUITE("run_analysis" * piezoflag::testing::validation) {
  TEST_CASE("response modes of structure-only runs whose state physics fixes") {
    // A regular cantilever (clamp at x = 0), no fluid, gravity across it, Kelvin-Voigt
    // damping so that the release's vibration dies out; released straight.
    auto sag_case = [](double stiffness, double froude) {
      Params p;
      p.flag.n_segments = 30;
      p.flag.ends = Ends::ClampedFree;
      p.flag.orientation = Orientation::Regular;
      p.flag.stiffness = stiffness;
      p.flag.froude = froude;
      p.flag.gravity_direction = {0.0, -1.0};
      p.flag.damping = 0.3 * stiffness;
      p.circuit.alpha = 0.0;
      p.run.t_end = 40;
      p.run.sample_dt = 0.02;
      p.run.field_dt = 0;
      p.solver.rtol = 1e-6;
      return p;
    };
    auto mode_of = [](const Params& p, const char* name) {
      TempDir dir(name);
      REQUIRE(run_case(p, dir.path, false) == 0);
      const nlohmann::json j = analyze_run(dir.path);
      INFO(j.dump(1));
      return std::make_pair(j["mode"].get<std::string>(), j["mean_deflection"].get<double>());
    };
    // Linear theory: K y'''' = -Fr gives the tip y = -Fr / (8 K).
    SUBCASE("no load: straight") {
      const auto [mode, d] = mode_of(sag_case(1.0, 0.0), "mode_straight");
      CHECK(mode == "straight");
      CHECK(std::abs(d) < 1e-9);
    }
    SUBCASE("light load: small deflection, by the linear theory") {
      const auto [mode, d] = mode_of(sag_case(1.0, 1.6), "mode_small");
      CHECK(mode == "small-deflection");
      // -0.2 by the linear theory; the geometric nonlinearity shortens it by a few percent.
      CHECK(d == doctest::Approx(-0.2).epsilon(0.05));
    }
    SUBCASE("heavy load: large deflection") {
      const auto [mode, d] = mode_of(sag_case(0.05, 1.0), "mode_large");
      CHECK(mode == "large-deflection");
      CHECK(d < -0.5);
    }
    SUBCASE("heaving at resonance, undamped by gravity: symmetric oscillation") {
      Params p = validation::heave_case(3.3, 0.0, 30);
      p.flag.heave.amplitude = 0.02; // tip p2p ~ 2 A |Y| ~ 0.3 > the 0.1 flutter threshold
      p.flag.heave.start = HeaveStart::Harmonic;
      p.run.t_end = 20;
      const auto [mode, d] = mode_of(p, "mode_heave");
      CHECK(mode == "symmetric-flutter");
    }
  }
}
