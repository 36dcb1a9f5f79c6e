// The analytic Jacobian of the beam's residual against central finite differences, shared
// by the suites that add circuit equations (test_electrodes.cpp, test_switched_interfaces.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "config.hpp"
#include "structure/beam.hpp"
#include "structure/initial_shape.hpp"
#include "structure/sparse_pattern.hpp"

namespace piezoflag::testing {

inline std::vector<std::vector<double>> dense(const SparsePattern& P) {
  const int n = P.size();
  std::vector<std::vector<double>> D(n, std::vector<double>(n, 0.0));
  for (int c = 0; c < n; ++c)
    for (auto k = P.colptr()[c]; k < P.colptr()[c + 1]; ++k)
      D[P.rowind()[k]][c] += P.values()[k];
  return D;
}

/// max |J - J_fd| / max |J_fd| at a randomly perturbed state, in the circuits' `modes` (the
/// bridges' and switches' conduction states, Beam::set_bridge_modes; empty: all 0).
inline double jacobian_error(const Params& p, const std::vector<int>& modes = {}) {
  Beam beam(p.flag, p.circuit);
  const BeamLayout& L = beam.layout();
  std::vector<double> y, yp;
  const auto X = initial_positions(beam, p.flag.initial);
  beam.consistent_state(0.3, X, std::vector<Vec2>(X.size(), Vec2::Zero()), {}, {}, y, yp);
  if (!modes.empty()) beam.set_bridge_modes(modes);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int i = 0; i < L.size; ++i) {
    y[i] += u(rng);
    yp[i] += u(rng);
  }
  const double t = 0.3, cj = 17.0, h = 1e-7;
  SparsePattern P(L.size);
  BeamKinematics kin;
  beam.jacobian(t, cj, y.data(), P, kin);
  beam.jacobian(t, cj, y.data(), P, kin); // the second pass uses the recorded pattern
  const auto Ja = dense(P);
  std::vector<double> r1(L.size), r2(L.size);
  double max_err = 0.0, max_val = 0.0;
  for (int c = 0; c < L.size; ++c) {
    auto yy = y, yyp = yp;
    yy[c] += h;
    yyp[c] += cj * h;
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
  return max_err / max_val;
}

} // namespace piezoflag::testing
