// Tests of the embedded Ghia, Ghia & Shin (1982) cavity tables (src/validation/ghia.*):
// the shape of each table, its boundary values, the extremes and single entries checked
// against the published tables, and the deviation helpers on synthetic profiles.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include "validation/ghia.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using namespace piezoflag::validation;

namespace {

constexpr std::size_t kPoints = 17; // rows of Tables I and II

/// Index of the smallest (or largest) value of a profile.
std::size_t argmin(const CentrelineProfile& p) {
  return static_cast<std::size_t>(std::ranges::min_element(p.value) - p.value.begin());
}
std::size_t argmax(const CentrelineProfile& p) {
  return static_cast<std::size_t>(std::ranges::max_element(p.value) - p.value.begin());
}

/// The value tabulated at coordinate c (exact match: the coordinates are data, not results).
double at(const CentrelineProfile& p, double c) {
  const auto it = std::ranges::find(p.coord, c);
  REQUIRE(it != p.coord.end());
  return p.value[static_cast<std::size_t>(it - p.coord.begin())];
}

/// Ghia et al. sample the 129 x 129 grid: every coordinate is some (k - 1)/128, printed to
/// four digits. A mistyped coordinate lands within 5e-5 of one only about 1 time in 80.
bool on_129_grid(double c) { return std::abs(std::round(c * 128) / 128 - c) <= 5e-5 + 1e-12; }

void check_shape(const CentrelineProfile& p) {
  REQUIRE(p.coord.size() == kPoints);
  REQUIRE(p.value.size() == kPoints);
  CHECK(std::ranges::is_sorted(p.coord));
  CHECK(std::ranges::adjacent_find(p.coord) == p.coord.end());
  CHECK(p.coord.front() == 0.0);
  CHECK(p.coord.back() == 1.0);
  for (const double c : p.coord)
    CHECK_MESSAGE(on_129_grid(c), "coord " << c);
}

} // namespace

