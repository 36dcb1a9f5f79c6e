// Tests of src/analysis/dmd.*: exact DMD of synthetic curvature fields (frequencies, growth
// rates, amplitudes, noise), the n-independent amplitude normalization, and the per-mode
// power checked against the circuit ODE integrated in time (RK4), for RC and RLC.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include "analysis/dmd.hpp"
#include "piezoflag/errors.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

using namespace piezoflag::analysis;
using piezoflag::InputError;

namespace {

using cplx = std::complex<double>;
constexpr double pi = std::numbers::pi;

/// A real oscillation Re(C(s) e^{(growth + i omega) t}).
struct Wave {
  double omega;
  double growth;
  std::function<cplx(double)> shape;
};

/// Snapshots (points x times) of mean(s) + sum of waves at s_i, t_k = k dt.
Eigen::MatrixXd sample_field(const std::vector<double>& s, double dt, int m,
                             const std::function<double(double)>& mean,
                             const std::vector<Wave>& waves) {
  Eigen::MatrixXd x(static_cast<long>(s.size()), m);
  for (int k = 0; k < m; ++k)
    for (std::size_t i = 0; i < s.size(); ++i) {
      double v = mean ? mean(s[i]) : 0.0;
      for (const Wave& w : waves)
        v += (w.shape(s[i]) * std::exp(cplx(w.growth, w.omega) * (k * dt))).real();
      x(static_cast<long>(i), k) = v;
    }
  return x;
}

/// s_i = (i + offset) / n, i = 1..n for offset 0 (the paper's s_i = i ds, B2).
std::vector<double> points(int n, double offset = 0.0) {
  std::vector<double> s;
  for (int i = 1; i <= n; ++i)
    s.push_back((i + offset) / n);
  return s;
}

/// The samples of a wave's complex shape C(s_i).
Eigen::VectorXcd shape_vector(const Wave& w, const std::vector<double>& s) {
  Eigen::VectorXcd c(static_cast<long>(s.size()));
  for (std::size_t i = 0; i < s.size(); ++i)
    c(static_cast<long>(i)) = w.shape(s[i]);
  return c;
}

/// The reported mode whose frequency is closest to omega.
const DmdMode& closest(const DmdResult& r, double omega) {
  REQUIRE(!r.modes.empty());
  return *std::min_element(r.modes.begin(), r.modes.end(), [&](const auto& a, const auto& b) {
    return std::abs(a.frequency - omega) < std::abs(b.frequency - omega);
  });
}

/// Three waves (distinct frequencies, growing, decaying, neutral) with complex shapes (so
/// each is a rank-2 travelling pattern) and a mean: rank 7. The shapes have distinct
/// wavenumbers so that the 7 spatial patterns are far from linearly dependent (smooth
/// low-order shapes would be nearly so, and sigma_7 would drop below the automatic rank's
/// cut-off).
std::vector<Wave> three_waves() {
  return {{2.1, 0.01, [](double s) { return (0.5 + s) * std::exp(cplx(0, 2 * pi * s)); }},
          {5.3, -0.02, [](double s) { return 0.5 * std::exp(cplx(0, 1 + 4 * pi * s)); }},
          {8.9, 0.0,
           [](double s) { return cplx(0.3 * std::cos(6 * pi * s), 0.2 * std::sin(5 * pi * s)); }}};
}
double three_waves_mean(double s) { return 0.3 + 0.2 * s; }

/// Time-averaged harvested power sum_i ds <v_i^2> / beta of the circuit of structure/beam.cpp
/// at every point, driven by the curvature Lambda(s_i, t), integrated from rest by RK4:
///   v = Q - alpha sqrt(K) Lambda,  Q' = -v / beta - omega0^2 phi,  phi' = v.
/// Integrates [0, t_settle] (the transient, left out), then averages over [t_settle,
/// t_settle + window] with `steps` RK4 steps of the window's length (rectangle rule on the
/// step points: exact for a trigonometric polynomial of period window/j up to the step
/// count's Nyquist limit).
double direct_power(const std::function<Eigen::ArrayXd(double)>& lambda, long n,
                    const ModeEnergyCircuit& c, double ds, double t_settle, double window,
                    int steps) {
  const double h = window / steps, alpha_sqrt_k = c.alpha * std::sqrt(c.stiffness);
  const double omega0_sq = c.omega0 * c.omega0;
  Eigen::ArrayXd q = Eigen::ArrayXd::Zero(n), phi = Eigen::ArrayXd::Zero(n);
  const auto rhs = [&](double t, const Eigen::ArrayXd& qq, const Eigen::ArrayXd& pp,
                       Eigen::ArrayXd& dq, Eigen::ArrayXd& dp) {
    const Eigen::ArrayXd v = qq - alpha_sqrt_k * lambda(t);
    dq = -v / c.beta - omega0_sq * pp;
    dp = v;
  };
  const auto step = [&](double t) {
    Eigen::ArrayXd q1, p1, q2, p2, q3, p3, q4, p4;
    rhs(t, q, phi, q1, p1);
    rhs(t + h / 2, q + h / 2 * q1, phi + h / 2 * p1, q2, p2);
    rhs(t + h / 2, q + h / 2 * q2, phi + h / 2 * p2, q3, p3);
    rhs(t + h, q + h * q3, phi + h * p3, q4, p4);
    q += h / 6 * (q1 + 2 * q2 + 2 * q3 + q4);
    phi += h / 6 * (p1 + 2 * p2 + 2 * p3 + p4);
  };
  const int settle_steps = static_cast<int>(std::ceil(t_settle / h));
  double t = 0;
  for (int k = 0; k < settle_steps; ++k, t = k * h)
    step(t);
  double sum = 0;
  for (int k = 0; k < steps; ++k) {
    const double tk = (settle_steps + k) * h;
    sum += (q - alpha_sqrt_k * lambda(tk)).square().sum();
    step(tk);
  }
  return sum / steps * ds / c.beta;
}

/// Lambda(s_i, t) of a field of real waves and a mean, as the RK4 driver wants it (the
/// shapes sampled once: the driver calls this 4 times a step).
std::function<Eigen::ArrayXd(double)> field_at(const std::vector<double>& s,
                                               const std::function<double(double)>& mean,
                                               const std::vector<Wave>& waves) {
  const long n = static_cast<long>(s.size());
  Eigen::ArrayXd m0 = Eigen::ArrayXd::Zero(n);
  for (long i = 0; i < n; ++i)
    if (mean) m0(i) = mean(s[static_cast<std::size_t>(i)]);
  std::vector<Eigen::ArrayXcd> shapes;
  for (const Wave& w : waves)
    shapes.push_back(shape_vector(w, s).array());
  return [=](double t) {
    Eigen::ArrayXd l = m0;
    for (std::size_t j = 0; j < waves.size(); ++j)
      l += (shapes[j] * std::exp(cplx(waves[j].growth, waves[j].omega) * t)).real();
    return l;
  };
}

double total_mode_power(const DmdResult& r, const ModeEnergyCircuit& c, double ds) {
  double sum = 0;
  for (const DmdMode& m : r.modes)
    sum += mode_power(m, c, ds);
  return sum;
}

} // namespace

