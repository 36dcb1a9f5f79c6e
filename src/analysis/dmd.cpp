#include "analysis/dmd.hpp"

#include "piezoflag/circuit_transfer.hpp"

#include "piezoflag/errors.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace piezoflag::analysis {

namespace {

using cplx = std::complex<double>;

/// Eigenvalues below this modulus are a mode that vanishes after one step: no frequency.
constexpr double kZeroEigenvalue = 1e-12;

void check_snapshots(const Eigen::MatrixXd& x, double dt, const DmdOptions& o) {
  if (x.rows() < 1)
    throw InputError(fmt::format("exact_dmd: snapshots has {} rows (points); need >= 1", x.rows()));
  if (x.cols() < 3)
    throw InputError(
        fmt::format("exact_dmd: snapshots has {} columns (times); need >= 3", x.cols()));
  if (!x.allFinite()) throw InputError("exact_dmd: snapshots contain a NaN or infinite value");
  if (!(std::isfinite(dt) && dt > 0))
    throw InputError(fmt::format("exact_dmd: dt = {}; must be finite and > 0", dt));
  const long max_r = std::min<long>(x.rows(), x.cols() - 1);
  if (o.rank < 0 || o.rank > max_r)
    throw InputError(fmt::format("exact_dmd: rank = {}; allowed 0 (automatic) .. {} "
                                 "(min(points, snapshots - 1))",
                                 o.rank, max_r));
  if (!(o.energy > 0 && o.energy <= 1))
    throw InputError(fmt::format("exact_dmd: energy = {}; allowed (0, 1]", o.energy));
  if (o.max_rank < 1)
    throw InputError(fmt::format("exact_dmd: max_rank = {}; must be >= 1", o.max_rank));
}

/// Number of singular values above round-off (numpy's matrix_rank tolerance): beyond it
/// S^-1 would amplify noise of order eps into the reduced operator.
int numerical_rank(const Eigen::VectorXd& sigma, long rows, long cols) {
  const double tol =
      sigma.size() ? sigma(0) * std::max(rows, cols) * std::numeric_limits<double>::epsilon() : 0;
  int r = 0;
  while (r < sigma.size() && sigma(r) > tol)
    ++r;
  return r;
}

int choose_rank(const Eigen::VectorXd& sigma, long rows, long cols, const DmdOptions& o) {
  int r = o.rank;
  if (r == 0) {
    const double total = sigma.squaredNorm();
    double sum = 0;
    while (r < sigma.size() && sum < o.energy * total)
      sum += sigma(r) * sigma(r), ++r;
    r = std::min(std::max(r, o.min_rank), o.max_rank);
  }
  return std::min(r, numerical_rank(sigma, rows, cols));
}

/// Time basis E(j, k) = lambda_j^k, k = 0..m-1, each row divided by exp(shift_j) =
/// max_k |lambda_j^k| so that a mode that grows strongly over the record cannot overflow;
/// its amplitude is then b_j = btilde_j exp(-shift_j).
Eigen::MatrixXcd scaled_vandermonde(const Eigen::VectorXcd& log_lambda, long m,
                                    Eigen::VectorXd& shift) {
  const long r = log_lambda.size();
  Eigen::MatrixXcd e(r, m);
  shift.resize(r);
  for (long j = 0; j < r; ++j) {
    shift(j) = std::max(0.0, static_cast<double>(m - 1) * log_lambda(j).real());
    for (long k = 0; k < m; ++k)
      e(j, k) = std::exp(static_cast<double>(k) * log_lambda(j) - shift(j));
  }
  return e;
}

/// Least-squares amplitudes over all snapshots: with X ~ Phi diag(c) E, the normal
/// equations are [(Phi^H Phi) .* conj(E E^H)] c = conj(diag(E X^H Phi)) (Jovanovic et al.
/// 2014, eq. 14). Column-pivoted QR copes with a nearly singular Gram matrix (close
/// eigenvalues) better than a Cholesky factorization would.
Eigen::VectorXcd fit_amplitudes(const Eigen::MatrixXcd& phi, const Eigen::MatrixXcd& e,
                                const Eigen::MatrixXd& x) {
  const Eigen::MatrixXcd gram = phi.adjoint() * phi;
  const Eigen::MatrixXcd ee = e * e.adjoint();
  const Eigen::MatrixXcd p = gram.cwiseProduct(ee.conjugate());
  const Eigen::MatrixXcd phx = phi.adjoint() * x.cast<cplx>(); // r x m
  const Eigen::VectorXcd q = (phx.cwiseProduct(e.conjugate())).rowwise().sum();
  return p.colPivHouseholderQr().solve(q);
}

double relative_residual(const Eigen::MatrixXd& x, const Eigen::MatrixXcd& phi,
                         const Eigen::VectorXcd& c, const Eigen::MatrixXcd& e) {
  // The imaginary part cancels between conjugate modes; what is left of it is round-off.
  const Eigen::MatrixXd recon = (phi * c.asDiagonal() * e).real();
  return (x - recon).norm() / x.norm();
}

DmdMode make_mode(cplx lambda, cplx log_lambda, const Eigen::VectorXcd& phi, cplx b, double dt) {
  DmdMode mode;
  mode.lambda = lambda;
  mode.omega = log_lambda / dt;
  mode.frequency = mode.omega.imag();
  mode.growth_rate = mode.omega.real();
  mode.b = b;
  mode.amplitude = std::abs(b) / std::sqrt(static_cast<double>(phi.size()));
  mode.phi = phi;
  mode.conjugate_pair = lambda.imag() > 0;
  return mode;
}

void check_circuit(const ModeEnergyCircuit& c, double ds) {
  const auto bad = [](const char* key, double v, const char* allowed) {
    throw InputError(fmt::format("mode_power: {} = {}; allowed {}", key, v, allowed));
  };
  if (!(std::isfinite(ds) && ds > 0)) bad("ds", ds, "finite > 0");
  if (!(std::isfinite(c.beta) && c.beta > 0)) bad("beta", c.beta, "finite > 0");
  if (!(std::isfinite(c.stiffness) && c.stiffness > 0)) bad("stiffness", c.stiffness, "finite > 0");
  if (!(std::isfinite(c.alpha) && c.alpha >= 0)) bad("alpha", c.alpha, "finite >= 0");
  if (!(std::isfinite(c.omega0) && c.omega0 >= 0)) bad("omega0", c.omega0, "finite >= 0");
}

/// |H(W)|^2 of the per-node circuit (piezoflag/circuit_transfer.hpp). W > 0.
double transfer_squared(const ModeEnergyCircuit& c, double w) {
  return std::norm(circuit_transfer(c.alpha, c.stiffness, c.beta, c.omega0, w));
}

} // namespace

