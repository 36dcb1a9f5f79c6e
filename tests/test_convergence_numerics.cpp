// Observed order, Richardson extrapolation and the GCI (analysis/convergence.hpp) against
// made-up sequences f(h) = a + c h^p whose answers are known exactly.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <stdexcept>

#include "analysis/convergence.hpp"

using namespace piezoflag::analysis;

namespace {
double power_law(double a, double c, double p, double h) { return a + c * std::pow(h, p); }
} // namespace

TEST_SUITE("convergence_numerics" * piezoflag::testing::unit) {
  TEST_CASE("two levels with an assumed order: Richardson exact for f = f0 + c h^p") {
    // f = 0.0694 - 3 h^1.69 at h = 0.02 and 0.0156 (a map's two grids): the extrapolation
    // recovers f0 to rounding, and the band is 3 times the distance to it.
    const double p = 1.69;
    auto f = [&](double h) { return 0.0694 - 3 * std::pow(h, p); };
    const ConvergenceEstimate e = two_level_estimate(0.0156, f(0.0156), 0.02, f(0.02), p);
    CHECK(e.kind == ConvergenceKind::Monotone);
    CHECK(*e.extrapolated == doctest::Approx(0.0694).epsilon(1e-12));
    CHECK(*e.band == doctest::Approx(3 * (0.0694 - f(0.0156))).epsilon(1e-9));
    CHECK_THROWS_AS(two_level_estimate(0.02, 1, 0.0156, 1, p), std::invalid_argument);
    CHECK_THROWS_AS(two_level_estimate(0.0156, 1, 0.02, 1, 0), std::invalid_argument);
  }

  TEST_CASE("a + c h^p with unequal ratios: order p, the limit a, a band of 1.25 |f1 - a|") {
    const double a = 0.748, c = -0.9, p = 1.5;
    // Ratios 1.4 and 1.5: the order needs Celik's fixed point, not the log of the ratio.
    const double h1 = 0.01, h2 = 0.014, h3 = 0.021;
    const ConvergenceEstimate e = three_level_estimate(
        h1, power_law(a, c, p, h1), h2, power_law(a, c, p, h2), h3, power_law(a, c, p, h3));
    CHECK(e.kind == ConvergenceKind::Monotone);
    REQUIRE(e.order);
    CHECK(*e.order == doctest::Approx(p).epsilon(1e-9));
    REQUIRE(e.extrapolated);
    CHECK(*e.extrapolated == doctest::Approx(a).epsilon(1e-12));
    // For an exact power law |e21| / (r21^p - 1) is exactly the fine value's error.
    REQUIRE(e.band);
    CHECK(*e.band == doctest::Approx(1.25 * std::abs(power_law(a, c, p, h1) - a)).epsilon(1e-9));
    CHECK(e.ratio_of_differences > 0);
    CHECK(e.ratio_of_differences < 1);
    REQUIRE(e.gci_fine);
    CHECK(*e.gci_fine == doctest::Approx(*e.band / std::abs(power_law(a, c, p, h1))));
  }

  TEST_CASE("a fine pair refined more than the coarse one: R above 1 is still convergence") {
    // The accuracy study's bspline3 series: h = 0.0078, 0.0156, 0.02 (ratios 2 and 1.28).
    const double a = 0.7473, c = -3.0, p = 1.7;
    const double h1 = 0.0078, h2 = 0.0156, h3 = 0.02;
    const ConvergenceEstimate e = three_level_estimate(
        h1, power_law(a, c, p, h1), h2, power_law(a, c, p, h2), h3, power_law(a, c, p, h3));
    // R = (2^1.7 - 1) / (2^1.7 (1.282^1.7 - 1)) = 1.33, under ln 2 / ln 1.282 = 2.79.
    CHECK(e.ratio_of_differences > 1.2);
    CHECK(e.kind == ConvergenceKind::Monotone);
    REQUIRE(e.order);
    CHECK(*e.order == doctest::Approx(p).epsilon(1e-9));
    CHECK(*e.extrapolated == doctest::Approx(a).epsilon(1e-12));
    // Growing errors with the same ratios stay divergent: R beyond the bound.
    const ConvergenceEstimate g = three_level_estimate(h1, 1 + 1 / h1, h2, 1 + 1 / h2, h3, 1 + 1 / h3);
    CHECK(g.kind == ConvergenceKind::Divergent);
  }

  TEST_CASE("second order with ratio 2: R = 1/4") {
    const ConvergenceEstimate e = three_level_estimate(1, 1 + 3, 2, 1 + 12, 4, 1 + 48);
    CHECK(e.kind == ConvergenceKind::Monotone);
    CHECK(e.ratio_of_differences == doctest::Approx(0.25));
    CHECK(*e.order == doctest::Approx(2.0));
    CHECK(*e.extrapolated == doctest::Approx(1.0));
  }

  TEST_CASE("alternating errors are oscillatory: no extrapolation, the half range as the band") {
    const double a = 2.0, c = 0.3, p = 2;
    const double f1 = a + c * 0.1 * 0.1, f2 = a - c * 0.2 * 0.2, f3 = a + c * 0.4 * 0.4;
    const ConvergenceEstimate e = three_level_estimate(0.1, f1, 0.2, f2, 0.4, f3);
    CHECK(e.kind == ConvergenceKind::Oscillatory);
    CHECK(e.ratio_of_differences < 0);
    CHECK(e.ratio_of_differences > -1);
    CHECK_FALSE(e.extrapolated);
    REQUIRE(e.band);
    CHECK(*e.band == doctest::Approx(1.25 * 0.5 * (f3 - f2)));
    CHECK(to_string(e.kind) == "oscillatory");
  }

  TEST_CASE("errors that grow under refinement are divergent: no order, no band") {
    const double f1 = 1 + 1 / 0.1, f2 = 1 + 1 / 0.2, f3 = 1 + 1 / 0.4; // a + c h^-1
    const ConvergenceEstimate e = three_level_estimate(0.1, f1, 0.2, f2, 0.4, f3);
    CHECK(e.kind == ConvergenceKind::Divergent);
    CHECK(e.ratio_of_differences == doctest::Approx(2.0));
    CHECK_FALSE(e.order);
    CHECK_FALSE(e.extrapolated);
    CHECK_FALSE(e.band);
    // Alternating and growing: divergent too.
    const ConvergenceEstimate o = three_level_estimate(0.1, 1.3, 0.2, 0.8, 0.4, 1.1);
    CHECK(o.kind == ConvergenceKind::Divergent);
    CHECK(o.ratio_of_differences < -1);
  }

  TEST_CASE("a quantity that does not change is exact; bad spacings are refused") {
    const ConvergenceEstimate e = three_level_estimate(0.1, 3.3, 0.2, 3.3, 0.4, 3.3);
    CHECK(e.kind == ConvergenceKind::Exact);
    CHECK(*e.extrapolated == 3.3);
    CHECK(*e.band == 0.0);
    CHECK_THROWS_AS(three_level_estimate(0.2, 1, 0.1, 1, 0.4, 1), std::invalid_argument);
    CHECK_THROWS_AS(three_level_estimate(0.1, 1, 0.1, 1, 0.4, 1), std::invalid_argument);
  }
}