TEST_SUITE("dmd" * piezoflag::testing::unit) {

  TEST_CASE("three waves and a mean: frequencies, growth rates, amplitudes, shapes") {
    const int n = 80, m = 600;
    const double dt = 0.02;
    const auto s = points(n);
    const auto waves = three_waves();
    const Eigen::MatrixXd clean = sample_field(s, dt, m, three_waves_mean, waves);

    // Noise of 1e-4 of the field's RMS per entry.
    const double eps = 1e-4;
    std::mt19937 rng(11);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const double rms = clean.norm() / std::sqrt(static_cast<double>(clean.size()));
    Eigen::MatrixXd noisy = clean;
    for (long k = 0; k < noisy.size(); ++k)
      noisy.data()[k] += eps * rms * gauss(rng);

    for (bool with_noise : {false, true}) {
      CAPTURE(with_noise);
      const DmdResult r = exact_dmd(with_noise ? noisy : clean, dt);
      // The noise's share of sigma^2 (1e-8) is far below the 1e-5 the automatic rank
      // leaves out, and every one of the 7 signal directions carries more than that.
      CHECK(r.rank == 7);
      REQUIRE(r.modes.size() == 4); // each oscillation once, plus the mean
      CHECK(r.singular_values.size() == static_cast<std::size_t>(n));
      // Tolerances. Without noise the data are exactly 7 exponentials and exact DMD
      // recovers them to round-off (1e-9 leaves room for the conditioning of the SVD and
      // the eigenproblem; measured 1e-13). With noise sigma = eps rms per entry, for a wave
      // of RMS a: the Cramer-Rao bound on omega from n m samples over T = m dt is
      // sqrt(12) (sigma/a) / (T sqrt(n m)) (7e-7 for the weakest wave); a one-step
      // predictor x_{k+1} = A x_k fitted to the noisy data errs by about
      // (sigma/a) / (dt sqrt(n m)) (1.2e-4 there), and exact DMD on the rank-7 projection
      // lies between the two (measured 2e-5). Asked: 3x the one-step figure in omega and
      // in the growth rate. A growth-rate error dg shifts the fitted b by about dg T/2 (b
      // is fitted over the whole record), plus the fit's own (sigma/a)/sqrt(n m).
      for (const Wave& w : waves) {
        CAPTURE(w.omega);
        const Eigen::VectorXcd c = shape_vector(w, s);
        const double a = c.norm() / std::sqrt(2.0 * n), snr = eps * rms / a;
        const double tol_w = with_noise ? 3 * snr / (dt * std::sqrt(n * m)) : 1e-9 * w.omega;
        const double tol_g = with_noise ? tol_w : 1e-9;
        const double tol_b = with_noise ? tol_g * m * dt / 2 + 3 * snr / std::sqrt(n * m) : 1e-9;
        const DmdMode& mode = closest(r, w.omega);
        CHECK(mode.conjugate_pair);
        CHECK(std::abs(mode.frequency - w.omega) < tol_w);
        CHECK(std::abs(mode.growth_rate - w.growth) < tol_g);
        CHECK(mode.lambda.imag() > 0);
        CHECK(std::abs(mode.omega - std::log(mode.lambda) / dt) < 1e-12);
        // Re(C e^{omega t}) = (C e^{omega t} + conj) / 2: b phi = C / 2 at t = 0.
        CHECK(std::abs(mode.b) == doctest::Approx(0.5 * c.norm()).epsilon(tol_b));
        CHECK(mode.amplitude == doctest::Approx(0.5 * c.norm() / std::sqrt(n)).epsilon(tol_b));
        CHECK(std::abs(mode.phi.norm() - 1) < 1e-12);
        // Same shape up to a phase: |<phi, C/|C|>| = 1, and b phi = C/2 including the phase.
        CHECK(std::abs(mode.phi.dot(c)) / c.norm() == doctest::Approx(1).epsilon(tol_b));
        CHECK((mode.b * mode.phi - 0.5 * c).norm() / c.norm() < 2 * tol_b);
      }
      const DmdMode& mean = closest(r, 0.0);
      CHECK_FALSE(mean.conjugate_pair);
      CHECK(mean.frequency == 0.0);
      Eigen::VectorXd m0(n);
      for (int i = 0; i < n; ++i)
        m0(i) = three_waves_mean(s[i]);
      // The same estimates for the mean (RMS a = |m0| / sqrt(n), no 1/2: it is real).
      const double snr0 = eps * rms * std::sqrt(n) / m0.norm();
      const double tol_g0 = with_noise ? 3 * snr0 / (dt * std::sqrt(n * m)) : 1e-9;
      const double tol_b0 = with_noise ? tol_g0 * m * dt / 2 + 3 * snr0 / std::sqrt(n * m) : 1e-9;
      CHECK(std::abs(mean.growth_rate) < tol_g0);
      CHECK(std::abs(mean.b) == doctest::Approx(m0.norm()).epsilon(tol_b0));
      for (std::size_t j = 1; j < r.modes.size(); ++j)
        CHECK(r.modes[j - 1].amplitude >= r.modes[j].amplitude);
      // Without noise: round-off. With noise: the residual is the noise (eps = 1e-4 of
      // ||X||, to 1/sqrt(n m) = 0.5%) less what the model absorbs, plus the model's own
      // error from modes estimated on noisy data. A rank-7 model whose subspaces the signal
      // sets absorbs the noise in its 7 (n + m) degrees of freedom, a fraction 0.1 of its
      // energy (even the noise's own top 7 directions hold only 7 (sqrt n + sqrt m)^2 /
      // (n m) = 0.16): residual >= eps sqrt(0.84) = 0.92e-4. The model errors above
      // (phases dw T <= 4e-3 rad on the weak waves, amplitudes) keep it within 1.2e-4. So
      // the reconstruction neither misses the signal nor fits the noise.
      if (with_noise) {
        CHECK(r.reconstruction_error > 0.9e-4);
        CHECK(r.reconstruction_error < 1.2e-4);
      } else {
        CHECK(r.reconstruction_error < 1e-10);
      }
      MESSAGE("noise " << with_noise << ": rank " << r.rank << ", reconstruction error "
                       << r.reconstruction_error);
    }
  }

  TEST_CASE("explicit rank truncates; the rank is cut to the numerical rank") {
    const auto s = points(40);
    const Eigen::MatrixXd x = sample_field(s, 0.05, 200, three_waves_mean, three_waves());
    // Rank 3: the reconstruction is a rank-3 matrix, so by Eckart-Young it errs by at
    // least (sum_{i>3} sigma_i(X)^2)^(1/2), and sigma_i(X) >= sigma_i(X1) (X1 is X less a
    // column).
    const DmdResult r3 = exact_dmd(x, 0.05, {.rank = 3});
    CHECK(r3.rank == 3);
    double tail = 0;
    for (std::size_t i = 3; i < r3.singular_values.size(); ++i)
      tail += r3.singular_values[i] * r3.singular_values[i];
    CHECK(r3.reconstruction_error >= std::sqrt(tail) / x.norm());
    CHECK(std::sqrt(tail) / x.norm() > 0.05); // and that is far from exact
    // Asking for 20 on rank-7 data: cut to 7, exact again.
    const DmdResult r20 = exact_dmd(x, 0.05, {.rank = 20});
    CHECK(r20.rank == 7);
    CHECK(r20.reconstruction_error < 1e-10);
    // The automatic rank obeys its cap.
    CHECK(exact_dmd(x, 0.05, {.max_rank = 2}).rank == 2);
  }

  TEST_CASE("a real negative eigenvalue is a single mode at the Nyquist frequency") {
    const int n = 30, m = 40;
    const double dt = 0.1;
    Eigen::MatrixXd x(n, m);
    for (int k = 0; k < m; ++k)
      for (int i = 0; i < n; ++i)
        x(i, k) = std::sin(pi * (i + 1.0) / n) * (k % 2 ? -0.9 : 0.9) * std::pow(0.99, k);
    const DmdResult r = exact_dmd(x, dt);
    REQUIRE(r.modes.size() == 1);
    const DmdMode& mode = r.modes[0];
    CHECK_FALSE(mode.conjugate_pair);
    CHECK(mode.lambda.real() == doctest::Approx(-0.99).epsilon(1e-12));
    CHECK(mode.frequency == doctest::Approx(pi / dt).epsilon(1e-12));
    CHECK(mode.growth_rate == doctest::Approx(std::log(0.99) / dt).epsilon(1e-12));
    // Lambda = b phi cos(pi t / dt): power |H|^2 |b|^2 ds / (2 beta), H at W = pi/dt.
    const ModeEnergyCircuit c{0.9, 0.25, 0.5, 0.0};
    const double w = pi / dt;
    const double h2 = std::norm(c.alpha * std::sqrt(c.stiffness) * c.beta * w * w /
                                cplx(c.beta * (c.omega0 * c.omega0 - w * w), w));
    CHECK(mode_power(mode, c, 1.0 / n) ==
          doctest::Approx(h2 * std::norm(mode.b) / n / (2 * c.beta)).epsilon(1e-12));
  }

  TEST_CASE("normalized amplitude and mode power do not depend on the number of points") {
    // One continuous wave Re(C(s) e^{i 3 t}), C = s^2 + 0.5 i sin(pi s), sampled at
    // s_i = i/N (the paper's B2) for N = 50 and 200.
    // amplitude_N^2 = (1/4) (1/N) sum |C(s_i)|^2; with f = |C|^2 = s^4 + sin^2(pi s)/4 the
    // right-endpoint rule gives, by Euler-Maclaurin, (1/N) sum f(s_i) = int f + (f(1) -
    // f(0)) / (2N) + (f'(1) - f'(0)) / (12 N^2) + O(N^-4) = 0.325 + 1/(2N) + 1/(3N^2) +
    // 1/(30 N^4)... So the amplitudes differ by the sampling's O(1/N) (3% at N = 50, as
    // the right-endpoint rule does) and each one agrees with the expansion to 1e-8.
    const Wave w{3.0, 0.0, [](double s) { return cplx(s * s, 0.5 * std::sin(pi * s)); }};
    const auto expected = [](double n) {
      return 0.5 * std::sqrt(0.325 + 1 / (2 * n) + 1 / (3 * n * n));
    };
    const ModeEnergyCircuit c{0.9, 0.25, 0.3, 0.0};
    double b50 = 0, b200 = 0, a50 = 0, a200 = 0, p50 = 0, p200 = 0;
    for (int n : {50, 200}) {
      const DmdResult r = exact_dmd(sample_field(points(n), 0.02, 300, nullptr, {w}), 0.02);
      REQUIRE(r.modes.size() == 1);
      const DmdMode& mode = r.modes[0];
      CHECK(mode.amplitude == doctest::Approx(expected(n)).epsilon(1e-8));
      (n == 50 ? b50 : b200) = std::abs(mode.b);
      (n == 50 ? a50 : a200) = mode.amplitude;
      (n == 50 ? p50 : p200) = mode_power(mode, c, 1.0 / n);
    }
    // The raw |b| grows like sqrt(N) (B13): 2x from 50 to 200, up to the sampling error.
    CHECK(b200 / b50 == doctest::Approx(2 * expected(200) / expected(50)).epsilon(1e-8));
    const double sampling = expected(50) / expected(200) - 1; // 1.5e-2 (estimated above)
    CHECK(a50 / a200 - 1 == doctest::Approx(sampling).epsilon(1e-6));
    CHECK(p50 / p200 == doctest::Approx(a50 * a50 / (a200 * a200)).epsilon(1e-10));
    // Midpoint samples s_i = (i - 1/2)/N err at O(1/N^2): (f'(1) - f'(0)) / (24 N^2 int f)
    // = 2e-4 relative in amplitude^2 at N = 50. Asked: the same to 2e-4 in amplitude.
    const auto mid = [&](int n) {
      return exact_dmd(sample_field(points(n, -0.5), 0.02, 300, nullptr, {w}), 0.02)
          .modes.at(0)
          .amplitude;
    };
    CHECK(mid(50) == doctest::Approx(mid(200)).epsilon(2e-4));
    CHECK(mid(200) == doctest::Approx(0.5 * std::sqrt(0.325)).epsilon(2e-5));
  }

  TEST_CASE("power of one mode equals the circuit's time-averaged power (RK4), RC and RLC") {
    // Lambda(s, t) = A(s) cos(omega t + theta(s)) = Re(A e^{i theta} e^{i omega t}).
    const int n = 60;
    const double omega = 2.0, dt = 0.02;
    const auto s = points(n);
    const Wave w{omega, 0.0, [](double s) { return 0.8 * s * (2 - s) * std::exp(cplx(0, 2 * s)); }};
    const DmdResult r = exact_dmd(sample_field(s, dt, 400, nullptr, {w}), dt);
    REQUIRE(r.modes.size() == 1);
    const DmdMode& mode = r.modes[0];
    for (double omega0 : {0.0, 1.5}) {
      CAPTURE(omega0);
      const ModeEnergyCircuit c{0.9, 0.25, 0.5, omega0};
      // The transient decays like e^{-t/beta} (RC) or e^{-t/(2 beta)} (RLC): e^{-40} after
      // t = 40. RK4 with 1000 steps a period errs by ~(omega h)^4 = 2e-9 relative. 10
      // periods, rectangle rule: exact for the periodic v^2. Tolerance 1e-7.
      const double period = 2 * pi / omega;
      const double direct =
          direct_power(field_at(s, nullptr, {w}), n, c, 1.0 / n, 40.0, 10 * period, 10000);
      const double cp = mode_power(mode, c, 1.0 / n);
      CHECK(cp == doctest::Approx(direct).epsilon(1e-7));
      // The paper's formulas with its normalized |b|^2 = |b|^2 / N: eq. 4.1 (RC) and
      // B11 = 2 vhat^2 ds / beta with B14 (written as in 4.2), i.e. the same derivation.
      const double b2 = mode.amplitude * mode.amplitude, ak2 = c.alpha * c.alpha * c.stiffness;
      const double paper = omega0 == 0
                               ? 2 * ak2 * b2 / (c.beta + 1 / (c.beta * omega * omega))
                               : 2 * ak2 * b2 /
                                     (c.beta * std::pow(omega0 * omega0 / (omega * omega) - 1, 2) +
                                      1 / (c.beta * omega * omega));
      CHECK(cp == doctest::Approx(paper).epsilon(1e-9));
      MESSAGE("omega0 " << omega0 << ": Cp_j " << cp << ", RK4 " << direct << ", rel diff "
                        << cp / direct - 1);
    }
  }

  TEST_CASE("sum of the per-mode powers equals the total power for two frequencies") {
    const int n = 60;
    const double dt = 0.02;
    const auto s = points(n);
    const auto mean = [](double s) { return 0.4 * s; };
    // Shape a s e^{i k pi s}: distinct k, so that DMD can tell the two waves apart in space.
    const auto wave = [](double omega, double a, double k) {
      return Wave{omega, 0.0, [=](double s) { return a * s * std::exp(cplx(0, k * pi * s)); }};
    };
    for (double omega0 : {0.0, 1.5}) {
      const ModeEnergyCircuit c{0.9, 0.25, 0.5, omega0};
      CAPTURE(omega0);
      SUBCASE("a third harmonic: whole common periods, the cross terms vanish exactly") {
        // omega 1.5 and 4.5: v1 v2, v1^2 and v2^2 oscillate at multiples of 1.5, so over
        // whole periods 2 pi / 1.5 they average to zero exactly (no window error); the
        // mean drives no current. Left: RK4 error, h = 2pi/1.5/1500 -> (4.5 h)^4 ~ 1e-8.
        const std::vector<Wave> waves{wave(1.5, 1.0, 1), wave(4.5, 0.3, 3)};
        const DmdResult r = exact_dmd(sample_field(s, dt, 500, mean, waves), dt);
        REQUIRE(r.modes.size() == 3);
        CHECK(mode_power(closest(r, 0.0), c, 1.0 / n) == 0.0);
        const double direct =
            direct_power(field_at(s, mean, waves), n, c, 1.0 / n, 40.0, 20 * 2 * pi / 1.5, 30000);
        const double sum = total_mode_power(r, c, 1.0 / n);
        CHECK(sum == doctest::Approx(direct).epsilon(1e-7));
        MESSAGE("harmonic: sum Cp_j " << sum << ", direct " << direct << ", rel diff "
                                      << sum / direct - 1);
      }
      SUBCASE("incommensurate frequencies: the cross terms are within the window bound") {
        // omega 1.5 and 1.5 sqrt(5) = 3.354 over a window T of 100 periods of the first.
        // With v = v1 + v2 (v_j of amplitude V_j at each point), Cp_j = sum ds |V_j|^2 /
        // (2 beta): the mean of cos(2 w2 t + c) over T is at most 1/(w2 T), of
        // cos((w2 -+ w1) t + c) at most 2 / ((w2 -+ w1) T); by Cauchy-Schwarz
        //   |Cp - Cp1 - Cp2| <= Cp2 / (w2 T) + 4 sqrt(Cp1 Cp2) (1/(dw T) + 1/(sw T)).
        const double w1 = 1.5, w2 = 1.5 * std::sqrt(5.0), window = 100 * 2 * pi / w1;
        const std::vector<Wave> waves{wave(w1, 1.0, 1), wave(w2, 0.5, 3)};
        const DmdResult r = exact_dmd(sample_field(s, dt, 500, mean, waves), dt);
        REQUIRE(r.modes.size() == 3);
        const double cp1 = mode_power(closest(r, w1), c, 1.0 / n);
        const double cp2 = mode_power(closest(r, w2), c, 1.0 / n);
        const double bound =
            cp2 / (w2 * window) +
            4 * std::sqrt(cp1 * cp2) * (1 / ((w2 - w1) * window) + 1 / ((w2 + w1) * window));
        const double direct =
            direct_power(field_at(s, mean, waves), n, c, 1.0 / n, 40.0, window, 100000);
        CHECK(std::abs(cp1 + cp2 - direct) < bound);
        CHECK(total_mode_power(r, c, 1.0 / n) == doctest::Approx(cp1 + cp2).epsilon(1e-14));
        MESSAGE("incommensurate: |sum - direct| / direct " << std::abs(cp1 + cp2 - direct) / direct
                                                           << ", bound " << bound / direct);
      }
    }
  }

  TEST_CASE("degenerate data: no mode carries over, an empty result rather than a crash") {
    Eigen::MatrixXd last_only = Eigen::MatrixXd::Zero(5, 6), first_only = last_only;
    last_only(2, 5) = 1;  // X1 = 0: rank 0
    first_only(2, 0) = 1; // X2 = 0: the one eigenvalue is 0
    for (const Eigen::MatrixXd* x : {&last_only, &first_only}) {
      const DmdResult r = exact_dmd(*x, 0.1);
      CHECK(r.modes.empty());
      CHECK(r.reconstruction_error == 1.0);
    }
    CHECK(exact_dmd(last_only, 0.1).rank == 0);
    CHECK(exact_dmd(first_only, 0.1).rank == 1);
  }

  TEST_CASE("bad input throws InputError") {
    const Eigen::MatrixXd x = sample_field(points(10), 0.1, 20, three_waves_mean, three_waves());
    CHECK_THROWS_AS(exact_dmd(x.leftCols(2), 0.1), InputError);
    CHECK_THROWS_AS(exact_dmd(Eigen::MatrixXd(0, 10), 0.1), InputError);
    CHECK_THROWS_AS(exact_dmd(x, 0.0), InputError);
    CHECK_THROWS_AS(exact_dmd(x, -0.1), InputError);
    CHECK_THROWS_AS(exact_dmd(x, std::numeric_limits<double>::infinity()), InputError);
    CHECK_THROWS_AS(exact_dmd(x, std::nan("")), InputError);
    Eigen::MatrixXd bad = x;
    bad(3, 7) = std::nan("");
    CHECK_THROWS_AS(exact_dmd(bad, 0.1), InputError);
    bad(3, 7) = std::numeric_limits<double>::infinity();
    CHECK_THROWS_AS(exact_dmd(bad, 0.1), InputError);
    CHECK_THROWS_AS(exact_dmd(Eigen::MatrixXd::Zero(10, 20), 0.1), InputError);
    CHECK_THROWS_AS(exact_dmd(x, 0.1, {.rank = -1}), InputError);
    CHECK_THROWS_AS(exact_dmd(x, 0.1, {.rank = 11}), InputError); // > min(10, 19)
    CHECK_NOTHROW(exact_dmd(x, 0.1, {.rank = 10}));
    CHECK_THROWS_AS(exact_dmd(x, 0.1, {.energy = 0.0}), InputError);
    CHECK_THROWS_AS(exact_dmd(x, 0.1, {.energy = 1.5}), InputError);
    CHECK_THROWS_AS(exact_dmd(x, 0.1, {.max_rank = 0}), InputError);
    CHECK_THROWS_WITH_AS(exact_dmd(x, -0.1), doctest::Contains("dt = -0.1"), InputError);

    const DmdMode mode = exact_dmd(x, 0.1).modes.at(0);
    const ModeEnergyCircuit ok{0.9, 0.25, 0.5, 1.0};
    CHECK_NOTHROW(mode_power(mode, ok, 0.1));
    CHECK_THROWS_AS(mode_power(mode, ok, 0.0), InputError);
    CHECK_THROWS_AS(mode_power(mode, {0.9, 0.25, 0.0, 1.0}, 0.1), InputError);
    CHECK_THROWS_AS(mode_power(mode, {0.9, -1.0, 0.5, 1.0}, 0.1), InputError);
    CHECK_THROWS_AS(mode_power(mode, {-0.1, 0.25, 0.5, 1.0}, 0.1), InputError);
    CHECK_THROWS_AS(mode_power(mode, {0.9, 0.25, 0.5, -1.0}, 0.1), InputError);
    CHECK_THROWS_AS(mode_power(mode, {0.9, 0.25, std::nan(""), 1.0}, 0.1), InputError);
  }
}

