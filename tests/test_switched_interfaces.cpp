// Synchronized-switch interfaces on a segment electrode (issue 28): parallel SSHI (the
// bridge, with the electrode's voltage inverted, V -> -gamma V, where each conduction
// ends) and SECE (the electrode emptied into the storage capacitor at each extremum of
// its voltage). Both switch at IDA roots, as the bridge does (structure/beam.cpp
// switch_bridges, jump_voltages). docs/circuits.md has the model and the closed forms.
#include <doctest/doctest.h>

#include "test_helpers.hpp"
#include "test_heave.hpp"
#include "test_jacobian.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "analysis/inductor_design.hpp"
#include "config.hpp"
#include "piezoflag/errors.hpp"
#include "structure/initial_shape.hpp"
#include "validation/measurements.hpp"

using namespace piezoflag;
using piezoflag::testing::uncoupled_harmonic_start;

namespace {

constexpr double kPi = std::numbers::pi;

/// A regular cantilever heaved at the clamp (m* = K* = 1), one segment over the whole
/// flag feeding `load` (rectifier, sshi or sece).
Params interface_case(ElectrodeLoad load, double omega, double alpha, double storage,
                      double load_beta, double inversion = 0.8, int n = 30) {
  Params p;
  p.flag.n_segments = n;
  p.flag.ends = Ends::ClampedFree;
  p.flag.orientation = Orientation::Regular;
  p.flag.heave = {1e-3, omega};
  ElectrodeParams e;
  e.span = {0.0, 1.0};
  e.kind = ElectrodeKind::Segment;
  e.alpha = alpha;
  e.load = load;
  e.storage = storage;
  e.load_beta = load_beta;
  e.inversion = inversion;
  p.circuit.electrodes = {e};
  p.flag.damping = 1e-4; // the discrete top modes of the start, as in test_rectifier.cpp
  p.solver.rtol = 1e-6;
  p.solver.atol = 1e-12;
  p.run.sample_dt = 2 * kPi / omega / 32;
  return p;
}

enum Col { kV = 0, kI, kP, kVdc, kPdc, kEstore, kPdiode };

/// Parallel SSHI on a resistor R (tau = R C_e) under the source I0 sin(omega t), inverted
/// at each extremum of the motion (the source's zeros). Per length (i0 = I0 / l) the
/// voltage is the RC's steady response B sin(omega t) - B omega tau cos(omega t), B = i0
/// tau / (1 + (omega tau)^2), plus a free decay D e^{-t/tau} restarted at each inversion.
/// At t = 0 (the source rising through 0) V jumps from -X to gamma X; the decay then
/// starts at D = gamma X + B omega tau, and periodicity, X = D E - B omega tau with E =
/// e^{-pi/(omega tau)}, gives X = B omega tau (1 + E) / (1 - gamma E). Over a half period
/// the cross term of V^2 integrates to zero exactly, so P = (l / tau)(omega / pi)
/// [B^2 (1 + (omega tau)^2) pi / (2 omega) + D^2 tau (1 - E^2) / 2].
double sshi_ac_power(double I0, double w, double l, double beta, double gamma) {
  const double tau = beta, wt = w * tau, i0 = I0 / l;
  const double B = i0 * tau / (1 + wt * wt), E = std::exp(-kPi / wt);
  const double X = B * wt * (1 + E) / (1 - gamma * E), D = gamma * X + B * wt;
  return (l / tau) * (w / kPi) * (B * B * (1 + wt * wt) * kPi / (2 * w) + D * D * tau * (1 - E * E) / 2);
}

/// The constant-amplitude closed forms (C_s >> C_e, V_dc constant, ideal diodes): per
/// half period the source delivers 2 I0/omega of charge.
///   standard: 2 C_e V_dc of it swings the electrode from -V_dc to V_dc;
///   SSHI:     (1 - gamma) C_e V_dc, the swing left after the inversion to -gamma V_dc;
///   the rest, pi V_dc / (omega R_L), feeds the load:
///     V_dc = 2 R_L I0 / (pi + omega C_e R_L (1 - gamma)),  gamma = -1 for the standard;
///   SECE: each extremum moves C_e (2 V0)^2 / 2 into C_s, V0 = I0 / (omega C_e), twice a
///     period: P = 2 I0^2 / (pi omega C_e), whatever the load.
double theory_power(const Params& p) {
  const ElectrodeParams& e = p.circuit.electrodes.front();
  const double w = p.flag.heave.omega, l = e.span[1] - e.span[0], RL = e.load_beta / l;
  const double I0 = piezoflag::testing::heave_source_current(p);
  if (e.load == ElectrodeLoad::Sece) return 2 * I0 * I0 / (kPi * w * l);
  if (e.load == ElectrodeLoad::SeriesSshi) {
    const double g = e.inversion, k = RL * l * (2 * w / kPi) * (1 + g) / (1 - g);
    const double vdc = k / (1 + k) * (I0 / (w * l) - 2 * e.diode_drop);
    return vdc * vdc / RL;
  }
  if (e.load == ElectrodeLoad::SshiAc) return sshi_ac_power(I0, w, l, e.beta, e.inversion);
  const double g = e.load == ElectrodeLoad::Sshi ? e.inversion : -1.0;
  const double vdc = 2 * RL * I0 / (kPi + w * l * RL * (1 - g));
  return vdc * vdc / RL;
}

/// The load's optimum, R_L C_e = pi / (omega (1 - gamma)) (the standard: gamma = -1).
double optimum_load_beta(double omega, double gamma) { return kPi / (omega * (1 - gamma)); }

/// The mean power over the last `periods` periods of the column `rate` (the trapezoid rule
/// on the samples) plus the rise of the energy column `stored` (-1: none) over them.
double window_power(const RunOutput& out, int rate, int stored, double omega, int periods) {
  const double t1 = out.samples.back().t, t0 = t1 - periods * 2 * kPi / omega;
  double work = 0, e0 = 0, ta = 0;
  const Sample* prev = nullptr;
  for (const Sample& s : out.samples) {
    if (s.t < t0 - 1e-9) continue;
    if (!prev) {
      e0 = stored >= 0 ? s.extra[stored] : 0.0;
      ta = s.t;
    } else {
      work += 0.5 * (s.t - prev->t) * (s.extra[rate] + prev->extra[rate]);
    }
    prev = &s;
  }
  return ((stored >= 0 ? prev->extra[stored] - e0 : 0.0) + work) / (prev->t - ta);
}

/// The power delivered into C_s and R_L over the last `periods` periods: the stored
/// energy's rise plus the load's work, over the span.
double delivered_power(const RunOutput& out, double omega, int periods) {
  return window_power(out, kPdc, kEstore, omega, periods);
}

/// The energy delivered into C_s and R_L over the whole run: C_s's energy at the end (it
/// starts empty) plus the load's work (the trapezoid rule on the samples).
double delivered_energy(const RunOutput& out) {
  double work = 0;
  for (std::size_t k = 1; k < out.samples.size(); ++k)
    work += 0.5 * (out.samples[k].t - out.samples[k - 1].t) *
            (out.samples[k].extra[kPdc] + out.samples[k - 1].extra[kPdc]);
  return out.samples.back().extra[kEstore] + work;
}

} // namespace

