#pragma once
/// \file params.hpp
/// The validated parameter tree of one case (docs/user-guide.md "Case files"). Everything is
/// non-dimensional: lengths by L, speeds by U, density by rho (docs/theory.md "Non-dimensional
/// form"). Defaults live here, in one place; the case schema (src/config/case_schema.cpp) names
/// every key, reads these structs from TOML, checks every range and writes them back; the key
/// reference docs/case-keys.md is generated from it, its defaults from these.

#include <array>
#include <string>
#include <vector>

namespace piezoflag {

/// When a run stops: at run.t_end, or once its statistics have settled (then t_end is the
/// cap; analysis/settle.hpp has the test).
enum class RunUntil { TEnd, Settled };

/// [run] — what to integrate and how often to sample.
struct RunParams {
  double t_end = 10.0;     ///< final time (> 0)
  double sample_dt = 0.01; ///< time-series sampling interval (> 0)
  double field_dt = 0.0;   ///< field snapshot interval; 0 = initial and final state only
  /// Flow-structure runs: the grid fields go with every k-th field snapshot (the beam's go
  /// with all), and with the first and last; 0 = first and last only. The beam snapshots
  /// are small and the DMD wants many; a 500 x 400 grid snapshot is 6 MB.
  int grid_field_every = 1;
  /// Deflate level of fields.h5's snapshot series, 0 (none) .. 9; see docs/paraview.md.
  int field_compression = 0;
  std::string out = "out"; ///< run directory (overridden by --out)
  /// Step budget checked before a run starts: the fluid's steps (fixed dt, or estimated
  /// from the CFL number) and the fixed-step structure's steps (config/run_budget.hpp).
  long max_steps = 100000000;
  /// Output budget checked before a run starts: the estimated size of timeseries.csv and
  /// fields.h5, in GB (1e9 bytes).
  double max_output_gb = 10.0;
  /// Flow-structure runs with a flag: stop at t_end, or as soon as the first flag's
  /// statistics have settled (two windows of settle_periods cycles agree in omega, tip p2p,
  /// tip mean and Cp within settle_tolerance or their sampling error, and in mode).
  RunUntil until = RunUntil::TEnd;
  int settle_periods = 3;
  double settle_tolerance = 0.005;
};

/// Which ends are held and how.
enum class Ends { ClampedFree, PinnedFree, PinnedPinned };
/// Where the held end of a cantilever sits: inverted = trailing edge s = 1 (x = 1),
/// regular = leading edge s = 0 (x = 0).
enum class Orientation { Inverted, Regular };
enum class ShapeKind { Straight, Sine, Arc, Loaded };

/// [flag.initial] — the shape at t = 0 (always made exactly inextensible).
/// loaded: the static shape of a clamped-free beam under a uniform transverse load,
/// y = amplitude (6u^2 - 4u^3 + u^4) / 3 with u the arc length from the clamp. Unlike an
/// arc it meets every end condition (zero curvature and shear at the free end), so a
/// release excites no discrete high modes.
struct InitialShape {
  ShapeKind shape = ShapeKind::Straight;
  /// sine: y = amplitude * sin(pi s); loaded: the tip deflection
  double amplitude = 0.0;
  double curvature = 0.0; ///< arc: constant signed curvature, angle grows from the held end
  /// straight: the flag rotated by this angle (rad, counter-clockwise) about its held end
  /// (pinned ends only: a clamp holds the tangent along x)
  double angle = 0.0;
};

/// [flag.heave] — prescribed motion of the held end, y0(t) = amplitude sin(omega t).
/// How a heaved flag starts: at rest, or in the exact harmonic state of the linear theory
/// (small amplitudes; skips the slowly decaying transient of a lightly damped beam).
enum class HeaveStart { Rest, Harmonic };

struct HeaveParams {
  double amplitude = 0.0;
  double omega = 0.0;
  HeaveStart start = HeaveStart::Rest;
  bool active() const { return amplitude != 0.0; }
};

/// [flag] — the inextensible Euler–Bernoulli beam.
struct FlagParams {
  int n_segments = 150;    ///< N (>= 4); nodes s_k = k/N
  double mass_ratio = 1.0; ///< m* = rho L / m_s (> 0); beam mass per length is 1/m*
  double stiffness = 1.0;  ///< K* = k_b / (rho U^2 L^3) (> 0)
  double froude = 0.0;     ///< Fr = g L / U^2 (>= 0; 0 = no gravity)
  /// Kelvin–Voigt internal damping eta (>= 0): M += eta dLambda/dt. 0 = the paper's model.
  /// Damps bending mode k at rate eta omega_k^2 / (2 K*): a small value removes the
  /// discrete high modes that a non-smooth release excites (docs/theory.md, IDA).
  double damping = 0.0;
  std::array<double, 2> gravity_direction{1.0, 0.0}; ///< unit vector e_g
  Ends ends = Ends::ClampedFree;
  Orientation orientation = Orientation::Inverted;
  /// Where the flag's frame sits in the flow: the rest position of s = 0 (the leading
  /// edge) is this point; the frame is translated, not rotated. Unused without a fluid.
  std::array<double, 2> position{0.0, 0.0};
  InitialShape initial;
  HeaveParams heave;
};

/// [[electrode]] — how an electrode collects charge over its span (docs/circuits.md).
///  continuous a field of infinitesimal patches, each with its own lineic circuit (the
///             paper's model), restricted to the span: no coupling outside it
///  segment    one equipotential electrode over the span, voltage V(t): its charge couples
///             to the curvature integrated over the span, and its voltage bends the beam
///             by moments at the span's ends
enum class ElectrodeKind { Continuous, Segment };

/// What an electrode feeds ([[electrode]] load).
///  resistor  the RC (omega0 = 0) or RLC circuit of beta and omega0
///  rectifier an ideal full-wave diode bridge (forward drop diode_drop per diode) charging a
///            storage capacitor C_s = storage C_e that feeds a DC load R_L (load_beta =
///            R_L C_e U / L); segment electrodes only (docs/circuits.md)
/// What a segment electrode feeds: its RC/RLC circuit, or a full-wave bridge charging a
/// storage capacitor across a DC load, alone (rectifier), with a synchronized inversion
/// of the electrode's voltage at each of its extrema (sshi: parallel SSHI), through a
/// switch and inductor in series that close at each extremum (series_sshi), or emptied into
/// the storage at each extremum through an ideal flyback (sece); or its resistor with a
/// parallel SSHI inversion at each extremum of the driving motion (sshi_ac: no bridge).
enum class ElectrodeLoad { Resistor, Rectifier, Sshi, Sece, SeriesSshi, SshiAc };

/// The rectifier's diodes ([[electrode]] diode).
///  ideal     a switch with an optional constant forward drop (diode_drop): the bridge
///            conducts or blocks, switchings found by IDA's roots
///  shockley  the exponential law i = I_s (exp(v / (n V_T)) - 1) of each diode (I_s
///            saturation_current, n V_T thermal_voltage): smooth, no events; right where
///            the voltages are of the order of n V_T, where a constant drop is wrong
enum class DiodeModel { Ideal, Shockley };

/// [[electrode]] — one electrode and its own RC (omega0 = 0) or RLC circuit. The
/// normalization is the paper's, per unit length for `continuous`; for `segment` the same
/// numbers per electrode: beta = R C_e U / L and omega0 = L / (U sqrt(L_e C_e)) with C_e
/// = c (s1 - s0) the electrode's capacitance, so K equal segments with the field's beta
/// and omega0 tend to the field as K grows.
struct ElectrodeParams {
  std::array<double, 2> span{0.0, 1.0}; ///< [s0, s1] in arc length from s = 0, 0 <= s0 < s1 <= 1
  ElectrodeKind kind = ElectrodeKind::Continuous;
  double alpha = 0.3;  ///< coupling chi / sqrt(k_b c) (> 0)
  double beta = 1.0;   ///< resistance (time constant of the electrode's RC) (> 0)
  double omega0 = 0.0; ///< LC frequency (>= 0; 0 = RC circuit)
  ElectrodeLoad load = ElectrodeLoad::Resistor;
  double storage = 100.0;   ///< rectifier: C_s / C_e (> 0)
  double load_beta = 1.0;   ///< rectifier: R_L C_e U / L (> 0)
  double diode_drop = 0.0;  ///< rectifier, sshi, series_sshi: forward drop V_f of each diode (>= 0)
  /// sshi, sshi_ac: V -> -inversion V at each switching; series_sshi: the loop's ringing
  /// about the bridge's rail, V - V_r -> -inversion (V - V_r); in [0, 1)
  double inversion = 0.8;
  /// sshi, series_sshi, sshi_ac, sece: the switch's on-time (0 = an instantaneous jump).
  /// Finite: the switching loop's current is a state while the switch is closed: half a
  /// ringing period of the inversion loop (the SSHIs) or a quarter period of the flyback's
  /// primary (sece).
  double switching_time = 0.0;
  /// sece, series_sshi, sshi_ac (switched at the extrema of the motion): the trigger's
  /// blanking time after each switching, from the switch's closing (0 = none); a real
  /// controller's hold-off, which keeps the ringing after a jump, or a harmonic's extra
  /// extrema near a peak, from firing it again.
  double hold_off = 0.0;
  DiodeModel diode = DiodeModel::Ideal; ///< rectifier: the diodes' law
  double saturation_current = 1e-9;     ///< shockley: I_s per length of electrode, in dQ/dt's units
  double thermal_voltage = 1e-3;        ///< shockley: n V_T, in the electrode voltage's units
  bool has_inductor() const { return load == ElectrodeLoad::Resistor && omega0 > 0.0; }
  bool is_rectifier() const { return load == ElectrodeLoad::Rectifier; }
  /// The bridge, storage capacitor and DC load of rectifier, sshi, series_sshi and sece.
  bool has_bridge() const { return load != ElectrodeLoad::Resistor && load != ElectrodeLoad::SshiAc; }
  /// The synchronized switches: the three SSHIs and SECE.
  bool is_switched() const {
    return load == ElectrodeLoad::Sshi || load == ElectrodeLoad::Sece ||
           load == ElectrodeLoad::SeriesSshi || load == ElectrodeLoad::SshiAc;
  }
  /// An SSHI inversion (parallel on the bridge or the resistor, or series).
  bool is_sshi() const { return is_switched() && load != ElectrodeLoad::Sece; }
  /// Switched at the extrema of the motion (Theta' = 0): SECE, series SSHI, SSHI on a resistor.
  bool motion_triggered() const {
    return load == ElectrodeLoad::Sece || load == ElectrodeLoad::SeriesSshi || load == ElectrodeLoad::SshiAc;
  }
  /// The switching loop's current is resolved in time (switching_time > 0).
  bool resolved_switch() const { return is_switched() && switching_time > 0.0; }
};

/// [circuit] — the continuous piezoelectric patch field and its load; [[electrode]]
/// tables instead give electrodes of finite length, each with its own circuit. [circuit]
/// is the shorthand of one continuous electrode over the whole flag (and keeps its exact
/// discrete form: a case without [[electrode]] runs as before, bit for bit).
struct CircuitParams {
  double alpha = 0.0;  ///< coupling chi / sqrt(k_b c) (>= 0; 0 = no circuit unknowns)
  double beta = 1.0;   ///< resistance  c U / (gamma L) (> 0)
  double omega0 = 0.0; ///< LC frequency L / (U sqrt(l c)) (>= 0; 0 = RC circuit)
  std::vector<ElectrodeParams> electrodes{}; ///< [[electrode]]; non-empty excludes alpha > 0
  /// The [circuit] shorthand's continuous field is on (alpha > 0).
  bool active() const { return alpha > 0.0; }
  bool has_inductor() const { return omega0 > 0.0; }
  bool has_electrodes() const { return !electrodes.empty(); }
  /// Any circuit unknowns at all: the shorthand field or electrodes.
  bool any() const { return active() || has_electrodes(); }
};

/// What holds the flow at one side of the rectangle ([fluid.boundary]).
///  inflow    u = (inflow_speed, 0) (x sides only)
///  outflow   convective: d(u,v)/dt + U_c d(u,v)/dn = 0, flux corrected to balance (x sides only)
///  no_slip   wall; the tangential velocity is the side's *_speed
///  free_slip normal velocity 0, zero tangential stress
///  periodic  both opposite sides; the direction must be uniform
enum class BoundaryKind { Inflow, Outflow, NoSlip, FreeSlip, Periodic };
enum class FluidInit { Uniform, Rest, TaylorGreen };
/// Linear solver for the Crank–Nicolson Helmholtz and the pressure Poisson problems.
///  fdm     fast diagonalization: eigenvectors of one direction (Eigen), tridiagonal
///          solves in the other (LAPACK); needs only the tensor-product structure
///  cholmod sparse Cholesky of the 2-D matrices (SuiteSparse), factored once
///  factored the Helmholtz problems by approximate factorization (I - aLx)(I - aLy),
///          tridiagonal solves only (LAPACK), second-order like the exact solve; the
///          pressure by fdm (the projection needs the exact Poisson solve)
enum class FluidSolverKind { Fdm, Cholmod, Factored };

/// One direction of the tensor-product grid: uniform spacing `spacing` inside
/// `uniform`, geometric stretching (one ratio for both sides, <= max_stretch) outside.
/// spacing = 0 means uniform over the whole range (uniform is then ignored).
struct GridAxisParams {
  std::array<double, 2> range{0.0, 1.0};
  int cells = 64;
  std::array<double, 2> uniform{0.0, 1.0};
  double spacing = 0.0;
};

/// [fluid.boundary] — kind per side, and the tangential speed of no_slip walls
/// (bottom/top along +x, left/right along +y).
struct FluidBoundaryParams {
  BoundaryKind left = BoundaryKind::Inflow, right = BoundaryKind::Outflow;
  BoundaryKind bottom = BoundaryKind::FreeSlip, top = BoundaryKind::FreeSlip;
  double left_speed = 0.0, right_speed = 0.0, bottom_speed = 0.0, top_speed = 0.0;
};

/// [[fluid.lines]] — a line probe written at t_end to line_<name>.csv (x, y, u, v, p).
struct LineProbeParams {
  std::string name;
  std::array<double, 2> from{0.0, 0.0}, to{1.0, 0.0};
  int n = 101; ///< points, ends included (>= 2)
};

/// The navier_stokes model's keys of [fluid]. Defaults are the reference paper's
/// flag grid: 500 x 400 cells, dx = dy = 0.011 around the flag, a freestream.
struct NavierStokesParams {
  double re = 200.0;           ///< Reynolds number U L / nu (> 0)
  double inflow_speed = 1.0;   ///< speed of the inflow (the scale U: 1 unless a case says so)
  double cfl = 0.5;            ///< target CFL number (0, 1]
  double dt = 0.0;             ///< fixed time step (> 0), or 0 = follow the CFL number
  double max_stretch = 1.1;    ///< bound on the spacing ratio of neighbouring cells (1, 1.25]
  double steady_tol = 0.0;     ///< stop when max |du/dt| < steady_tol (0 = run to t_end)
  std::array<double, 2> body_force{0.0, 0.0}; ///< uniform force density (e.g. a channel's -dp/dx)
  GridAxisParams x{{-8.0, 20.0}, 500, {-0.5, 2.5}, 0.011};
  GridAxisParams y{{-10.0, 10.0}, 400, {-1.2, 1.2}, 0.011};
  FluidBoundaryParams boundary;
  FluidInit initial = FluidInit::Uniform;
  FluidSolverKind linear_solver = FluidSolverKind::Factored;
  std::vector<LineProbeParams> lines;
};

/// The fluid model of a case ([fluid] model = "none" or "navier_stokes").
///  none          vacuum: the flag alone, no load from a fluid
///  navier_stokes the 2-D incompressible flow on a grid, coupled by immersed boundaries
enum class FluidModelKind { None, NavierStokes };

/// [fluid] — the fluid model, and the navier_stokes keys (read only with that model).
struct FluidParams {
  FluidModelKind model = FluidModelKind::None;
  NavierStokesParams ns;
};

/// [[body]] — a rigid body held fixed in the flow by the feedback force.
enum class BodyKind { Cylinder };
struct BodyParams {
  BodyKind kind = BodyKind::Cylinder;
  std::array<double, 2> center{0.0, 0.0};
  double diameter = 1.0; ///< (> 0); force coefficients are by this diameter
  /// Spin (rad per time unit, counter-clockwise) for t < rotation_until, then held fixed:
  /// a short kick that breaks the symmetry so that a wake sheds without waiting for
  /// round-off to grow (0 = never spins).
  double rotation_rate = 0.0;
  double rotation_until = 0.0;
};

/// [coupling] — the immersed-boundary coupling of flags and bodies to the navier_stokes
/// fluid (docs/theory.md "Coupling"): F = a int (U - V) dt + b (U - V), the paper's eq. 3.8.
/// The feedback forcing's stability edge |coupling.feedback_a| dt^2 for a fluid step dt.
/// Measured on the section 4 flag (K* 0.25): stable at 1.2 (the paper's grid, CFL 0.8,
/// dt 0.0024), the load runs away at 3.6 (docs/validation.md "feedback gains"); 2 lies
/// between them. config/run_budget warns about it before a run, the coupled run counts
/// its steps above it (docs/reliability.md "Stability edge").
inline constexpr double kFeedbackStabilityEdge = 2.0;

struct CouplingParams {
  double feedback_a = -2.0e5; ///< the integral gain a (< 0)
  double feedback_b = -2.0e3; ///< the proportional gain b (< 0)
  std::string kernel = "peskin4"; ///< regularized delta function (delta_kernel.hpp names)
  /// Order of the extrapolation of the fluid's force that the structure feels over a
  /// fluid step: 0 = held at the last step's value, 1 = linear from the last two steps.
  int extrapolation = 0;
  /// Most passes of the structure–force iteration per fluid step (the paper's steps
  /// iii–v): 1 = none, the structure feels the last step's force (explicit, lagged).
  /// Above 1 the flag is re-advanced under the step's own force, with Aitken relaxation,
  /// until the force changes by less than iteration_tol (docs/theory.md "Coupling").
  int max_iterations = 1;
  /// Convergence of that iteration: the change of the force over its size, weighted by
  /// arc length, over all flags.
  double iteration_tol = 1e-3;
  /// A run whose slip |U - V| at any body point exceeds this (in freestream units) has
  /// diverged: it stops there, partial, naming the point (a healthy run stays below 0.1).
  double max_slip = 1.0;
  /// How far a flag's Lagrangian points are held back from each edge, in grid spacings h
  /// (0 = the points are the beam's nodes): the smoothed sheet's reach past its edges,
  /// an O(h) error, cancelled (docs/convergence.md "Edge retraction").
  double edge_retraction = 0.0;
  /// Lagrangian point spacing on rigid bodies, in grid spacings h (0.3..2).
  double body_spacing = 1.0;
  /// The structure's IDA tolerances inside a coupled run (they replace solver.rtol and
  /// solver.atol there): the coupling's error is far above them, and tighter ones only
  /// resolve discrete high bending modes at tiny steps (docs/theory.md "Coupling").
  double rtol = 1e-4;
  double atol = 1e-6;
  /// Interval of checkpoints in time units (0 = none): `piezoflag run --restart DIR`.
  double checkpoint_dt = 0.0;
};

enum class Method { Ida, FixedStep };

/// [solver] — the structure's time integrator.
struct SolverParams {
  Method method = Method::Ida;
  double rtol = 1e-6;    ///< IDA relative tolerance (0, 1)
  double atol = 1e-9;    ///< IDA absolute tolerance (> 0)
  double dt = 1e-3;      ///< fixed_step time step (> 0)
  int max_order = 2;     ///< IDA maximum BDF order (1..5); 2 = A-stable (docs/theory.md)
  double max_step = 0.0; ///< IDA maximum step (0 = no limit)
  long max_steps = 100000000; ///< total step budget of a run
  double newton_tol = 1e-10;  ///< fixed_step Newton tolerance on the scaled update
  int newton_max_iter = 20;   ///< fixed_step Newton iteration limit per step
};

/// One whole case.
struct Params {
  RunParams run;
  /// False for a pure fluid scene: the case has no [flag] (only with a fluid model).
  bool has_flag = true;
  FlagParams flag; ///< the first (or only) flag
  /// The flags of [[flag]] after the first, which is `flag`: each flag is stored once, so
  /// none can be edited (or read) in one place and ignored in another. Use all_flags().
  std::vector<FlagParams> more_flags;
  std::vector<BodyParams> bodies;
  CouplingParams coupling;
  CircuitParams circuit;
  FluidParams fluid;
  SolverParams solver;
};

/// The flags of a case: `flag`, then `more_flags`; none without a flag.
inline std::vector<FlagParams> all_flags(const Params& p) {
  std::vector<FlagParams> f;
  if (!p.has_flag) return f;
  f.push_back(p.flag);
  f.insert(f.end(), p.more_flags.begin(), p.more_flags.end());
  return f;
}

// The case-file names of the enums. Defined with their name tables in
// src/types/enum_names.cpp (include/piezoflag/enum_names.hpp), which needs nothing but
// this header: fluid/ and structure/ can print an enum without the case-file reader.

const char* to_string(Ends e);
const char* to_string(HeaveStart s);
const char* to_string(RunUntil u);
const char* to_string(Orientation o);
const char* to_string(ShapeKind s);
const char* to_string(Method m);
const char* to_string(BodyKind k);
const char* to_string(BoundaryKind b);
const char* to_string(FluidInit i);
const char* to_string(FluidSolverKind k);
const char* to_string(FluidModelKind m);
const char* to_string(ElectrodeKind k);
const char* to_string(ElectrodeLoad l);
const char* to_string(DiodeModel d);

} // namespace piezoflag
