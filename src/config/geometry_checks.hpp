#pragma once
/// \file geometry_checks.hpp
/// Input validation that needs the fluid's grid (config.cpp checks each key alone).

#include "piezoflag/fluid_model.hpp"
#include "piezoflag/params.hpp"

namespace piezoflag {

/// The bodies inside the uniform block (2 h clear of its edges, resolved, not overlapping),
/// each flag inside it at rest, the disc a flag can sweep inside the domain, and no flag
/// or body overlapping another: InputError naming the keys.
void validate_coupled_geometry(const Params& p, const FlowGridInfo& grid);

} // namespace piezoflag
