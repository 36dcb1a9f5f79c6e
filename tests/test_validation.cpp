// Validation of the structure–circuit solver against exact solutions, conservation
// laws and observed convergence orders (issue: foundation). Every reference is derived
// in src/model/analytic.* and tested there.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <numbers>

#include "analysis/time_series.hpp"
#include "structure/initial_shape.hpp"
#include "validation/cases.hpp"

using namespace piezoflag;
using namespace piezoflag::validation;

namespace {

constexpr double kPi = std::numbers::pi;

double observed_order(double e_coarse, double e_fine, double ratio) {
  return std::log(e_coarse / e_fine) / std::log(ratio);
}

/// A large-deflection scene: clamped–free flag released from an arc.
Params arc_release(double curvature, double t_end) {
  Params p;
  p.run.t_end = t_end;
  p.run.sample_dt = 0.01;
  p.flag.ends = Ends::ClampedFree;
  p.flag.orientation = Orientation::Inverted;
  p.flag.stiffness = 0.25;
  p.flag.initial = {ShapeKind::Arc, 0.0, curvature};
  p.circuit = {0.5, 0.3, 0.0};
  // Releasing an arc whose curvature does not vanish at the free end excites every
  // discrete bending mode; undamped, IDA must resolve the highest (omega ~ 4e4 at N = 150).
  // A Kelvin–Voigt damping eta = 4e-4 K* damps modes above omega ~ 2000 within a few of
  // their periods and changes the first mode's damping ratio by eta omega_1/(2 K*) ~ 4e-4.
  p.flag.damping = 4e-4 * p.flag.stiffness;
  p.solver.rtol = 1e-6;
  p.solver.atol = 1e-9;
  return p;
}

/// Runs to the end; the constraint holds to the Newton tolerance (which IDA ties to rtol);
/// the energy balance holds to the global error, which for BDF2 under local error control
/// scales like rtol^(2/3) (asserted in "convergence"): allow 5 rtol^(2/3).
void check_hard_case(const Params& p) {
  const RunOutput out = simulate(p);
  INFO("status " << out.status << " " << out.reason << ", steps " << out.stats.steps);
  REQUIRE(out.status == "complete");
  CHECK(out.samples.back().t == doctest::Approx(p.run.t_end));
  const double c = max_constraint_error(out), e = energy_defect(out);
  INFO("constraint_err " << c << ", energy defect " << e);
  CHECK(c < p.solver.rtol);
  CHECK(e < 5 * std::pow(p.solver.rtol, 2.0 / 3.0));
}

} // namespace

TEST_SUITE("pinned_pinned" * piezoflag::testing::validation) {
  TEST_CASE("free vibration of the simply supported piezoelectric beam (paper A.2.2)") {
    // N = 150, t in [0, 20]. Against the semi-discrete exact solution the error is the
    // time-integration error (rtol 1e-8); against the continuous one it adds the O(ds^2)
    // frequency error pi^2 ds^2/12 accumulated over ~31 periods (~2e-4 of the amplitude
    // after the circuit's damping).
    const Params p = pinned_case(150, 20.0, 1e-8);
    const RunOutput out = simulate(p);
    REQUIRE(out.status == "complete");
    const ModalError semi = pinned_error(out, p, analytic::central_difference_lambda(150));
    const ModalError cont = pinned_error(out, p, kPi * kPi);
    INFO("semi-discrete: y " << semi.y << ", v " << semi.v << "; continuous: y " << cont.y << ", v "
                             << cont.v);
    CHECK(semi.y < 1e-4);
    CHECK(semi.v < 1e-4);
    CHECK(cont.y < 1e-3);
    CHECK(cont.v < 1e-3);
    CHECK(max_constraint_error(out) < 1e-10);
  }
}

