#pragma once
/// \file initial_shape.hpp
/// Initial node positions, built outward from the held end so that every segment has
/// length exactly ds (the inextensibility constraint holds to round-off at t = 0).

#include <vector>

#include "beam.hpp"

namespace piezoflag {

/// Node positions of [flag.initial]: straight (y = 0), sine (y = a sin(pi s) at the
/// nodes), arc (constant curvature, tangent (1, 0) at the held end).
std::vector<Vec2> initial_positions(const Beam& beam, const InitialShape& shape);

/// Nodes with the given heights y_k; x follows from |X_{k+1} - X_k| = ds, marching away
/// from the held end (node 0 for pinned–pinned). Throws if a height step exceeds ds.
std::vector<Vec2> positions_from_heights(const Beam& beam, const std::vector<double>& y);

/// The node that initial shapes are built from (the clamp or pin).
int held_node(const Beam& beam);

} // namespace piezoflag