TEST_SUITE("sshi_sece" * piezoflag::testing::unit) {
  TEST_CASE("bad interface descriptions are input errors naming the key") {
    const std::string base = R"(
[flag]
n_segments = 20
ends = "clamped-free"
[flag.heave]
amplitude = 0.001
omega = 10.0
[[electrode]]
span = [0.0, 1.0]
kind = "segment"
)";
    auto error_of = [&](const std::string& extra) {
      try {
        parse_case(base + extra, "case.toml");
      } catch (const InputError& e) {
        return std::string(e.what());
      }
      return std::string();
    };
    CHECK(error_of("load = \"sshi\"\ninversion = 1.0\n").find("electrode[0].inversion") != std::string::npos);
    CHECK(error_of("load = \"sshi\"\ninversion = -0.1\n").find("inversion") != std::string::npos);
    CHECK(error_of("load = \"sece\"\ndiode_drop = 0.1\n").find("diode_drop") != std::string::npos);
    CHECK(error_of("load = \"sece\"\nomega0 = 2.0\n").find("omega0") != std::string::npos);
    CHECK(error_of("load = \"rectifier\"\nswitching_time = 0.01\n").find("electrode[0].switching_time") != std::string::npos);
    CHECK(error_of("load = \"sshi\"\nswitching_time = 1.5\n").find("switching_time") != std::string::npos);
    CHECK(error_of("load = \"sshi\"\ninversion = 0.0\nswitching_time = 0.01\n").find("electrode[0].inversion") != std::string::npos);
    CHECK(error_of("load = \"sece\"\nswitching_time = 0.01\n").empty());
    // The interfaces need IDA's roots: the fixed-step scheme is refused, naming the key.
    CHECK(error_of("load = \"sshi\"\n[solver]\nmethod = \"fixed_step\"\n").find("solver.method") != std::string::npos);
    const std::string cont = error_of("load = \"sshi\"\n");
    CHECK(cont.empty());
    std::string c2 = base;
    c2.replace(c2.find("\"segment\""), 9, "\"continuous\"");
    try {
      parse_case(c2 + "load = \"sece\"\n", "case.toml");
      FAIL("a continuous electrode with sece was accepted");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("segment") != std::string::npos);
    }
  }

  TEST_CASE("SSHI inversions and SECE extractions keep the energy balance") {
    // From rest at omega = 20 the first mode's transient rides on the forcing: many
    // switchings of each kind. The inversion's loss goes into w_r; the extraction moves
    // energy from the electrode into C_s within e_elec. rtol 1e-8: the integrator's
    // defect is ~rtol^(2/3) = 5e-6 (bound 2e-5, as the bridge's).
    for (double t_sw : {0.0, 0.01})
    for (ElectrodeLoad load : {ElectrodeLoad::Sshi, ElectrodeLoad::Sece}) {
      // A resolved switch (t_sw > 0) keeps its loop's inductor energy in e_elec and its
      // resistor's loss in w_r; SECE's flyback moves the primary's energy into C_s.
      // On [0.25, 1]: every term per length of electrode carries its length l != 1 (a
      // resolved loop's loss counted with l^2 broke this by 30% at l = 0.5).
      Params p = interface_case(load, 20.0, 0.3, 1.0, 0.2, 0.7);
      p.circuit.electrodes[0].span = {0.25, 1.0};
      p.circuit.electrodes[0].switching_time = t_sw;
      p.run.t_end = 4.0;
      p.solver.rtol = 1e-8;
      p.solver.atol = 1e-14;
      const RunOutput out = simulate(p);
      REQUIRE(out.status == "complete");
      const double d = validation::energy_defect(out);
      double vdc = 0;
      for (const Sample& s : out.samples)
        vdc = std::max(vdc, s.extra[kVdc]);
      INFO(std::string(to_string(load)) << " t_sw " << t_sw << ": events " << out.stats.events << ", defect " << d);
      // two extrema a period (a resolved switch: its closing and its opening)
      CHECK(out.stats.events >= (t_sw > 0 ? 2 : 1) * (2 * 4.0 * 20.0 / (2 * kPi) - 2));
      CHECK(vdc > 0.0);
      CHECK(d < 2e-5);
      CHECK(validation::max_constraint_error(out) < p.solver.rtol);
    }
  }
}

