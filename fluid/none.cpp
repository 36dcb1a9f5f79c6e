#include "none.hpp"

#include <algorithm>

namespace piezoflag {

void NoFluid::body_load(double, std::span<const double>, std::span<const double>,
                        std::span<const double>, std::span<const double>, std::span<double> fx,
                        std::span<double> fy) {
  std::fill(fx.begin(), fx.end(), 0.0);
  std::fill(fy.begin(), fy.end(), 0.0);
}

} // namespace piezoflag
