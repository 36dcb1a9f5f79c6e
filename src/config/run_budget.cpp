/// \file run_budget.cpp
/// The estimate of a run's steps and output, and the budgets.

#include "config/run_budget.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "piezoflag/errors.hpp"

namespace piezoflag {

namespace {

/// Bytes of one number in timeseries.csv: 17 significant digits, sign, exponent, comma.
constexpr double kCsvBytesPerValue = 24;
/// Grid fields per snapshot (u, v, p, vorticity), doubles.
constexpr double kGridValuesPerCell = 4;
/// Beam fields per node per snapshot (x, y, curvature, velocity, force, ...), doubles.
constexpr double kBeamValuesPerNode = 10;

double finest_cell(const GridAxisParams& a) {
  return a.spacing > 0 ? a.spacing : (a.range[1] - a.range[0]) / a.cells;
}

/// The flow's speed scale at t = 0 and the key it comes from ("" when at rest).
std::pair<double, std::string> speed_scale(const NavierStokesParams& ns) {
  double u = 0;
  std::string key;
  const auto take = [&](double v, const std::string& k) {
    if (std::abs(v) > u) u = std::abs(v), key = k;
  };
  const auto& b = ns.boundary;
  const bool inflow = b.left == BoundaryKind::Inflow || b.right == BoundaryKind::Inflow;
  if (inflow || ns.initial == FluidInit::Uniform) take(ns.inflow_speed, "fluid.inflow_speed");
  if (ns.initial == FluidInit::TaylorGreen) take(1.0, "fluid.initial = \"taylor_green\"");
  take(b.left_speed, "fluid.boundary.left_speed");
  take(b.right_speed, "fluid.boundary.right_speed");
  take(b.bottom_speed, "fluid.boundary.bottom_speed");
  take(b.top_speed, "fluid.boundary.top_speed");
  return {u, key};
}

void estimate_fluid_steps(const Params& p, RunEstimate& e) {
  const NavierStokesParams& ns = p.fluid.ns;
  if (ns.dt > 0) {
    e.fluid_steps = p.run.t_end / ns.dt;
    e.fluid_dt_how = fmt::format("fluid.dt = {:g}", ns.dt);
    return;
  }
  const auto [u, key] = speed_scale(ns);
  if (u == 0) return; // at rest: the first steps' dt follows the flow as it starts
  const double hx = finest_cell(ns.x), hy = finest_cell(ns.y);
  const double h = std::min(hx, hy);
  const double dt = ns.cfl * h / u;
  e.fluid_steps = p.run.t_end / dt;
  e.fluid_dt_how = fmt::format(
      "dt ~ fluid.cfl x h / U = {:g} x {:g} / {:g} = {:.3g} (h the finest cell, {}; U from {})",
      ns.cfl, h, u, dt, hx <= hy ? "fluid.x.spacing or range / cells" : "fluid.y.spacing or range / cells",
      key);
}

} // namespace

RunEstimate estimate_run(const Params& p) {
  RunEstimate e;
  const bool fluid = p.fluid.model == FluidModelKind::NavierStokes;
  if (fluid) estimate_fluid_steps(p, e);
  if (p.solver.method == Method::FixedStep && p.has_flag) e.structure_steps = p.run.t_end / p.solver.dt;
  const double flags = p.has_flag ? double(all_flags(p).size()) : 0.0;
  e.rows = std::floor(p.run.t_end / p.run.sample_dt) + 1;
  e.columns = 8 + 24 * flags + 8 * double(p.bodies.size());
  e.snapshots = p.run.field_dt > 0 ? std::floor(p.run.t_end / p.run.field_dt) + 2 : 2;
  double beam_nodes = 0;
  if (p.has_flag)
    for (const FlagParams& f : all_flags(p))
      beam_nodes += f.n_segments + 1;
  if (fluid) {
    e.grid_cells = double(p.fluid.ns.x.cells) * double(p.fluid.ns.y.cells);
    const bool coupled = p.has_flag || !p.bodies.empty();
    e.grid_snapshots = !coupled ? e.snapshots
                       : p.run.grid_field_every > 0
                           ? std::floor(e.snapshots / p.run.grid_field_every) + 2
                           : 2;
    e.grid_snapshots = std::min(e.grid_snapshots, e.snapshots);
  }
  // Line probes: one row of (x, y, u, v, p) per point, written once at t_end.
  double probe_values = 0;
  if (fluid)
    for (const LineProbeParams& l : p.fluid.ns.lines)
      probe_values += 5.0 * l.n;
  e.output_bytes = probe_values * kCsvBytesPerValue + e.rows * e.columns * kCsvBytesPerValue +
                   e.snapshots * beam_nodes * kBeamValuesPerNode * 8 +
                   e.grid_snapshots * e.grid_cells * kGridValuesPerCell * 8;
  return e;
}

namespace {

/// The machine's memory in bytes (0 when it cannot be said).
double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? double(pages) * double(size) : 0.0;
}

/// A grid that cannot fit this machine's memory is refused before anything is allocated:
/// it would pass every other check and die of bad_alloc at its first array.
void check_memory(const Params& p, const RunEstimate& e) {
  // 90%: the system and the rest of the run (the flags, the output buffers) need some too.
  const double machine = physical_memory_bytes();
  const double need = e.grid_cells * kGridBytesPerCell, have = 0.9 * machine;
  if (have <= 0 || need <= have) return;
  throw InputError(fmt::format(
      "the fluid grid fluid.x.cells x fluid.y.cells = {} x {} = {:.3g} cells needs about {:.3g} "
      "GB of memory ({:g} bytes per cell), more than 90% of this machine's memory ({:.3g} GB): "
      "use fewer cells "
      "(at most about {:.3g})",
      p.fluid.ns.x.cells, p.fluid.ns.y.cells, e.grid_cells, need / 1e9, kGridBytesPerCell,
      machine / 1e9, have / kGridBytesPerCell));
}

} // namespace