TEST_SUITE("sshi_sece" * piezoflag::testing::unit) {
  TEST_CASE("design: the closed forms' optimum, gain and ripple of each interface") {
    using analysis::bridge_design;
    const auto std_ = bridge_design("rectifier", 10.0, 100.0);
    CHECK(std_.load_beta_opt == doctest::Approx(kPi / 20.0).scale(0));
    CHECK(std_.gain == 1.0);
    CHECK(std_.ripple == doctest::Approx(0.02).scale(0));
    const auto sshi = bridge_design("sshi", 10.0, 100.0, 0.8);
    CHECK(sshi.load_beta_opt == doctest::Approx(kPi / 2.0).epsilon(1e-12).scale(0));
    CHECK(sshi.gain == doctest::Approx(10.0).epsilon(1e-12).scale(0));
    CHECK(sshi.ripple == doctest::Approx(0.002).epsilon(1e-12).scale(0));
    // gamma = 0 (the voltage dumped to zero) already doubles the bridge's power.
    CHECK(bridge_design("sshi", 10.0, 100.0, 0.0).gain == doctest::Approx(2.0).scale(0));
    // Series SSHI: R_L C_e = pi (1 - gamma) / (2 omega (1 + gamma)), gain (1 + gamma) /
    // (1 - gamma), ripple pi / (omega R_L C_s) there.
    const auto series = bridge_design("series_sshi", 10.0, 100.0, 0.8);
    CHECK(series.load_beta_opt == doctest::Approx(kPi * 0.2 / (20.0 * 1.8)).epsilon(1e-12).scale(0));
    CHECK(series.gain == doctest::Approx(9.0).epsilon(1e-12).scale(0));
    CHECK(series.ripple == doctest::Approx(0.18).epsilon(1e-12).scale(0));
    CHECK(series.inversion == 0.8);
    CHECK(analysis::bridge_power_fraction("series_sshi", 0.5) == doctest::Approx(8.0 / 9.0).scale(0));
    CHECK(analysis::bridge_resistance_si("series_sshi", 100.0, 1e-8, 0.5) ==
          doctest::Approx(kPi * 0.5 / (2 * 100.0 * 1e-8 * 1.5)).epsilon(1e-12).scale(0));
    CHECK_THROWS_AS(bridge_design("series_sshi", 10.0, 100.0, 1.0), std::invalid_argument);
    const auto sece = bridge_design("sece", 10.0, 100.0);
    CHECK(sece.gain == 4.0);
    CHECK(sece.load_beta_opt == 0.0);
    CHECK(analysis::bridge_power_fraction("sece", 0.5) == 1.0);
    CHECK(analysis::bridge_power_fraction("sshi", 2.0) == doctest::Approx(8.0 / 9.0).scale(0));
    CHECK(analysis::bridge_resistance_si("sshi", 100.0, 1e-8, 0.5) ==
          doctest::Approx(kPi / (100.0 * 1e-8 * 0.5)).epsilon(1e-12).scale(0));
    CHECK_THROWS_AS(bridge_design("sshi", 10.0, 100.0, 1.0), std::invalid_argument);
    CHECK_THROWS_AS(bridge_design("ssh", 10.0, 100.0), std::invalid_argument);
  }
}

