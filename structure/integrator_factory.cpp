#include "fixed_step_integrator.hpp"
#include "ida_integrator.hpp"
#include "integrator.hpp"

namespace piezoflag {

std::unique_ptr<StructureIntegrator> make_integrator(const Beam& beam, const SolverParams& p,
                                                     double t_stop) {
  switch (p.method) {
  case Method::Ida: return std::make_unique<IdaIntegrator>(beam, p, t_stop);
  case Method::FixedStep: return std::make_unique<FixedStepIntegrator>(beam, p);
  }
  return nullptr;
}

} // namespace piezoflag
