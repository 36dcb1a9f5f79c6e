// analysis::flag_summary_stats (src/analysis/flag_summary.*): the flag statistics of
// summary.json in one call, against the frequencies a forced and a free cantilever must
// show.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include "analysis/flag_summary.hpp"
#include "drivers/structure_driver.hpp"
#include "validation/cases.hpp"
#include "validation/measurements.hpp"

#include <nlohmann/json.hpp>

#include <numbers>
#include <stdexcept>
#include <vector>

using namespace piezoflag;

namespace {

/// The flag statistics of `out`, read from its samples as summary.json's are.
analysis::FlagSummaryStats stats_of(const Params& p, const RunOutput& out) {
  std::vector<double> t, tip, wr;
  for (const Sample& s : out.samples) {
    t.push_back(s.t);
    tip.push_back(s.tip_y);
    wr.push_back(s.w_r);
  }
  return analysis::flag_summary_stats(t, tip, wr, p.flag.position[1], p.flag.heave.active());
}

} // namespace

TEST_SUITE("time_series" * piezoflag::testing::unit) {
  TEST_CASE("flag_summary_stats: the frequency of a forced and of a free cantilever") {
    SUBCASE("heaved from its harmonic state: the forcing frequency, mode forced, Cp > 0") {
      // Far below the first mode (3.5): the small transient that the continuous theory's
      // state leaves on the N = 16 beam barely moves the crossings.
      const double omega = 1.5;
      Params p = validation::heave_case(omega, 0.0, 16);
      p.run.t_end = 8 * 2 * std::numbers::pi / omega; // 4 periods in the last half
      const InitialState st0 = validation::harmonic_heave_state(p);
      const RunOutput out = simulate(p, &st0);
      REQUIRE(out.status == "complete");
      const auto st = stats_of(p, out);
      CHECK(st.periods >= 2);
      // Crossings interpolated between samples 1/64 period apart: well within 1e-3.
      CHECK(st.omega == doctest::Approx(omega).epsilon(1e-3));
      CHECK(st.cp > 0);
      CHECK(st.mode == "forced");
      CHECK(summarize(p, out)["omega"].get<double>() == st.omega);
    }
    SUBCASE("released in vacuum: the first bending mode, a mode by the rule") {
      Params p;
      p.flag.n_segments = 16;
      p.flag.orientation = Orientation::Regular;
      p.flag.initial.shape = ShapeKind::Loaded;
      p.flag.initial.amplitude = 0.05;
      p.flag.position = {0.0, 0.25}; // the mode rule judges the deflection from rest
      p.run.t_end = 6.0;
      p.run.sample_dt = 0.02;
      const RunOutput out = simulate(p);
      REQUIRE(out.status == "complete");
      const auto st = stats_of(p, out);
      CHECK(st.periods >= 1); // the classify_mode path, with a period spread
      CHECK(st.mode != "forced");
      // omega_1 = lambda_1^2 sqrt(K* m*) = 3.5160 (K* = m* = 1); N = 16 and 5% amplitude
      // shift it by well under 1%.
      const double lambda1 = 1.8751040687119611;
      CHECK(st.omega == doctest::Approx(lambda1 * lambda1).epsilon(0.01));
    }
  }

  TEST_CASE("flag_summary_stats needs >= 4 samples of matching length") {
    const std::vector<double> t{0, 1, 2}, y{0, 1, 0};
    CHECK_THROWS_AS(analysis::flag_summary_stats(t, y, y, 0.0, false), std::invalid_argument);
    const std::vector<double> t4{0, 1, 2, 3}, y4{0, 1, 0, 1};
    CHECK_THROWS_AS(analysis::flag_summary_stats(t4, y4, y, 0.0, false), std::invalid_argument);
    CHECK_NOTHROW(analysis::flag_summary_stats(t4, y4, y4, 0.0, false));
  }
}
