#pragma once
#include "piezoflag/fluid_model.hpp"

namespace piezoflag {

/// Vacuum: F = 0. The driver sees exerts_load() == false and carries no fluid at all.
class NoFluid final : public FluidModel {
public:
  std::string name() const override { return "none"; }
  bool exerts_load() const override { return false; }
  void body_load(double, std::span<const double>, std::span<const double>, std::span<const double>,
                 std::span<const double>, std::span<double> fx, std::span<double> fy) override;
};

} // namespace piezoflag
