#pragma once
/// \file cycles.hpp
/// A tip history cut into cycles at the upward crossings of a level: the pieces that the
/// analysis window (postprocess/run_analysis.hpp) and the settle test (settle.hpp) judge.
/// Times strictly increasing, y of the same size.

#include <span>
#include <vector>

namespace piezoflag::analysis {

/// One cycle between two successive upward crossings.
struct Cycle {
  double t0 = 0, t1 = 0, p2p = 0, mean = 0;
  double period() const { return t1 - t0; }
};

/// The time mean of y over [a, b] by the trapezoid rule, y linearly interpolated at a and
/// b so that partial first and last intervals count.
double trapezoid_mean(std::span<const double> t, std::span<const double> y, double a, double b);

/// The least and greatest sample of y with t in [a, b] (+-inf when none lies there).
void window_extrema(std::span<const double> t, std::span<const double> y, double a, double b,
                    double& lo, double& hi);

/// Upward crossings of `level` with hysteresis h: the signal must have been below
/// level - h, and the crossing is its last upward passage of the level before it rises
/// above level + h (linear interpolation).
std::vector<double> level_crossings(std::span<const double> t, std::span<const double> y,
                                    double level, double h);

/// The cycles between successive crossings, with their p2p and mean.
std::vector<Cycle> cycles_of(std::span<const double> t, std::span<const double> y,
                             const std::vector<double>& crossings);

/// The median of v (v not empty).
double median(std::vector<double> v);

} // namespace piezoflag::analysis
