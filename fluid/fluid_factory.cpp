#include <fmt/format.h>
#include <fmt/ranges.h>

#include "none.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag {

std::vector<std::string> fluid_model_names() { return {"none", "navier_stokes"}; }

std::unique_ptr<FluidModel> make_fluid_model(const FluidParams& p) {
  if (p.model == FluidModelKind::None) return std::make_unique<NoFluid>();
  if (p.model == FluidModelKind::NavierStokes)
    throw InputError("fluid.model = \"navier_stokes\" is a grid flow: it acts on a flag through "
                     "the immersed-boundary driver (piezoflag run), not as a structure load model");
  throw InputError(fmt::format("fluid.model = \"{}\" is not a known fluid model; allowed: {}",
                               to_string(p.model), fmt::join(fluid_model_names(), ", ")));
}

} // namespace piezoflag
