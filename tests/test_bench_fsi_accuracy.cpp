// The accuracy column of `bench fsi` (src/bench/bench_fsi.*): which value each setting's
// error is measured against.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <tuple>

#include "bench/bench_fsi.hpp"
#include "config.hpp"
#include "piezoflag/errors.hpp"
#include "piezoflag/fluid_model.hpp"
#include "validation/fsi_cases.hpp"

using namespace piezoflag;

TEST_SUITE("bench_fsi_accuracy" * piezoflag::testing::unit) {
  TEST_CASE("three CFLs converging as cfl^p: the Richardson value, whatever their order") {
    // omega = 0.748 - 0.05 cfl^2 (an exact second-order step error), CFLs out of order.
    const std::vector<double> cfl{0.8, 0.3, 0.5};
    std::vector<double> v;
    for (double c : cfl)
      v.push_back(0.748 - 0.05 * c * c);
    const AccuracyReference r = accuracy_reference(cfl, v, 0.7);
    CHECK(r.value == doctest::Approx(0.748).epsilon(1e-12));
    CHECK(r.source.find("Richardson") != std::string::npos);
    CHECK(r.source.find("p = 2.00") != std::string::npos);
  }

  TEST_CASE("no monotone sequence: the dt 2e-4 run, else the smallest CFL") {
    const std::vector<double> cfl{0.3, 0.5, 0.8};
    const std::vector<double> oscillating{1.00, 1.02, 0.99}; // R = -0.67
    AccuracyReference r = accuracy_reference(cfl, oscillating, 1.005);
    CHECK(r.value == 1.005);
    CHECK(r.source == "dt 2e-4");
    r = accuracy_reference(cfl, oscillating, std::nullopt);
    CHECK(r.value == 1.00);
    CHECK(r.source == "finest setting");
    // Monotone but with an implausible order (differences nearly equal: p ~ 0.03, as
    // measured for Cp over too short a window; here R = 0.97, p ~ 0.08): not extrapolated.
    r = accuracy_reference(cfl, {0.061421, 0.061391, 0.061360}, std::nullopt); // R = 0.97
    CHECK(r.value == 0.061421);
    CHECK(r.source == "finest setting");
    // Two settings (the default --cfl 0.5,0.8): too few for Richardson.
    r = accuracy_reference({0.8, 0.5}, {1.1, 1.05}, std::nullopt);
    CHECK(r.value == 1.05);
  }

  TEST_CASE("grid spacings converging as h^p: the Richardson value in h, with its band") {
    // omega = 0.7473 - c h^1.7 on the fitted family's spacings, out of order; the
    // coarsest (0.02) is not among the three finest and must not enter the estimate.
    const std::vector<double> h{0.0156, 0.0078, 0.02, 0.011};
    std::vector<double> v;
    for (double x : h)
      v.push_back(0.7473 - 1.2 * std::pow(x, 1.7) + (x == 0.02 ? 0.01 : 0.0));
    const AccuracyReference r = grid_reference(h, v);
    CHECK(r.value == doctest::Approx(0.7473).epsilon(1e-9));
    CHECK(r.source == "Richardson in h, p = 1.70");
    REQUIRE(r.band.has_value());
    // Roache's band of the finest: Fs |f1 - f2| / (r^p - 1) with Fs = 1.25.
    const double f1 = v[1], f2 = v[3], rp = std::pow(0.011 / 0.0078, 1.7);
    CHECK(*r.band == doctest::Approx(1.25 * std::abs(f1 - f2) / (rp - 1)).epsilon(1e-6));
  }

  TEST_CASE("grids that do not converge monotonically: the finest run, no band") {
    const AccuracyReference r = grid_reference({0.02, 0.0156, 0.011}, {0.70, 0.72, 0.71});
    CHECK(r.value == 0.71);
    CHECK(r.source == "finest setting");
    CHECK_FALSE(r.band.has_value());
  }

  TEST_CASE("grid settings: paper:H, fitted:H and retracted:H, anything else refused with the rule") {
    const GridSetting g = parse_grid_setting("fitted:0.0078");
    CHECK(g.family == "fitted");
    CHECK(g.h == 0.0078);
    CHECK(parse_grid_setting("paper:0.011").family == "paper");
    CHECK(parse_grid_setting("retracted:0.0078").family == "retracted");
    CHECK(g.label() == "fitted");
    // An outer stretching bound other than the default is its own family for Richardson.
    const GridSetting s = parse_grid_setting("fitted:0.011:1.2");
    CHECK(s.h == 0.011);
    CHECK(s.max_stretch == 1.2);
    CHECK(s.label() == "fitted:1.2");
    for (const char* bad : {"fitted", "coarse:0.02", "paper:0.5", "paper:0.02x", "paper:", "paper:0",
                            "fitted:0.01:1.3", "fitted:0.01:1", "fitted:0.01:x"})
      CHECK_THROWS_WITH_AS(parse_grid_setting(bad),
                           doctest::Contains("expected paper:H, fitted:H or"), InputError);
  }

  TEST_CASE("the fitted setting: the figure sweeps' grid, kernel and ds = h") {
    // examples/inverted_piezo_flag_re200_fitted.toml has 375 x 356 cells at h = 0.0078 and
    // the figure sweeps 190 x 180 at h = 0.02: the helper must give the same grids, with
    // an even count across y (the pressure solve's mirror symmetry).
    for (const auto& [h, nx, ny, n] : {std::tuple{0.02, 190, 180, 50}, std::tuple{0.0078, 375, 356, 128},
                                       std::tuple{0.0156, 226, 214, 64}}) {
      Params p = validation::piezo_flag_case(0.25, 0.9, 0.3, 0.0, h, 80, 1.0);
      validation::use_fitted_grid(p, h);
      CHECK(p.fluid.ns.x.cells == nx);
      CHECK(p.fluid.ns.y.cells == ny);
      CHECK(p.flag.n_segments == n);
      CHECK(p.coupling.kernel == "bspline3");
      CHECK(p.fluid.ns.x.uniform == std::array<double, 2>{-0.3, 1.8});
      CHECK(p.fluid.ns.y.uniform == std::array<double, 2>{-1.0, 1.0});
      CHECK(make_fluid_model(p.fluid)->pressure_mirrored());
      CHECK(p.coupling.edge_retraction == 0.0);
      // The retracted setting is the same grid with the fitted example's retraction.
      Params r = validation::piezo_flag_case(0.25, 0.9, 0.3, 0.0, h, 80, 1.0);
      validation::use_retracted_grid(r, h);
      CHECK(r.fluid.ns.y.cells == ny);
      CHECK(r.coupling.edge_retraction == validation::kFittedEdgeRetraction);
    }
    // The fitted example is the retracted setting at h = 0.0078.
    const Params ex = load_case(std::string(PIEZOFLAG_EXAMPLES_DIR) +
                                "/inverted_piezo_flag_re200_fitted.toml");
    CHECK(ex.coupling.edge_retraction == validation::kFittedEdgeRetraction);
    CHECK(ex.coupling.kernel == "bspline3");
  }

  TEST_CASE("a window's rates over whole periods, not an odd count of unequal halves") {
    // y = sin(w t) + 0.4 cos(2 w t): the halves above and below the mean differ. Power
    // 1 + cos(2 w t) (mean 1 over whole periods and over whole half periods alike).
    const double w = 0.74;
    std::vector<double> t, y, wr;
    for (double s = 0; s <= 4.4 * std::numbers::pi / w; s += 1e-3) { // 4.4 half periods
      t.push_back(s);
      y.push_back(std::sin(w * s) + 0.4 * std::cos(2 * w * s));
      wr.push_back(s + std::sin(2 * w * s) / (2 * w));
    }
    const WindowRates r = window_rates(t, y, wr);
    CHECK(r.half_periods == 2);
    CHECK(r.omega == doctest::Approx(w).epsilon(2e-3));
    CHECK(r.cp == doctest::Approx(1.0).epsilon(2e-3));
    // The three half periods an odd count would use give a frequency several % off.
    std::vector<double> cross;
    double mean = 0;
    for (double v : y)
      mean += v / double(y.size());
    for (std::size_t k = 1; k < t.size(); ++k)
      if ((y[k - 1] - mean) * (y[k] - mean) < 0) cross.push_back(t[k]);
    REQUIRE(cross.size() == 4);
    CHECK(std::abs(std::numbers::pi * 3 / (cross[3] - cross[0]) / w - 1) > 0.03);
  }
}
