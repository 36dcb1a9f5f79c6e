/// \file case_schema.cpp
/// The case schema: one table per section, each key once, with its range and its meaning
/// (units: everything is non-dimensional, lengths by L, speeds by U, times by L/U). The
/// defaults are not here: they are the member initializers of params.hpp, and the key
/// reference takes them from a default-constructed Params. Reading a table reads its
/// entries in this order (the order of "allowed keys" in messages), then rejects unknown
/// keys, then runs its checks (case_checks.cpp).

#include "config/case_schema.hpp"

#include "config/case_checks.hpp"

#include <vector>

namespace piezoflag::config {

namespace {

constexpr double kTwoPi = 6.283185307179586;

// Bounds that follow from the physics and from double precision (docs/reliability.md
// "Limits"). Values beyond them are not a regime the model describes, and they overflow or
// lose every digit somewhere in the solvers (1/beta, omega t, the mass 1/m*):
/// Frequencies (units U/L): 1e4 is a period of 6e-4 L/U, far above a flag's bending
/// frequencies at any resolution the fluid holds; sin(omega t) keeps 10 digits to t = 1e2.
constexpr double kMaxFrequency = 1e4;
/// Ratios of the model's scales (m*, K*, beta): 1e-6 to 1e6 spans every published flag
/// and circuit by orders of magnitude; outside, 1/x and x^2 in the residuals leave the
/// range where IDA's error test works (its weights are 1/(rtol |y| + atol)).
inline Range scale_ratio() { return between(1e-6, 1e6); }

// ---------------------------------------------------------------- [run]

Table<RunParams> run_table() {
  using R = RunParams;
  return {
      .doc = "What to integrate and how often to sample.",
      .entries = {
          // t = 1e12 still resolves a step of 1e-3 (2.2e-16 t = 2e-4).
          real("t_end", &R::t_end, open_between(0, 1e12), "final time"),
          real("sample_dt", &R::sample_dt, open_between(0, 1e12),
               "time-series sampling interval (the rows of `timeseries.csv`)"),
          real("field_dt", &R::field_dt, between(0, 1e12),
               "field snapshot interval of `fields.h5`; 0 = the initial and final state only"),
          integer("grid_field_every", &R::grid_field_every, 0, 1000000,
                  "flow-structure runs: the grid fields go with every k-th field snapshot (and "
                  "with the first and last; 0 = those only), the beam's with all: the beam can "
                  "be sampled densely for the DMD without gigabytes of flow"),
          integer("field_compression", &R::field_compression, 0, 9,
                  "deflate level (with shuffle) of the snapshot series in `fields.h5`; 0 = "
                  "none. Every dataset carries a Fletcher32 checksum either way"),
          text("out", &R::out, "run directory (`--out` overrides it)"),
          integer("max_steps", &R::max_steps, 1,
                  "step budget, checked before the run starts: the fluid's steps (t_end / "
                  "fluid.dt, or estimated from fluid.cfl, the finest cell and the flow's speed "
                  "scale) and the fixed_step structure's (t_end / solver.dt); a case above it "
                  "is refused with the numbers (docs/reliability.md \"Budgets\")"),
          real("max_output_gb", &R::max_output_gb, between(1e-6, 1e6),
               "output budget in GB (1e9 bytes), checked before the run starts: the estimated "
               "size of `timeseries.csv` (rows x columns) and `fields.h5` (snapshots x grid "
               "and beam size); a case above it is refused with the numbers"),
          choice("until", &R::until,
                 "t_end: run to run.t_end; settled (flow-structure runs with a flag): stop as "
                 "soon as the first flag's statistics have settled, run.t_end being the cap. "
                 "Settled: the last two windows of settle_periods cycles agree in mode and in "
                 "omega, tip p2p, tip mean and Cp within settle_tolerance (relative; the mean "
                 "relative to the p2p) or 2 standard errors of their difference; a still tip "
                 "compares two windows of 10 time units. summary.json's `settle` has the "
                 "verdict and its windows (docs/user-guide.md \"Runs that stop when settled\")"),
          integer("settle_periods", &R::settle_periods, 2, 1000,
                  "run.until = settled: cycles in each of the two windows compared (an "
                  "irregular state's windows hold twice as many)"),
          real("settle_tolerance", &R::settle_tolerance, open_between(0, 0.2),
               "run.until = settled: the drift allowed between the windows beyond their "
               "sampling error, relative"),
      }};
}

// ---------------------------------------------------------------- [flag]

Table<InitialShape> initial_table() {
  using I = InitialShape;
  return {
      .doc = "The shape at t = 0, always made exactly inextensible. At rest the flag lies on "
             "x in [0, 1], y = 0, s running with x (s = 0 is the leading edge); the initial "
             "velocity is the held end's, so a heave starts consistent.",
      .entries = {
          choice("shape", &I::shape,
                 "straight; sine: y = amplitude sin(pi s); arc: constant curvature, tangent "
                 "(1, 0) at the held end; loaded: the static shape of a clamped-free beam under "
                 "a uniform load, y = amplitude (6u^2 - 4u^3 + u^4) / 3 with u the arc length "
                 "from the clamp, which meets every end condition, so a release excites no "
                 "discrete high modes (clamped-free only)"),
          real("amplitude", &I::amplitude, magnitude(0.5),
               "sine: the amplitude; loaded: the tip deflection"),
          real("curvature", &I::curvature, magnitude(kTwoPi),
               "arc: the constant signed curvature (the angle grows from the held end)"),
          real("angle", &I::angle, magnitude(kTwoPi),
               "straight: the flag rotated by this angle (rad, counter-clockwise) about its held "
               "end; pinned ends only (a clamp holds the tangent along x)"),
      }};
}

Table<HeaveParams> heave_table() {
  using H = HeaveParams;
  return {
      .doc = "Prescribed motion of the held end, y0(t) = amplitude sin(omega t).",
      .entries = {
          real("amplitude", &H::amplitude, magnitude(0.5), "heave amplitude (0 = no heave)"),
          real("omega", &H::omega, between(0, kMaxFrequency),
               "heave angular frequency; > 0 when amplitude != 0"),
          choice("start", &H::start,
                 "rest: the flag starts at rest; harmonic: in the exact harmonic state of the "
                 "linear theory (small amplitudes; skips the slowly decaying transient of a "
                 "lightly damped beam), which needs a heaving clamp, ends = \"clamped-free\" "
                 "and a straight initial shape"),
      },
      .check = check_heave};
}

Table<FlagParams> flag_table() {
  using F = FlagParams;
  return {
      .doc = "The inextensible Euler-Bernoulli beam. Several flags in one flow: one [[flag]] "
             "table per flag, each with these keys and sub-tables (needs fluid.model = "
             "\"navier_stokes\"; the time-series columns of flag 2 are prefixed `flag2_`). A "
             "case with a fluid model and no [flag] has no flag (a pure fluid scene, or "
             "bodies in a flow).",
      .entries = {
          integer("n_segments", &F::n_segments, 4, 100000, "N, the number of segments: nodes at s_k = k/N"),
          real("mass_ratio", &F::mass_ratio, scale_ratio(),
               "m* = rho L / m_s; the beam's mass per length is 1/m*"),
          real("stiffness", &F::stiffness, scale_ratio(), "K* = k_b / (rho U^2 L^3)"),
          real("froude", &F::froude, between(0, 1e6), "Fr = g L / U^2; 0 = no gravity"),
          real("damping", &F::damping, between(0, 1e6),
               "Kelvin-Voigt internal damping eta: M += eta dLambda/dt (0 = the paper's model); "
               "damps bending mode k at the rate eta omega_k^2 / (2 K*), so a small value removes "
               "the discrete high modes that a non-smooth release excites (docs/theory.md, "
               "\"Time integration of the flag\")"),
          direction("gravity_direction", &F::gravity_direction, "unit vector e_g of gravity"),
          choice("ends", &F::ends,
                 "which ends are held and how; pinned-pinned: pinned at s = 0, a sliding pin (y "
                 "held, x free, no moment) at s = 1"),
          choice("orientation", &F::orientation,
                 "where a cantilever is held: inverted = the trailing edge s = 1 (x = 1), "
                 "regular = the leading edge s = 0 (x = 0)"),
          pair("position", &F::position,
               "where the flag's frame sits in the flow: the rest position of s = 0 (the "
               "frame is translated, not rotated); an error without a fluid"),
          table("initial", &F::initial, initial_table(), AfterTable<F>(check_initial_shape)),
          table("heave", &F::heave, heave_table(), AfterTable<F>(check_harmonic_start)),
      }};
}

bool has_flag(const Params& p) { return p.has_flag; }

/// [flag], or [[flag]] for several: the first is Params::flag, the others more_flags.
Entry<Params> flag_section() {
  const Table<FlagParams> flags = flag_table();
  // Without a fluid, flag.position is refused (case_checks.cpp), so the resolved case of
  // such a run must not write it.
  Table<FlagParams> in_vacuum = flags;
  std::erase_if(in_vacuum.entries, [](const Entry<FlagParams>& e) { return e.name == "position"; });
  Entry<Params> e;
  e.name = "flag";
  e.read = [flags](Section& root, Params& p) {
    const toml::node* node = root.table()->get("flag");
    if (!node || !node->is_array()) {
      Section s = root.section("flag");
      read_table(s, flags, p.flag);
      return;
    }
    std::vector<FlagParams> read;
    for (Section s : root.sections("flag")) {
      FlagParams f;
      read_table(s, flags, f);
      read.push_back(f);
    }
    if (read.empty())
      fail("[[flag]] is empty: give at least one flag or remove it", node->source());
    p.flag = read.front();
    p.more_flags.assign(read.begin() + 1, read.end());
  };
  e.write = [flags, in_vacuum](TomlWriter& w, const Params& p, Pass pass) {
    if (pass != Pass::Tables) return;
    if (!p.has_flag) {
      w.header("# No [flag] and no [circuit]: a pure fluid scene.");
      return;
    }
    const std::vector<FlagParams> all = all_flags(p);
    w.path = "flag";
    for (const FlagParams& f : all) {
      w.header(all.size() > 1 ? "[[flag]]" : "[flag]");
      write_table(w, p.fluid.model == FluidModelKind::None ? in_vacuum : flags, f);
    }
    w.path.clear();
  };
  e.document = [flags](DocWriter& d, const Params& defaults, Pass pass) {
    if (pass != Pass::Tables) return;
    const auto saved = d.begin_table(table_doc("flag", "[flag] or [[flag]]", flags.doc));
    document_table(d, flags, defaults.flag);
    d.end_table(saved);
  };
  return e;
}

// ---------------------------------------------------------------- [circuit]

Table<CircuitParams> circuit_table() {
  using C = CircuitParams;
  return {
      .doc = "The continuous piezoelectric patch field and its load (needs a flag).",
      .entries = {
          real("alpha", &C::alpha, between(0, 10),
               "coupling chi / sqrt(k_b c); 0 = no circuit unknowns at all"),
          real("beta", &C::beta, scale_ratio(), "resistance c U / (gamma L)"),
          real("omega0", &C::omega0, between(0, kMaxFrequency),
               "LC frequency L / (U sqrt(l c)); 0 = an RC circuit, no flux unknowns"),
      }};
}

// ---------------------------------------------------------------- [[electrode]]

Table<ElectrodeParams> electrode_table() {
  using E = ElectrodeParams;
  return {
      .doc = "An electrode of finite length and its own circuit (needs a flag, solver.method "
             "= \"ida\", and no [circuit] alpha; docs/circuits.md). Every flag of the case "
             "carries the same electrodes.",
      .entries = {
          pair("span", &E::span,
               "[s0, s1]: the covered arc length, 0 <= s0 < s1 <= 1 (s from the leading edge "
               "s = 0); spans of different electrodes do not overlap"),
          choice("kind", &E::kind,
                 "continuous: the paper's field of infinitesimal patches, each with its own "
                 "lineic circuit, restricted to the span; segment: one equipotential electrode "
                 "over the span (its charge couples to the curvature integrated over the "
                 "span, its voltage bends the beam by moments at the span's ends)"),
          real("alpha", &E::alpha, open_between(0, 10), "coupling chi / sqrt(k_b c)"),
          real("beta", &E::beta, scale_ratio(),
               "resistance: c U / (gamma L) per unit length (continuous); R C_e U / L with "
               "C_e = c (s1 - s0) the electrode's capacitance (segment)"),
          real("omega0", &E::omega0, between(0, kMaxFrequency),
               "LC frequency, per unit length (continuous) or L / (U sqrt(L_e C_e)) (segment); "
               "0 = an RC circuit"),
          choice("load", &E::load,
                 "resistor: the RC or RLC circuit of beta and omega0; rectifier: an ideal "
                 "full-wave diode bridge charging a storage capacitor that feeds a DC load; "
                 "sshi: the bridge with the electrode's voltage inverted at each of its "
                 "extrema (parallel SSHI); series_sshi: the bridge behind a switch and "
                 "inductor in series, closed at each extremum of the voltage (series SSHI); "
                 "sece: the electrode emptied into the storage at each extremum of its "
                 "voltage (synchronous electric charge extraction); sshi_ac: the resistor "
                 "beta with the voltage inverted at each extremum of the motion (parallel "
                 "SSHI without a bridge) (segment electrodes for all but resistor; beta and "
                 "omega0 unused by the bridges)"),
          real("storage", &E::storage, scale_ratio(),
               "rectifier, sshi, sece: the storage capacitor C_s over the electrode's "
               "capacitance C_e"),
          real("load_beta", &E::load_beta, scale_ratio(),
               "rectifier, sshi, sece: the DC load's time constant with the electrode, "
               "R_L C_e U / L"),
          real("diode_drop", &E::diode_drop, between(0, 1e6),
               "rectifier, sshi, series_sshi: forward voltage drop of each diode (two conduct "
               "at a time)"),
          real("inversion", &E::inversion, from_below(0, 1),
               "sshi, sshi_ac: the inversion factor gamma, V -> -gamma V at each switching; "
               "series_sshi: the loop's ringing about the bridge's rail V_r, V - V_r -> "
               "-gamma (V - V_r) (exp(-pi / (2 Q)) for a switching loop of quality factor Q)"),
          choice("diode", &E::diode,
                 "rectifier: the diodes' law; ideal: a switch with the constant forward "
                 "drop diode_drop (switchings at IDA roots); shockley: the exponential law "
                 "i = I_s (exp(v / (n V_T)) - 1) of each diode, smooth (no events)"),
          real("saturation_current", &E::saturation_current, between(1e-30, 1e6),
               "shockley: each diode's saturation current I_s, per length of electrode in "
               "the units of the charge's rate dQ/dt"),
          real("thermal_voltage", &E::thermal_voltage, between(1e-12, 1e6),
               "shockley: each diode's n V_T (ideality factor times thermal voltage), in the "
               "units of the electrode's voltage"),
          real("switching_time", &E::switching_time, between(0, 1),
               "sshi, series_sshi, sshi_ac, sece: the switch's on-time in units of L / U; 0 = "
               "an instantaneous "
               "jump of the voltage, > 0 = the switching loop's current resolved in time "
               "(half a ringing period of the inversion loop, a quarter period of the "
               "flyback's primary)"),
          real("hold_off", &E::hold_off, between(0, 100),
               "sece, series_sshi, sshi_ac: the trigger's blanking time after each switching "
               "(from the switch's closing), in units of L / U; 0 = none. A trigger on the "
               "motion's extrema otherwise fires again on the ringing after an instantaneous "
               "jump and on a harmonic's extra extrema near each peak"),
      },
      .check = check_electrode};
}

/// [[electrode]] lives in Params::circuit (the beam builds its circuits from one
/// CircuitParams), so the table array of CircuitParams is read and written through it.
Entry<Params> electrode_section() {
  const Entry<CircuitParams> inner = table_array(
      "electrode", &CircuitParams::electrodes, electrode_table(),
      AfterEntry<CircuitParams, ElectrodeParams>(check_electrode_overlap));
  Entry<Params> e;
  e.name = inner.name;
  e.read = [inner](Section& root, Params& p) {
    inner.read(root, p.circuit);
    check_electrodes_in_case(root, p);
  };
  e.write = [inner](TomlWriter& w, const Params& p, Pass pass) {
    if (p.has_flag) inner.write(w, p.circuit, pass);
  };
  e.document = [inner](DocWriter& d, const Params& defaults, Pass pass) {
    inner.document(d, defaults.circuit, pass);
  };
  return e;
}

// ---------------------------------------------------------------- [fluid]

Table<GridAxisParams> axis_table() {
  using A = GridAxisParams;
  return {
      .doc = "One direction of the tensor-product grid: cells of width `spacing` in the "
             "block `uniform`, growing geometrically outside it (one ratio per side, at most "
             "fluid.max_stretch). [fluid.x] and [fluid.y] have these keys, with their own "
             "defaults (the paper's flag grid).",
      .entries = {
          pair("range", &A::range, "the direction's extent; range[0] < range[1]"),
          integer("cells", &A::cells, 8, 20000,
                  "cells over the range: at least the uniform block's, "
                  "ceil((uniform[1] - uniform[0]) / spacing)"),
          pair("uniform", &A::uniform,
               "the block of uniform spacing: range[0] <= uniform[0] < uniform[1] <= range[1] "
               "(when spacing > 0)"),
          real("spacing", &A::spacing, between(0, 2e6),
               "the cell width h in the uniform block, below range[1] - range[0]; 0 = uniform "
               "over the whole range (`uniform` is then unused; required for a periodic "
               "direction)"),
      },
      .check = check_axis};
}

Table<FluidBoundaryParams> boundary_table() {
  using B = FluidBoundaryParams;
  constexpr const char* kSpeed =
      "tangential speed of a no_slip wall (bottom and top along +x, left and right along +y; "
      "the cavity's lid: top_speed = 1); 0 unless the side is no_slip";
  return {
      .doc = "What holds the flow at each side of the rectangle. inflow: u = (inflow_speed, 0) "
             "(x sides only); outflow: convective, d(u,v)/dt + U_c d(u,v)/dn = 0, its flux "
             "corrected to balance (x sides only); no_slip: a wall, moving along itself at "
             "the side's speed; free_slip: no normal velocity, no tangential stress; periodic: "
             "on both opposite sides or neither, and the direction must be uniform.",
      .entries = {
          choice("left", &B::left, "the side x = fluid.x.range[0]"),
          choice("right", &B::right, "the side x = fluid.x.range[1]"),
          choice("bottom", &B::bottom, "the side y = fluid.y.range[0]: not inflow or outflow"),
          choice("top", &B::top, "the side y = fluid.y.range[1]: not inflow or outflow"),
          real("left_speed", &B::left_speed, magnitude(1e6), kSpeed),
          real("right_speed", &B::right_speed, magnitude(1e6), kSpeed),
          real("bottom_speed", &B::bottom_speed, magnitude(1e6), kSpeed),
          real("top_speed", &B::top_speed, magnitude(1e6), kSpeed),
      },
      .check = check_boundary};
}

Table<LineProbeParams> line_table() {
  using L = LineProbeParams;
  return {
      .doc = "A line probe, written at t_end to `line_<name>.csv` (x, y, u, v, p).",
      .entries = {
          text("name", &L::name,
               "required: letters, digits, _ and -, unique among the probes"),
          pair("from", &L::from, "the first point, inside the domain"),
          pair("to", &L::to, "the last point, inside the domain"),
          integer("n", &L::n, 2, 1000000, "points, both ends included"),
      },
      .check = check_line_name};
}

Table<NavierStokesParams> navier_stokes_table() {
  using N = NavierStokesParams;
  return {
      .doc = "The keys of the navier_stokes model in [fluid], and its sub-tables: an error "
             "with any other model. The defaults are the reference paper's flag grid (500 x "
             "400 cells, h = 0.011 around the flag) and a freestream "
             "(examples/freestream_empty.toml).",
      .entries = {
          real("re", &N::re, between(1e-3, 1e8), "Reynolds number U L / nu"),
          real("inflow_speed", &N::inflow_speed, between(1e-6, 1e6),
               "speed of the inflow (the scale U: 1 unless a case says otherwise); also the "
               "outflow's convection speed"),
          real("cfl", &N::cfl, above_up_to(0, 1),
               "target CFL number: the time step follows it unless dt is set"),
          real("dt", &N::dt, between(0, 1e6),
               "fixed time step; 0 = follow cfl (t_end / dt is held to run.max_steps)"),
          real("max_stretch", &N::max_stretch, above_up_to(1, 1.25),
               "largest ratio of the widths of neighbouring cells"),
          real("steady_tol", &N::steady_tol, at_least(0),
               "stop when max |du/dt| < steady_tol; 0 = run to t_end"),
          pair("body_force", &N::body_force,
               "uniform force density (e.g. a channel's pressure gradient -dp/dx)"),
          choice("initial", &N::initial,
                 "the flow at t = 0: uniform = (inflow_speed, 0), rest, or the Taylor-Green "
                 "vortex"),
          choice("linear_solver", &N::linear_solver,
                 "solver of the Crank-Nicolson Helmholtz and the pressure Poisson problems: fdm "
                 "= fast diagonalization; cholmod = sparse Cholesky (SuiteSparse); factored = "
                 "the Helmholtz problems by approximate factorization (second order), the "
                 "pressure by fdm (docs/theory.md, \"Discretization of the fluid\")"),
          table("x", &N::x, axis_table()),
          table("y", &N::y, axis_table()),
          table("boundary", &N::boundary, boundary_table(),
                AfterTable<N>(check_periodic_uniform)),
          table_array("lines", &N::lines, line_table(),
                      AfterEntry<N, LineProbeParams>(check_line_place)),
      }};
}

Table<FluidParams> fluid_table() {
  using F = FluidParams;
  return {
      .doc = "The fluid model.",
      .entries = {
          choice("model", &F::model,
                 "none: vacuum, the flag alone; navier_stokes: the 2-D incompressible flow on "
                 "a grid, coupled to flags and bodies by immersed boundaries (docs/theory.md)"),
          model_keys(FluidModelKind::NavierStokes, &F::model, &F::ns, navier_stokes_table()),
      }};
}

// ---------------------------------------------------------------- [[body]], [coupling]

Table<BodyParams> body_table() {
  using B = BodyParams;
  return {
      .doc = "A rigid body held fixed in the flow by the feedback force (needs fluid.model = "
             "\"navier_stokes\"). When the run starts, each body must lie inside the uniform "
             "block less 2 h, with a diameter of at least 4 h, and bodies 4 h apart.",
      .entries = {
          choice("kind", &B::kind, "the body's shape"),
          pair("center", &B::center, "the centre"),
          real("diameter", &B::diameter, open_between(0, 2e6),
               "the diameter; force coefficients are by it"),
          real("rotation_rate", &B::rotation_rate, magnitude(100),
               "spin (rad per time unit, counter-clockwise) for t < rotation_until, then held "
               "fixed: a kick that breaks the symmetry so that a wake sheds without waiting for "
               "round-off to grow; 0 = never spins"),
          real("rotation_until", &B::rotation_until, between(0, 1e12), "the end of the spin"),
      }};
}

Table<CouplingParams> coupling_table() {
  using C = CouplingParams;
  return {
      .doc = "The immersed-boundary coupling of flags and bodies to the navier_stokes fluid "
             "(docs/theory.md \"Coupling\"): F = a int (U - V) dt + b (U - V), the paper's "
             "eq. 3.8. Read with any model, but used, and written to `config.toml`, only with "
             "navier_stokes.",
      .entries = {
          // |a| dt^2 and |b| dt stay below 1e12 at any dt the budget allows; beyond, the
          // force overflows before the flag moves.
          real("feedback_a", &C::feedback_a, Range{.lo = -1e12, .hi = 0, .hi_open = true},
               "the integral gain a"),
          real("feedback_b", &C::feedback_b, Range{.lo = -1e12, .hi = 0, .hi_open = true},
               "the proportional gain b"),
          word("kernel", &C::kernel, {"peskin4", "roma3", "hat2", "bspline4", "bspline3", "keys4"},
               "regularized delta function (include/piezoflag/delta_kernel.hpp): peskin4 = "
               "Peskin's 4-point (the widest); roma3 = Roma, Peskin & Berger's 3-point; hat2 "
               "= the 2-point hat (bilinear, the narrowest); bspline4 = the cubic B-spline (4 "
               "points, smooth, narrower than peskin4); bspline3 = the quadratic B-spline (3 "
               "points, smooth, narrower than roma3); keys4 = Keys' cubic convolution (4 points, "
               "zero second moment, negative outer lobes); docs/convergence.md compares their "
               "accuracy"),
          integer("extrapolation", &C::extrapolation, 0, 1,
                  "the fluid force the structure feels over a fluid step: 0 = held at the last "
                  "step's value, 1 = extrapolated linearly from the last two steps"),
          integer("max_iterations", &C::max_iterations, 1, 100,
                  "most passes of the structure-force iteration per fluid step: 1 = none, the "
                  "structure feels the last step's force (explicit, lagged); above 1 the flag "
                  "is re-advanced under the step's own force, with Aitken relaxation, until the "
                  "force changes by less than iteration_tol"),
          real("iteration_tol", &C::iteration_tol, open_between(0, 1),
               "convergence of that iteration: the change of the force over its size, weighted "
               "by arc length, over all flags (keep it above rtol: IDA's error floors it)"),
          real("max_slip", &C::max_slip, open_between(0, 1e6),
               "a slip |U - V| above this (freestream units) at any body point stops the run "
               "as diverged, partial, naming the point (a healthy run stays below 0.1)"),
          real("edge_retraction", &C::edge_retraction, between(0, 4),
               "how far a flag's Lagrangian points are held back from each of its edges, in "
               "grid spacings h (0 = the points are the beam's nodes; less than one segment, "
               "edge_retraction h < 1 / flag.n_segments): cancels the O(h) reach of the "
               "smoothed sheet past its edges (docs/convergence.md \"Edge retraction\")"),
          real("body_spacing", &C::body_spacing, between(0.3, 2.0),
               "Lagrangian point spacing on rigid bodies, in grid spacings h"),
          real("rtol", &C::rtol, Range{.lo = 1e-14, .hi = 1, .hi_open = true},
               "the structure's IDA relative tolerance in a coupled run (replaces solver.rtol "
               "there: the coupling's error is far above it)"),
          real("atol", &C::atol, between(1e-20, 1),
               "the structure's IDA absolute tolerance in a coupled run (replaces "
               "solver.atol there)"),
          real("checkpoint_dt", &C::checkpoint_dt, between(0, 1e12),
               "interval of `checkpoint.h5` (0 = none): `piezoflag run --restart DIR` "
               "continues the run"),
      }};
}

bool is_navier_stokes(const Params& p) { return p.fluid.model == FluidModelKind::NavierStokes; }

// ---------------------------------------------------------------- [solver]

Table<SolverParams> solver_table() {
  using S = SolverParams;
  return {
      .doc = "The structure's time integrator (docs/theory.md \"Time integration of the flag\").",
      .entries = {
          choice("method", &S::method,
                 "ida: SUNDIALS IDA, variable-step BDF on the index-2 DAE; fixed_step: the "
                 "paper's fully implicit constant-step scheme (first order)"),
          // rtol: a few units of double precision (2.2e-16) is the floor IDA can meet.
          real("rtol", &S::rtol, Range{.lo = 1e-14, .hi = 1, .hi_open = true},
               "IDA relative tolerance"),
          real("atol", &S::atol, between(1e-20, 1), "IDA absolute tolerance"),
          real("dt", &S::dt, open_between(0, 1e6),
               "fixed_step time step (t_end / dt is held to run.max_steps; a structure run "
               "needs dt <= sample_dt)"),
          integer("max_order", &S::max_order, 1, 5,
                  "IDA's maximum BDF order; 2 = A-stable (docs/theory.md, IDA)"),
          real("max_step", &S::max_step, between(0, 1e12), "IDA's maximum step; 0 = no limit"),
          integer("max_steps", &S::max_steps, 1,
                  "total step budget of a run (a run that needs more stops, partial)"),
          real("newton_tol", &S::newton_tol, between(1e-15, 1),
               "fixed_step Newton tolerance on the scaled update"),
          integer("newton_max_iter", &S::newton_max_iter, 1,
                  "fixed_step Newton iteration limit per step"),
      }};
}

std::vector<CaseSection> make_case_sections() {
  using P = Params;
  return {
      {table("run", &P::run, run_table())},
      {flag_section()},
      {echoed_if(has_flag, table("circuit", &P::circuit, circuit_table())),
       /*after_case_checks=*/true},
      {table("fluid", &P::fluid, fluid_table())},
      {table_array("body", &P::bodies, body_table())},
      {echoed_if(is_navier_stokes, table("coupling", &P::coupling, coupling_table()))},
      {table("solver", &P::solver, solver_table()), /*after_case_checks=*/true},
      {electrode_section(), /*after_case_checks=*/true},
  };
}

} // namespace

const std::vector<CaseSection>& case_sections() {
  static const std::vector<CaseSection> sections = make_case_sections();
  return sections;
}

void settle_case(const Section& root, Params& p) {
  // A case without [flag] is a pure fluid scene, given a fluid; without one, it is a
  // structure case with the default flag.
  p.has_flag = root.table()->contains("flag") || p.fluid.model == FluidModelKind::None;
  check_sections(root, p);
}

} // namespace piezoflag::config
