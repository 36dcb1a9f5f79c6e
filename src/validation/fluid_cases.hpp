#pragma once
/// \file fluid_cases.hpp
/// The named validation cases of the Navier–Stokes solver, shared by the ctest suites
/// and `piezoflag validate cavity|taylor-green|channel`.

#include <vector>

#include "drivers/flow_driver.hpp"
#include "validation/cases.hpp"

namespace piezoflag::validation {

/// Lid-driven cavity on the unit square, uniform n x n grid, run to a steady state.
Params cavity_case(int re, int n);
/// Max deviation from Ghia, Ghia & Shin (1982) of u on x = 0.5 and v on y = 0.5 (over
/// the lid speed), the worst point of each, and the divergence after projection.
Report cavity_report(int re, int n);

/// Taylor–Green vortex u = sin x cos y e^{-2t/Re}, v = -cos x sin y e^{-2t/Re} on the
/// periodic box [0, 2 pi]^2, uniform n x n, fixed dt, up to t_end.
Params taylor_green_case(int n, double dt, double t_end, double re);
struct TaylorGreenErrors {
  double exact = 0;    ///< max |u - u_exact| / amplitude at t_end (u on the faces)
  double discrete = 0; ///< the same against the semi-discrete decay e^{lambda_h t / Re}
  double max_divergence = 0;
};
/// Runs taylor_green_case and measures both errors. The MAC grid's convection of this
/// field is balanced exactly by its pressure gradient, so the semi-discrete solution is
/// the initial field times exp(lambda_h t / Re), lambda_h = -4 (2 - 2 cos h) / h^2 / 2...
/// (see fluid_cases.cpp): the error against it is the time-stepping error alone.
TaylorGreenErrors taylor_green_errors(int n, double dt, double t_end, double re);
/// Max difference at t_end between runs at dt_coarse and dt_fine of the Taylor–Green vortex
/// carried by a uniform flow (1, 0.5) (n x n): the time error with convection at work.
double translating_taylor_green_difference(int n, double dt_coarse, double dt_fine, double t_end,
                                           double re);
/// Orders in space (n = 16, 32, 64 at small dt, against the exact decay) and in time
/// (n = 32, dt halving, against the semi-discrete decay).
Report taylor_green_report();

/// Plane Poiseuille flow: periodic in x, walls at y = 0 and 1, body force G: the steady
/// profile u = G Re y (1 - y) / 2. `ny` cells across, stretched when `stretched`.
Params channel_case(int ny, bool stretched);
/// Max |u - u_exact| / u_centre at the steady state.
double channel_error(int ny, bool stretched);
Report channel_report();

/// The fluid names accepted by run_validation (with their options).
Report run_fluid_validation(const std::string& name, int re, int cells);

} // namespace piezoflag::validation
