// The dominant-frequency estimator (src/analysis/spectrum.hpp).
#include <cmath>
#include <doctest/doctest.h>

#include "test_helpers.hpp"
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "analysis/spectrum.hpp"

using namespace piezoflag::analysis;

namespace {

constexpr double kPi = std::numbers::pi;

std::vector<double> tone(double omega, double dt, int n, double phase = 0.3, double amp = 1.0,
                         double mean = 0.0) {
  std::vector<double> y(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    y[std::size_t(k)] = mean + amp * std::sin(omega * k * dt + phase);
  return y;
}

} // namespace

TEST_SUITE("spectrum" * piezoflag::testing::unit) {
  TEST_CASE("a tone between bins is found far better than the bin width") {
    // 8.37 periods in the record: the tone sits between FFT bins on purpose.
    const double dt = 0.05, omega = 0.7314;
    const int n = int(std::round(8.37 * 2 * kPi / omega / dt));
    const auto y = tone(omega, dt, n, 0.3, 0.8, 0.25);
    const SpectralPeak pk = dominant_frequency(y, dt);
    INFO("omega = " << pk.omega << ", bin width = " << pk.bin_width);
    // A plain FFT could only say omega to +-bin/2 (about 0.044 here). The windowed-DTFT
    // maximum is biased only by the negative-frequency image's Hann tail, ~(bin/2omega)^3
    // relative: <1e-3 of the bin width is a strict bound with a margin.
    CHECK(std::abs(pk.omega - omega) < 1e-3 * pk.bin_width);
    CHECK(pk.magnitude == doctest::Approx(0.8).epsilon(0.02)); // Hann scalloping removed
    CHECK(pk.peak_fraction > 0.95);
  }

  TEST_CASE("the estimate converges as the record grows, and survives noise") {
    const double dt = 0.02, omega = 3.3;
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.05);
    double prev_err = 1e9;
    for (double periods : {4.3, 16.3, 64.3}) {
      const int n = int(periods * 2 * kPi / omega / dt);
      auto y = tone(omega, dt, n);
      for (double& v : y)
        v += noise(rng);
      const SpectralPeak pk = dominant_frequency(y, dt);
      const double err = std::abs(pk.omega - omega);
      INFO("periods " << periods << ": error " << err << ", bin " << pk.bin_width);
      // White noise of std 0.05 on a unit tone: the Cramer-Rao bound on omega is
      // ~ sqrt(24/n) sigma/(a T), far below 1% of the bin width at these n.
      CHECK(err < 0.01 * pk.bin_width);
      CHECK(err < 1.2 * prev_err + 1e-9); // no worse with a longer record
      prev_err = err;
    }
  }

  TEST_CASE("the larger of two tones wins, and a harmonic does not mislead") {
    const double dt = 0.05, w1 = 0.76;
    const int n = 4000;
    std::vector<double> y(n);
    for (int k = 0; k < n; ++k)
      y[k] = std::sin(w1 * k * dt) + 0.3 * std::sin(3 * w1 * k * dt + 1.0);
    const SpectralPeak pk = dominant_frequency(y, dt);
    CHECK(std::abs(pk.omega - w1) < 1e-3 * pk.bin_width);
    // The harmonic holds 0.09 / 1.09 of the variance: the fundamental's lobe the rest.
    CHECK(pk.peak_fraction == doctest::Approx(1.0 / 1.09).epsilon(0.03));
  }

  TEST_CASE("broadband noise has a small peak fraction; a constant has no peak") {
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<double> y(4096);
    for (double& v : y)
      v = noise(rng);
    // White noise spreads its power evenly: a 4-bin lobe holds ~4/2048 of it.
    CHECK(dominant_frequency(y, 0.01).peak_fraction < 0.05);
    const std::vector<double> c(100, 2.5);
    CHECK(dominant_frequency(c, 0.1).omega == 0.0);
  }

  TEST_CASE("the periodogram puts a tone's amplitude at its bin") {
    const double dt = 0.1;
    const int n = 1024;
    const double omega = 2 * kPi * 40.0 / (n * dt); // exactly on record bin 40
    const auto y = tone(omega, dt, n, 0.0, 2.0);
    const Periodogram pg = periodogram(y, dt, 1);
    std::size_t best = 1;
    for (std::size_t k = 1; k < pg.amplitude.size(); ++k)
      if (pg.amplitude[k] > pg.amplitude[best]) best = k;
    CHECK(pg.omega[best] == doctest::Approx(omega).epsilon(1e-12));
    CHECK(pg.amplitude[best] == doctest::Approx(2.0).epsilon(0.01));
  }

  TEST_CASE("resampling is exact on a linear signal; bad input throws") {
    const std::vector<double> t{0.0, 0.3, 1.0, 1.7, 2.0};
    std::vector<double> y;
    for (double v : t)
      y.push_back(2 * v - 1);
    const auto r = resample_uniform(t, y, 0.5, 2.0, 4);
    for (int k = 0; k < 4; ++k)
      CHECK(r[k] == doctest::Approx(2 * (0.5 + 0.5 * k) - 1).epsilon(1e-14));
    CHECK_THROWS_AS(resample_uniform(t, y, -0.1, 1.0, 4), std::invalid_argument);
    CHECK_THROWS_AS(dominant_frequency(std::vector<double>{1, 2, 3}, 0.1), std::invalid_argument);
    CHECK_THROWS_AS(dominant_frequency(std::vector<double>(10, 1.0), 0.0), std::invalid_argument);
    std::vector<double> bad(10, 1.0);
    bad[3] = std::nan("");
    CHECK_THROWS_AS(dominant_frequency(bad, 0.1), std::invalid_argument);
  }
}