TEST_SUITE("ghia" * piezoflag::testing::unit) {

  TEST_CASE("the tabulated Reynolds numbers are 100 and 1000") {
    CHECK(ghia1982_reynolds() == std::vector<int>{100, 1000});
  }

  TEST_CASE("each table has 17 distinct points on the 129-grid, from 0 to 1") {
    for (const int re : ghia1982_reynolds()) {
      CAPTURE(re);
      check_shape(ghia1982(re).u_vertical);
      check_shape(ghia1982(re).v_horizontal);
    }
  }

  TEST_CASE("both Reynolds numbers share the published coordinates") {
    const std::vector<double> y = {0.0000, 0.0547, 0.0625, 0.0703, 0.1016, 0.1719,
                                   0.2813, 0.4531, 0.5000, 0.6172, 0.7344, 0.8516,
                                   0.9531, 0.9609, 0.9688, 0.9766, 1.0000};
    const std::vector<double> x = {0.0000, 0.0625, 0.0703, 0.0781, 0.0938, 0.1563,
                                   0.2266, 0.2344, 0.5000, 0.8047, 0.8594, 0.9063,
                                   0.9453, 0.9531, 0.9609, 0.9688, 1.0000};
    for (const int re : ghia1982_reynolds()) {
      CAPTURE(re);
      CHECK(ghia1982(re).u_vertical.coord == y);
      CHECK(ghia1982(re).v_horizontal.coord == x);
    }
  }

  TEST_CASE("boundary values are the no-slip walls and the unit lid") {
    for (const int re : ghia1982_reynolds()) {
      CAPTURE(re);
      const GhiaTables& t = ghia1982(re);
      CHECK(t.u_vertical.value.front() == 0.0);   // u(y = 0): bottom wall
      CHECK(t.u_vertical.value.back() == 1.0);    // u(y = 1): lid
      CHECK(t.v_horizontal.value.front() == 0.0); // v(x = 0): left wall
      CHECK(t.v_horizontal.value.back() == 0.0);  // v(x = 1): right wall
    }
  }

  TEST_CASE("Re = 100 extremes match Tables I and II") {
    const GhiaTables& t = ghia1982(100);
    CHECK(t.u_vertical.value[argmin(t.u_vertical)] == -0.21090);
    CHECK(t.u_vertical.coord[argmin(t.u_vertical)] == 0.4531);
    CHECK(t.v_horizontal.value[argmax(t.v_horizontal)] == 0.17527);
    CHECK(t.v_horizontal.coord[argmax(t.v_horizontal)] == 0.2344);
    CHECK(t.v_horizontal.value[argmin(t.v_horizontal)] == -0.24533);
    CHECK(t.v_horizontal.coord[argmin(t.v_horizontal)] == 0.8047);
  }

  TEST_CASE("Re = 1000 extremes match Tables I and II") {
    const GhiaTables& t = ghia1982(1000);
    CHECK(t.u_vertical.value[argmin(t.u_vertical)] == -0.38289);
    CHECK(t.u_vertical.coord[argmin(t.u_vertical)] == 0.1719);
    CHECK(t.v_horizontal.value[argmax(t.v_horizontal)] == 0.37095);
    CHECK(t.v_horizontal.coord[argmax(t.v_horizontal)] == 0.1563);
    CHECK(t.v_horizontal.value[argmin(t.v_horizontal)] == -0.51550);
    CHECK(t.v_horizontal.coord[argmin(t.v_horizontal)] == 0.9063);
  }

  TEST_CASE("entries where public transcriptions disagree hold the majority reading") {
    // PetIBM's cavity-GGS82.txt reads 0.02426 here; others read -0.51500 at x = 0.9063.
    CHECK(at(ghia1982(1000).v_horizontal, 0.5) == 0.02526);
    CHECK(at(ghia1982(1000).v_horizontal, 0.9063) == -0.51550);
    // Spot checks next to the lid, where the profiles are steepest.
    CHECK(at(ghia1982(100).u_vertical, 0.9766) == 0.84123);
    CHECK(at(ghia1982(1000).u_vertical, 0.9766) == 0.65928);
  }

  TEST_CASE("an untabulated Reynolds number is refused, naming the tabulated ones") {
    for (const int re : {0, 400, -100, 10000}) {
      CAPTURE(re);
      CHECK_THROWS_AS(ghia1982(re), std::invalid_argument);
      try {
        ghia1982(re);
      } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        CHECK(msg.find("100, 1000") != std::string::npos);
        CHECK(msg.find(std::to_string(re)) != std::string::npos);
      }
    }
  }

  TEST_CASE("the embedded CSV carries its citation") {
    const auto text = ghia1982_csv_text();
    CHECK(text.find("Ghia") != std::string_view::npos);
    CHECK(text.find("Journal of Computational Physics 48(3), 387-411") != std::string_view::npos);
    CHECK(text.find("table,re,coord,value") != std::string_view::npos);
  }

  TEST_CASE("repeated calls return the same parsed tables") {
    CHECK(&ghia1982(100) == &ghia1982(100));
    CHECK(&ghia1982(100) != &ghia1982(1000));
  }

  TEST_CASE("max_deviation of the table against itself is zero") {
    const CentrelineProfile& ref = ghia1982(1000).u_vertical;
    const auto exact = [&](double y) { return at(ref, y); };
    CHECK(max_deviation(ref, exact) == 0.0);
  }

  TEST_CASE("max_deviation and worst_deviation on a synthetic profile") {
    const CentrelineProfile ref{{0.0, 0.25, 0.5, 1.0}, {0.0, 1.0, 2.0, 3.0}};
    // computed = value + error, errors 0.1, -0.4, 0.2, 0 at the four points
    const auto computed = [](double c) {
      if (c == 0.0) return 0.1;
      if (c == 0.25) return 0.6;
      if (c == 0.5) return 2.2;
      return 3.0;
    };
    CHECK(max_deviation(ref, computed) == doctest::Approx(0.4));
    const WorstDeviation w = worst_deviation(ref, computed);
    CHECK(w.deviation == doctest::Approx(0.4));
    CHECK(w.coord == 0.25);

    // A constant offset is seen everywhere; ties go to the first point. (The offset is a
    // power of two, so every difference is exact and the tie is real.)
    const auto offset = [&](double c) { return at(ref, c) - 0.25; };
    CHECK(worst_deviation(ref, offset).deviation == 0.25);
    CHECK(worst_deviation(ref, offset).coord == 0.0);
  }

  TEST_CASE("max_deviation against a smooth function at the Re = 100 points") {
    const CentrelineProfile& ref = ghia1982(100).u_vertical;
    // computed(y) = y; the expected worst point is found by a plain loop over the table.
    double expected = 0, where = 0;
    for (std::size_t k = 0; k < ref.coord.size(); ++k) {
      const double d = std::abs(ref.coord[k] - ref.value[k]);
      if (d > expected) expected = d, where = ref.coord[k];
    }
    const WorstDeviation w = worst_deviation(ref, [](double y) { return y; });
    CHECK(w.deviation == expected);
    CHECK(w.coord == where);
    CHECK(w.coord == 0.6172); // 0.6172 + 0.13641
  }

  TEST_CASE("a NaN from the computed profile makes the deviation NaN") {
    const CentrelineProfile& ref = ghia1982(100).v_horizontal;
    const auto broken = [](double x) {
      return x == 0.5 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    };
    const WorstDeviation w = worst_deviation(ref, broken);
    CHECK(std::isnan(w.deviation));
    CHECK(w.coord == 0.5);
    CHECK(std::isnan(max_deviation(ref, broken)));
  }

  TEST_CASE("max_deviation refuses an empty or ragged reference") {
    const auto zero = [](double) { return 0.0; };
    CHECK_THROWS_AS(max_deviation(CentrelineProfile{}, zero), std::invalid_argument);
    CHECK_THROWS_AS(max_deviation(CentrelineProfile{{0.0, 1.0}, {0.0}}, zero),
                    std::invalid_argument);
  }

} // TEST_SUITE("ghia")
