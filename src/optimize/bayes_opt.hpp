#pragma once
/// \file bayes_opt.hpp
/// Bayesian optimization on the unit cube (Jones, Schonlau & Welch 1998; Shahriari et al.
/// 2016): a space-filling start, then batches of the points of largest expected
/// improvement of a Gaussian-process surrogate, the batch's later points chosen with the
/// earlier ones "believed" at the model's mean (the kriging believer of Ginsbourger et al.
/// 2010), so that one batch runs in parallel. Always maximizes; the caller negates an
/// objective to minimize. Deterministic for a given seed.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "optimize/gaussian_process.hpp"

namespace piezoflag::optimize {

/// One measured point: its unit-cube coordinates, value and sampling sd.
struct Observation {
  std::vector<double> u;
  double y = 0;
  double noise_sd = 0;
};

/// n points of a Latin hypercube in [0, 1]^d: each coordinate's n values fall one in each
/// of n equal bins, at the bin's centre, the bins matched at random; of `tries` such
/// designs, the one whose closest two points lie farthest apart (maximin).
std::vector<std::vector<double>> latin_hypercube(std::size_t n, std::size_t d, std::uint64_t seed,
                                                 int tries = 200);

/// The model fitted to the observations (at least one).
GaussianProcess fit_model(const std::vector<Observation>& obs);

/// The incumbent for expected improvement with noisy values: the best posterior mean at
/// an observed point (a lucky sample does not become the bar).
double incumbent(const GaussianProcess& gp);

/// Closest a proposed point may come to one already run or proposed (unit-cube distance):
/// 0.5% of a key's range, well below any peak the surrogate can resolve.
inline constexpr double kMinSeparation = 0.005;

/// The point of largest expected improvement over `best` in the unit cube: the best of
/// `candidates` random points and small moves around the observed points, then polished
/// by BOBYQA; none within kMinSeparation of a point of the model. Returns the point and
/// its expected improvement.
std::pair<std::vector<double>, double> maximize_ei(const GaussianProcess& gp, double best,
                                                   std::uint64_t seed, int candidates = 2000);

/// The next q points: expected improvement's maximum, then q - 1 more, each after the
/// points before it are added at the model's mean (kriging believer, the fitted
/// hyperparameters kept). `ei` (if given) gets each point's expected improvement when
/// chosen.
std::vector<std::vector<double>> propose_batch(const std::vector<Observation>& obs, std::size_t q,
                                               std::uint64_t seed, std::vector<double>* ei = nullptr);

/// The surrogate's optimum and how well it is known.
struct ModelOptimum {
  std::vector<double> u;  ///< the maximum of the posterior mean
  GpPrediction at;        ///< the posterior there
  /// Per dimension, the range of points whose posterior mean is within one sd (at.sd) of
  /// the maximum (over a dense random sample of the cube): where else the optimum may be.
  std::vector<std::pair<double, double>> near;
  double ei_left = 0;     ///< the largest expected improvement left anywhere
};

ModelOptimum model_optimum(const GaussianProcess& gp, std::uint64_t seed, int samples = 20000);

} // namespace piezoflag::optimize