TEST_SUITE("sshi_sece_validation" * piezoflag::testing::validation) {
  TEST_CASE("weak coupling: delivered power against the closed forms over a load sweep") {
    // alpha = 0.02: the interfaces' back-action on the beam is O(alpha^2 G), G the gain
    // over the standard bridge (10 for SSHI at gamma = 0.8), 0.4% at most, off resonance
    // (omega = 10). The storage holds the ripple pi / (omega R_L C_s) at 2% p2p at each
    // interface's optimum load (C_s = 100 C_e at the standard's R_opt, scaled by the
    // optimum's ratio), which the constant-V_dc closed forms leave out: measured, SSHI at
    // gamma = 0.8 and half its optimum load misses by 1.4% with a 5% ripple and by 0.15%
    // with 2%. N = 30: the tip slope is O(ds^2) ~ 0.1% off. Tolerance 1% on the delivered
    // power (C_s's energy rise plus the load's work over the last 4 periods), after
    // 6 R_L C_s.
    const double w = 10.0, alpha = 0.02, std_opt = optimum_load_beta(w, -1.0);
    struct Interface {
      ElectrodeLoad load;
      double gamma; // the inversion for sshi; -1 for the standard's closed form
    };
    double p_std = 0;
    for (const Interface& f : {Interface{ElectrodeLoad::Rectifier, -1.0},
                               Interface{ElectrodeLoad::Sshi, 0.5}, Interface{ElectrodeLoad::Sshi, 0.8},
                               Interface{ElectrodeLoad::Sece, -1.0}}) {
      const double opt = optimum_load_beta(w, f.gamma), cs = 100.0 * std_opt / opt;
      std::vector<double> power;
      for (double r : {0.5, 1.0, 2.0}) {
        Params p = interface_case(f.load, w, alpha, cs, r * opt, f.gamma < 0 ? 0.8 : f.gamma);
        p.run.t_end = 6 * r * opt * cs + 4 * 2 * kPi / w;
        const InitialState st = uncoupled_harmonic_start(p);
        const RunOutput out = simulate(p, &st);
        REQUIRE(out.status == "complete");
        const double th = theory_power(p), m = delivered_power(out, w, 4);
        INFO(std::string(to_string(f.load)) << " gamma " << f.gamma << " R/R_opt " << r << ": P "
                                            << m << " theory " << th << ", events "
                                            << out.stats.events);
        CHECK(std::abs(m / th - 1) < 0.01);
        CHECK(validation::max_constraint_error(out) < p.solver.rtol);
        power.push_back(m);
      }
      if (f.load == ElectrodeLoad::Rectifier) p_std = power[1];
      if (f.load != ElectrodeLoad::Sece) {
        // The optimum load: the power there beats half and twice it (4r/(1+r)^2 = 0.889).
        CHECK(power[1] > power[0]);
        CHECK(power[1] > power[2]);
      } else {
        // SECE's power does not depend on the load (within the tolerance).
        CHECK(std::abs(power[0] / power[1] - 1) < 0.01);
        CHECK(std::abs(power[2] / power[1] - 1) < 0.01);
      }
      // The gain over the standard bridge at each one's optimum: 2 / (1 - gamma) for
      // SSHI, 4 for SECE (the standard's P_max = I0^2 / (2 pi omega C_e)).
      const double gain = f.load == ElectrodeLoad::Sece ? 4.0 : 2.0 / (1.0 - f.gamma);
      if (f.load != ElectrodeLoad::Rectifier) CHECK(std::abs(power[1] / p_std / gain - 1) < 0.02);
    }
  }
}

// About 4 minutes on one core: left out of CI (`ctest -L slow`).
TEST_SUITE("sshi_sece_charge_up" * piezoflag::testing::slow) {
  TEST_CASE("slow charge-up: many switchings to t = 500 with the constraint and the balance held") {
    // C_s = 100 C_e charging through ~3000 switchings (omega = 10), from rest; the balance
    // within 5 rtol^(2/3) (the rectifier's bound) and V_dc near its closed form at the end
    // (the start from rest leaves a first-mode transient, alpha = 0.3 its back-action: 25%).
    for (ElectrodeLoad load : {ElectrodeLoad::Sshi, ElectrodeLoad::Sece}) {
      const double w = 10.0, opt = optimum_load_beta(w, load == ElectrodeLoad::Sshi ? 0.8 : -1.0);
      Params p = interface_case(load, w, 0.3, 100.0 * optimum_load_beta(w, -1.0) / opt, opt, 0.8, 20);
      p.run.t_end = 500.0;
      p.run.sample_dt = 0.5;
      const RunOutput out = simulate(p);
      INFO(std::string(to_string(load)) << ": " << out.reason << ", events " << out.stats.events);
      REQUIRE(out.status == "complete");
      CHECK(out.samples.back().t == doctest::Approx(500.0).scale(0));
      CHECK(out.stats.events > 2 * 500.0 * w / (2 * kPi));
      CHECK(validation::max_constraint_error(out) < p.solver.rtol);
      CHECK(validation::energy_defect(out) < 5 * std::pow(p.solver.rtol, 2.0 / 3.0));
      const double vdc_theory = std::sqrt(theory_power(p) * opt);
      CHECK(std::abs(out.samples.back().extra[kVdc] / vdc_theory - 1) < 0.25);
    }
  }
}