TEST_SUITE("forced_heave" * piezoflag::testing::validation) {
  // |y_tip|/A of the steady state from time-domain runs started in the exact harmonic
  // state (so the nearly undamped RLC first mode needs no 1e5-long settling), measured by
  // a least-squares fit at the forcing frequency over whole periods. Tolerance 2%: with
  // N = 100 the second bending frequency is 4.2e-4 low (measured: -1.04e-2, -2.66e-3,
  // -6.6e-4 at N = 20, 40, 80), which moves |y_tip| by about 4.2e-4 * omega_2 / |omega -
  // omega_2| <= 0.7% at the frequencies below (omega_2 = 23.0 with the RC circuit); the
  // first mode's error is 5x smaller; rtol 1e-5 adds ~0.1%.
  void check_amplification(double omega, double omega0) {
    const Params p = heave_case(omega, omega0);
    const Amplification a = heave_amplification(p);
    REQUIRE(a.status == "complete");
    INFO("omega " << omega << ", omega0 " << omega0 << ": measured " << a.measured << ", exact "
                  << a.exact);
    CHECK(a.measured == doctest::Approx(a.exact).epsilon(0.02).scale(0));
    CHECK(a.constraint < p.solver.rtol); // the Newton tolerance
  }

  TEST_CASE("RC circuit (omega0 = 0): amplification across both first resonances") {
    for (double w : {1.0, 3.3, 3.8, 10.0, 15.0, 21.0, 25.0, 30.0})
      check_amplification(w, 0.0);
  }

  TEST_CASE("RLC circuit (omega0 = 15): the trough at omega = omega0") {
    for (double w : {1.0, 3.3, 3.8, 10.0, 14.0, 15.0, 16.0, 21.0})
      check_amplification(w, 15.0);
    // The trough: the inductor's resonance adds damping exactly at omega0.
    const double rc = std::abs(analytic::heave_tip_transfer(linear_beam(heave_case(15, 0)), 15));
    const double rlc = std::abs(analytic::heave_tip_transfer(linear_beam(heave_case(15, 15)), 15));
    CHECK(rlc < 0.7 * rc);
  }

  TEST_CASE("inverted orientation gives the mirror-image response") {
    Params p = heave_case(10.0, 0.0);
    p.flag.orientation = Orientation::Inverted;
    const Amplification a = heave_amplification(p);
    REQUIRE(a.status == "complete");
    CHECK(a.measured == doctest::Approx(a.exact).epsilon(0.02).scale(0));
  }
}

TEST_SUITE("energy" * piezoflag::testing::validation) {
  // The semi-discrete system keeps dE/dt = P_in - P_r exactly (docs/theory.md "Energy"); what is
  // left is the integrator's error, which shrinks with the tolerance.
  TEST_CASE("heaving clamp, RC: e_mech + e_elec + w_r - w_in is constant") {
    Params p = heave_case(3.0, 0.0, 60);
    p.run.t_end = 20;
    p.solver.rtol = 1e-8;
    p.solver.atol = 1e-12;
    const RunOutput out = simulate(p); // from rest: transients and forcing together
    REQUIRE(out.status == "complete");
    const double d = energy_defect(out);
    INFO("energy defect " << d << ", w_in " << out.samples.back().w_in);
    CHECK(out.samples.back().w_r > 0.0);
    CHECK(d < 1e-5);
  }

  TEST_CASE("RLC: the balance holds with the inductor's energy") {
    Params p = heave_case(3.0, 15.0, 60);
    p.run.t_end = 20;
    p.solver.rtol = 1e-8;
    p.solver.atol = 1e-12;
    const RunOutput out = simulate(p);
    REQUIRE(out.status == "complete");
    CHECK(energy_defect(out) < 1e-5);
  }

  TEST_CASE("alpha = 0: the mechanical energy alone is conserved (large amplitude)") {
    Params p = pinned_case(60, 5.0, 1e-8);
    p.flag.initial.amplitude = 0.1;
    p.solver.atol = 1e-10;
    p.circuit.alpha = 0.0;
    const RunOutput out = simulate(p);
    REQUIRE(out.status == "complete");
    double e0 = out.samples.front().e_mech, worst = 0.0;
    for (const Sample& s : out.samples) {
      CHECK(s.e_elec == 0.0);
      CHECK(s.w_in == doctest::Approx(0.0).epsilon(1e-14));
      worst = std::max(worst, std::abs(s.e_mech - e0));
    }
    INFO("relative drift " << worst / e0);
    CHECK(worst / e0 < 1e-5);
  }

  TEST_CASE("open circuit (beta = 1e8): mechanical plus electrical energy is conserved") {
    Params p = pinned_case(60, 5.0, 1e-8);
    p.flag.initial.amplitude = 0.1;
    p.solver.atol = 1e-10;
    p.circuit = {0.3, 1e8, 0.0};
    const RunOutput out = simulate(p);
    REQUIRE(out.status == "complete");
    const double e0 = out.samples.front().e_mech + out.samples.front().e_elec;
    double worst = 0.0, emax = 0.0;
    for (const Sample& s : out.samples) {
      worst = std::max(worst, std::abs(s.e_mech + s.e_elec - e0));
      emax = std::max(emax, s.e_elec);
    }
    INFO("relative drift " << worst / e0 << ", max e_elec " << emax);
    CHECK(emax > 1e-3 * e0); // the circuit does store energy
    CHECK(worst / e0 < 1e-5);
    CHECK(out.samples.back().w_r < 1e-6 * e0);
  }
}

