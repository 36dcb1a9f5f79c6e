// Tests of src/analysis/time_series.*: frequency and amplitude from coarse, noisy,
// non-uniform samples; window averages of cumulative integrals; mode classification.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include "analysis/response_mode.hpp"
#include "analysis/time_series.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

using namespace piezoflag::analysis;

namespace {

constexpr double pi = std::numbers::pi;

/// Sample times on [0, t_end] with spacing dt, each moved by up to +-jitter*dt.
std::vector<double> sample_times(double t_end, double dt, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<double> t;
  for (int i = 0; i * dt <= t_end; ++i)
    t.push_back(i == 0 ? 0.0 : (i + u(rng)) * dt);
  return t;
}

template <class F> std::vector<double> sample(const std::vector<double>& t, F f) {
  std::vector<double> y;
  for (double tt : t)
    y.push_back(f(tt));
  return y;
}

} // namespace

TEST_SUITE("time_series" * piezoflag::testing::unit) {

  TEST_CASE("coarse sine with a transient: omega to 1e-4, p2p and mean to 1e-3") {
    // ~20 samples per period (20.37, so that the sampling phase differs from crossing to
    // crossing and interpolation errors do not cancel), 100 periods, random phase, uniform
    // and jittered times. An FFT of the analysed half would resolve omega only to
    // 2 pi / T, i.e. 2e-2 relative; measured here: 2e-6.
    const double omega = 2.7, T = 2 * pi / omega, amp = 1.2, offset = 0.3;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> phase(0, 2 * pi);
    for (double jitter : {0.0, 0.3}) {
      for (int trial = 0; trial < 20; ++trial) {
        const double ph = phase(rng);
        const auto t = sample_times(100 * T, T / 20.37, jitter, 100 + trial);
        // the transient has decayed to e^-39 by the end of the skipped half
        const auto y = sample(t, [&](double tt) {
          return offset + amp * std::sin(omega * tt + ph) +
                 0.8 * std::exp(-tt / 3) * std::sin(5.1 * tt);
        });
        const PeriodicStats st = periodic_stats(t, y);
        CHECK(st.omega == doctest::Approx(omega).epsilon(1e-4).scale(0));
        // 50 periods analysed; the first and last crossing may each be lost to arming
        CHECK(st.periods >= 47);
        CHECK(st.periods <= 49);
        CHECK(st.t_begin >= 50 * T - T / 20);
        CHECK(st.t_begin < 52 * T); // the first crossing may be lost to arming
        CHECK(st.t_end - st.t_begin == doctest::Approx(st.periods * T).epsilon(1e-4).scale(0));
        // over 50 incommensurate periods some sample lands near a peak (measured 2e-7);
        // the parabola covers commensurate sampling (next test case)
        CHECK(st.p2p == doctest::Approx(2 * amp).epsilon(1e-3).scale(0));
        CHECK(std::abs(st.mean - offset) < 1e-3 * amp);
        CHECK(st.period_spread < 1e-3);
      }
    }
  }

  TEST_CASE("p2p: peaks that fall between samples are recovered by the parabola") {
    // Commensurate sampling, 20 per period, peaks and troughs exactly midway between
    // samples: the sample extremes are cos(pi/20) = 0.9877 A, 1.2% short in p2p. The
    // parabola through the (asymmetric) three samples at a peak errs at third order in
    // omega dt: measured 2.3e-4 A.
    const double omega = 1.7, T = 2 * pi / omega;
    const auto t = sample_times(30 * T, T / 20, 0.0, 0);
    const auto y = sample(t, [&](double tt) { return std::sin(omega * tt + pi / 20); });
    const PeriodicStats st = periodic_stats(t, y);
    double sample_p2p = 0;
    for (std::size_t i = t.size() / 2; i < t.size(); ++i)
      sample_p2p = std::max(sample_p2p, 2 * std::abs(y[i]));
    CHECK(sample_p2p < 2 * 0.988);
    CHECK(st.p2p == doctest::Approx(2.0).epsilon(5e-4).scale(0));
  }

  TEST_CASE("noise does not make spurious crossings") {
    // 200 samples per period, uniform noise +-8% of the amplitude: the level is passed
    // several times per crossing, the hysteresis band (+-5% of p2p ~ +-11% of A) is not.
    const double omega = 1.3, T = 2 * pi / omega;
    const auto t = sample_times(60 * T, T / 200, 0.0, 1);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> noise(-0.08, 0.08);
    const auto y = sample(t, [&](double tt) { return std::sin(omega * tt + 0.4) + noise(rng); });
    const PeriodicStats st = periodic_stats(t, y);
    CHECK(st.periods >= 29);
    CHECK(st.periods <= 30);
    // crossing-time jitter <= 0.08 / omega at each end, over ~29 periods: ~ 9e-4 relative
    CHECK(st.omega == doctest::Approx(omega).epsilon(2e-3).scale(0));
    CHECK(st.period_spread < 0.03);
    // without hysteresis the same signal counts many spurious crossings
    const PeriodicStats raw = periodic_stats(t, y, 0.5, 0.0);
    CHECK(raw.periods > st.periods + 10);
  }

  TEST_CASE("irregular periods show in period_spread") {
    // phase rises by 2 pi over cycles of random duration in [0.8, 1.2]: spread = 0.4/sqrt(12)
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> dur(0.8, 1.2);
    std::vector<double> edges{0.0};
    for (int k = 0; k < 400; ++k)
      edges.push_back(edges.back() + dur(rng));
    std::vector<double> t, y;
    std::size_t k = 0;
    for (double tt = 0; tt < edges.back(); tt += 0.01) {
      while (edges[k + 1] < tt)
        ++k;
      t.push_back(tt);
      y.push_back(std::sin(2 * pi * (k + (tt - edges[k]) / (edges[k + 1] - edges[k]))));
    }
    const PeriodicStats st = periodic_stats(t, y);
    CHECK(st.period_spread == doctest::Approx(0.4 / std::sqrt(12.0)).epsilon(0.25).scale(0));
  }

  TEST_CASE("window average of a cumulative integral equals the exact mean power") {
    // P(t) = 0.7 + 0.5 sin^2(w t + 0.3) + 0.2 cos(w t), mean 0.95; C = integral of P, exact.
    const double omega = 3.1, T = 2 * pi / omega, dt = T / 20;
    const auto t = sample_times(80 * T, dt, 0.2, 5);
    const auto C = sample(t, [&](double tt) {
      return 0.7 * tt +
             0.5 * (tt / 2 - (std::sin(2 * (omega * tt + 0.3)) - std::sin(0.6)) / (4 * omega)) +
             0.2 * std::sin(omega * tt) / omega;
    });
    const auto tip = sample(t, [&](double tt) { return 0.4 * std::sin(omega * tt + 1.1); });
    const PeriodicStats st = periodic_stats(t, tip);
    REQUIRE(st.periods >= 39);
    const double cp = window_average_rate(t, C, st.t_begin, st.t_end);
    // linear interpolation of C at each end errs by <= max|P'| dt^2 / 8 (max|P'| <= 0.7 w)
    const double bound = 2 * 0.7 * omega * (1.2 * dt) * (1.2 * dt) / 8 / (st.t_end - st.t_begin);
    CHECK(std::abs(cp - 0.95) < bound + 1e-6);
    CHECK(bound < 2e-4);
    // a window a quarter period short of whole periods is visibly off
    const double off = window_average_rate(t, C, st.t_begin, st.t_end - 0.25 * T);
    CHECK(std::abs(off - 0.95) > 3 * bound); // measured 6.3e-4; the whole-period window 6.5e-6
    // at sample times it is the exact difference quotient
    CHECK(window_average_rate(t, C, t[3], t[50]) ==
          doctest::Approx((C[50] - C[3]) / (t[50] - t[3])).epsilon(1e-14).scale(0));
  }

  TEST_CASE("fewer than two crossings: statistics over the analysed part") {
    const auto t = sample_times(10.0, 0.01, 0.0, 0);
    const auto y = sample(t, [](double tt) { return 2.0 * tt - 1.0; });
    const PeriodicStats st = periodic_stats(t, y, 0.5);
    CHECK(st.periods == 0);
    CHECK(st.omega == 0.0);
    CHECK(st.t_begin == doctest::Approx(5.0));
    CHECK(st.t_end == doctest::Approx(10.0));
    CHECK(st.p2p == doctest::Approx(10.0));
    CHECK(st.mean == doctest::Approx(14.0)); // the ramp's mean over [5, 10]
  }

  TEST_CASE("classification of synthetic histories") {
    const double omega = 2.0, T = 2 * pi / omega;
    const auto t = sample_times(40 * T, T / 25, 0.0, 0);
    auto classify = [&](auto f) {
      const auto y = sample(t, f);
      const PeriodicStats st = periodic_stats(t, y);
      ModeInputs in;
      in.periods = st.periods;
      in.p2p = st.p2p;
      in.mean = st.mean;
      in.period_spread = st.period_spread;
      return classify_mode(in);
    };
    CHECK(classify([](double tt) { return 1e-3 * std::exp(-0.1 * tt) * std::sin(3 * tt); }) ==
          "straight");
    CHECK(classify([](double tt) { return 0.05 * (1 - std::exp(-tt)); }) == "small-deflection");
    // tiny ripple: periods > 0 but p2p below the flutter threshold -> static
    CHECK(classify([](double tt) { return -0.7 + 1e-3 * std::sin(5 * tt); }) == "large-deflection");
    CHECK(classify([&](double tt) { return 0.02 + 0.5 * std::sin(omega * tt); }) ==
          "symmetric-flutter");
    CHECK(classify([&](double tt) { return 0.6 + 0.2 * std::sin(omega * tt); }) ==
          "asymmetric-flutter");
    CHECK(classify([&](double tt) { return -0.6 + 0.2 * std::sin(omega * tt); }) ==
          "asymmetric-flutter");
    // a period that wanders by +-30%: irregular
    CHECK(classify([&](double tt) { return 0.5 * std::sin(omega * tt + 3 * std::sin(0.3 * tt)); }) ==
          "irregular");
  }

  TEST_CASE("the thresholds of the documented rule") {
    const ModeThresholds th;
    ModeInputs s;
    s.periods = 10;
    s.p2p = 0.99 * th.flutter_p2p;
    s.mean = 1.01 * th.large_deflection;
    CHECK(classify_mode(s) == "large-deflection");
    s.mean = -0.99 * th.large_deflection;
    CHECK(classify_mode(s) == "small-deflection");
    s.mean = 0.99 * th.straight;
    CHECK(classify_mode(s) == "straight");
    s.p2p = 1.01 * th.flutter_p2p;
    s.mean = 0.99 * th.symmetric_mean * s.p2p / 2;
    CHECK(classify_mode(s) == "symmetric-flutter");
    s.mean = -1.01 * th.symmetric_mean * s.p2p / 2;
    CHECK(classify_mode(s) == "asymmetric-flutter");
    s.period_spread = 1.01 * th.irregular_spread;
    CHECK(classify_mode(s) == "irregular");
    s.period_spread = 0;
    s.peak_fraction = 0.99 * th.irregular_peak_fraction;
    CHECK(classify_mode(s) == "irregular");
    s.peak_fraction = 1;
    s.periods = 1; // moving, but fewer than two whole periods: no period found
    s.mean = 0.3;
    CHECK(classify_mode(s) == "irregular");
    s.p2p = 0.99 * th.flutter_p2p; // ... unless it hardly moves: static
    CHECK(classify_mode(s) == "small-deflection");
  }

  TEST_CASE("time_series: bad input is rejected") {
    const std::vector<double> t{0, 1, 2}, y{0, 1, 0}, bad_t{0, 2, 1}, short_y{0, 1};
    CHECK_THROWS_AS(periodic_stats(t, short_y), std::invalid_argument);
    CHECK_THROWS_AS(periodic_stats(bad_t, y), std::invalid_argument);
    CHECK_THROWS_AS(periodic_stats(t, y, 1.0), std::invalid_argument);
    CHECK_THROWS_AS(window_average_rate(t, y, 1.5, 1.0), std::invalid_argument);
    CHECK_THROWS_AS(window_average_rate(t, y, -0.1, 1.0), std::invalid_argument);
    ModeInputs s;
    s.p2p = NAN;
    CHECK_THROWS_AS(classify_mode(s), std::invalid_argument);
  }

} // TEST_SUITE("time_series")
