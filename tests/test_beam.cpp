// Unit checks of the semi-discrete beam: the analytic Jacobian against finite
// differences, the initial shapes' inextensibility, and the consistent initial state.
#include <doctest/doctest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <random>

#include "structure/beam.hpp"
#include "structure/initial_shape.hpp"
#include "structure/sparse_pattern.hpp"

using namespace piezoflag;

namespace {

Params generic_case(Ends ends, Orientation o) {
  Params p;
  p.flag.n_segments = 8;
  p.flag.ends = ends;
  p.flag.orientation = o;
  p.flag.stiffness = 0.7;
  p.flag.mass_ratio = 1.3;
  p.flag.froude = 0.4;
  p.flag.gravity_direction = {0.6, -0.8};
  p.flag.heave = {0.05, 2.0};
  p.flag.initial = {ShapeKind::Arc, 0.0, 1.2};
  p.circuit = {0.6, 0.7, 3.0};
  return p;
}

// Dense copy of the CSC pattern values.
std::vector<std::vector<double>> dense(const SparsePattern& P) {
  const int n = P.size();
  std::vector<std::vector<double>> D(n, std::vector<double>(n, 0.0));
  for (int c = 0; c < n; ++c)
    for (auto k = P.colptr()[c]; k < P.colptr()[c + 1]; ++k)
      D[P.rowind()[k]][c] = P.values()[k];
  return D;
}

void check_jacobian(const Params& p) {
  Beam beam(p.flag, p.circuit);
  const BeamLayout& L = beam.layout();
  std::vector<double> y, yp;
  const auto X = initial_positions(beam, p.flag.initial);
  beam.consistent_state(0.3, X, std::vector<Vec2>(X.size(), Vec2::Zero()), {}, {}, y, yp);
  // Perturb everything so that no term is accidentally zero.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int i = 0; i < L.size; ++i) {
    y[i] += u(rng);
    yp[i] += u(rng);
  }
  const double t = 0.3, cj = 17.0, h = 1e-7;
  SparsePattern P(L.size);
  BeamKinematics kin;
  beam.jacobian(t, cj, y.data(), P, kin);
  beam.jacobian(t, cj, y.data(), P, kin); // second pass uses the recorded pattern
  const auto Ja = dense(P);
  std::vector<double> r0(L.size), r1(L.size), r2(L.size);
  double max_err = 0.0, max_val = 0.0;
  for (int c = 0; c < L.size; ++c) {
    auto yy = y, yyp = yp;
    yy[c] += h;
    yyp[c] += cj * h; // d/dy + cj d/dy' in one directional difference
    beam.residual(t, yy.data(), yyp.data(), r1.data(), kin);
    yy[c] -= 2 * h;
    yyp[c] -= 2 * cj * h;
    beam.residual(t, yy.data(), yyp.data(), r2.data(), kin);
    for (int r = 0; r < L.size; ++r) {
      const double fd = (r1[r] - r2[r]) / (2 * h);
      max_err = std::max(max_err, std::abs(fd - Ja[r][c]));
      max_val = std::max(max_val, std::abs(fd));
    }
  }
  INFO("max |J - J_fd| = " << max_err << " of max |J| = " << max_val);
  // Central differences with h = 1e-7 on O(1e4)-sized entries: truncation ~h^2, rounding ~eps/h.
  CHECK(max_err < 1e-6 * max_val);
}

} // namespace

TEST_SUITE("beam" * piezoflag::testing::unit) {
  TEST_CASE("analytic Jacobian matches central finite differences") {
    check_jacobian(generic_case(Ends::ClampedFree, Orientation::Inverted));
    check_jacobian(generic_case(Ends::ClampedFree, Orientation::Regular));
    check_jacobian(generic_case(Ends::PinnedFree, Orientation::Inverted));
    check_jacobian(generic_case(Ends::PinnedPinned, Orientation::Regular));
    Params rc = generic_case(Ends::ClampedFree, Orientation::Inverted);
    rc.circuit.omega0 = 0.0;
    check_jacobian(rc);
    Params none = rc;
    none.circuit.alpha = 0.0;
    check_jacobian(none);
    Params damped = generic_case(Ends::ClampedFree, Orientation::Inverted);
    damped.flag.damping = 0.3;
    check_jacobian(damped);
    damped.flag.ends = Ends::PinnedPinned;
    check_jacobian(damped);
  }

  TEST_CASE("layout: alpha = 0 carries no circuit unknowns, RC no flux") {
    Params p = generic_case(Ends::ClampedFree, Orientation::Inverted);
    p.circuit.alpha = 0.0;
    const int N = p.flag.n_segments;
    Beam b0(p.flag, p.circuit);
    CHECK(b0.layout().size == 4 * N + 2 * N); // 2N free comps (x, v) + sigma + mu
    p.circuit.alpha = 0.5;
    p.circuit.omega0 = 0.0;
    Beam b1(p.flag, p.circuit);
    CHECK(b1.layout().size == 6 * N + N); // + Q at N curvature nodes (interior + clamp)
    p.circuit.omega0 = 2.0;
    Beam b2(p.flag, p.circuit);
    CHECK(b2.layout().size == 6 * N + 2 * N);
  }

  TEST_CASE("initial shapes are inextensible and have the requested curvature") {
    Params p = generic_case(Ends::ClampedFree, Orientation::Inverted);
    p.flag.n_segments = 64;
    p.flag.heave = {};
    for (auto o : {Orientation::Inverted, Orientation::Regular}) {
      p.flag.orientation = o;
      Beam beam(p.flag, p.circuit);
      const auto X = initial_positions(beam, p.flag.initial);
      std::vector<double> y, yp;
      beam.consistent_state(0.0, X, std::vector<Vec2>(X.size(), Vec2::Zero()), {}, {}, y, yp);
      BeamKinematics kin;
      beam.evaluate(0.0, y.data(), kin);
      CHECK(beam.constraint_error(kin) < 1e-13);
      // Discrete curvature of the arc: sin(kappa ds)/ds inside, 2 sin(kappa ds/2)/ds at the clamp.
      const double ds = beam.ds(), k = p.flag.initial.curvature;
      for (int i = 0; i < beam.layout().n_curv; ++i) {
        const int node = beam.curvature_node(i);
        const bool clamp = node == 0 || node == p.flag.n_segments;
        const double expect = clamp ? 2 * std::sin(k * ds / 2) / ds : std::sin(k * ds) / ds;
        CHECK(kin.lambda[i] == doctest::Approx(expect).epsilon(1e-12));
      }
    }
  }

  TEST_CASE("consistent state satisfies the residual at t = 0") {
    for (auto ends : {Ends::ClampedFree, Ends::PinnedFree, Ends::PinnedPinned}) {
      Params p = generic_case(ends, Orientation::Inverted);
      p.flag.n_segments = 20;
      Beam beam(p.flag, p.circuit);
      auto X = initial_positions(beam, p.flag.initial);
      std::vector<Vec2> V(X.size(), Vec2(0.1, -0.2)); // arbitrary: projected onto G V = 0
      std::vector<double> y, yp, r(beam.layout().size);
      beam.consistent_state(0.0, X, V, {}, {}, y, yp);
      BeamKinematics kin;
      beam.residual(0.0, y.data(), yp.data(), r.data(), kin);
      double rmax = 0.0;
      for (double v : r)
        rmax = std::max(rmax, std::abs(v));
      // The velocity-level and acceleration-level constraints hold; the force rows are
      // satisfied by construction of y'.
      CHECK(rmax < 1e-9);
    }
  }
}