void check_run_budget(const Params& p) {
  const RunEstimate e = estimate_run(p);
  const double max_steps = double(p.run.max_steps);
  if (e.fluid_steps > max_steps)
    throw InputError(fmt::format(
        "run.t_end = {:g} takes about {:.3g} fluid steps ({}), above the step budget "
        "run.max_steps = {}: lower run.t_end, make the step larger, or raise run.max_steps",
        p.run.t_end, e.fluid_steps, e.fluid_dt_how, p.run.max_steps));
  if (e.structure_steps > max_steps)
    throw InputError(fmt::format(
        "run.t_end = {:g} / solver.dt = {:g} is {:.3g} fixed_step steps, above the step budget "
        "run.max_steps = {}: raise solver.dt, lower run.t_end, or raise run.max_steps",
        p.run.t_end, p.solver.dt, e.structure_steps, p.run.max_steps));
  if (p.fluid.model == FluidModelKind::None && p.solver.method == Method::FixedStep &&
      p.solver.dt > std::min(p.run.sample_dt, p.run.t_end))
    throw InputError(fmt::format(
        "solver.dt = {:g} is above {} = {:g}: a fixed_step run samples its steps, so the "
        "samples would repeat one state; allowed solver.dt <= min(run.sample_dt, run.t_end)",
        p.solver.dt, p.run.sample_dt <= p.run.t_end ? "run.sample_dt" : "run.t_end",
        std::min(p.run.sample_dt, p.run.t_end)));
  check_memory(p, e);
  const double limit = p.run.max_output_gb * 1e9;
  if (e.output_bytes > limit)
    throw InputError(fmt::format(
        "the run would write about {:.3g} GB, above the output budget run.max_output_gb = {:g}: "
        "timeseries.csv {:.3g} rows (run.t_end = {:g} / run.sample_dt = {:g}) x {:g} columns; "
        "fields.h5 {:.3g} snapshots (run.field_dt = {:g}), {:.3g} of them with the {:.3g} grid "
        "cells (fluid.x.cells x fluid.y.cells, run.grid_field_every = {}); raise the intervals, "
        "lower run.t_end, or raise run.max_output_gb",
        e.output_bytes / 1e9, p.run.max_output_gb, e.rows, p.run.t_end, p.run.sample_dt,
        e.columns, e.snapshots, p.run.field_dt, e.grid_snapshots, e.grid_cells,
        p.run.grid_field_every));
}