TEST_SUITE("convergence" * piezoflag::testing::validation) {
  TEST_CASE("second order in 1/N: pinned-pinned against the continuous exact solution") {
    std::vector<double> err;
    for (int n : {16, 32, 64}) {
      const Params p = pinned_case(n, 2.0, 1e-10);
      const RunOutput out = simulate(p);
      REQUIRE(out.status == "complete");
      err.push_back(pinned_error(out, p, kPi * kPi).y);
    }
    const double q1 = observed_order(err[0], err[1], 2), q2 = observed_order(err[1], err[2], 2);
    INFO("errors " << err[0] << " " << err[1] << " " << err[2] << ", orders " << q1 << " " << q2);
    CHECK(q1 > 1.8);
    CHECK(q2 > 1.8);
  }

  TEST_CASE("second order in 1/N: cantilever first natural frequency (clamp and free end)") {
    // omega_1 = 1.875104^2 sqrt(K*/ (1/m*)) for alpha = 0, measured from zero crossings of a
    // run started in the first mode shape.
    const double k1 = 1.8751040687119611;
    std::vector<double> err;
    // Measured: 1.29e-2, 3.29e-3, 8.2e-4 at N = 8, 16, 32 (the time error at rtol 1e-7 is
    // two orders below the last).
    for (int n : {8, 16, 32}) {
      Params p;
      p.run.t_end = 6 * 2 * kPi / (k1 * k1);
      p.run.sample_dt = p.run.t_end / 3000;
      p.flag.n_segments = n;
      p.flag.orientation = Orientation::Regular;
      p.solver.rtol = 1e-7;
      p.solver.atol = 1e-11;
      Beam beam(p.flag, p.circuit);
      const double c = (std::cos(k1) + std::cosh(k1)) / (std::sin(k1) + std::sinh(k1));
      std::vector<double> y(n + 1);
      for (int k = 0; k <= n; ++k) {
        const double s = k1 * k / double(n);
        y[k] = 1e-4 * (std::cosh(s) - std::cos(s) - c * (std::sinh(s) - std::sin(s)));
      }
      InitialState st;
      st.X = positions_from_heights(beam, y);
      const RunOutput out = simulate(p, &st);
      REQUIRE(out.status == "complete");
      std::vector<double> t, tip;
      for (const Sample& s : out.samples) {
        t.push_back(s.t);
        tip.push_back(s.tip_y);
      }
      const auto stats = analysis::periodic_stats(t, tip, 0.0);
      err.push_back(std::abs(stats.omega / (k1 * k1) - 1.0));
    }
    const double q1 = observed_order(err[0], err[1], 2), q2 = observed_order(err[1], err[2], 2);
    INFO("relative frequency errors " << err[0] << " " << err[1] << " " << err[2] << ", orders "
                                      << q1 << " " << q2);
    CHECK(q1 > 1.8);
    CHECK(q2 > 1.8);
  }

  TEST_CASE("IDA: time error falls like rtol^(2/3) (BDF2 under local error control)") {
    // For a method of order q the global error of a tolerance-controlled run scales like
    // rtol^(q/(q+1)); with max_order = 2 that is 2/3.
    std::vector<double> err;
    const std::vector<double> rtols{1e-6, 1e-7, 1e-8};
    for (double r : rtols) {
      const Params p = pinned_case(40, 5.0, r);
      const RunOutput out = simulate(p);
      REQUIRE(out.status == "complete");
      err.push_back(pinned_error(out, p, analytic::central_difference_lambda(40)).y);
    }
    const double q = observed_order(err[0], err[2], 100);
    INFO("errors " << err[0] << " " << err[1] << " " << err[2] << ", order in rtol " << q);
    CHECK(q > 0.55);
    CHECK(q < 0.85);
  }

  TEST_CASE("fixed_step: first order in dt (paper's scheme)") {
    std::vector<double> err;
    for (double dt : {2e-3, 1e-3, 5e-4}) {
      Params p = pinned_case(40, 5.0, 1e-8);
      p.solver.method = Method::FixedStep;
      p.solver.dt = dt;
      const RunOutput out = simulate(p);
      REQUIRE(out.status == "complete");
      err.push_back(pinned_error(out, p, analytic::central_difference_lambda(40)).y);
    }
    const double q = observed_order(err[1], err[2], 2);
    INFO("errors " << err[0] << " " << err[1] << " " << err[2] << ", order " << q);
    CHECK(q > 0.9);
    CHECK(q < 1.2);
  }
}

