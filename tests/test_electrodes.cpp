// Electrodes of finite length (issue 13): continuous fields restricted to a span and
// equipotential segments, in the beam–circuit DAE (structure/beam.*) and in the linear
// theory (src/model/analytic.*, ElectrodeHeave). docs/circuits.md has the derivations.
#include <doctest/doctest.h>

#include "test_helpers.hpp"
#include "test_jacobian.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "structure/beam.hpp"
#include "structure/initial_shape.hpp"
#include "structure/sparse_pattern.hpp"
#include "validation/cases.hpp"
#include "validation/measurements.hpp"

using namespace piezoflag;
using piezoflag::testing::jacobian_error;
using analytic::ElectrodeHeave;
using analytic::LinearElectrode;

namespace {

constexpr double kPi = std::numbers::pi;

ElectrodeParams electrode(double s0, double s1, ElectrodeKind kind, double alpha = 0.3,
                          double beta = 1.0, double omega0 = 0.0) {
  ElectrodeParams e;
  e.span = {s0, s1};
  e.kind = kind;
  e.alpha = alpha;
  e.beta = beta;
  e.omega0 = omega0;
  return e;
}

Params mixed_case(Ends ends) {
  Params p;
  p.flag.n_segments = 10;
  p.flag.ends = ends;
  p.flag.stiffness = 0.7;
  p.flag.mass_ratio = 1.3;
  p.flag.heave = {0.05, 2.0};
  p.flag.damping = 0.1;
  p.flag.initial = {ShapeKind::Arc, 0.0, 1.2};
  // spans that cut cells in two (0.33, 0.47, 0.81 are off the nodes k/10)
  p.circuit.electrodes = {electrode(0.0, 0.33, ElectrodeKind::Continuous, 0.5, 0.7, 3.0),
                          electrode(0.33, 0.47, ElectrodeKind::Segment, 0.4, 0.3, 0.0),
                          electrode(0.47, 0.81, ElectrodeKind::Segment, 0.6, 0.9, 2.0),
                          electrode(0.81, 1.0, ElectrodeKind::Continuous, 0.2, 1.5, 0.0)};
  return p;
}

/// Regular cantilever heaved at the clamp, as in paper A.2.1 (m* = K* = 1, A = 1e-3).
Params heave_scene(double omega, int n, std::vector<ElectrodeParams> el) {
  Params p = validation::heave_case(omega, 0.0, n);
  p.circuit.alpha = 0.0;
  p.circuit.electrodes = std::move(el);
  return p;
}

std::vector<LinearElectrode> linear(const std::vector<ElectrodeParams>& el) {
  std::vector<LinearElectrode> out;
  for (const ElectrodeParams& e : el)
    out.push_back({e.span[0], e.span[1], e.kind == ElectrodeKind::Segment, e.alpha, e.beta,
                   e.omega0});
  return out;
}

/// The closed form's harmonic state on the case's nodes (regular orientation: s from the
/// clamp), one voltage per DAE circuit, so the run starts on its steady state.
InitialState harmonic_start(const Params& p, const ElectrodeHeave& h) {
  Beam beam(p.flag, p.circuit);
  const int N = p.flag.n_segments;
  const double A = p.flag.heave.amplitude, w = p.flag.heave.omega;
  std::vector<double> y(N + 1);
  InitialState st;
  st.V.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    const auto s = h.at(double(k) / N);
    y[k] = A * s.Y.imag();
    st.V[k] = Vec2(0.0, A * w * s.Y.real());
  }
  st.X = positions_from_heights(beam, y);
  for (const BeamCircuit& c : beam.circuits()) {
    // a continuous patch: the field's voltage at its node; a segment: its V
    const double s = c.segment ? 0.5 * (p.circuit.electrodes[c.electrode].span[0] +
                                        p.circuit.electrodes[c.electrode].span[1])
                               : double(beam.curvature_node(c.taps[0].node)) / N;
    const auto v = c.segment ? h.segment_voltage(c.electrode) : h.at(s).V;
    st.volt.push_back(A * v.imag());
    st.phi.push_back(A * (v / std::complex<double>(0.0, w)).imag());
  }
  return st;
}