TEST_SUITE("sshi_sece_validation" * piezoflag::testing::validation) {
  TEST_CASE("resolved switching converges to the instantaneous jump as the on-time goes to 0") {
    // The weak-coupling scene of the closed-form test at each interface's optimum load,
    // from the harmonic start to t = 20 (32 switchings): the energy delivered into C_s
    // and R_L against the instantaneous jump's, for on-times T/20 to T/320. eta = 1e-3
    // damps the discrete beam's top modes (period ~T/400 at N = 30), which an
    // instantaneous jump rings and a resolved one does not: with the scene's 1e-4 they
    // ring on, and the differences stop shrinking at ~4e-4 (measured at T/2560).
    // Measured: SSHI (gamma = 0.8) -3.2%, -0.95%, -0.30%, -0.10%, -0.037%: order 1.8 to
    // 1.5 (tolerance: each step's order in [1.2, 2.2], 0.1% at T/320). SECE: -5.7% at
    // T/20, then two terms of opposite sign (+0.005%, +0.36%, +0.19%, +0.023%): no
    // clean order; the bound is 0.5% from T/80 on, shrinking from T/80 to T/320.
    const double w = 10.0, T = 2 * kPi / w;
    const std::vector<double> fractions = {1.0 / 20, 1.0 / 40, 1.0 / 80, 1.0 / 160, 1.0 / 320};
    for (ElectrodeLoad load : {ElectrodeLoad::Sshi, ElectrodeLoad::Sece}) {
      const double gamma = load == ElectrodeLoad::Sshi ? 0.8 : -1.0;
      const double opt = optimum_load_beta(w, gamma);
      auto delivered = [&](double t_sw) {
        Params p = interface_case(load, w, 0.02, 10.0, opt, 0.8);
        p.circuit.electrodes[0].switching_time = t_sw;
        p.flag.damping = 1e-3;
        p.run.t_end = 20.0;
        const InitialState st = uncoupled_harmonic_start(p);
        const RunOutput out = simulate(p, &st);
        REQUIRE(out.status == "complete");
        CHECK(validation::max_constraint_error(out) < p.solver.rtol);
        return delivered_energy(out);
      };
      const double ref = delivered(0.0);
      std::vector<double> diff;
      for (double f : fractions) {
        diff.push_back(delivered(f * T) / ref - 1);
        MESSAGE(std::string(to_string(load)) << ": on-time T/" << std::lround(1 / f) << ", delivered energy "
                                << diff.back() * 100 << "% off the instantaneous jump's");
      }
      if (load == ElectrodeLoad::Sshi) {
        for (std::size_t k = 1; k < diff.size(); ++k) {
          const double order = std::log2(diff[k - 1] / diff[k]);
          MESSAGE("  observed order T/" << std::lround(1 / fractions[k - 1]) << " -> T/"
                                        << std::lround(1 / fractions[k]) << ": " << order);
          CHECK(order > 1.2);
          CHECK(order < 2.2);
        }
        CHECK(std::abs(diff.back()) < 1e-3);
      } else {
        for (std::size_t k = 2; k < diff.size(); ++k)
          CHECK(std::abs(diff[k]) < 5e-3);
        CHECK(std::abs(diff.back()) < std::abs(diff[2]));
      }
    }
  }
}

TEST_SUITE("shockley_bridge" * piezoflag::testing::unit) {
  TEST_CASE("the exponential diode tends to the ideal bridge as n V_T goes to 0, with the balance held") {
    // A bridge of Shockley diodes (i = I_s (exp(v / n V_T) - 1) each, two in series per
    // path) drops 2 n V_T ln(1 + i / I_s) per conducting path: with I_s fixed the drop,
    // and the delivered energy's shortfall against the ideal bridge, shrink like n V_T
    // (to the logarithm's slow change: observed order about 1). Heave from rest at
    // alpha = 0.3, C_s = 10 C_e, V ~ 5e-4 against n V_T = 4e-6 .. 5e-7 (drops of 3 to 25%
    // of V_dc at I_s = 1e-9). No events: the law is smooth.
    auto run = [&](double nvt) {
      Params p = interface_case(ElectrodeLoad::Rectifier, 10.0, 0.3, 10.0, 0.157);
      p.circuit.electrodes[0].span = {0.25, 1.0};
      p.run.t_end = 10.0;
      p.solver.rtol = 1e-8;
      p.solver.atol = 1e-14;
      if (nvt > 0) {
        p.circuit.electrodes[0].diode = DiodeModel::Shockley;
        p.circuit.electrodes[0].thermal_voltage = nvt;
        p.circuit.electrodes[0].saturation_current = 1e-9;
      }
      const RunOutput out = simulate(p);
      REQUIRE(out.status == "complete");
      CHECK(validation::max_constraint_error(out) < p.solver.rtol);
      const double d = validation::energy_defect(out);
      INFO("n V_T " << nvt << ": defect " << d << ", events " << out.stats.events);
      CHECK(d < 2e-5);
      if (nvt > 0) {
        CHECK(out.stats.events == 0);
        double loss = 0;
        for (const Sample& s : out.samples)
          loss = std::max(loss, s.extra[kPdiode]);
        CHECK(loss > 0.0); // the diodes dissipate
      }
      return delivered_energy(out);
    };
    const double ideal = run(0.0);
    std::vector<double> short_of;
    for (double nvt : {4e-6, 2e-6, 1e-6, 5e-7}) {
      short_of.push_back(1.0 - run(nvt) / ideal);
      MESSAGE("n V_T " << nvt << ": delivered energy " << short_of.back() * 100 << "% below the ideal bridge's");
      CHECK(short_of.back() > 0.0); // a real diode's drop costs energy
    }
    for (std::size_t k = 1; k < short_of.size(); ++k) {
      const double order = std::log2(short_of[k - 1] / short_of[k]);
      MESSAGE("  observed order: " << order);
      CHECK(order > 0.7);
      CHECK(order < 1.3);
    }
  }

  TEST_CASE("a Shockley bridge is a rectifier's option: other loads and a drop are input errors") {
    const std::string base = "[flag]\nn_segments = 20\nends = \"clamped-free\"\n[flag.heave]\n"
                             "amplitude = 0.001\nomega = 10.0\n[[electrode]]\nspan = [0.0, 1.0]\n"
                             "kind = \"segment\"\ndiode = \"shockley\"\n";
    auto error_of = [&](const std::string& extra) {
      try {
        parse_case(base + extra, "case.toml");
      } catch (const InputError& e) {
        return std::string(e.what());
      }
      return std::string();
    };
    CHECK(error_of("load = \"rectifier\"\n").empty());
    CHECK(error_of("load = \"sshi\"\n").find("electrode[0].diode") != std::string::npos);
    CHECK(error_of("load = \"rectifier\"\ndiode_drop = 0.1\n").find("electrode[0].diode_drop") != std::string::npos);
    CHECK(error_of("load = \"rectifier\"\nthermal_voltage = 0.0\n").find("electrode[0].thermal_voltage") != std::string::npos);
    CHECK(error_of("load = \"rectifier\"\nsaturation_current = -1.0\n").find("saturation_current") != std::string::npos);
    CHECK(error_of("load = \"rectifier\"\ndiode = \"zener\"\n").find("diode") != std::string::npos);
  }
}

