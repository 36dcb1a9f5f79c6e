#include "optimize/gaussian_process.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace piezoflag::optimize {

double matern52(double r) {
  const double s = std::sqrt(5.0) * r;
  return (1.0 + s + s * s / 3.0) * std::exp(-s);
}

double expected_improvement(double mean, double sd, double best) {
  const double gain = mean - best;
  if (!(sd > 0)) return std::max(gain, 0.0);
  const double z = gain / sd;
  const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
  const double cdf = 0.5 * std::erfc(-z / std::numbers::sqrt2);
  return gain * cdf + sd * pdf;
}

namespace {

void check_data(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                const std::vector<double>& noise_sd) {
  if (x.empty()) throw std::invalid_argument("GaussianProcess: no points");
  if (y.size() != x.size() || noise_sd.size() != x.size())
    throw std::invalid_argument("GaussianProcess: x, y and noise_sd differ in length");
  const std::size_t d = x.front().size();
  if (d == 0) throw std::invalid_argument("GaussianProcess: points without coordinates");
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i].size() != d) throw std::invalid_argument("GaussianProcess: ragged points");
    for (double v : x[i])
      if (!std::isfinite(v)) throw std::invalid_argument("GaussianProcess: non-finite point");
    if (!std::isfinite(y[i]) || !std::isfinite(noise_sd[i]) || noise_sd[i] < 0)
      throw std::invalid_argument("GaussianProcess: non-finite value or negative noise");
  }
}

/// The hyperparameters as NLopt's vector: log lengths, log signal, log nugget.
std::vector<double> pack(const GpHyper& h) {
  std::vector<double> v;
  for (double l : h.length)
    v.push_back(std::log(l));
  v.push_back(std::log(h.signal));
  v.push_back(std::log(h.nugget));
  return v;
}

GpHyper unpack(const double* v, std::size_t d) {
  GpHyper h;
  for (std::size_t k = 0; k < d; ++k)
    h.length.push_back(std::exp(v[k]));
  h.signal = std::exp(v[d]);
  h.nugget = std::exp(v[d + 1]);
  return h;
}

double log_prior(const GpHyper& h) {
  double p = 0;
  for (double l : h.length) {
    const double z = (std::log(l) - std::log(kPriorLength)) / kPriorLogSd;
    p -= 0.5 * z * z;
  }
  return p;
}

} // namespace

GaussianProcess::GaussianProcess(std::vector<std::vector<double>> x, std::vector<double> y,
                                 std::vector<double> noise_sd)
    : x_(std::move(x)) {
  check_data(x_, y, noise_sd);
  standardize(y, noise_sd);
  fit();
}

GaussianProcess::GaussianProcess(std::vector<std::vector<double>> x, std::vector<double> y,
                                 std::vector<double> noise_sd, GpHyper hyper)
    : x_(std::move(x)), hyper_(std::move(hyper)) {
  check_data(x_, y, noise_sd);
  if (hyper_.length.size() != x_.front().size())
    throw std::invalid_argument("GaussianProcess: one length per dimension needed");
  standardize(y, noise_sd);
  if (!factor()) {
    hyper_.nugget = std::max(hyper_.nugget, 1e-6);
    if (!factor()) throw std::runtime_error("GaussianProcess: kernel matrix not positive definite");
  }
}

void GaussianProcess::standardize(const std::vector<double>& y, const std::vector<double>& noise_sd) {
  const std::size_t n = y.size();
  double sum = 0;
  for (double v : y)
    sum += v;
  mean_ = sum / static_cast<double>(n);
  double var = 0;
  for (double v : y)
    var += (v - mean_) * (v - mean_);
  var = n > 1 ? var / static_cast<double>(n - 1) : 0.0;
  // Data that do not vary (one point, or all equal) keep their own units: the noise then
  // sets the scale, or 1 where there is none.
  double noise_max = 0;
  for (double s : noise_sd)
    noise_max = std::max(noise_max, s);
  scale_ = var > 0 ? std::sqrt(var) : noise_max > 0 ? noise_max : 1.0;
  y_.resize(static_cast<Eigen::Index>(n));
  noise_var_.resize(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    y_[static_cast<Eigen::Index>(i)] = (y[i] - mean_) / scale_;
    noise_var_[static_cast<Eigen::Index>(i)] = (noise_sd[i] / scale_) * (noise_sd[i] / scale_);
  }
}