struct HeaveMeasure {
  double amp = 0, exact = 0, power = 0, exact_power = 0, constraint = 0;
  std::string status;
};

/// Tip amplitude and mean resistor power over whole periods of a run started on the
/// closed form's harmonic state.
HeaveMeasure measure_heave(const Params& p) {
  const ElectrodeHeave h(p.flag.mass_ratio, p.flag.stiffness, linear(p.circuit.electrodes),
                         p.flag.heave.omega);
  const InitialState st = harmonic_start(p, h);
  const RunOutput out = simulate(p, &st);
  const double w = p.flag.heave.omega, period = 2 * kPi / w, A = p.flag.heave.amplitude;
  const double t1 = out.samples.back().t;
  const double t0 = t1 - std::floor((t1 - 1.0) / period) * period;
  HeaveMeasure m;
  m.status = out.status;
  m.amp = validation::harmonic_amplitude(out, w, t0, t1, &Sample::tip_y) / A;
  m.exact = std::abs(h.tip());
  // The mean power from w_r over the window: its start is the sample nearest t0 (the
  // samples are T/64 apart, so the window is whole periods to 1/128 of one).
  const Sample* first = &out.samples.front();
  for (const Sample& s : out.samples)
    if (std::abs(s.t - t0) < std::abs(first->t - t0)) first = &s;
  const Sample& last = out.samples.back();
  m.power = (last.w_r - first->w_r) / (last.t - first->t) / (A * A);
  m.exact_power = h.mean_resistor_power();
  m.constraint = validation::max_constraint_error(out);
  return m;
}

double observed_order(double e_coarse, double e_fine, double ratio) {
  return std::log(e_coarse / e_fine) / std::log(ratio);
}

} // namespace

