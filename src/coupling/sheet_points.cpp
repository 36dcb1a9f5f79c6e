#include "sheet_points.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace piezoflag {

SheetPoints::SheetPoints(int n, double ds, double delta0, double delta1) : ds_(ds) {
  const double L = n * ds;
  if (n < 1 || !(ds > 0) || !(delta0 >= 0) || !(delta1 >= 0) || !(delta0 + delta1 < L))
    throw std::invalid_argument("sheet points: need n >= 1, ds > 0 and retractions >= 0 "
                                "that leave part of the beam");
  // At the nodes the weights are the beam's own, bit for bit (n ds / n need not be ds).
  const bool at_nodes = delta0 == 0 && delta1 == 0;
  const double ds_p = at_nodes ? ds : (L - delta0 - delta1) / n;
  for (int k = 0; k <= n; ++k)
    weight_.push_back(k == 0 || k == n ? 0.5 * ds_p : ds_p);
  if (at_nodes) return;
  for (int k = 0; k <= n; ++k) {
    const double u = (delta0 + k * ds_p) / ds;
    const int j = std::clamp(static_cast<int>(std::floor(u)), 0, n - 1);
    seg_.push_back(j), frac_.push_back(u - j);
  }
}

std::vector<SheetPoints::Vec2> SheetPoints::to_nodes(const std::vector<double>& fx,
                                                     const std::vector<double>& fy) const {
  std::vector<Vec2> F(fx.size(), Vec2::Zero());
  if (seg_.empty()) {
    for (std::size_t k = 0; k < F.size(); ++k)
      F[k] = Vec2(fx[k], fy[k]);
    return F;
  }
  for (std::size_t k = 0; k < F.size(); ++k) {
    const Vec2 f = weight_[k] * Vec2(fx[k], fy[k]);
    F[seg_[k]] += (1 - frac_[k]) * f, F[seg_[k] + 1] += frac_[k] * f;
  }
  for (std::size_t j = 0; j < F.size(); ++j)
    F[j] /= node_weight(j);
  return F;
}

} // namespace piezoflag
