#pragma once
/// \file delta_kernel.hpp
/// The one-dimensional regularized delta functions phi(r) (r in grid spacings) of the
/// immersed boundary, delta_h(x, y) = phi(x / h) phi(y / h) / h^2. Every kernel here has a
/// support of at most 4 h, and its discrete zeroth and first moments are exact for every
/// shift r: sum_j phi(r - j) = 1 and sum_j (r - j) phi(r - j) = 0, so it interpolates a
/// linear field exactly and spreads a force with its total and its moment. They differ in
/// width (the second moment m2 = sum_j (r - j)^2 phi(r - j), its mean over a cell in
/// brackets), which sets how far a zero-thickness flag is smeared (docs/convergence.md,
/// "Where the coupled error comes from"):
///   hat2      the linear hat, 2 points (bilinear interpolation): m2 = r (1 - r) [1/6], the
///             narrowest, not translation invariant;
///   roma3     Roma, Peskin & Berger (1999), 3 points: sum of squares 1/2 for every shift
///             [0.298];
///   bspline3  the quadratic B-spline, 3 points: m2 = 1/4 for every shift, smooth (C1);
///   bspline4  the cubic B-spline, 4 points: m2 = 1/3 for every shift, the smoothest (C2);
///   peskin4   Peskin (2002), 4 points: sum of squares 3/8 for every shift [0.524], the
///             default and the widest;
///   keys4     Keys' (1981) cubic convolution, 4 points, with negative outer lobes: m2 = 0
///             for every shift, so it interpolates a quadratic field exactly; C1. No
///             smearing at second order, at the price of weights of both signs.

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>

namespace piezoflag {

enum class DeltaKernel { Peskin4, Roma3, Hat2, Bspline4, Bspline3, Keys4 };

/// The case-file names (`coupling.kernel`), in the enum's order.
inline constexpr std::array<std::string_view, 6> delta_kernel_names{
    "peskin4", "roma3", "hat2", "bspline4", "bspline3", "keys4"};

/// The kernel of a case-file name; Peskin4 for an unknown one (the schema admits only these).
inline DeltaKernel delta_kernel_from_name(std::string_view name) {
  for (std::size_t k = 0; k < delta_kernel_names.size(); ++k)
    if (delta_kernel_names[k] == name) return static_cast<DeltaKernel>(k);
  return DeltaKernel::Peskin4;
}

/// The number of grid points the kernel covers along one direction (its support in h).
inline int delta_kernel_width(DeltaKernel k) {
  switch (k) {
  case DeltaKernel::Hat2: return 2;
  case DeltaKernel::Roma3:
  case DeltaKernel::Bspline3: return 3;
  case DeltaKernel::Peskin4:
  case DeltaKernel::Bspline4:
  case DeltaKernel::Keys4: return 4;
  }
  return 4;
}

/// phi(r), r in grid spacings.
inline double delta_kernel_phi(DeltaKernel k, double r) {
  r = std::abs(r);
  switch (k) {
  case DeltaKernel::Peskin4:
    if (r < 1) return (3 - 2 * r + std::sqrt(1 + 4 * r - 4 * r * r)) / 8;
    if (r < 2) return (5 - 2 * r - std::sqrt(-7 + 12 * r - 4 * r * r)) / 8;
    return 0;
  case DeltaKernel::Roma3:
    if (r <= 0.5) return (1 + std::sqrt(1 - 3 * r * r)) / 3;
    if (r < 1.5) return (5 - 3 * r - std::sqrt(std::max(0.0, 1 - 3 * (1 - r) * (1 - r)))) / 6;
    return 0;
  case DeltaKernel::Hat2: return r < 1 ? 1 - r : 0;
  case DeltaKernel::Bspline3:
    if (r < 0.5) return 0.75 - r * r;
    if (r < 1.5) return 0.5 * (1.5 - r) * (1.5 - r);
    return 0;
  case DeltaKernel::Bspline4:
    if (r < 1) return 2.0 / 3.0 - r * r + 0.5 * r * r * r;
    if (r < 2) return (2 - r) * (2 - r) * (2 - r) / 6;
    return 0;
  case DeltaKernel::Keys4: // parameter a = -1/2, the one of third-order accuracy
    if (r < 1) return 1 + r * r * (1.5 * r - 2.5);
    if (r < 2) return 2 + r * (-4 + r * (2.5 - 0.5 * r));
    return 0;
  }
  return 0;
}

/// The first of the width grid indices the kernel covers around a point at s grid
/// spacings from index 0: the points are first, ..., first + width - 1.
inline int delta_kernel_first_index(DeltaKernel k, double s) {
  return static_cast<int>(std::floor(s - 0.5 * delta_kernel_width(k))) + 1;
}

} // namespace piezoflag
