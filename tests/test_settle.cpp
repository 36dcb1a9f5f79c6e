// The settle test (src/analysis/settle.hpp) on signals whose answer is known: a limit
// cycle settles and its windows give its frequency, amplitude and power; an approach, a
// drift or a jump does not; an irregular state settles on its stationarity.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "analysis/settle.hpp"

using namespace piezoflag::analysis;

namespace {

constexpr double kPi = std::numbers::pi;

/// A sampled tip y = mean(t) + amp(t) sin(phase(t)) and a resistor work growing at
/// rate(t) = cp (amp / amp_end)^2 (as a resistor's power follows the amplitude squared).
struct Signal {
  std::vector<double> t, y, w;
};
template <class Amp, class Mean, class Phase>
Signal make_signal(double t_end, double dt, Amp amp, Mean mean, Phase phase, double cp) {
  Signal s;
  double w = 0;
  const double a_end = amp(t_end);
  for (double t = 0; t <= t_end + 1e-12; t += dt) {
    if (!s.t.empty()) {
      const double a = amp(t - 0.5 * dt) / a_end;
      w += cp * a * a * dt;
    }
    s.t.push_back(t);
    s.y.push_back(mean(t) + amp(t) * std::sin(phase(t)));
    s.w.push_back(w);
  }
  return s;
}

SettleVerdict judge(const Signal& s, SettleOptions o = {}) {
  return judge_settled(s.t, s.y, s.w, 0.0, o);
}

} // namespace

