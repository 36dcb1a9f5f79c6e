/// \file fluid_factory.cpp
/// The fluid models by name. A new fluid (say, a reduced added-mass model) implements
/// FluidModel in fluid/, gets a FluidModelKind with its case-file name, and adds one row
/// here; nothing in src/coupling/ or src/drivers/ changes.

#include <fmt/format.h>

#include <functional>

#include "grid.hpp"
#include "navier_stokes.hpp"
#include "piezoflag/errors.hpp"
#include "piezoflag/fluid_model.hpp"

namespace piezoflag {

namespace {

struct FluidBuilder {
  FluidModelKind kind;
  std::function<std::unique_ptr<FluidModel>(const FluidParams&)> build;
};

const std::vector<FluidBuilder>& builders() {
  static const std::vector<FluidBuilder> table{
      {FluidModelKind::NavierStokes,
       [](const FluidParams& p) { return std::make_unique<fluid::NavierStokes>(p.ns); }},
  };
  return table;
}

} // namespace

std::unique_ptr<FluidModel> make_fluid_model(const FluidParams& p) {
  for (const FluidBuilder& b : builders())
    if (p.model == b.kind) return b.build(p);
  throw InputError(fmt::format("fluid.model = \"{}\" is vacuum: there is no fluid to build (a "
                               "structure-only run has no fluid object)",
                               to_string(p.model)));
}

void check_fluid_grid(const FluidParams& p) {
  if (p.model != FluidModelKind::NavierStokes) return;
  const auto periodic = [](BoundaryKind k) { return k == BoundaryKind::Periodic; };
  fluid::build_axis(p.ns.x, p.ns.max_stretch, periodic(p.ns.boundary.left), "fluid.x");
  fluid::build_axis(p.ns.y, p.ns.max_stretch, periodic(p.ns.boundary.bottom), "fluid.y");
}

} // namespace piezoflag
