#pragma once
/// \file circuit_transfer.hpp
/// The lineic circuit's response in the harmonic state (e^{+i omega t}): with the charge
/// Q = v + alpha sqrt(K*) Lambda, dQ/dt = -v/beta - omega0^2 phi and dphi/dt = v,
///     (i omega + 1/beta + omega0^2/(i omega)) V = -alpha sqrt(K*) i omega L
/// for the voltage V and curvature L amplitudes (the linear theory's L = Y''), so V = H L'
/// with the curvature's acceleration L' = -omega^2 L and
///     H(omega) = alpha sqrt(K*) beta omega^2 / (beta (omega0^2 - omega^2) + i omega);
/// a curvature Re(L e^{i omega t}) then drives <v^2> = |H|^2 |L|^2 / 2. One formula for
/// the linear theory (src/model/) and the DMD's per-mode energy (src/analysis/).

#include <cmath>
#include <complex>

namespace piezoflag {

/// H(omega) above; omega > 0 (omega0 = 0: the RC circuit).
inline std::complex<double> circuit_transfer(double alpha, double stiffness, double beta,
                                             double omega0, double omega) {
  return alpha * std::sqrt(stiffness) * beta * omega * omega /
         std::complex<double>{beta * (omega0 * omega0 - omega * omega), omega};
}

} // namespace piezoflag