// Series SSHI and SSHI on a resistor: triggered at the extrema of the motion, resolved.

namespace {

/// The resistor's energy rate over the last `periods` periods (e<k>_p; sample_dt must
/// resolve the on-time).
double resistor_power(const RunOutput& out, double omega, int periods) {
  return window_power(out, kP, -1, omega, periods);
}

/// The weak-coupling heave scene of an SSHI on a resistor R C_e = tau, on-time t_sw (0: the
/// instantaneous jump, with a hold-off of T/8): the resistor's power over the last 4 of 20
/// periods, from the harmonic start.
double sshi_ac_run(double omega, double tau, double gamma, double t_sw, double* theory = nullptr) {
  Params p = interface_case(ElectrodeLoad::SshiAc, omega, 0.02, 1.0, 1.0, gamma);
  p.circuit.electrodes[0].beta = tau;
  p.circuit.electrodes[0].switching_time = t_sw;
  if (t_sw == 0) p.circuit.electrodes[0].hold_off = 2 * kPi / omega / 8;
  p.run.t_end = 20 * 2 * kPi / omega;
  if (t_sw > 0) p.run.sample_dt = std::min(p.run.sample_dt, t_sw / 8); // the ring's V^2 on the samples
  const InitialState st = uncoupled_harmonic_start(p);
  const RunOutput out = simulate(p, &st);
  REQUIRE(out.status == "complete");
  CHECK(validation::max_constraint_error(out) < p.solver.rtol);
  // per half period one closing and one opening, or one jump and the hold-off's end (the
  // harmonic start's first one included)
  CHECK(out.stats.events == 2 * 2 * 20);
  if (theory) *theory = sshi_ac_power(piezoflag::testing::heave_source_current(p), omega, 1.0, tau, gamma);
  return resistor_power(out, omega, 4);
}

/// Series SSHI's optimum load: R_L C_e = pi (1 - gamma) / (2 omega (1 + gamma)).
double series_optimum_load_beta(double omega, double gamma) {
  return kPi * (1 - gamma) / (2 * omega * (1 + gamma));
}

} // namespace