namespace {

/// The fluid step the feedback meets once the flow runs, and how it was found (0 when
/// the flow starts at rest and no step can be said in advance).
std::pair<double, std::string> running_fluid_dt(const NavierStokesParams& ns) {
  if (ns.dt > 0) return {ns.dt, fmt::format("fluid.dt = {:g}", ns.dt)};
  const auto [u, key] = speed_scale(ns);
  if (u == 0) return {0.0, ""};
  const double h = std::min(finest_cell(ns.x), finest_cell(ns.y));
  const double dt = ns.cfl * h / (kFlagFlowRateFactor * u);
  return {dt, fmt::format("dt ~ fluid.cfl h / ({:g} U) = {:g} x {:g} / ({:g} x {:g}) = {:.3g}, "
                          "the step of a CFL-stepped flow past a flag",
                          kFlagFlowRateFactor, ns.cfl, h, kFlagFlowRateFactor, u, dt)};
}

} // namespace

std::vector<std::string> stability_warnings(const Params& p) {
  std::vector<std::string> w;
  if (p.fluid.model != FluidModelKind::NavierStokes || !p.has_flag) return w;
  const NavierStokesParams& ns = p.fluid.ns;
  const auto [dt, how] = running_fluid_dt(ns);
  const double a_dt2 = std::abs(p.coupling.feedback_a) * dt * dt;
  if (dt > 0 && a_dt2 > kFeedbackEdge)
    w.push_back(fmt::format(
        "stability edge: |coupling.feedback_a| dt^2 = {:g} x {:.3g}^2 = {:.3g} is above {:g} "
        "({}); the feedback has run away on soft flags there: lower |coupling.feedback_a|, "
        "fluid.cfl or fluid.dt",
        std::abs(p.coupling.feedback_a), dt, a_dt2, kFeedbackEdge, how));
  const double h = std::min(finest_cell(ns.x), finest_cell(ns.y));
  const std::vector<FlagParams> flags = all_flags(p);
  for (std::size_t m = 0; m < flags.size(); ++m) {
    const double ds = 1.0 / flags[m].n_segments, r = ds / h;
    if (r >= kDsOverHMin && r <= kDsOverHMax) continue;
    w.push_back(fmt::format(
        "stability edge: flag {} segment ds = 1 / flag.n_segments = 1 / {} = {:.3g} is {:.3g} "
        "grid spacings h = {:.3g} (the finest cell, fluid.x/y.spacing); the immersed boundary "
        "wants {:g} h <= ds <= {:g} h: set flag.n_segments near {:.0f}",
        m + 1, flags[m].n_segments, ds, r, h, kDsOverHMin, kDsOverHMax, std::round(1.0 / h)));
  }
  // An instantaneous SSHI or SECE jump rings the discrete flag's top modes: in the flow the
  // coupling diverged (docs/circuits.md "Interfaces in the flow").
  for (std::size_t e = 0; e < p.circuit.electrodes.size(); ++e) {
    const ElectrodeParams& el = p.circuit.electrodes[e];
    if (el.is_switched() && el.switching_time == 0.0)
      w.push_back(fmt::format(
          "stability edge: electrode[{}].load = \"{}\" switches instantaneously "
          "(electrode[{}].switching_time = 0): each jump of its voltage rings the flag's top "
          "modes, and in the flow the coupling has diverged on them; set "
          "electrode[{}].switching_time, e.g. 0.02",
          e, to_string(el.load), e, e));
  }
  // Points held back by a whole segment or more leave an end segment with none: the fluid
  // does not hold it and it can flap free (the Huang flag at ds = 0.67 h, retraction
  // 0.75: the slip grew to 0.3).
  const double delta = p.coupling.edge_retraction * h;
  for (std::size_t m = 0; m < flags.size(); ++m) {
    const double ds = 1.0 / flags[m].n_segments;
    if (delta < ds) continue;
    w.push_back(fmt::format(
        "stability edge: coupling.edge_retraction h = {:g} x {:.3g} = {:.3g} is not below flag "
        "{} segment ds = {:.3g}: its end segments carry no point and are not held by the "
        "fluid; keep edge_retraction below ds / h = {:.3g} or use fewer segments",
        p.coupling.edge_retraction, h, delta, m + 1, ds, ds / h));
  }
  return w;
}

} // namespace piezoflag