namespace {

DmdResult dmd_core(const Eigen::MatrixXd& snapshots, double dt, const DmdOptions& options) {
  check_snapshots(snapshots, dt, options);
  if (snapshots.norm() == 0) throw InputError("exact_dmd: snapshots are all zero");
  const long n = snapshots.rows(), m = snapshots.cols();
  const Eigen::MatrixXd x1 = snapshots.leftCols(m - 1);
  const Eigen::MatrixXd x2 = snapshots.rightCols(m - 1);

  Eigen::BDCSVD<Eigen::MatrixXd> svd(x1, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  DmdResult result;
  result.dt = dt;
  result.singular_values.assign(sigma.data(), sigma.data() + sigma.size());
  const int r = choose_rank(sigma, n, m - 1, options);
  result.rank = r;
  if (r == 0) { // X1 = 0 (only the last snapshot is not): nothing maps one snapshot on the next
    result.reconstruction_error = 1.0;
    return result;
  }

  const Eigen::MatrixXd u = svd.matrixU().leftCols(r);
  // X2 V S^-1: shared by the reduced operator and the exact modes.
  const Eigen::MatrixXd x2vs =
      x2 * svd.matrixV().leftCols(r) * sigma.head(r).cwiseInverse().asDiagonal();
  const Eigen::MatrixXd a_tilde = u.transpose() * x2vs;
  // The real solver (real Schur form) returns complex eigenvalues in exactly conjugate
  // pairs with conjugate eigenvectors: pairing needs no tolerance.
  Eigen::EigenSolver<Eigen::MatrixXd> eig(a_tilde);
  if (eig.info() != Eigen::Success) throw std::runtime_error("exact_dmd: eigensolver failed");

  std::vector<long> kept;
  for (long j = 0; j < r; ++j)
    if (std::abs(eig.eigenvalues()(j)) >= kZeroEigenvalue) kept.push_back(j);
  const long nk = static_cast<long>(kept.size());
  Eigen::VectorXcd lambda(nk), log_lambda(nk);
  Eigen::MatrixXcd phi(n, nk);
  for (long i = 0; i < nk; ++i) {
    lambda(i) = eig.eigenvalues()(kept[i]);
    log_lambda(i) = std::log(lambda(i));
    // Tu et al.'s exact mode X2 V S^-1 w / lambda; the unit norm absorbs 1/lambda's modulus
    // and b absorbs its phase, so only the direction matters.
    phi.col(i) = x2vs.cast<cplx>() * eig.eigenvectors().col(kept[i]);
    phi.col(i) /= phi.col(i).norm();
  }

  Eigen::VectorXd shift;
  const Eigen::MatrixXcd e = scaled_vandermonde(log_lambda, m, shift);
  const Eigen::VectorXcd c = nk ? fit_amplitudes(phi, e, snapshots) : Eigen::VectorXcd();
  result.reconstruction_error = nk ? relative_residual(snapshots, phi, c, e) : 1.0;

  for (long i = 0; i < nk; ++i) {
    if (lambda(i).imag() < 0) continue; // the Im > 0 partner stands for the pair
    const cplx b = c(i) * std::exp(-shift(i));
    result.modes.push_back(make_mode(lambda(i), log_lambda(i), phi.col(i), b, dt));
  }
  std::stable_sort(result.modes.begin(), result.modes.end(),
                   [](const DmdMode& a, const DmdMode& b) { return a.amplitude > b.amplitude; });
  return result;
}

} // namespace

DmdResult exact_dmd(const Eigen::MatrixXd& snapshots, double dt, const DmdOptions& options) {
  if (options.delays < 0 || options.delays > snapshots.cols() - 3)
    throw InputError(fmt::format("exact_dmd: delays = {}; allowed 0 .. snapshots - 3 = {}",
                                 options.delays, snapshots.cols() - 3));
  if (options.delays == 0) return dmd_core(snapshots, dt, options);
  const long n = snapshots.rows(), d = options.delays, m = snapshots.cols() - d;
  Eigen::MatrixXd stacked(n * (d + 1), m);
  for (long q = 0; q <= d; ++q)
    stacked.middleRows(q * n, n) = snapshots.middleCols(q, m);
  DmdResult r = dmd_core(stacked, dt, options);
  // Report each mode on the physical block: the same time evolution, so b phi is unchanged
  // there; phi is renormalized to unit norm on the n points, b scaled to match.
  for (DmdMode& md : r.modes) {
    const Eigen::VectorXcd top = md.phi.head(n);
    const double norm = top.norm();
    md.phi = norm > 0 ? Eigen::VectorXcd(top / norm) : top;
    md.b *= norm;
    md.amplitude = std::abs(md.b) / std::sqrt(static_cast<double>(n));
  }
  std::stable_sort(r.modes.begin(), r.modes.end(),
                   [](const DmdMode& a, const DmdMode& b) { return a.amplitude > b.amplitude; });
  return r;
}

double mode_power(const DmdMode& mode, const ModeEnergyCircuit& circuit, double ds) {
  check_circuit(circuit, ds);
  const double w = mode.frequency;
  if (!(w > 0)) return 0.0; // steady curvature: Q follows it, v -> 0 (H(0) = 0)
  // <cos^2> = 1/2 of the real amplitude 2|b| (pair) or |b| (single real mode).
  const double weight = mode.conjugate_pair ? 2.0 : 0.5;
  return weight * transfer_squared(circuit, w) * std::norm(mode.b) * ds / circuit.beta;
}

double mode_power(const DmdMode& mode, const ModeEnergyCircuit& circuit,
                  const std::vector<double>& weights) {
  if (weights.size() != static_cast<std::size_t>(mode.phi.size()))
    throw InputError(fmt::format("mode_power: {} weights for a mode on {} points",
                                 weights.size(), mode.phi.size()));
  double wsum = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!(std::isfinite(weights[i]) && weights[i] >= 0))
      throw InputError(fmt::format("mode_power: weight {} = {}; must be finite >= 0", i, weights[i]));
    wsum += weights[i] * std::norm(mode.phi(static_cast<long>(i)));
  }
  // mode_power(ds) weighs the unit-norm phi by ds: sum w |phi|^2 takes ds's place.
  return wsum > 0 ? mode_power(mode, circuit, 1.0) * wsum : 0.0;
}

double window_power_factor(double growth_rate, double span) {
  const double x = 2 * growth_rate * span;
  if (std::abs(x) < 1e-8) return 1 + 0.5 * x;
  return std::expm1(x) / x;
}

} // namespace piezoflag::analysis
