#pragma once
/// \file initial_state.hpp
/// A beam–circuit state to start a run from. Its own header, below the drivers, so that
/// what builds a state (harmonic_state.hpp) need not see the driver that runs it.

#include <vector>

#include "structure/beam.hpp"

namespace piezoflag {

/// An initial state other than [flag.initial] (e.g. a harmonic state); empty vectors
/// take the defaults (velocity of the held end, zero voltage and flux).
struct InitialState {
  std::vector<Vec2> X, V;
  std::vector<double> volt, phi;
};

} // namespace piezoflag
