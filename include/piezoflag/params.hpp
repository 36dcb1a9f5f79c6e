#pragma once
/// \file params.hpp
/// The validated parameter tree of one case (DESIGN.md §6). Everything is
/// non-dimensional: lengths by L, speeds by U, density by rho (DESIGN.md §2).
/// Defaults live here, in one place; `src/config.cpp` fills these structs from
/// TOML and checks every range.

#include <array>
#include <string>

namespace piezoflag {

/// [run] — what to integrate and how often to sample.
struct RunParams {
  double t_end = 10.0;     ///< final time (> 0)
  double sample_dt = 0.01; ///< time-series sampling interval (> 0)
  double field_dt = 0.0;   ///< field snapshot interval; 0 = initial and final state only
  std::string out = "out"; ///< run directory (overridden by --out)
};

/// Which ends are held and how.
enum class Ends { ClampedFree, PinnedFree, PinnedPinned };
/// Where the held end of a cantilever sits: inverted = trailing edge s = 1 (x = 1),
/// regular = leading edge s = 0 (x = 0).
enum class Orientation { Inverted, Regular };
enum class ShapeKind { Straight, Sine, Arc };

/// [flag.initial] — the shape at t = 0 (always made exactly inextensible).
struct InitialShape {
  ShapeKind shape = ShapeKind::Straight;
  double amplitude = 0.0; ///< sine: y = amplitude * sin(pi s)
  double curvature = 0.0; ///< arc: constant signed curvature, angle grows from the held end
};

/// [flag.heave] — prescribed motion of the held end, y0(t) = amplitude sin(omega t).
struct HeaveParams {
  double amplitude = 0.0;
  double omega = 0.0;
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
  /// discrete high modes that a non-smooth release excites (README "Time integration").
  double damping = 0.0;
  std::array<double, 2> gravity_direction{1.0, 0.0}; ///< unit vector e_g
  Ends ends = Ends::ClampedFree;
  Orientation orientation = Orientation::Inverted;
  InitialShape initial;
  HeaveParams heave;
};

/// [circuit] — the continuous piezoelectric patch field and its load.
struct CircuitParams {
  double alpha = 0.0;  ///< coupling chi / sqrt(k_b c) (>= 0; 0 = no circuit unknowns)
  double beta = 1.0;   ///< resistance  c U / (gamma L) (> 0)
  double omega0 = 0.0; ///< LC frequency L / (U sqrt(l c)) (>= 0; 0 = RC circuit)
  bool active() const { return alpha > 0.0; }
  bool has_inductor() const { return omega0 > 0.0; }
};

/// [fluid] — the fluid model selected by name.
struct FluidParams {
  std::string model = "none";
};

enum class Method { Ida, FixedStep };

/// [solver] — the structure's time integrator.
struct SolverParams {
  Method method = Method::Ida;
  double rtol = 1e-6;    ///< IDA relative tolerance (0, 1)
  double atol = 1e-9;    ///< IDA absolute tolerance (> 0)
  double dt = 1e-3;      ///< fixed_step time step (> 0)
  int max_order = 2;     ///< IDA maximum BDF order (1..5); 2 = A-stable (README "Time integration")
  double max_step = 0.0; ///< IDA maximum step (0 = no limit)
  long max_steps = 100000000; ///< total step budget of a run
  double newton_tol = 1e-10;  ///< fixed_step Newton tolerance on the scaled update
  int newton_max_iter = 20;   ///< fixed_step Newton iteration limit per step
};

/// One whole case.
struct Params {
  RunParams run;
  FlagParams flag;
  CircuitParams circuit;
  FluidParams fluid;
  SolverParams solver;
};

const char* to_string(Ends e);
const char* to_string(Orientation o);
const char* to_string(ShapeKind s);
const char* to_string(Method m);

} // namespace piezoflag