TEST_SUITE("electrodes" * piezoflag::testing::unit) {
  TEST_CASE("analytic Jacobian matches finite differences with electrodes of every kind") {
    // Continuous and segment spans that cut cells, RC and RLC, damping, clamp and pins.
    for (Ends ends : {Ends::ClampedFree, Ends::PinnedPinned}) {
      const double e = jacobian_error(mixed_case(ends));
      INFO("ends " << to_string(ends) << ": relative error " << e);
      CHECK(e < 1e-6); // as in the beam suite: central differences, h = 1e-7
    }
  }

  TEST_CASE("layout: one charge per tapped node or per segment, a voltage per segment") {
    Params p = mixed_case(Ends::ClampedFree);
    Beam beam(p.flag, p.circuit);
    const BeamLayout& L = beam.layout();
    // N = 10 inverted clamp: curvature nodes 1..10 (node 10 the clamp, cell [0.95, 1]).
    // [0, 0.33]: nodes 1..3 (node 3's cell [0.25, 0.35] cut); [0.81, 1]: nodes 8 (cut), 9, 10.
    CHECK(L.n_circ == 3 + 2 + 3);
    CHECK(L.n_segment == 2);
    CHECK(L.n_inductor == 3 + 1);
    CHECK(L.size == L.volt + 2);
    double covered = 0.0;
    for (const BeamCircuit& c : beam.circuits())
      if (!c.segment) covered += c.length;
    // continuous spans: [0.05, 0.33] (no curvature node at the free end) and [0.81, 1]
    CHECK(covered == doctest::Approx(0.28 + 0.19).epsilon(1e-12));
  }

  TEST_CASE("a continuous electrode over [0, 1] is the [circuit] field") {
    // Same physics, different bookkeeping: the runs agree to round-off and the solver
    // tolerance (both rtol 1e-8 on the same steps up to round-off).
    Params a = validation::pinned_case(24, 2.0, 1e-8);
    a.circuit = {0.3, 1.0, 10.0};
    Params b = a;
    b.circuit = {};
    b.circuit.electrodes = {electrode(0.0, 1.0, ElectrodeKind::Continuous, 0.3, 1.0, 10.0)};
    const RunOutput ra = simulate(a), rb = simulate(b);
    REQUIRE(ra.status == "complete");
    REQUIRE(rb.status == "complete");
    double dy = 0, dv = 0, de = 0;
    for (std::size_t i = 0; i < ra.samples.size(); ++i) {
      dy = std::max(dy, std::abs(ra.samples[i].mid_y - rb.samples[i].mid_y));
      dv = std::max(dv, std::abs(ra.samples[i].mid_v - rb.samples[i].mid_v));
      de = std::max(de, std::abs(ra.samples[i].e_elec - rb.samples[i].e_elec) +
                            std::abs(ra.samples[i].w_r - rb.samples[i].w_r));
    }
    INFO("dy " << dy << ", dv " << dv << ", de " << de);
    CHECK(dy < 1e-9 * 1e-3 * 1e3); // 1e-9 of the amplitude 1e-3, times a margin of 1e3
    CHECK(dv < 1e-9);
    CHECK(de < 1e-12);
  }

  TEST_CASE("energy balance with continuous and segment electrodes (RC and RLC)") {
    // The semi-discrete system keeps dE/dt = P_in - P_r - P_damp exactly; with rtol 1e-8
    // the defect is the integrator's, ~rtol^(2/3) = 5e-6 (the energy suite's bound 1e-5).
    Params p = mixed_case(Ends::ClampedFree);
    p.flag.n_segments = 40;
    p.flag.damping = 0.0;
    p.flag.initial = {};
    p.flag.heave = {1e-2, 3.0};
    p.run.t_end = 6.0;
    p.solver.rtol = 1e-8;
    p.solver.atol = 1e-12;
    const RunOutput out = simulate(p);
    REQUIRE(out.status == "complete");
    const double d = validation::energy_defect(out);
    INFO("energy defect " << d << ", w_r " << out.samples.back().w_r);
    CHECK(out.samples.back().w_r > 0.0);
    CHECK(out.samples.back().e_elec > 0.0);
    CHECK(d < 1e-5);
  }

  TEST_CASE("closed form: a continuous electrode over [0, 1] is the A.2.1 closed form") {
    const analytic::LinearBeam lb{1.0, 1.0, 0.3, 1.0, 0.0};
    for (double w : {1.0, 3.8, 10.0, 25.0}) {
      const ElectrodeHeave h(1.0, 1.0, {{0.0, 1.0, false, 0.3, 1.0, 0.0}}, w);
      CHECK(std::abs(h.tip() - analytic::heave_tip_transfer(lb, w)) <
            1e-10 * std::abs(h.tip()));
      CHECK(h.mean_resistor_power() ==
            doctest::Approx(analytic::heave_mean_resistor_power(lb, w)).epsilon(1e-10));
    }
  }

  TEST_CASE("closed form: the clamp's work rate equals the resistors' power") {
    // An independent check of the piecewise solution: energy flows in only at the clamp.
    const std::vector<std::vector<LinearElectrode>> layouts{
        {{0.5, 1.0, false, 0.3, 1.0, 0.0}},
        {{0.0, 0.5, false, 0.3, 1.0, 5.0}},
        {{0.0, 1.0, true, 0.3, 1.0, 0.0}},
        {{0.2, 0.6, true, 0.5, 0.3, 4.0}, {0.6, 0.9, false, 0.4, 2.0, 0.0}},
    };
    for (const auto& el : layouts)
      for (double w : {2.0, 3.5, 12.0}) {
        const ElectrodeHeave h(1.0, 1.0, el, w);
        INFO("omega " << w << ": P_r " << h.mean_resistor_power() << ", clamp "
                      << h.mean_clamp_power());
        CHECK(h.mean_resistor_power() > 0.0);
        CHECK(h.mean_clamp_power() == doctest::Approx(h.mean_resistor_power()).epsilon(1e-9));
      }
  }

  TEST_CASE("closed form: K equal segments tend to the continuous field at order 2") {
    // With each segment's V = H (mean curvature over it), the segments replace the field's
    // moment by its projection on piecewise constants; the response is a quadratic
    // functional of that projection, so its error is O(h^2) = O(K^-2) (docs/circuits.md).
    for (double w : {3.0, 10.0}) {
      const ElectrodeHeave field(1.0, 1.0, {{0.0, 1.0, false, 0.3, 1.0, 0.0}}, w);
      std::vector<double> err;
      for (int K : {4, 8, 16, 32}) {
        std::vector<LinearElectrode> el;
        for (int k = 0; k < K; ++k)
          el.push_back({double(k) / K, double(k + 1) / K, true, 0.3, 1.0, 0.0});
        const ElectrodeHeave seg(1.0, 1.0, el, w);
        err.push_back(std::abs(seg.tip() - field.tip()) / std::abs(field.tip()));
      }
      for (std::size_t i = 0; i + 1 < err.size(); ++i) {
        const double q = observed_order(err[i], err[i + 1], 2.0);
        INFO("omega " << w << ": K = " << (4 << i) << " error " << err[i] << ", order " << q);
        CHECK(q == doctest::Approx(2.0).epsilon(0.1));
      }
    }
  }
}

