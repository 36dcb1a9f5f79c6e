#pragma once
/// \file sheet_points.hpp
/// Where a flag's Lagrangian points lie on its beam. By default they are the beam's nodes.
/// With an edge retraction delta > 0 there are as many points, evenly spaced over
/// [delta, L - delta] of the beam's polygon, with trapezoid weights.
///
/// Why: a smoothed delta function makes a zero-thickness sheet act as if it reached about
/// a kernel's half-width past each edge, which lengthens the plate the fluid sees by O(h)
/// and makes the added mass, the frequency and the harvested power converge at first order
/// in h. Holding the points back by delta ~ h cancels that reach (docs/convergence.md
/// "Edge retraction"); Breugem (2012, J. Comput. Phys. 231) retracts a sphere's points for
/// the same reason.
///
/// The map P takes nodal values to the points (linear along each segment); the fluid's
/// force on the nodes is its transpose, so the total force and the power the fluid does on
/// the beam are the points' own: sum_j w_j F_j . V_j = sum_k w'_k f_k . (P V)_k.

#include <Eigen/Core>
#include <vector>

namespace piezoflag {

class SheetPoints {
public:
  using Vec2 = Eigen::Vector2d;

  /// A beam of n segments of length ds; the points held delta0 back from node 0 and
  /// delta1 from node n (each >= 0, together < n ds).
  SheetPoints(int n_segments, double ds, double delta0, double delta1);

  std::size_t size() const { return weight_.size(); }
  bool at_nodes() const { return seg_.empty(); }
  /// Arc-length weight of point k.
  double weight(std::size_t k) const { return weight_[k]; }
  /// A nodal field (n + 1 values) at point k.
  Vec2 at_point(const std::vector<Vec2>& nodal, std::size_t k) const {
    if (seg_.empty()) return nodal[k];
    const int j = seg_[k];
    return (1 - frac_[k]) * nodal[j] + frac_[k] * nodal[j + 1];
  }
  /// Force per length on the nodes from force per length (fx, fy) at the points.
  std::vector<Vec2> to_nodes(const std::vector<double>& fx, const std::vector<double>& fy) const;

private:
  double node_weight(std::size_t j) const {
    return j == 0 || j + 1 == weight_.size() ? 0.5 * ds_ : ds_;
  }

  double ds_;
  std::vector<int> seg_;      ///< point k lies on segment seg_[k] (nodes j, j + 1) ...
  std::vector<double> frac_;  ///< ... at this fraction of it
  std::vector<double> weight_;
};

} // namespace piezoflag
