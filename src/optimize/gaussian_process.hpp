#pragma once
/// \file gaussian_process.hpp
/// Gaussian-process regression on the unit cube: the optimizer's surrogate of an objective
/// that each coupled run measures with a sampling error (Rasmussen & Williams 2006, ch. 2
/// and 5). The kernel is Matern 5/2 with one length per dimension (ARD); the data are
/// standardized (zero mean, unit variance); each point carries its own noise variance (its
/// run's sampling error) plus one fitted nugget. The hyperparameters are the maximum of the
/// marginal likelihood times a weak log-normal prior on the lengths, which keeps a fit to a
/// handful of points from collapsing to a needle or a plane; NLopt's BOBYQA maximizes it
/// from several starts.

#include <cstddef>
#include <vector>

#include <Eigen/Dense>

namespace piezoflag::optimize {

/// The kernel's hyperparameters, in standardized units.
struct GpHyper {
  std::vector<double> length; ///< per dimension, in units of the unit cube's side
  double signal = 1;          ///< signal variance (units of the data's variance)
  double nugget = 1e-6;       ///< noise variance added to every point beyond its own
};

/// The posterior at one point, in the data's units.
struct GpPrediction {
  double mean = 0;
  double sd = 0; ///< of the latent function (the noise not included)
};

/// Bounds of the fitted hyperparameters (lengths in unit-cube sides, variances in units of
/// the data's variance).
inline constexpr double kMinLength = 0.03, kMaxLength = 5.0;
inline constexpr double kMinSignal = 0.01, kMaxSignal = 100.0;
inline constexpr double kMinNugget = 1e-8, kMaxNugget = 1.0;
/// The prior on each log length: normal about log(kPriorLength) with sd kPriorLogSd.
inline constexpr double kPriorLength = 0.3, kPriorLogSd = 1.5;

class GaussianProcess {
public:
  /// Fits the hyperparameters to the data: n >= 1 points x (each with the same number
  /// d >= 1 of coordinates in [0, 1]), values y and each point's noise sd (>= 0).
  /// Throws std::invalid_argument for empty, ragged or non-finite data.
  GaussianProcess(std::vector<std::vector<double>> x, std::vector<double> y,
                  std::vector<double> noise_sd);
  /// The same with the hyperparameters given (no fit), e.g. a fitted model's, for the
  /// believer points of a batch.
  GaussianProcess(std::vector<std::vector<double>> x, std::vector<double> y,
                  std::vector<double> noise_sd, GpHyper hyper);

  GpPrediction predict(const std::vector<double>& x) const;
  const GpHyper& hyper() const { return hyper_; }
  /// Log marginal likelihood of the standardized data at the hyperparameters.
  double log_likelihood() const { return log_likelihood_; }
  std::size_t size() const { return x_.size(); }
  std::size_t dimension() const { return x_.front().size(); }
  const std::vector<std::vector<double>>& points() const { return x_; }

  /// The kernel between two points for the current hyperparameters (standardized units).
  double kernel(const std::vector<double>& a, const std::vector<double>& b) const;

private:
  void standardize(const std::vector<double>& y, const std::vector<double>& noise_sd);
  /// Factor K + noise for hyper_; false where it is not positive definite.
  bool factor();
  void fit();

  std::vector<std::vector<double>> x_;
  Eigen::VectorXd y_;         ///< standardized values
  Eigen::VectorXd noise_var_; ///< standardized per-point noise variances
  double mean_ = 0, scale_ = 1;
  GpHyper hyper_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_; ///< (K + noise)^-1 y
  double log_likelihood_ = 0;
};

/// The Matern 5/2 correlation at scaled distance r >= 0: (1 + sqrt5 r + 5 r^2/3) e^(-sqrt5 r).
double matern52(double r);

/// Expected improvement over `best` of a normal with this mean and sd (maximization);
/// max(mean - best, 0) where sd = 0.
double expected_improvement(double mean, double sd, double best);

} // namespace piezoflag::optimize