double GaussianProcess::kernel(const std::vector<double>& a, const std::vector<double>& b) const {
  double r2 = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double d = (a[k] - b[k]) / hyper_.length[k];
    r2 += d * d;
  }
  return hyper_.signal * matern52(std::sqrt(r2));
}

bool GaussianProcess::factor() {
  const auto n = static_cast<Eigen::Index>(x_.size());
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j)
      k(i, j) = k(j, i) = kernel(x_[static_cast<std::size_t>(i)], x_[static_cast<std::size_t>(j)]);
  for (Eigen::Index i = 0; i < n; ++i)
    k(i, i) += noise_var_[i] + hyper_.nugget;
  llt_.compute(k);
  if (llt_.info() != Eigen::Success) return false;
  alpha_ = llt_.solve(y_);
  const Eigen::MatrixXd l = llt_.matrixL();
  double log_det = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    log_det += 2.0 * std::log(l(i, i));
  log_likelihood_ = -0.5 * y_.dot(alpha_) - 0.5 * log_det -
                    0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
  return std::isfinite(log_likelihood_);
}

void GaussianProcess::fit() {
  const std::size_t d = x_.front().size();
  const unsigned n_par = static_cast<unsigned>(d + 2);
  std::vector<double> lower(n_par), upper(n_par);
  for (std::size_t k = 0; k < d; ++k) {
    lower[k] = std::log(kMinLength);
    upper[k] = std::log(kMaxLength);
  }
  lower[d] = std::log(kMinSignal);
  upper[d] = std::log(kMaxSignal);
  lower[d + 1] = std::log(kMinNugget);
  upper[d + 1] = std::log(kMaxNugget);

  struct Context {
    GaussianProcess* gp;
    std::size_t d;
  } ctx{this, d};
  auto objective = [](unsigned, const double* v, double*, void* data) -> double {
    auto* c = static_cast<Context*>(data);
    c->gp->hyper_ = unpack(v, c->d);
    if (!c->gp->factor()) return -1e30;
    return c->gp->log_likelihood_ + log_prior(c->gp->hyper_);
  };

  // Deterministic starts: short, middling and long lengths, a small nugget.
  double best = -std::numeric_limits<double>::infinity();
  GpHyper best_hyper;
  for (double l0 : {0.15, 0.4, 1.2}) {
    GpHyper start;
    start.length.assign(d, l0);
    start.signal = 1.0;
    start.nugget = 1e-4;
    std::vector<double> v = pack(start);
    nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, n_par);
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
    nlopt_set_max_objective(opt, objective, &ctx);
    nlopt_set_xtol_abs1(opt, 1e-4);
    nlopt_set_maxeval(opt, 600);
    double value = 0;
    const nlopt_result rc = nlopt_optimize(opt, v.data(), &value);
    nlopt_destroy(opt);
    if (rc > 0 || rc == NLOPT_ROUNDOFF_LIMITED) {
      if (value > best) {
        best = value;
        best_hyper = unpack(v.data(), d);
      }
    }
  }
  if (!std::isfinite(best)) {
    best_hyper.length.assign(d, kPriorLength);
    best_hyper.signal = 1.0;
    best_hyper.nugget = 1e-4;
  }
  hyper_ = best_hyper;
  if (!factor()) {
    hyper_.nugget = std::max(hyper_.nugget, 1e-6);
    if (!factor()) throw std::runtime_error("GaussianProcess: kernel matrix not positive definite");
  }
}

GpPrediction GaussianProcess::predict(const std::vector<double>& x) const {
  const auto n = static_cast<Eigen::Index>(x_.size());
  Eigen::VectorXd k(n);
  for (Eigen::Index i = 0; i < n; ++i)
    k[i] = kernel(x, x_[static_cast<std::size_t>(i)]);
  const double mean = k.dot(alpha_);
  const Eigen::VectorXd v = llt_.matrixL().solve(k);
  const double var = std::max(hyper_.signal - v.squaredNorm(), 0.0);
  return {mean_ + scale_ * mean, scale_ * std::sqrt(var)};
}

} // namespace piezoflag::optimize
