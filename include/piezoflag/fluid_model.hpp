#pragma once
/// \file fluid_model.hpp
/// The one door between the coupling driver and any fluid (DESIGN.md §3).
/// A fluid model knows nothing about piezoelectricity: it sees body points and
/// their velocities and returns the load per unit length the body feels.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "piezoflag/params.hpp"

namespace piezoflag {

class FluidModel {
public:
  virtual ~FluidModel() = default;
  /// The name the case file selects it by ([fluid] model).
  virtual std::string name() const = 0;
  /// False for vacuum: the driver then builds a structure with no load term at all.
  virtual bool exerts_load() const = 0;
  /// Load per unit length F(s, t) that the structure feels (the beam equation's -F
  /// uses it with a minus sign), at body points (x, y) moving with (vx, vy).
  virtual void body_load(double t, std::span<const double> x, std::span<const double> y,
                         std::span<const double> vx, std::span<const double> vy,
                         std::span<double> fx, std::span<double> fy) = 0;
};

/// Names accepted by make_fluid_model, for error messages and validation.
std::vector<std::string> fluid_model_names();
/// Factory keyed by FluidParams::model; an unknown name throws InputError listing the valid ones.
std::unique_ptr<FluidModel> make_fluid_model(const FluidParams& p);

} // namespace piezoflag