TEST_SUITE("sshi_variants" * piezoflag::testing::unit) {
  TEST_CASE("series SSHI and SSHI on a resistor: bad descriptions are input errors naming the key") {
    const std::string base = R"(
[flag]
n_segments = 20
ends = "clamped-free"
[flag.heave]
amplitude = 0.001
omega = 10.0
[[electrode]]
span = [0.0, 1.0]
kind = "segment"
)";
    auto error_of = [&](const std::string& extra) {
      try {
        parse_case(base + extra, "case.toml");
      } catch (const InputError& e) {
        return std::string(e.what());
      }
      return std::string();
    };
    // Triggered by the motion: an instantaneous jump's ringing would refire the trigger
    // without a hold-off.
    for (const char* load : {"series_sshi", "sshi_ac"}) {
      const std::string l = std::string("load = \"") + load + "\"\n";
      INFO(std::string(load));
      const std::string e0 = error_of(l);
      CHECK(e0.find("electrode[0].switching_time = 0 and electrode[0].hold_off = 0") != std::string::npos);
      CHECK(e0.find("0 < switching_time <= 1 or hold_off > 0") != std::string::npos);
      CHECK(error_of(l + "switching_time = 0.02\n").empty());
      CHECK(error_of(l + "hold_off = 0.1\n").empty());
      CHECK(error_of(l + "hold_off = -0.1\n").find("electrode[0].hold_off") != std::string::npos);
      CHECK(error_of(l + "switching_time = 0.02\ninversion = 0.0\n").find("electrode[0].inversion") != std::string::npos);
      CHECK(error_of(l + "switching_time = 0.02\nomega0 = 1.0\n").find("electrode[0].omega0") != std::string::npos);
      CHECK(error_of(l + "switching_time = 0.02\n[solver]\nmethod = \"fixed_step\"\n").find("solver.method") != std::string::npos);
    }
    CHECK(error_of("load = \"sshi_ac\"\nswitching_time = 0.02\ndiode_drop = 0.1\n").find("electrode[0].diode_drop") != std::string::npos);
    // A hold-off only where the motion triggers the switch.
    for (const char* load : {"sshi", "rectifier", "resistor"})
      CHECK(error_of(std::string("load = \"") + load + "\"\nhold_off = 0.1\n").find("electrode[0].hold_off") != std::string::npos);
    CHECK(error_of("load = \"sece\"\nhold_off = 0.1\n").empty());
    CHECK(error_of("load = \"series_sshi\"\nswitching_time = 0.02\ndiode_drop = 0.1\n").empty());
    std::string c2 = base;
    c2.replace(c2.find("\"segment\""), 9, "\"continuous\"");
    try {
      parse_case(c2 + "load = \"sshi_ac\"\nswitching_time = 0.02\n", "case.toml");
      FAIL("a continuous electrode with sshi_ac was accepted");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("segment") != std::string::npos);
    }
  }

  TEST_CASE("the analytic Jacobian matches finite differences in every mode of every interface") {
    // A heaved cantilever (N = 10) with one segment electrode on [0.3, 1] feeding each load,
    // in each of its modes (0 blocking or open, +-1 conducting, +-2 a closed resolved
    // switch; t_sw = 0.02 puts omega_sw^2 ~ 2.5e4 into the loop's rows, so a wrong term
    // there stands out of the global max). Central differences, h = 1e-7: 1e-6 as the
    // electrodes' suite.
    // The motion-triggered ones also with a hold-off (its clock, and mode 1: held off).
    struct Load {
      ElectrodeLoad load;
      double t_sw, hold_off;
      std::vector<int> modes;
    };
    for (const Load& l : {Load{ElectrodeLoad::Rectifier, 0.0, 0.0, {0, 1, -1}},
                          Load{ElectrodeLoad::Sshi, 0.02, 0.0, {0, 1, -1, 2, -2}},
                          Load{ElectrodeLoad::Sece, 0.02, 0.0, {0, 2, -2}},
                          Load{ElectrodeLoad::Sece, 0.02, 0.1, {0, 1, 2, -2}},
                          Load{ElectrodeLoad::SeriesSshi, 0.02, 0.0, {0, 2, -2}},
                          Load{ElectrodeLoad::SeriesSshi, 0.0, 0.1, {0, 1}},
                          Load{ElectrodeLoad::SshiAc, 0.02, 0.1, {0, 1, 2, -2}}})
      for (int m : l.modes) {
        Params p = interface_case(l.load, 10.0, 0.3, 2.0, 0.5, 0.7, 10);
        p.circuit.electrodes[0].span = {0.3, 1.0};
        p.circuit.electrodes[0].switching_time = l.t_sw;
        p.circuit.electrodes[0].hold_off = l.hold_off;
        p.circuit.electrodes[0].diode_drop = l.load == ElectrodeLoad::Sece || l.load == ElectrodeLoad::SshiAc ? 0.0 : 0.01;
        p.circuit.electrodes[0].beta = 0.4;
        const double e = piezoflag::testing::jacobian_error(p, {m});
        INFO(std::string(to_string(l.load)) << " mode " << m << ": relative error " << e);
        CHECK(e < 1e-6);
      }
  }

  TEST_CASE("series SSHI and SSHI on a resistor keep the energy balance") {
    // As the parallel interfaces' balance test: from rest at omega = 20, on [0.25, 1],
    // rtol 1e-8 (the integrator's defect ~rtol^(2/3) = 5e-6, bound 2e-5). The loop's
    // inductor energy is in e_elec, its resistor's loss in w_r with the load's and (series)
    // the diodes' drop.
    // Both models: resolved (t_sw = 0.01), and the instantaneous jump with a hold-off.
    for (double t_sw : {0.01, 0.0})
    for (ElectrodeLoad load : {ElectrodeLoad::SeriesSshi, ElectrodeLoad::SshiAc}) {
      Params p = interface_case(load, 20.0, 0.3, 1.0, 0.2, 0.7);
      p.circuit.electrodes[0].span = {0.25, 1.0};
      p.circuit.electrodes[0].switching_time = t_sw;
      p.circuit.electrodes[0].hold_off = t_sw > 0 ? 0.0 : 0.03;
      p.circuit.electrodes[0].beta = 0.1;
      if (load == ElectrodeLoad::SeriesSshi) p.circuit.electrodes[0].diode_drop = 1e-5;
      p.run.t_end = 4.0;
      p.solver.rtol = 1e-8;
      p.solver.atol = 1e-14;
      const RunOutput out = simulate(p);
      INFO(out.reason);
      REQUIRE(out.status == "complete");
      const double d = validation::energy_defect(out);
      double top = 0; // V_dc (series) or the resistor's power (on a resistor)
      for (const Sample& s : out.samples)
        top = std::max(top, s.extra[load == ElectrodeLoad::SeriesSshi ? kVdc : kP]);
      INFO(std::string(to_string(load)) << " t_sw " << t_sw << ": events " << out.stats.events << ", defect " << d);
      CHECK(out.stats.events >= 2 * (2 * 4.0 * 20.0 / (2 * kPi) - 2));
      CHECK(top > 0.0);
      CHECK(d < 2e-5);
      CHECK(validation::max_constraint_error(out) < p.solver.rtol);
    }
  }
}