TEST_SUITE("electrodes_validation" * piezoflag::testing::validation) {
  // Runs started on the closed form's harmonic state (so no transient), N = 100, rtol 1e-5:
  // the tolerance of the forced_heave suite (2%: the O(ds^2) shift of the second bending
  // frequency amplified near it, ~0.7%, plus ~0.1% from rtol).
  void check_heave(const Params& p) {
    const HeaveMeasure m = measure_heave(p);
    REQUIRE(m.status == "complete");
    INFO("omega " << p.flag.heave.omega << ": |y_tip|/A " << m.amp << " exact " << m.exact
                  << "; <P_r>/A^2 " << m.power << " exact " << m.exact_power);
    CHECK(m.amp == doctest::Approx(m.exact).epsilon(0.02));
    // The power is quadratic in the amplitudes: twice the tolerance.
    CHECK(m.power == doctest::Approx(m.exact_power).epsilon(0.04));
    CHECK(m.constraint < p.solver.rtol);
  }

  TEST_CASE("coverage: a continuous electrode on the free half [0.5, 1]") {
    for (double w : {3.3, 10.0, 15.0})
      check_heave(heave_scene(w, 100, {electrode(0.5, 1.0, ElectrodeKind::Continuous)}));
  }

  TEST_CASE("one segment over the whole cantilever: amplification and power") {
    for (double w : {3.3, 10.0, 15.0})
      check_heave(heave_scene(w, 100, {electrode(0.0, 1.0, ElectrodeKind::Segment)}));
  }

  TEST_CASE("K equal segments converge to the continuous field at order 2 (DAE)") {
    // Pinned–pinned beam released from 1e-3 sin(pi s) (paper A.2.2 scene, RC, alpha = 0.5,
    // beta = 0.3 so that the circuit acts within t = 2), N = 96, rtol 1e-9: the difference
    // to the continuous run on the same grid is the segments' error alone. Expected O(K^-2)
    // (see the closed-form case); asserted within [1.7, 2.3]: the pinned ends' uncovered
    // half cells and the time error (~1e-9 relative) perturb the ratio of errors ~1e-3
    // and ~1e-4 by well under 15%.
    auto run = [](std::vector<ElectrodeParams> el) {
      Params p = validation::pinned_case(96, 2.0, 1e-9);
      p.circuit = {};
      p.circuit.electrodes = std::move(el);
      return simulate(p);
    };
    const RunOutput field = run({electrode(0.0, 1.0, ElectrodeKind::Continuous, 0.5, 0.3)});
    REQUIRE(field.status == "complete");
    std::vector<double> err;
    for (int K : {3, 6, 12}) {
      std::vector<ElectrodeParams> el;
      for (int k = 0; k < K; ++k)
        el.push_back(electrode(double(k) / K, double(k + 1) / K, ElectrodeKind::Segment, 0.5, 0.3));
      const RunOutput seg = run(el);
      REQUIRE(seg.status == "complete");
      double e = 0;
      for (std::size_t i = 0; i < seg.samples.size(); ++i)
        e = std::max(e, std::abs(seg.samples[i].mid_y - field.samples[i].mid_y));
      err.push_back(e / 1e-3);
    }
    for (std::size_t i = 0; i + 1 < err.size(); ++i) {
      const double q = observed_order(err[i], err[i + 1], 2.0);
      INFO("K = " << (3 << i) << ": error " << err[i] << ", next " << err[i + 1] << ", order "
                  << q);
      CHECK(q > 1.7);
      CHECK(q < 2.3);
    }
  }
}
