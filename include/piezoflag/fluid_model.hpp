#pragma once
/// \file fluid_model.hpp
/// The one door between the rest of the program and any fluid: what a fluid scene, the
/// validation cases, the benchmark and the immersed-boundary coupling may ask of a flow,
/// without knowing its grid's insides. A fluid model lives in fluid/ and is built by name
/// (`[fluid] model`) through make_fluid_model; the coupling (src/coupling/) and the drivers
/// see only this class, so a second fluid joins by implementing it and registering a
/// builder in fluid/fluid_factory.cpp, without touching them.
///
/// The immersed-boundary hooks work in the flow's frame on Lagrangian points with a
/// weight (arc length) each: the coupling interpolates the velocity at them, asks for the
/// kernel's velocity response to solve the implicit feedback force, spreads that force
/// and adds it to the step as a projected impulse.

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "piezoflag/delta_kernel.hpp"
#include "piezoflag/errors.hpp"
#include "piezoflag/params.hpp"
#include "piezoflag/results.hpp"

namespace piezoflag {

/// Accumulated wall-clock seconds per phase of the time step.
struct FlowTimings {
  double convection = 0; ///< explicit terms: convection, explicit diffusion, boundaries
  double diffusion = 0;  ///< the Crank–Nicolson Helmholtz solves for u and v
  double pressure = 0;   ///< the pressure Poisson solve
  double rest = 0;       ///< projection, pressure update, CFL and checks
  double mean_threads = 1; ///< OpenMP threads per step, on average (fluid/thread_governor.hpp)
  double total() const { return convection + diffusion + pressure + rest; }
};

/// Integral and pointwise measures of the current flow.
struct FlowDiagnostics {
  double kinetic_energy = 0; ///< integral of (u^2 + v^2) / 2 over the domain
  double max_divergence = 0; ///< max |div u| over the cells after projection
  double cfl = 0;            ///< dt max (|u|/dx + |v|/dy) of the last step
  double max_change = 0;     ///< max |u^{n+1} - u^n| / dt of the last step
};

/// What the grid looks like (for output and reports).
struct FlowGridInfo {
  int nx = 0, ny = 0;
  double h = 0;                        ///< spacing inside the uniform block
  std::array<double, 4> uniform_box{}; ///< x0, x1, y0, y1 of the uniform block
  std::array<double, 4> domain{};      ///< x0, x1, y0, y1
  double ratio_x = 1, ratio_y = 1;     ///< largest stretching ratio per direction
};

/// Everything a flow solver needs to continue bit for bit (checkpoint/restart): named
/// arrays of doubles (scalars as one-element arrays).
using FlowState = std::map<std::string, std::vector<double>>;

class FluidModel {
public:
  virtual ~FluidModel() = default;
  /// The name the case file selects it by ([fluid] model).
  virtual std::string name() const = 0;
  /// Advances one time step (its size follows the CFL number unless the case fixes dt).
  /// Throws SolverError at once if the flow blows up (NaN or a CFL far above its bound),
  /// naming the time, the step and the grid cell.
  virtual void step() = 0;
  /// Limits the next step so that it ends at or before t (e.g. an output time or t_end).
  virtual void limit_next_step_to(double t) = 0;
  virtual double time() const = 0;
  virtual long steps() const = 0;
  virtual double dt() const = 0;
  /// All measures of FlowDiagnostics (a pass over the grid: call it at samples).
  virtual FlowDiagnostics diagnostics() const = 0;
  /// max |u^{n+1} - u^n| / dt of the last step, without a pass over the grid.
  virtual double max_change() const = 0;
  virtual FlowTimings timings() const = 0;
  virtual FlowGridInfo grid() const = 0;
  virtual std::string linear_solver() const = 0;
  /// True when the pressure solve's transforms use the grid's mirror symmetry (half size).
  virtual bool pressure_mirrored() const { return false; }

  /// Replaces the velocity by f(x, y) = {u, v} sampled at the staggered points (before the
  /// first step; the boundaries then impose their values). The field is not projected: give
  /// a divergence-free one.
  virtual void set_velocity(const std::function<std::array<double, 2>(double, double)>& f) = 0;

  /// Velocity and pressure at (x, y) by bilinear interpolation of the staggered fields.
  virtual std::array<double, 3> probe(double x, double y) const = 0;
  virtual LineSample sample_line(const LineProbeParams& line) const = 0;
  virtual GridSnapshot snapshot() const = 0;

  // --- immersed-boundary hooks: regularized delta function (Peskin's 4-point kernel
  // unless set_delta_kernel chose another); valid only at points 2 h inside the uniform
  // block, otherwise SolverError.
  /// Chooses the kernel of the hooks below (`coupling.kernel`). A fluid that has only
  /// Peskin's 4-point kernel refuses another with InputError.
  virtual void set_delta_kernel(DeltaKernel k) {
    if (k != DeltaKernel::Peskin4)
      throw InputError("coupling.kernel: this fluid model has only \"peskin4\"");
  }
  /// Fluid velocity at Lagrangian points.
  virtual void interpolate_velocity(std::span<const double> x, std::span<const double> y,
                                    std::span<double> u, std::span<double> v) const = 0;
  /// Adds the force density of point forces (fx, fy) per unit length, ds each, to the body
  /// force of the next momentum step: f(x) = sum_k F_k delta_h(x - X_k) ds.
  virtual void spread_force(std::span<const double> x, std::span<const double> y,
                            std::span<const double> fx, std::span<const double> fy, double ds) = 0;
  /// Same with a weight (arc length) per point instead of one ds for all.
  virtual void spread_force_weighted(std::span<const double> x, std::span<const double> y,
                                     std::span<const double> fx, std::span<const double> fy,
                                     std::span<const double> w) = 0;
  /// The velocity response of the kernel pair for one component (0 = u, 1 = v): the n x n
  /// row-major matrix R with R(k, l) = w_l / (hx hy) sum_cells phi_k phi_l, i.e. the
  /// velocity interpolated at point k per unit force per length at point l, spread with
  /// weight w_l, per unit time (before the projection). The implicit feedback solve uses it.
  virtual void ib_response(std::span<const double> x, std::span<const double> y,
                           std::span<const double> w, int component,
                           std::vector<double>& R) const = 0;
  /// Adds dt * (spread force) of the last step to the velocity and projects again (the
  /// pressure takes the impulse's part). For a force computed after the step, from the
  /// velocity the step produced.
  virtual void apply_force_impulse() = 0;
  /// The state after the last step, and its restoration into a solver built from the same
  /// parameters (std::invalid_argument if a name or size does not match).
  virtual FlowState save_state() const = 0;
  virtual void restore_state(const FlowState& s) = 0;
  /// Sets the spread body force back to zero (the uniform [fluid] body_force stays).
  virtual void clear_force() = 0;
  /// Integral of the spread body force over the grid (for conservation checks).
  virtual std::array<double, 2> force_integral() const = 0;
};

/// Builds the fluid of [fluid] by its model (FluidModelKind, named in the case file);
/// InputError on a bad grid, or on "none" (vacuum: there is nothing to build, a
/// structure-only run has no fluid object).
std::unique_ptr<FluidModel> make_fluid_model(const FluidParams& p);

/// The grid checks of make_fluid_model alone (cheap: no fields, no solver): InputError
/// naming the axis's keys when its cells cannot reach the range within the stretch
/// limit, or the uniform block does not fit. Nothing for a model without a grid.
void check_fluid_grid(const FluidParams& p);

} // namespace piezoflag
