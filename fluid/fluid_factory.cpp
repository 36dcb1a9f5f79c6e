/// \file fluid_factory.cpp
/// The fluid models by name. A new fluid (say, a reduced added-mass model) implements
/// FluidModel in fluid/ and adds one row here; nothing in src/ changes.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <functional>

#include "navier_stokes.hpp"
#include "piezoflag/errors.hpp"
#include "piezoflag/fluid_model.hpp"

namespace piezoflag {

namespace {

struct FluidBuilder {
  const char* name;
  std::function<std::unique_ptr<FluidModel>(const FluidParams&)> build;
};

const std::vector<FluidBuilder>& builders() {
  static const std::vector<FluidBuilder> table{
      {"navier_stokes",
       [](const FluidParams& p) { return std::make_unique<fluid::NavierStokes>(p.ns); }},
  };
  return table;
}

} // namespace

std::vector<std::string> fluid_model_names() {
  std::vector<std::string> names{"none"};
  for (const FluidBuilder& b : builders())
    names.emplace_back(b.name);
  return names;
}

std::unique_ptr<FluidModel> make_fluid_model(const FluidParams& p) {
  for (const FluidBuilder& b : builders())
    if (p.model == b.name) return b.build(p);
  if (p.model == "none")
    throw InputError("fluid.model = \"none\" is vacuum: there is no fluid to build (a "
                     "structure-only run has no fluid object)");
  throw InputError(fmt::format("fluid.model = \"{}\" is not a known fluid model; allowed: {}",
                               p.model, fmt::join(fluid_model_names(), ", ")));
}

} // namespace piezoflag