TEST_SUITE("large_deflection" * piezoflag::testing::validation) {
  TEST_CASE("clamped-free beam under gravity released from an arc (paper A.1, no fluid)") {
    Params p;
    p.run.t_end = 5.0;
    p.run.sample_dt = 0.01;
    p.flag.n_segments = 100;
    p.flag.orientation = Orientation::Regular;
    p.flag.stiffness = 0.01;
    p.flag.froude = 0.5;
    p.flag.gravity_direction = {1.0, 0.0};
    p.flag.initial = {ShapeKind::Arc, 0.0, -1.5}; // A1: angle grows by a = 0.01 per node
    p.flag.damping = 4e-4 * p.flag.stiffness;     // see arc_release
    p.solver.rtol = 1e-6;
    p.solver.atol = 1e-9;
    const RunOutput out = simulate(p);
    REQUIRE(out.status == "complete");
    double ymin = 1e9, ymax = -1e9;
    for (const Sample& s : out.samples) {
      ymin = std::min(ymin, s.tip_y);
      ymax = std::max(ymax, s.tip_y);
    }
    INFO("tip y range " << ymin << " .. " << ymax << ", constraint " << max_constraint_error(out)
                        << ", energy defect " << energy_defect(out));
    CHECK(ymax - ymin > 0.5); // a genuinely large motion
    CHECK(max_constraint_error(out) < p.solver.rtol);
    CHECK(energy_defect(out) < 5 * std::pow(p.solver.rtol, 2.0 / 3.0));
  }
}

TEST_SUITE("hard_cases" * piezoflag::testing::validation) {
  TEST_CASE("stiff circuits: beta = 0.01 and beta = 100 with omega0 = 10") {
    for (double beta : {0.01, 100.0}) {
      Params p = arc_release(1.0, 5.0);
      p.circuit = {0.5, beta, 10.0};
      check_hard_case(p);
    }
  }
  TEST_CASE("stiff beam: K* = 0.4 with N = 300") {
    Params p = arc_release(1.0, 5.0);
    p.flag.stiffness = 0.4;
    p.flag.damping = 4e-4 * 0.4;
    p.flag.n_segments = 300;
    check_hard_case(p);
  }
  TEST_CASE("strong coupling: alpha = 0.9") {
    Params p = arc_release(1.0, 5.0);
    p.circuit.alpha = 0.9;
    check_hard_case(p);
  }
  TEST_CASE("large deflection: K* = 0.1 released from an arc turning the tip by 115 degrees") {
    Params p = arc_release(2.0, 2.0);
    p.flag.stiffness = 0.1;
    p.flag.damping = 4e-4 * 0.1;
    check_hard_case(p);
  }
  TEST_CASE("long run: forced heave to t = 200") {
    Params p = heave_case(3.0, 0.0, 60);
    p.run.t_end = 200;
    p.run.sample_dt = 0.05;
    p.solver.rtol = 1e-7;
    p.solver.atol = 1e-10;
    check_hard_case(p); // from rest: the smooth forcing excites no high modes
  }
}

TEST_SUITE("slow" * piezoflag::testing::slow) {
  TEST_CASE("forced heave at N = 200, rtol 1e-7: amplification within 1%") {
    // Second-mode frequency error 4.2/N^2 ~ 1e-4 at N = 200: |y_tip| moves by < 0.2% at
    // these frequencies; the time error at rtol 1e-7 is ~1e-4.
    for (double w0 : {0.0, 15.0})
      for (double w : {3.3, 3.8, 15.0, 21.0, 25.0}) {
        Params p = heave_case(w, w0, 200);
        p.solver.rtol = 1e-7;
        p.solver.atol = 1e-11;
        const Amplification a = heave_amplification(p);
        REQUIRE(a.status == "complete");
        REQUIRE(a.status == "complete");
        INFO("omega " << w << ", omega0 " << w0 << ": measured " << a.measured << ", exact "
                      << a.exact);
        CHECK(a.measured == doctest::Approx(a.exact).epsilon(0.01).scale(0));
      }
  }

  TEST_CASE("the paper's fixed step dt = 2e-4 on the pinned-pinned case (N = 150, t = 20)") {
    // First-order numerical damping: the amplitude error after t is about
    // omega^2 dt t / 2 relative (omega ~ 10): 1e-2 at t = 20. It must be first order: the
    // run at dt = 4e-4 has twice the error within 15%.
    std::vector<double> err;
    for (double dt : {4e-4, 2e-4}) {
      Params p = pinned_case(150, 20.0, 1e-8);
      p.solver.method = Method::FixedStep;
      p.solver.dt = dt;
      const RunOutput out = simulate(p);
      REQUIRE(out.status == "complete");
      err.push_back(pinned_error(out, p, analytic::central_difference_lambda(150)).y);
    }
    INFO("errors " << err[0] << " " << err[1]);
    CHECK(err[1] < 2e-2);
    CHECK(err[0] / err[1] == doctest::Approx(2.0).epsilon(0.15));
  }
}

TEST_SUITE("slow" * piezoflag::testing::slow) {
  TEST_CASE("undamped release from an arc: correct but slow (IDA resolves the top modes)") {
    // The same scene as the hard cases with eta = 0: every discrete mode up to
    // omega ~ 4.5e4 is excited and kept, so h ~ 3e-7 (1.5e6 steps to t = 0.5, ~2 min).
    Params p = arc_release(1.0, 0.25);
    p.flag.damping = 0.0;
    check_hard_case(p);
  }
}
