#include "model/harmonic_state.hpp"

#include <vector>

#include "structure/beam.hpp"
#include "structure/initial_shape.hpp"

namespace piezoflag::model {

InitialState harmonic_heave_state(const Params& p) {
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

} // namespace piezoflag::model