TEST_SUITE("sshi_variants_validation" * piezoflag::testing::validation) {
  TEST_CASE("series SSHI: delivered power against its closed form over a load sweep") {
    // The closed form (C_s >> C_e, constant amplitude, ideal diodes): the switch closes at
    // each extremum V_M of the open electrode; the loop rings about the rail V_dc + 2 V_f,
    // V_M - V_r -> -gamma (V_M - V_r), moving (1 + gamma)(V_M - V_r) C_e into C_s. With V
    // swinging by 2 V0 = 2 I0 / (omega C_e) between extrema, periodicity gives a charge
    // 2 (1 + gamma)(V0 - V_r) C_e / (1 - gamma) per half period, so V_dc = k (V0 - 2 V_f) /
    // (1 + k), k = 2 omega R_L C_e (1 + gamma) / (pi (1 - gamma)): the optimum is k = 1
    // and the gain over the standard bridge's best is (1 + gamma) / (1 - gamma).
    // The weak-coupling scene of the parallel interfaces (alpha = 0.02, omega = 10, C_s
    // for a 2% ripple at the optimum), both models: the instantaneous jump with a hold-off
    // of T/8, and the resolved loop at on-time T/320 (the resolved one's difference from
    // the jump is below the scene's own error: bound 0.3%); tolerance 1%.
    const double w = 10.0, T = 2 * kPi / w, std_opt = optimum_load_beta(w, -1.0);
    for (double g : {0.5, 0.8}) {
      const double opt = series_optimum_load_beta(w, g), cs = 100.0 * std_opt / opt;
      std::vector<double> power;
      for (double r : {0.5, 1.0, 2.0}) {
        double jump = 0;
        for (double t_sw : {0.0, T / 320}) {
          Params p = interface_case(ElectrodeLoad::SeriesSshi, w, 0.02, cs, r * opt, g);
          p.circuit.electrodes[0].switching_time = t_sw;
          p.circuit.electrodes[0].hold_off = t_sw > 0 ? 0.0 : T / 8;
          p.run.t_end = 6 * r * opt * cs + 4 * T;
          const InitialState st = uncoupled_harmonic_start(p);
          const RunOutput out = simulate(p, &st);
          REQUIRE(out.status == "complete");
          const double th = theory_power(p), m = delivered_power(out, w, 4);
          MESSAGE("series SSHI gamma " << g << " R/R_opt " << r << std::string(t_sw > 0 ? " resolved T/320" : " jump")
                                       << ": P " << m << ", closed form " << th << " ("
                                       << (m / th - 1) * 100 << "%), gain over the standard's best "
                                       << m / (std::pow(piezoflag::testing::heave_source_current(p), 2) / (2 * kPi * w)));
          CHECK(std::abs(m / th - 1) < 0.01);
          CHECK(validation::max_constraint_error(out) < p.solver.rtol);
          if (t_sw == 0) {
            jump = m;
            power.push_back(m);
          } else {
            CHECK(std::abs(m / jump - 1) < 3e-3);
          }
        }
      }
      CHECK(power[1] > power[0]);
      CHECK(power[1] > power[2]);
    }
  }

  TEST_CASE("SSHI on a resistor: the closed form over a load sweep, and the on-time's first order") {
    // The closed form (sshi_ac_power) is the instantaneous inversion at the motion's
    // extrema. A finite on-time t_sw shifts the inversion from the drive's zero by O(t_sw)
    // and rings V^2 through the resistor for t_sw: a first-order error. An independent
    // solution of the circuit under a prescribed drive (scripts/sshi_ac_reference.py, an
    // explicit ODE solver at rtol 1e-11, gamma 0.5, omega tau 2) gives +1.14%, +0.61%,
    // +0.31%, +0.16% at T/80 to T/640: consecutive differences of order 0.85 and 0.93,
    // still approaching 1. Here, on the weakly coupled beam (alpha 0.02), the load sweep
    // at T/640 is within 1% of the closed form (the on-time's error plus the scene's own,
    // 0.2%, as the instantaneous jump's), the observed orders are in [0.8, 1.2], and the
    // Richardson limit 2 P(T/640) - P(T/320) is within 0.5% of the closed form and 0.25%
    // of the instantaneous jump's power. The jump (with a hold-off of T/8, without which
    // the ringing it starts refired it at omega tau = 8) is within 1% at every load.
    const double w = 10.0, T = 2 * kPi / w;
    for (double g : {0.5, 0.8})
      for (double wt : {0.5, 2.0, 8.0})
        for (double t_sw : {0.0, T / 640}) {
          double th = 0;
          const double m = sshi_ac_run(w, wt / w, g, t_sw, &th);
          MESSAGE("SSHI on a resistor gamma " << g << " omega tau " << wt << std::string(t_sw > 0 ? " resolved T/640" : " jump")
                                              << ": P " << m << ", closed form " << th << " ("
                                              << (m / th - 1) * 100 << "%)");
          CHECK(std::abs(m / th - 1) < 0.01);
        }
    std::vector<double> p;
    double th = 0;
    for (int n : {80, 160, 320, 640}) p.push_back(sshi_ac_run(w, 2.0 / w, 0.5, T / n, &th));
    for (std::size_t k = 0; k < p.size(); ++k) MESSAGE("T/" << (80 << k) << ": " << (p[k] / th - 1) * 100 << "% off the closed form");
    for (std::size_t k = 2; k < p.size(); ++k) {
      const double order = std::log2((p[k - 2] - p[k - 1]) / (p[k - 1] - p[k]));
      MESSAGE("observed order T/" << (80 << (k - 1)) << " -> T/" << (80 << k) << ": " << order);
      CHECK(order > 0.8);
      CHECK(order < 1.2);
    }
    const double limit = 2 * p[3] - p[2], jump = sshi_ac_run(w, 2.0 / w, 0.5, 0.0);
    MESSAGE("Richardson limit " << (limit / th - 1) * 100 << "% off the closed form, "
                                << (limit / jump - 1) * 100 << "% off the instantaneous jump");
    CHECK(std::abs(limit / th - 1) < 5e-3);
    CHECK(std::abs(limit / jump - 1) < 2.5e-3);
  }
}
