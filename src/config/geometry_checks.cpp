/// \file geometry_checks.cpp
/// Checks of a case that need more than its keys: where its bodies and flags sit on the
/// fluid's grid.

#include "config/geometry_checks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "piezoflag/errors.hpp"

namespace piezoflag {

namespace {

bool inside(const std::array<double, 4>& box, double x, double y, double margin) {
  return box[0] + margin <= x && x <= box[1] - margin && box[2] + margin <= y &&
         y <= box[3] - margin;
}

std::string box_text(const std::array<double, 4>& b) {
  return fmt::format("[{:.6g}, {:.6g}] x [{:.6g}, {:.6g}]", b[0], b[1], b[2], b[3]);
}

} // namespace

namespace {

/// Each body inside the uniform block, resolved, and clear of the others.
void validate_bodies(const Params& p, const FlowGridInfo& g) {
  const double margin = 2 * g.h;
  const auto& box = g.uniform_box;
  for (std::size_t k = 0; k < p.bodies.size(); ++k) {
    const BodyParams& b = p.bodies[k];
    const double r = 0.5 * b.diameter;
    if (!inside(box, b.center[0] - r, b.center[1] - r, margin) ||
        !inside(box, b.center[0] + r, b.center[1] + r, margin))
      throw InputError(fmt::format(
          "body[{}] (center = [{}, {}], diameter = {}) is not inside the uniform block {} less "
          "2 h = {:.4g} (the delta function needs uniform cells): move it or enlarge "
          "fluid.x.uniform / fluid.y.uniform",
          k, b.center[0], b.center[1], b.diameter, box_text(box), margin));
    if (r < 2 * g.h)
      throw InputError(fmt::format("body[{}].diameter = {} is below 4 h = {:.4g}: the grid cannot "
                                   "resolve it (refine fluid.x.spacing / fluid.y.spacing)",
                                   k, b.diameter, 4 * g.h));
    for (std::size_t l = 0; l < k; ++l) {
      const BodyParams& o = p.bodies[l];
      const double d = std::hypot(b.center[0] - o.center[0], b.center[1] - o.center[1]);
      if (d < r + 0.5 * o.diameter + 4 * g.h)
        throw InputError(fmt::format(
            "body[{}] and body[{}] overlap or lie within 4 h = {:.4g} of each other (centres "
            "{:.4g} apart, radii {} and {}): their delta functions would share cells",
            l, k, 4 * g.h, d, 0.5 * o.diameter, r));
    }
  }
}

/// Each flag inside the uniform block at rest, its reach inside the domain, and clear of
/// the bodies and the other flags.
void validate_flags(const Params& p, const FlowGridInfo& g) {
  const double margin = 2 * g.h;
  const auto& box = g.uniform_box;
  const std::vector<FlagParams> flag_list = all_flags(p);
  for (std::size_t m = 0; m < flag_list.size(); ++m) {
    const FlagParams& f = flag_list[m];
    const std::string key = all_flags(p).size() > 1 ? fmt::format("flag[{}]", m) : "flag";
    // The rest shape, and the disc of radius L around the held end that it can sweep.
    const double x0 = f.position[0], y0 = f.position[1];
    const double hx = x0 + (f.orientation == Orientation::Inverted ? 1.0 : 0.0);
    const auto& dom = g.domain;
    if (!inside(box, x0, y0, margin) || !inside(box, x0 + 1.0, y0, margin))
      throw InputError(fmt::format(
          "{}.position = [{}, {}] puts the flag (length 1 along x) outside the uniform block "
          "{} less 2 h = {:.4g}: move it or enlarge fluid.x.uniform / fluid.y.uniform",
          key, x0, y0, box_text(box), margin));
    if (!inside(dom, hx - 1.0, y0 - 1.0, 0.0) || !inside(dom, hx + 1.0, y0 + 1.0, 0.0))
      throw InputError(fmt::format(
          "{}: the flag (length 1, held at x = {}) can reach 1 from its held end, beyond the "
          "domain {}: the flag is too long for this domain; enlarge fluid.x.range / "
          "fluid.y.range",
          key, hx, box_text(dom)));
    for (std::size_t k = 0; k < p.bodies.size(); ++k) {
      const BodyParams& b = p.bodies[k];
      // Distance from the centre to the rest segment.
      const double cx = std::clamp(b.center[0], x0, x0 + 1.0);
      const double d = std::hypot(b.center[0] - cx, b.center[1] - y0);
      if (d < 0.5 * b.diameter + 4 * g.h)
        throw InputError(fmt::format("{} and body[{}] overlap (or lie within 4 h = {:.4g}): the "
                                     "flag passes {:.4g} from the centre, the radius is {}",
                                     key, k, 4 * g.h, d, 0.5 * b.diameter));
    }
    for (std::size_t l = 0; l < m; ++l)
      if (std::abs(flag_list[l].position[1] - y0) < 4 * g.h &&
          std::abs(flag_list[l].position[0] - x0) < 1.0 + 4 * g.h)
        throw InputError(fmt::format("flag[{}] and flag[{}] overlap at rest", l, m));
  }
}

/// The retracted points must leave most of the flag: both edges together lose at most a
/// quarter of it.
void validate_edge_retraction(const Params& p, const FlowGridInfo& g) {
  const double delta = p.coupling.edge_retraction * g.h;
  if (!all_flags(p).empty() && 2 * delta > 0.25)
    throw InputError(fmt::format(
        "coupling.edge_retraction = {} holds the points {:.4g} back from each edge at h = "
        "{:.4g}: allowed up to {:.4g} on this grid (2 edge_retraction h <= L / 4)",
        p.coupling.edge_retraction, delta, g.h, 0.125 / g.h));
}

} // namespace

void validate_coupled_geometry(const Params& p, const FlowGridInfo& grid) {
  validate_bodies(p, grid);
  validate_flags(p, grid);
  validate_edge_retraction(p, grid);
}

} // namespace piezoflag
