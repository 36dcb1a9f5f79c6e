// analysis::flag_summary_stats (src/analysis/flag_summary.*): the flag statistics of
// summary.json in one call. It must give what the drivers' own summaries write, bit for
// bit, so that a driver can switch to it without changing any summary.json.
#include <doctest/doctest.h>

#include "analysis/flag_summary.hpp"
#include "run_driver.hpp"
#include "validation/cases.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <vector>

using namespace piezoflag;

namespace {

/// The flag statistics of `out`, as summarize() reads its samples.
analysis::FlagSummaryStats stats_of(const Params& p, const RunOutput& out) {
  std::vector<double> t, tip, wr;
  for (const Sample& s : out.samples) {
    t.push_back(s.t);
    tip.push_back(s.tip_y);
    wr.push_back(s.w_r);
  }
  return analysis::flag_summary_stats(t, tip, wr, p.flag.position[1], p.flag.heave.active());
}

/// Every flag statistic of summary.json equals the one flag_summary_stats gives; returns them.
analysis::FlagSummaryStats check_same_as_summary(const Params& p) {
  const RunOutput out = simulate(p);
  REQUIRE(out.status == "complete");
  const nlohmann::json j = summarize(p, out);
  const analysis::FlagSummaryStats st = stats_of(p, out);
  INFO(j.dump(1));
  CHECK(j["omega"].get<double>() == st.omega);
  CHECK(j["periods_analysed"].get<int>() == st.periods);
  CHECK(j["analysis_window"][0].get<double>() == st.t_begin);
  CHECK(j["analysis_window"][1].get<double>() == st.t_end);
  CHECK(j["tip_amplitude_p2p"].get<double>() == st.tip_p2p);
  CHECK(j["tip_mean_y"].get<double>() == st.tip_mean_y);
  CHECK(j["Cp"].get<double>() == st.cp);
  CHECK(j["response_mode"].get<std::string>() == st.mode);
  return st;
}

} // namespace

TEST_SUITE("time_series") {
  TEST_CASE("flag_summary_stats gives summarize()'s flag statistics, bit for bit") {
    SUBCASE("a heaved cantilever: periodic, mode forced, Cp > 0") {
      Params p = validation::heave_case(3.3, 0.0, 16);
      p.run.t_end = 8.0;
      const auto st = check_same_as_summary(p);
      CHECK(st.periods >= 1);
      CHECK(st.cp > 0);
      CHECK(st.mode == "forced");
    }
    SUBCASE("a released cantilever in still air: free vibration, a mode by the rule") {
      Params p;
      p.flag.n_segments = 16;
      p.flag.orientation = Orientation::Regular;
      p.flag.initial.shape = ShapeKind::Loaded;
      p.flag.initial.amplitude = 0.05;
      p.flag.position = {0.0, 0.25}; // the mode rule judges the deflection from rest
      p.run.t_end = 6.0;
      p.run.sample_dt = 0.02;
      const auto st = check_same_as_summary(p);
      CHECK(st.periods >= 1); // the classify_mode path, with a period spread
      CHECK(st.mode != "forced");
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
