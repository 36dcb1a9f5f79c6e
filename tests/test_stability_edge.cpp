// The stability-edge warnings of a coupled case (config/run_budget.hpp): computed from the
// case file alone, before a run starts.

#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <string>
#include <vector>

#include "config.hpp"
#include "config/run_budget.hpp"
#include "drivers/fsi_driver.hpp"
#include "output/run_reader.hpp"

#include <cmath>
#include <filesystem>

using namespace piezoflag;

namespace {

const std::string kFlag = std::string(PIEZOFLAG_EXAMPLES_DIR) + "/inverted_piezo_flag_re200.toml";

bool any_contains(const std::vector<std::string>& w, const std::string& frag) {
  for (const std::string& s : w)
    if (s.find(frag) != std::string::npos) return true;
  return false;
}

} // namespace

TEST_SUITE("stability_edge" * piezoflag::testing::unit) {
  TEST_CASE("the paper's section 4 example is inside both ranges") {
    // CFL 0.8, h = 0.011: dt ~ 0.8 x 0.011 / 3.7 = 2.38e-3, |a| dt^2 = 1.13 (measured
    // stable); ds = 1/150 = 0.61 h.
    CHECK(stability_warnings(load_case(kFlag)).empty());
  }

  TEST_CASE("a gain five times larger is on the edge, with its numbers") {
    // |a| dt^2 = 1e6 x 2.378e-3^2 = 5.66 > 2.
    const auto w = stability_warnings(load_case(kFlag, {"coupling.feedback_a=-1e6"}));
    REQUIRE(w.size() == 1);
    CHECK(any_contains(w, "|coupling.feedback_a| dt^2 = 1e+06 x 0.00238^2 = 5.66 is above 2"));
  }

  TEST_CASE("a fixed fluid.dt is used as given") {
    // 2e5 x 0.004^2 = 3.2 (the measured runaway was at 3.6); 0.003 gives 1.8, no warning.
    CHECK(any_contains(stability_warnings(load_case(kFlag, {"fluid.dt=0.004"})),
                       "dt^2 = 200000 x 0.004^2 = 3.2 is above 2 (fluid.dt = 0.004)"));
    CHECK(stability_warnings(load_case(kFlag, {"fluid.dt=0.003"})).empty());
  }

  TEST_CASE("ds outside 0.5 h .. 2 h is warned about, both ways") {
    // N = 40: ds = 0.025 = 2.27 h; N = 200: 0.005 = 0.455 h; N = 60: 1.52 h is inside.
    const auto coarse = stability_warnings(load_case(kFlag, {"flag.n_segments=40"}));
    REQUIRE(coarse.size() == 1);
    CHECK(any_contains(coarse, "1 / 40 = 0.025 is 2.27 grid spacings h = 0.011"));
    const auto fine = stability_warnings(load_case(kFlag, {"flag.n_segments=200"}));
    REQUIRE(fine.size() == 1);
    CHECK(any_contains(fine, "is 0.455 grid spacings"));
    CHECK(stability_warnings(load_case(kFlag, {"flag.n_segments=60"})).empty());
  }

  TEST_CASE("edge retraction of a whole segment or more is warned about") {
    // ds = 1/150 = 0.606 h: 0.6 is inside, 0.75 leaves the end segments without a point.
    CHECK(stability_warnings(load_case(kFlag, {"coupling.edge_retraction=0.6"})).empty());
    const auto w = stability_warnings(load_case(kFlag, {"coupling.edge_retraction=0.75"}));
    REQUIRE(w.size() == 1);
    CHECK(any_contains(w, "edge_retraction below ds / h = 0.606"));
    // The fitted example holds 0.75 h back at ds = h.
    CHECK(stability_warnings(load_case(std::string(PIEZOFLAG_EXAMPLES_DIR) +
                                       "/inverted_piezo_flag_re200_fitted.toml"))
              .empty());
  }

  TEST_CASE("the edge met as the run goes warns when it was held, not when it was crossed briefly") {
    const Params p = load_case(kFlag);
    CouplingCost cost;
    cost.max_feedback_dt2 = 15.5, cost.max_feedback_dt2_at = 0.0088;
    // The example at CFL 0.8 to t = 40 (measured): 8% of its steps, most in the start-up,
    // and its results within 0.1% of the run held below the edge: no warning.
    cost.fluid_steps = 14900, cost.steps_above_feedback_edge = 1232;
    CHECK(running_edge_warning(p, cost, {}).empty());
    // The Huang flag at CFL 0.5 (955 of 1106 steps; its p2p came out 6% high) warns, with
    // the numbers; a closed box above the edge in every step too.
    cost.fluid_steps = 1106, cost.steps_above_feedback_edge = 955;
    const std::string w = running_edge_warning(p, cost, {});
    CHECK(w.find("955 of 1106 fluid steps") != std::string::npos);
    cost.fluid_steps = 36, cost.steps_above_feedback_edge = 36;
    CHECK_FALSE(running_edge_warning(p, cost, {}).empty());
    // Fewer than 20 steps are a start, whatever their share; a warning before the run
    // that named the gain is not repeated.
    cost.fluid_steps = 19, cost.steps_above_feedback_edge = 19;
    CHECK(running_edge_warning(p, cost, {}).empty());
    cost.fluid_steps = 36, cost.steps_above_feedback_edge = 36;
    CHECK(running_edge_warning(p, cost, {"stability edge: |coupling.feedback_a| dt^2 = 9"}).empty());
  }

  TEST_CASE("the example's crossings of the edge are harmless, as measured: no warning") {
    // docs/data/feedback_edge_section4.csv (scripts/feedback_edge_study.sh): the example
    // as shipped against the same case held below the edge, to t = 40.
    const auto file = std::filesystem::path(PIEZOFLAG_EXAMPLES_DIR).parent_path() / "docs" /
                      "data" / "feedback_edge_section4.csv";
    const output::TimeSeriesTable t = output::TimeSeriesTable::read(file);
    const auto& steps = t.column("fluid_steps");
    const auto& above = t.column("steps_above_edge");
    REQUIRE(t.rows() == 2);
    CHECK(above[1] == 0);          // the reference never crossed the edge
    CHECK(above[0] >= 20);         // the example did, in more than a start's few steps
    CHECK(above[0] / steps[0] < kEdgeFraction); // ... and the rule lets it pass
    // Within the sampling error of Cp, and 0.1% in omega and p2p.
    const auto& cp = t.column("cp");
    const auto& se = t.column("cp_stderr");
    CHECK(std::abs(cp[0] - cp[1]) < 2 * std::hypot(se[0], se[1]));
    CHECK(std::abs(t.column("omega")[0] / t.column("omega")[1] - 1) < 1e-3);
    CHECK(std::abs(t.column("p2p")[0] / t.column("p2p")[1] - 1) < 1e-3);
  }

  TEST_CASE("a structure-only case has no fluid step and no grid to warn about") {
    const std::string heave = std::string(PIEZOFLAG_EXAMPLES_DIR) + "/heave_cantilever_rc.toml";
    CHECK(stability_warnings(load_case(heave)).empty());
  }
}