TEST_SUITE("dmd" * piezoflag::testing::unit) {
  TEST_CASE("weighted mode power: uniform weights reproduce ds, the clamp's half weight counts") {
    using namespace piezoflag::analysis;
    // A standing wave phi(s) cos(w t) on 41 nodes: one delay gives the oscillating pair.
    const int n = 41, m = 200;
    const double dt = 0.05, w = 2.0, ds = 1.0 / (n - 1);
    Eigen::MatrixXd x(n, m);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < m; ++k)
        x(i, k) = std::cos(1.3 * i * ds) * std::cos(w * k * dt);
    DmdOptions o;
    CHECK(exact_dmd(x, dt, o).modes.front().frequency == 0.0); // rank 1: no oscillation
    o.delays = 1;
    const DmdResult r = exact_dmd(x, dt, o);
    REQUIRE(!r.modes.empty());
    const DmdMode& md = r.modes.front();
    CHECK(md.frequency == doctest::Approx(w).epsilon(1e-9));
    CHECK(std::abs(md.growth_rate) < 1e-9);
    CHECK(md.phi.size() == n);
    const ModeEnergyCircuit c{0.5, 1.0, 2.0, 0.0};
    const std::vector<double> uniform(n, ds);
    CHECK(mode_power(md, c, uniform) == doctest::Approx(mode_power(md, c, ds)).epsilon(1e-12));
    // Trapezoid weights against the exact time mean of sum_i w_i v_i^2 / beta, with
    // v = H Lambda: <cos^2> = 1/2 of |H|^2 phi_i^2.
    std::vector<double> trap(n, ds);
    trap.front() = trap.back() = 0.5 * ds;
    const double h2 = std::pow(c.alpha * std::sqrt(c.stiffness) * c.beta * w * w, 2) /
                      (std::pow(c.beta * (c.omega0 * c.omega0 - w * w), 2) + w * w);
    double direct = 0;
    for (int i = 0; i < n; ++i)
      direct += trap[i] * 0.5 * h2 * std::pow(std::cos(1.3 * i * ds), 2) / c.beta;
    CHECK(mode_power(md, c, trap) == doctest::Approx(direct).epsilon(1e-8));
    CHECK_THROWS_AS(mode_power(md, c, std::vector<double>(n - 1, ds)), piezoflag::InputError);
    o.delays = m;
    CHECK_THROWS_AS(exact_dmd(x, dt, o), piezoflag::InputError);
  }
}
