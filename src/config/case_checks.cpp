/// \file case_checks.cpp
/// The checks of a case that span keys (case_checks.hpp). The messages say what the key
/// is, what it is here, and what would be allowed.

#include "config/case_checks.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "config.hpp"
#include "piezoflag/enum_names.hpp"

namespace piezoflag::config {

// ---------------------------------------------------------------- [flag]

void check_initial_shape(const Section& flag, const Section& initial, const FlagParams& f) {
  if (f.initial.angle != 0.0 && f.ends == Ends::ClampedFree)
    fail(fmt::format("{} = {} needs a pinned end: a clamp holds the tangent along x (allowed "
                     "0 with {} = \"clamped-free\")",
                     initial.full("angle"), f.initial.angle, flag.full("ends")),
         initial.source("angle"));
  if (f.initial.shape == ShapeKind::Loaded && f.ends != Ends::ClampedFree)
    fail(fmt::format("{} = \"loaded\" is the shape of a clamped-free flag (here {} = {})",
                     initial.full("shape"), flag.full("ends"), string_text(to_string(f.ends))),
         initial.source("shape"));
  if (f.initial.angle != 0.0 && f.initial.shape != ShapeKind::Straight)
    fail(fmt::format("{} = {} applies to shape = \"straight\" only", initial.full("angle"),
                     f.initial.angle),
         initial.source("angle"));
}

void check_heave(const Section& heave, const HeaveParams& h) {
  if (h.active() && h.omega <= 0)
    fail(fmt::format("{} = {} is out of range: allowed omega > 0 when {} != 0 (here {})",
                     heave.full("omega"), h.omega, heave.full("amplitude"), h.amplitude),
         heave.source("omega"));
}

void check_harmonic_start(const Section&, const Section& heave, const FlagParams& f) {
  if (f.heave.start == HeaveStart::Harmonic &&
      (!f.heave.active() || f.ends != Ends::ClampedFree ||
       f.initial.shape != ShapeKind::Straight))
    fail(fmt::format("{} = \"harmonic\" needs a heaving clamp ({} != 0), ends = "
                     "\"clamped-free\" and a straight initial shape (the linear theory's "
                     "state replaces it)",
                     heave.full("start"), heave.full("amplitude")),
         heave.source("start"));
}

// ---------------------------------------------------------------- [fluid] (navier_stokes)

namespace {

/// Cells the uniform box takes at the given spacing. The slack keeps a box that is a
/// whole number of cells to rounding (1.1 / 0.1 = 11.000000000000002) at that number;
/// the same rule as the grid builder's (fluid/grid.cpp).
double uniform_cell_count(const GridAxisParams& a) {
  return std::ceil((a.uniform[1] - a.uniform[0]) / a.spacing - 1e-9);
}

bool is_probe_name(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

/// One side of the rectangle, as the boundary checks see it.
struct Side {
  const char* name;
  BoundaryKind kind;
  double speed;
  bool x_side; ///< left/right: the ends of the x direction
};

std::array<Side, 4> sides_of(const FluidBoundaryParams& b) {
  return {Side{"left", b.left, b.left_speed, true}, Side{"right", b.right, b.right_speed, true},
          Side{"bottom", b.bottom, b.bottom_speed, false},
          Side{"top", b.top, b.top_speed, false}};
}

} // namespace

void check_axis(const Section& s, const GridAxisParams& a) {
  if (!(a.range[0] < a.range[1]))
    fail(fmt::format("{} = {} is out of range: allowed range[0] < range[1]", s.full("range"),
                     pair_text(a.range)),
         s.source("range"));
  const double length = a.range[1] - a.range[0];
  if (!(a.spacing < length))
    fail(
        fmt::format("{} = {} is out of range: allowed spacing < range[1] - range[0] = {} ({} = {})",
                    s.full("spacing"), a.spacing, length, s.full("range"), pair_text(a.range)),
        s.source("spacing"));
  if (a.spacing == 0.0) return; // uniform over the whole range; `uniform` is not used
  if (!(a.range[0] <= a.uniform[0] && a.uniform[0] < a.uniform[1] && a.uniform[1] <= a.range[1]))
    fail(fmt::format("{} = {} is out of range: allowed range[0] <= uniform[0] < uniform[1] <= "
                     "range[1] with {} = {} (when {} > 0)",
                     s.full("uniform"), pair_text(a.uniform), s.full("range"), pair_text(a.range),
                     s.full("spacing")),
         s.source("uniform"));
  const double needed = uniform_cell_count(a);
  if (needed > a.cells)
    fail(fmt::format("{} = {} is out of range: {} = {} at {} = {} takes {} cells; allowed "
                     "cells >= {} (or a coarser spacing or a smaller uniform box)",
                     s.full("cells"), a.cells, s.full("uniform"), pair_text(a.uniform),
                     s.full("spacing"), a.spacing, needed, needed),
         s.source("cells"));
}

void check_boundary(const Section& s, const FluidBoundaryParams& b) {
  const std::array<Side, 4> sides = sides_of(b);
  const auto kind_text = [](BoundaryKind k) { return string_text(to_string(k)); };
  for (const Side& side : sides)
    if (!side.x_side && (side.kind == BoundaryKind::Inflow || side.kind == BoundaryKind::Outflow))
      fail(fmt::format("{} = {} is not allowed: \"inflow\" and \"outflow\" are for the x sides "
                       "(left, right) only; allowed for {}: \"no_slip\", \"free_slip\", "
                       "\"periodic\"",
                       s.full(side.name), kind_text(side.kind), side.name),
           s.source(side.name));
  for (std::size_t k = 0; k < 4; k += 2) {
    const Side &lo = sides[k], &hi = sides[k + 1];
    if ((lo.kind == BoundaryKind::Periodic) == (hi.kind == BoundaryKind::Periodic)) continue;
    const Side& periodic = lo.kind == BoundaryKind::Periodic ? lo : hi;
    const Side& other = lo.kind == BoundaryKind::Periodic ? hi : lo;
    fail(fmt::format("{} = \"periodic\" needs {} = \"periodic\" as well (here {}): periodic goes "
                     "on both opposite sides or neither",
                     s.full(periodic.name), s.full(other.name), kind_text(other.kind)),
         s.source(periodic.name));
  }
  for (const Side& side : sides) {
    const std::string key = fmt::format("{}_speed", side.name);
    if (side.speed != 0.0 && side.kind != BoundaryKind::NoSlip)
      fail(fmt::format("{} = {} is not allowed: a wall speed needs {} = \"no_slip\" (here {}); "
                       "allowed {} = 0",
                       s.full(key), side.speed, s.full(side.name), kind_text(side.kind), key),
           s.source(key));
  }
}

void check_periodic_uniform(const Section& fluid, const Section& boundary,
                            const NavierStokesParams& ns) {
  // A periodic direction is uniform: the fast solvers and the periodic wrap assume it.
  const auto check = [&](const Section& axis_section, const GridAxisParams& axis,
                         BoundaryKind kind, const char* lo, const char* hi) {
    if (kind == BoundaryKind::Periodic && axis.spacing != 0.0)
      fail(fmt::format("{} = {} is out of range: a periodic direction ({} = {} = \"periodic\") "
                       "must be uniform: allowed spacing = 0",
                       axis_section.full("spacing"), axis.spacing, boundary.full(lo),
                       boundary.full(hi)),
           source_or(axis_section, "spacing", boundary.source(lo)));
  };
  check(fluid.view("x"), ns.x, ns.boundary.left, "left", "right");
  check(fluid.view("y"), ns.y, ns.boundary.bottom, "bottom", "top");
}

void check_line_name(const Section& e, const LineProbeParams& line) {
  if (line.name.empty())
    fail(fmt::format("{} is missing: each line probe needs a name (letters, digits, _ and -)",
                     e.full("name")),
         e.source("name"));
  if (!is_probe_name(line.name))
    fail(fmt::format("{} = {} is not allowed: use letters, digits, _ and - only (it names "
                     "line_<name>.csv)",
                     e.full("name"), string_text(line.name)),
         e.source("name"));
}

void check_line_place(const Section& fluid, const Section& e, const NavierStokesParams& ns,
                      std::span<const LineProbeParams> before, const LineProbeParams& line) {
  for (std::size_t k = 0; k < before.size(); ++k)
    if (before[k].name == line.name)
      fail(fmt::format("{} = {} is not allowed: {}[{}] has the same name; names must be unique",
                       e.full("name"), string_text(line.name), fluid.full("lines"), k),
           e.source("name"));
  const Section x = fluid.view("x"), y = fluid.view("y");
  for (const auto& [key, point] : {std::pair{"from", line.from}, std::pair{"to", line.to}}) {
    const bool inside = ns.x.range[0] <= point[0] && point[0] <= ns.x.range[1] &&
                        ns.y.range[0] <= point[1] && point[1] <= ns.y.range[1];
    if (!inside)
      fail(fmt::format("{} = {} lies outside the domain: allowed x in {} = {} and y in {} = {}",
                       e.full(key), pair_text(point), x.full("range"), pair_text(ns.x.range),
                       y.full("range"), pair_text(ns.y.range)),
           e.source(key));
  }
}

// ---------------------------------------------------------------- [[electrode]]

void check_electrode(const Section& e, const ElectrodeParams& el) {
  const auto [s0, s1] = el.span;
  if (!(0.0 <= s0 && s0 < s1 && s1 <= 1.0))
    fail(fmt::format("{} = {} is out of range: allowed 0 <= s0 < s1 <= 1", e.full("span"),
                     pair_text(el.span)),
         e.source("span"));
  const bool interface = el.has_bridge() || el.is_switched();
  if (interface && el.kind != ElectrodeKind::Segment)
    fail(fmt::format("{} = \"{}\" needs {} = \"segment\" (here {}): one interface per "
                     "equipotential electrode",
                     e.full("load"), to_string(el.load), e.full("kind"),
                     string_text(to_string(el.kind))),
         e.source("load"));
  if (interface && el.omega0 != 0.0)
    fail(fmt::format("{} = {} is not allowed with {} = \"{}\": allowed 0 (the interface "
                     "feeds a capacitor or a resistor, not an inductor)",
                     e.full("omega0"), el.omega0, e.full("load"), to_string(el.load)),
         e.source("omega0"));
  if (el.load == ElectrodeLoad::Sece && el.diode_drop != 0.0)
    fail(fmt::format("{} = {} is not allowed with {} = \"sece\": allowed 0 (the extraction "
                     "is an ideal flyback: it has no diode drop)",
                     e.full("diode_drop"), el.diode_drop, e.full("load")),
         e.source("diode_drop"));
  if (el.load == ElectrodeLoad::SshiAc && el.diode_drop != 0.0)
    fail(fmt::format("{} = {} is not allowed with {} = \"sshi_ac\": allowed 0 (the "
                     "resistor is fed without a bridge)",
                     e.full("diode_drop"), el.diode_drop, e.full("load")),
         e.source("diode_drop"));
  if (el.diode == DiodeModel::Shockley && el.load != ElectrodeLoad::Rectifier)
    fail(fmt::format("{} = \"shockley\" is not allowed with {} = \"{}\": allowed with "
                     "\"rectifier\" (the switched interfaces find their switchings on the "
                     "ideal bridge's roots)",
                     e.full("diode"), e.full("load"), to_string(el.load)),
         e.source("diode"));
  if (el.diode == DiodeModel::Shockley && el.diode_drop != 0.0)
    fail(fmt::format("{} = {} is not allowed with {} = \"shockley\": allowed 0 (the "
                     "exponential law has its own drop)",
                     e.full("diode_drop"), el.diode_drop, e.full("diode")),
         e.source("diode_drop"));
  if (el.switching_time > 0.0 && !el.is_switched())
    fail(fmt::format("{} = {} is not allowed with {} = \"{}\": allowed 0 (only \"sshi\", "
                     "\"series_sshi\", \"sshi_ac\" and \"sece\" switch)",
                     e.full("switching_time"), el.switching_time, e.full("load"),
                     to_string(el.load)),
         e.source("switching_time"));
  if (el.hold_off > 0.0 && !el.motion_triggered())
    fail(fmt::format("{} = {} is not allowed with {} = \"{}\": allowed 0 (only \"sece\", "
                     "\"series_sshi\" and \"sshi_ac\" are triggered by the motion)",
                     e.full("hold_off"), el.hold_off, e.full("load"), to_string(el.load)),
         e.source("hold_off"));
  if (el.is_sshi() && el.motion_triggered() && el.switching_time == 0.0 && el.hold_off == 0.0)
    fail(fmt::format("{} = 0 and {} = 0 are not allowed together with {} = \"{}\": allowed "
                     "0 < switching_time <= 1 or hold_off > 0 (an instantaneous inversion "
                     "triggered by the motion fires again on the ringing it starts; give the "
                     "switch's on-time, e.g. 0.02, or the trigger's hold-off, e.g. an eighth "
                     "of the period)",
                     e.full("switching_time"), e.full("hold_off"), e.full("load"), to_string(el.load)),
         e.source("load"));
  if (el.resolved_switch() && el.is_sshi() && !(el.inversion > 0.0))
    fail(fmt::format("{} = {} is not allowed with {} = {}: allowed 0 < inversion < 1 (a "
                     "resolved inversion rings through zero current; gamma = 0 is a "
                     "critically damped loop that never does)",
                     e.full("inversion"), el.inversion, e.full("switching_time"),
                     el.switching_time),
         e.source("inversion"));
}

void check_electrode_overlap(const Section& root, const Section& e, const CircuitParams&,
                             std::span<const ElectrodeParams> before, const ElectrodeParams& el) {
  for (std::size_t k = 0; k < before.size(); ++k)
    if (el.span[0] < before[k].span[1] && before[k].span[0] < el.span[1])
      fail(fmt::format("{} = {} overlaps {}[{}].span = {}: electrodes do not overlap",
                       e.full("span"), pair_text(el.span), root.full("electrode"), k,
                       pair_text(before[k].span)),
           e.source("span"));
}

void check_electrodes_in_case(const Section& root, const Params& p) {
  if (p.circuit.electrodes.empty()) return;
  const auto where = root.source("electrode");
  if (!p.has_flag)
    fail("[[electrode]] needs a [flag]: this case has none; add a [flag] or remove "
         "[[electrode]]",
         where);
  if (p.circuit.active())
    fail(fmt::format("circuit.alpha = {} is not allowed with [[electrode]]: [circuit] is the "
                     "shorthand of one continuous electrode over the whole flag; give that "
                     "as an [[electrode]] (span = [0.0, 1.0]) or drop the [[electrode]] tables",
                     p.circuit.alpha),
         where);
  if (p.solver.method != Method::Ida)
    fail(fmt::format("solver.method = {} is not allowed with [[electrode]]: allowed \"ida\" "
                     "(the fixed_step scheme has no segment voltages)",
                     string_text(to_string(p.solver.method))),
         where);
  for (const FlagParams& f : all_flags(p))
    if (f.heave.start == HeaveStart::Harmonic)
      fail("flag.heave.start = \"harmonic\" is not allowed with [[electrode]]: allowed "
           "\"rest\" (the harmonic start is the [circuit] field's linear state)",
           where);
}

// ---------------------------------------------------------------- across sections

void check_sections(const Section& root, const Params& p) {
  const bool flow = p.fluid.model == FluidModelKind::NavierStokes;
  const std::string model = string_text(to_string(p.fluid.model));
  if (!flow && !p.bodies.empty())
    fail(fmt::format("[[body]] needs fluid.model = \"navier_stokes\" (here {}): a rigid body "
                     "only acts through the flow",
                     model),
         root.source("body"));
  const std::size_t flags = all_flags(p).size();
  if (!flow && flags > 1)
    fail(fmt::format("{} flags in [[flag]] need fluid.model = \"navier_stokes\": without a "
                     "fluid they do not interact; run them as separate cases",
                     flags),
         root.source("flag"));
  // flag.position places the flag in the flow: without one it would be silently unused,
  // as fluid.re would (which is refused as a key of another model).
  if (const toml::table* flag = root.table()->get_as<toml::table>("flag");
      !flow && flag && flag->contains("position"))
    fail(fmt::format("flag.position applies only with fluid.model = \"navier_stokes\" (here "
                     "{}): it places the flag in the flow; without a fluid remove it"
                     ,
                     model),
         flag->get("position")->source());
  if (!p.has_flag && root.table()->contains("circuit"))
    fail(fmt::format("[circuit] needs a [flag]: this case has none (a pure fluid scene with "
                     "fluid.model = {}); add a [flag] or remove [circuit]",
                     model),
         root.source("circuit"));
  // The settle test judges a flag's tip in a flow; elsewhere the key would do nothing.
  if (p.run.until == RunUntil::Settled && !(flow && p.has_flag))
    fail("run.until = \"settled\" applies to flow-structure runs with a [flag] (fluid.model = "
         "\"navier_stokes\"); a structure or flow case runs to run.t_end: remove run.until",
         root.table()->get_as<toml::table>("run")->get("until")->source());
}

} // namespace piezoflag::config
