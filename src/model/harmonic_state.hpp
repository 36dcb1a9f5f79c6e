#pragma once
/// \file harmonic_state.hpp
/// The linear theory's steady state of a heaved flag, as a discrete initial state: what a
/// case with [flag.heave] start = "harmonic" starts from, and what the forced-heave
/// validation compares against. Linear beam theory, not a check: the run path depends on
/// it, and validation/measurements.hpp re-exports it for the validation cases.

#include "model/analytic.hpp"
#include "model/initial_state.hpp"
#include "piezoflag/params.hpp"

namespace piezoflag::model {

/// The linear model's parameters (m*, K*, alpha, beta, omega0) of a case's flag and circuit.
inline analytic::LinearBeam linear_beam(const Params& p) {
  return {p.flag.mass_ratio, p.flag.stiffness, p.circuit.alpha, p.circuit.beta, p.circuit.omega0};
}

/// The exact harmonic state of the forced-heave cantilever (clamp at s = 0 for a regular
/// flag, at s = 1 for an inverted one) at t = 0, y = A Im[Y e^{i omega t}], on the
/// case's N-segment beam: positions, velocities, and (with an active circuit) the
/// voltage and flux at the curvature nodes.
InitialState harmonic_heave_state(const Params& p);

} // namespace piezoflag::model
