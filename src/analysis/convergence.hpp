#pragma once
/// \file convergence.hpp
/// Observed order, Richardson extrapolation and Roache's grid convergence index from a
/// quantity computed at three resolutions (docs/convergence.md). Pure functions.
///
/// With h1 < h2 < h3 (fine, medium, coarse), values f1, f2, f3, ratios r21 = h2/h1 and
/// r32 = h3/h2 (any > 1, not only 2), and the differences e21 = f2 - f1, e32 = f3 - f2:
/// R = e21 / e32 classifies the convergence against the bound L = ln r21 / ln r32:
/// 0 <= R < L monotone, -L < R < 0 oscillatory, |R| >= L divergent. With equal ratios L = 1,
/// Stern et al.'s (2001) rule. With unequal ones, an error c h^p (p > 0) gives
/// R = (r21^p - 1) / (r21^p (r32^p - 1)), which falls from L at p -> 0 towards 0: R above 1
/// is still convergence when the fine pair is refined more (r21 = 2, r32 = 1.28, p = 1.7:
/// R = 1.33, L = 2.79). The order p solves (Celik et al. 2008)
///     p = | ln|e32/e21| + q(p) | / ln r21,  q(p) = ln((r21^p - s) / (r32^p - s)),
/// s = sign(e32/e21), by fixed-point iteration (q = 0 and one step when r21 = r32).

#include <optional>
#include <string>

namespace piezoflag::analysis {

enum class ConvergenceKind {
  Monotone,    ///< 0 < R < L: Richardson applies
  Oscillatory, ///< -L < R < 0: no extrapolation; the band is the oscillation's half range
  Divergent,   ///< |R| >= L: no order, no extrapolation, no band
  Exact,       ///< e21 = e32 = 0 (to rounding): nothing left to converge
};

/// "monotone", "oscillatory", "divergent", "exact".
std::string to_string(ConvergenceKind k);

/// Roache's safety factor for a three-grid study whose order is observed.
inline constexpr double kGciSafetyFactor = 1.25;

struct ConvergenceEstimate {
  ConvergenceKind kind = ConvergenceKind::Divergent;
  double ratio_of_differences = 0;    ///< R = e21 / e32 (0 when e32 = 0)
  std::optional<double> order;        ///< observed p (monotone and oscillatory)
  std::optional<double> extrapolated; ///< Richardson f_ext = f1 + (f1 - f2)/(r21^p - 1) (monotone)
  /// Absolute error band of the finest value: monotone: Fs |e21| / (r21^p - 1) (GCI_fine
  /// times |f1|); oscillatory: Fs (max - min) / 2 over the three (Stern et al.); exact: 0.
  std::optional<double> band;
  std::optional<double> gci_fine; ///< band / |f1| (monotone, f1 != 0)
};

/// Roache's safety factor for a two-grid study with an assumed order: the order is not
/// checked against the data, so the band is wider.
inline constexpr double kTwoGridSafetyFactor = 3.0;

/// Richardson from two resolutions with an order p known from elsewhere (a refinement
/// study of the same family): kind monotone, f_ext = f1 + (f1 - f2)/(r^p - 1), band
/// kTwoGridSafetyFactor |f2 - f1|/(r^p - 1), r = h2/h1. h1 < h2 and p > 0 required
/// (std::invalid_argument).
ConvergenceEstimate two_level_estimate(double h1, double f1, double h2, double f2, double p);

/// The estimate from three resolutions; h1 < h2 < h3 required (std::invalid_argument).
ConvergenceEstimate three_level_estimate(double h1, double f1, double h2, double f2, double h3,
                                         double f3, double safety = kGciSafetyFactor);

} // namespace piezoflag::analysis