TEST_SUITE("settle" * piezoflag::testing::unit) {
  TEST_CASE("a limit cycle settles; its windows give its frequency, amplitude, mean and power") {
    const double omega = 0.75;
    const Signal s = make_signal(
        120, 0.01, [](double) { return 0.8; }, [](double) { return 0.05; },
        [&](double t) { return omega * t; }, 0.066);
    const SettleVerdict v = judge(s);
    INFO(v.reason);
    REQUIRE(v.settled);
    CHECK(v.state == "periodic");
    CHECK(v.later.cycles == 3);
    // Crossings by linear interpolation at dt = 0.01 and the p2p of the samples: errors
    // of (omega dt)^2 ~ 6e-5.
    CHECK(std::abs(v.later.omega / omega - 1) < 1e-4);
    CHECK(std::abs(v.later.p2p - 1.6) < 1e-4);
    CHECK(std::abs(v.later.mean - 0.05) < 1e-4);
    CHECK(std::abs(v.later.cp / 0.066 - 1) < 1e-6);
    CHECK(v.later.mode == "symmetric-flutter");
    // The windows are the last 6 whole cycles, back to back.
    CHECK(v.earlier.t_end == doctest::Approx(v.later.t_begin));
    CHECK(v.later.t_end > 120 - 2 * kPi / omega);
  }

  TEST_CASE("an amplitude still approaching its limit has not settled") {
    // A(t) = 0.8 (1 - 0.3 exp(-t / 60)): at t = 120 the last two windows of 3 periods
    // (8.4 each) differ by about 0.8 x 0.3 e^-2 x (1 - e^-0.42) = 1.1% in p2p, above the
    // 0.5% tolerance, with no cycle-to-cycle noise to excuse it.
    auto amp = [](double t) { return 0.8 * (1 - 0.3 * std::exp(-t / 60)); };
    const Signal s = make_signal(
        120, 0.01, amp, [](double) { return 0.0; }, [](double t) { return 0.75 * t; }, 0.066);
    const SettleVerdict v = judge(s);
    INFO(v.reason);
    CHECK_FALSE(v.settled);
    CHECK(v.state == "periodic");
    CHECK(v.reason.find("not settled") != std::string::npos);
    // The same approach judged much later (difference ~ 0.8 x 0.3 e^-6 x 0.34 = 2e-4 of
    // 1.6): settled.
    const Signal late = make_signal(
        360, 0.01, amp, [](double) { return 0.0; }, [](double t) { return 0.75 * t; }, 0.066);
    CHECK(judge(late).settled);
  }

  TEST_CASE("the windows must agree for a whole window: a jump just behind is caught") {
    // The amplitude jumps by 20% at t = 60. At t = 60 + 6 periods + 1 the last two
    // windows both lie after the jump and agree; cut one period back, the earlier window
    // straddles it. The test waits until the agreement has held for the later window.
    const double T = 2 * kPi / 0.75;
    auto amp = [](double t) { return t < 60 ? 0.8 : 0.96; };
    auto phase = [](double t) { return 0.75 * t; };
    const Signal s = make_signal(60 + 6 * T + 1, 0.01, amp, [](double) { return 0.0; }, phase,
                                 0.066);
    const SettleVerdict v = judge(s);
    INFO(v.reason);
    CHECK_FALSE(v.settled);
    CHECK(v.reason.find("did not at t") != std::string::npos);
    const Signal later = make_signal(60 + 10 * T + 1, 0.01, amp, [](double) { return 0.0; },
                                     phase, 0.066);
    CHECK(judge(later).settled);
  }

  TEST_CASE("an irregular state settles when stationary, and not while its mean drifts") {
    // Periods drawn at random within +-40% (a chaotic flapping's spread, std 23%), amplitude 0.7
    // +- 10% cycle to cycle.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<double> edges{0}, amps;
    while (edges.back() < 700) {
      edges.push_back(edges.back() + 8.0 * (1 + 0.4 * u(rng)));
      amps.push_back(0.7 * (1 + 0.1 * u(rng)));
    }
    auto cycle_of = [&](double t) {
      std::size_t k = 0;
      while (k + 2 < edges.size() && edges[k + 1] <= t)
        ++k;
      return k;
    };
    auto amp = [&](double t) { return amps[cycle_of(t)]; };
    auto phase = [&](double t) {
      const std::size_t k = cycle_of(t);
      return 2 * kPi * (double(k) + (t - edges[k]) / (edges[k + 1] - edges[k]));
    };
    const Signal s = make_signal(600, 0.02, amp, [](double) { return 0.0; }, phase, 0.02);
    const SettleVerdict v = judge(s);
    INFO(v.reason);
    CHECK(v.state == "irregular");
    CHECK(v.later.cycles == 6); // an irregular state's windows are twice as long
    CHECK(v.settled);
    // Its Cp carries the sampling error of its cycles' spread (amplitude +-10%: power
    // +-20%, over 6 cycles), far above a limit cycle's.
    CHECK(v.later.cp_se > 0.01 * v.later.cp);
    // The same state with its mean drifting by 0.02 per period: not settled.
    const Signal drift = make_signal(
        600, 0.02, amp, [](double t) { return 0.0025 * t; }, phase, 0.02);
    const SettleVerdict d = judge(drift);
    INFO(d.reason);
    CHECK_FALSE(d.settled);
  }

  TEST_CASE("a still tip: settled at a constant deflection, not while creeping") {
    const Signal held = make_signal(
        60, 0.01, [](double) { return 0.001; }, [](double) { return 0.3; },
        [](double t) { return 2.0 * t; }, 1e-6);
    const SettleVerdict v = judge(held);
    INFO(v.reason);
    CHECK(v.settled);
    CHECK(v.state == "still");
    CHECK(v.later.mode == "small-deflection");
    // Creeping by 1e-3 per time unit (the K* = 0.4, beta = 100 flag's drift): 1% of the
    // deflection per window of 10 time units, twice the tolerance.
    const Signal creep = make_signal(
        60, 0.01, [](double) { return 0.001; }, [](double t) { return 0.3 + 0.001 * t; },
        [](double t) { return 2.0 * t; }, 1e-6);
    const SettleVerdict c = judge(creep);
    INFO(c.reason);
    CHECK_FALSE(c.settled);
    CHECK(c.state == "still");
  }

  TEST_CASE("a record too short to judge, and options out of range") {
    const Signal s = make_signal(
        20, 0.01, [](double) { return 0.8; }, [](double) { return 0.0; },
        [](double t) { return 0.75 * t; }, 0.05);
    const SettleVerdict v = judge(s);
    CHECK_FALSE(v.settled);
    CHECK(v.state.empty());
    SettleOptions bad;
    bad.periods = 1;
    CHECK_THROWS_AS(judge(s, bad), std::invalid_argument);
    bad = {};
    bad.tolerance = 0;
    CHECK_THROWS_AS(judge(s, bad), std::invalid_argument);
    std::vector<double> shorter(s.t.begin(), s.t.end() - 1);
    CHECK_THROWS_AS(judge_settled(shorter, s.y, s.w, 0.0), std::invalid_argument);
  }
}
