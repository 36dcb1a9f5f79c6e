#include "drivers/run_case.hpp"

#include <fmt/format.h>

#include <fstream>

#include "config.hpp"
#include "drivers/flow_driver.hpp"
#include "drivers/fsi_driver.hpp"
#include "drivers/structure_driver.hpp"
#include "output/checkpoint_h5.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag {

RunKind run_kind(const Params& p) {
  if (p.fluid.model == FluidModelKind::None) return RunKind::Structure;
  return p.has_flag || !p.bodies.empty() ? RunKind::Coupled : RunKind::Flow;
}

const char* to_string(RunKind k) {
  switch (k) {
  case RunKind::Structure: return "structure";
  case RunKind::Flow: return "flow";
  case RunKind::Coupled: return "coupled";
  }
  return "?";
}

int run_case(const Params& p, const std::filesystem::path& dir, bool progress, double stop_at) {
  const RunKind kind = run_kind(p);
  if (stop_at >= 0 && kind != RunKind::Coupled)
    throw InputError("--stop-at applies to flow-structure runs (they write checkpoints)");
  switch (kind) {
  case RunKind::Structure: return run_structure_case(p, dir, progress);
  case RunKind::Flow: return run_flow_case(p, dir, progress);
  case RunKind::Coupled: return run_fsi_case(p, dir, progress, stop_at);
  }
  return 1;
}

int restart_case(const std::filesystem::path& dir, bool progress, double t_end_override,
                 double stop_at) {
  if (!std::filesystem::is_directory(dir))
    throw InputError(fmt::format("--restart {}: no such run directory", dir.string()));
  Params p = load_case((dir / "config.toml").string());
  if (run_kind(p) != RunKind::Coupled)
    throw InputError(fmt::format("--restart {}: only flow–structure runs (a navier_stokes "
                                 "fluid with a flag or a body) write checkpoints",
                                 dir.string()));
  Checkpoint ckpt;
  try {
    ckpt = read_checkpoint(dir / "checkpoint.h5");
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("--restart {}: {}", dir.string(), e.what()));
  }
  if (t_end_override > 0) {
    if (t_end_override <= ckpt.t)
      throw InputError(fmt::format("--set run.t_end = {} with --restart: allowed t_end > the "
                                   "checkpoint's t = {:.6g}",
                                   t_end_override, ckpt.t));
    p.run.t_end = t_end_override;
    std::ofstream(dir / "config.toml") << resolved_toml(p);
  }
  return resume_fsi_case(p, dir, ckpt, progress, stop_at);
}

} // namespace piezoflag
