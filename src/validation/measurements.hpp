#pragma once
/// \file measurements.hpp
/// Measurements shared by the validation tests and `piezoflag validate`: energy-balance
/// defect, constraint error, harmonic amplitude, and the exact forced-heave initial state.

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <vector>

#include "beam.hpp"
#include "initial_shape.hpp"
#include "drivers/structure_driver.hpp"
#include "validation/analytic.hpp"

namespace piezoflag::validation {

inline analytic::LinearBeam linear_beam(const Params& p) {
  return {p.flag.mass_ratio, p.flag.stiffness, p.circuit.alpha, p.circuit.beta, p.circuit.omega0};
}

/// Energy balance defect: max_t |E(t) - E(0) - (w_in - w_r - w_damp)(t)| over the energy scale
/// max(|E|, w_in, w_r) of the run (E = e_mech + e_elec).
inline double energy_defect(const RunOutput& out) {
  const Sample& s0 = out.samples.front();
  const double e0 = s0.e_mech + s0.e_elec;
  double worst = 0.0, scale = 0.0;
  for (const Sample& s : out.samples) {
    const double e = s.e_mech + s.e_elec;
    worst = std::max(worst, std::abs(e - e0 - (s.w_in - s.w_r - s.w_damp)));
    scale = std::max({scale, std::abs(e), std::abs(s.w_in), std::abs(s.w_r), std::abs(s.e_mech)});
  }
  return worst / scale;
}

inline double max_constraint_error(const RunOutput& out) {
  double c = 0.0;
  for (const Sample& s : out.samples)
    c = std::max(c, s.constraint_err);
  return c;
}

/// Amplitude of the component at omega of y(t) over [t0, t1] (least squares on
/// c + a cos(omega t) + b sin(omega t)).
inline double harmonic_amplitude(const RunOutput& out, double omega, double t0, double t1,
                                 double Sample::*field) {
  std::vector<const Sample*> win;
  for (const Sample& s : out.samples)
    if (s.t >= t0 - 1e-12 && s.t <= t1 + 1e-12) win.push_back(&s);
  Eigen::MatrixXd A(win.size(), 3);
  Eigen::VectorXd b(win.size());
  for (std::size_t i = 0; i < win.size(); ++i) {
    const double t = win[i]->t;
    A(i, 0) = 1.0;
    A(i, 1) = std::cos(omega * t);
    A(i, 2) = std::sin(omega * t);
    b[i] = win[i]->*field;
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  return std::hypot(c[1], c[2]);
}

/// The exact harmonic state of the forced-heave cantilever (clamp at s = 0 for a regular
/// flag, at s = 1 for an inverted one) at t = 0, y = A Im[Y e^{i omega t}].
inline InitialState harmonic_heave_state(const Params& p) {
  Beam beam(p.flag, p.circuit);
  const analytic::LinearBeam lb = linear_beam(p);
  const double A = p.flag.heave.amplitude, w = p.flag.heave.omega;
  const int N = p.flag.n_segments;
  const bool inverted = p.flag.orientation == Orientation::Inverted;
  std::vector<double> y(N + 1), yt(N + 1);
  std::vector<analytic::HarmonicShape> shape(N + 1);
  for (int k = 0; k <= N; ++k) {
    const double s = double(k) / N;
    shape[k] = analytic::heave_shape(lb, w, inverted ? 1.0 - s : s);
    y[k] = A * shape[k].Y.imag();
    yt[k] = A * w * shape[k].Y.real();
  }
  InitialState st;
  st.X = positions_from_heights(beam, y);
  st.V.resize(N + 1);
  for (int k = 0; k <= N; ++k)
    st.V[k] = Vec2(0.0, yt[k]);
  if (p.circuit.active()) {
    for (int i = 0; i < beam.layout().n_curv; ++i) {
      const auto& h = shape[beam.curvature_node(i)];
      st.volt.push_back(A * h.V.imag());
      st.phi.push_back(A * h.Phi.imag());
    }
  }
  return st;
}

} // namespace piezoflag::validation
