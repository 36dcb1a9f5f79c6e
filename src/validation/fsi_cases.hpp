#pragma once
/// \file fsi_cases.hpp
/// Validation cases of the immersed-boundary coupling, shared by the ctest suites and
/// `piezoflag validate cylinder`.

#include "drivers/fsi_driver.hpp"
#include "validation/cases.hpp"

namespace piezoflag::validation {

/// A fixed circular cylinder (D = 1 at the origin) in a uniform stream at Re = U D / nu:
/// domain [-20, 30] x [-15, 15] (inflow, convective outflow, free-slip sides), uniform
/// spacing h = 1 / cells_per_diameter on [-1, 3] x [-1.5, 1.5], stretched beyond (ratio
/// <= 1.1). The cylinder spins at rate 1 for t < 2, a kick that starts the shedding.
Params cylinder_case(double re, int cells_per_diameter, double t_end);

struct CylinderForces {
  double cd_mean = 0, cl_amplitude = 0, strouhal = 0, max_slip = 0;
  int periods = 0;
  std::string status;
};
/// Runs a cylinder case; the force statistics are over the last half of the run.
CylinderForces cylinder_forces(const Params& p);

/// The published spread (immersed-boundary and body-fitted results) at Re = 100 or 200.
struct CylinderReference {
  double cd_lo, cd_hi, cl_lo, cl_hi, st_lo, st_hi;
};
/// Throws InputError for a Re without data.
const CylinderReference& cylinder_reference(int re);
/// The sources of cylinder_reference, for the report.
const char* cylinder_sources();

/// Cd, lift amplitude and St against the published spread; each row's error is the
/// distance outside the spread, its tolerance `allowance` times the spread's width.
Report cylinder_report(int re, int cells_per_diameter, double t_end, double allowance);

/// The paper's inverted piezoelectric flag (section 4): Re = 200, m* = 1, clamped at x = 1,
/// released from the loaded shape with tip deflection 0.005, on the paper's domain
/// [-8, 20] x [-10, 10] with spacing h on [-0.5, 2.5] x [-1.2, 1.2] (h = 0.011 and N = 150
/// are the paper's resolution).
Params piezo_flag_case(double stiffness, double alpha, double beta, double omega0, double h,
                       int n_segments, double t_end);

/// Puts a flag case on the fitted setting of docs/convergence.md: spacing h on the block
/// [-0.3, 1.8] x [-1, 1] where the inverted flag (clamped at x = 1) moves, the fewest cells
/// that keep the stretching <= 1.1 outside it (rounded up to an even count across y, as in
/// the recorded studies), the quadratic B-spline kernel and
/// ds = h (N = round(1 / h) for a flag of length 1). At h = 0.02 and 0.0078 this is
/// 190 x 180 and 375 x 356 cells, as in the figure sweeps and the fitted example.
void use_fitted_grid(Params& p, double h);
/// The fitted setting with the flag's points held kFittedEdgeRetraction h back from its
/// edges (coupling.edge_retraction): the fitted example's setting.
inline constexpr double kFittedEdgeRetraction = 0.75;
void use_retracted_grid(Params& p, double h);

/// Response modes at points of the paper's figure 5 (RC column, omega0 = 0) against the
/// modes its text names; with h = 0.02, N = 80 (coarser than the paper's) unless given.
Report flag_modes_report(double h, int n_segments, double t_end);

/// `validate plain-flags`: inverted flags with alpha = 0 (Re 200, K* = 0.1, 0.25, 0.4; Re
/// 250, K* = 0.25) against the modes the paper gives for them.
Report plain_flags_report(double h, int n_segments, double t_end);

} // namespace piezoflag::validation
