#include "model/analytic.hpp"

#include "piezoflag/circuit_transfer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <unsupported/Eigen/MatrixFunctions>

namespace piezoflag::analytic {

namespace {

using cplx = std::complex<double>;
constexpr cplx I{0.0, 1.0};

void check_params(const LinearBeam& p) {
  if (!(p.m_star > 0) || !(p.K_star > 0) || !(p.beta > 0) || !(p.alpha >= 0) || !(p.omega0 >= 0))
    throw std::invalid_argument(
        "analytic::LinearBeam: need m_star > 0, K_star > 0, alpha >= 0, beta > 0, "
        "omega0 >= 0; got m_star = " +
        std::to_string(p.m_star) + ", K_star = " + std::to_string(p.K_star) +
        ", alpha = " + std::to_string(p.alpha) + ", beta = " + std::to_string(p.beta) +
        ", omega0 = " + std::to_string(p.omega0));
}

void check_omega(double omega, bool zero_allowed) {
  if (!(omega > 0 || (zero_allowed && omega == 0)))
    throw std::invalid_argument("analytic: heave frequency omega must be " +
                                std::string(zero_allowed ? ">= 0" : "> 0") + ", got " +
                                std::to_string(omega));
}

/// Coefficients (a, b, c, d) of Y = a cos(ks) + b sin(ks) + c e^{-ks} + d e^{-k(1-s)}.
/// The decaying exponentials replace cosh/sinh: the same solution space, but every
/// basis function is O(1) on [0,1] (Re k > 0), so the 4x4 system stays well
/// conditioned where cosh k ~ sinh k would cancel (large k).
Eigen::Vector4cd heave_coefficients(cplx k) {
  const cplx E = std::exp(-k);
  const cplx c1 = std::cos(k), s1 = std::sin(k);
  Eigen::Matrix4cd M;
  // rows: Y(0) = 1, Y'(0)/k = 0, Y''(1)/k^2 = 0, Y'''(1)/k^3 = 0
  M << 1.0, 0.0, 1.0, E, 0.0, 1.0, -1.0, E, -c1, -s1, E, 1.0, s1, -c1, -E, 1.0;
  Eigen::Vector4cd rhs(1.0, 0.0, 0.0, 0.0);
  return M.fullPivLu().solve(rhs);
}

} // namespace

cplx circuit_transfer(const LinearBeam& p, double omega) {
  check_params(p);
  check_omega(omega, false);
  return piezoflag::circuit_transfer(p.alpha, p.K_star, p.beta, p.omega0, omega);
}

cplx effective_stiffness(const LinearBeam& p, double omega) {
  check_params(p);
  check_omega(omega, false);
  // M = K Y'' - alpha sqrt(K) H Y''
  return p.K_star - p.alpha * std::sqrt(p.K_star) * circuit_transfer(p, omega);
}

cplx heave_kappa(const LinearBeam& p, double omega) {
  check_params(p);
  check_omega(omega, true);
  if (omega == 0) return 0.0;
  const cplx k4 = omega * omega / (p.m_star * effective_stiffness(p, omega));
  return std::sqrt(std::sqrt(k4)); // principal root: arg k4 in (-pi, 0] -> Re k > 0
}

namespace {

/// The harmonic state of one heave frequency: wavenumber, circuit transfer and the
/// coefficients of the shape, solved once and evaluated at many s.
struct HeaveSolution {
  double omega;
  cplx k, H;
  Eigen::Vector4cd c;
};

HeaveSolution solve_heave(const LinearBeam& p, double omega) {
  const cplx k = heave_kappa(p, omega); // validates p and omega
  if (omega == 0) return HeaveSolution{0.0, 0.0, 0.0, Eigen::Vector4cd(1.0, 0.0, 0.0, 0.0)};
  return HeaveSolution{omega, k, circuit_transfer(p, omega), heave_coefficients(k)};
}

HarmonicShape shape_at(const HeaveSolution& h, double s) {
  if (h.omega == 0) return HarmonicShape{1.0, 0.0, 0.0, 0.0, 0.0, 0.0}; // rigid, static
  const cplx k = h.k;
  const auto& c = h.c;
  const cplx cs = std::cos(k * s), sn = std::sin(k * s);
  const cplx e0 = std::exp(-k * s), e1 = std::exp(-k * (1.0 - s));
  HarmonicShape r;
  r.Y = c[0] * cs + c[1] * sn + c[2] * e0 + c[3] * e1;
  r.Y_s = k * (-c[0] * sn + c[1] * cs - c[2] * e0 + c[3] * e1);
  r.Y_ss = k * k * (-c[0] * cs - c[1] * sn + c[2] * e0 + c[3] * e1);
  r.Y_sss = k * k * k * (c[0] * sn - c[1] * cs - c[2] * e0 + c[3] * e1);
  r.V = h.H * r.Y_ss;
  r.Phi = r.V / (I * h.omega); // phi_t = v
  return r;
}

void check_s(double s) {
  if (!(s >= 0 && s <= 1))
    throw std::invalid_argument("analytic::heave_shape: s must be in [0, 1], got " +
                                std::to_string(s));
}

} // namespace

HarmonicShape heave_shape(const LinearBeam& p, double omega, double s) {
  check_s(s);
  return shape_at(solve_heave(p, omega), s);
}

cplx heave_tip_transfer(const LinearBeam& p, double omega) { return heave_shape(p, omega, 1.0).Y; }

double heave_mean_resistor_power(const LinearBeam& p, double omega) {
  const HeaveSolution h = solve_heave(p, omega);
  if (omega == 0) return 0.0;
  // Composite 5-point Gauss–Legendre: |V|^2 is smooth and oscillates ~ Re(k)/pi times
  // over [0,1]; panels of width <= 1/(4 + 2|k|) keep the rule exact to round-off.
  static constexpr double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                  0.9061798459386640};
  static constexpr double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                  0.2369268850561891, 0.2369268850561891};
  const int panels = 4 + 2 * static_cast<int>(std::ceil(std::abs(h.k)));
  const double width = 1.0 / panels;
  double sum = 0.0;
  for (int j = 0; j < panels; ++j)
    for (int q = 0; q < 5; ++q) {
      const double s = (j + 0.5 + 0.5 * x[q]) * width;
      sum += w[q] * 0.5 * width * std::norm(shape_at(h, s).V);
    }
  return sum / (2.0 * p.beta);
}

double central_difference_lambda(int n_segments, int mode) {
  if (n_segments < 1 || mode < 1 || mode >= n_segments)
    throw std::invalid_argument("analytic::central_difference_lambda: need n_segments >= 1 "
                                "and 1 <= mode < n_segments, got n_segments = " +
                                std::to_string(n_segments) + ", mode = " + std::to_string(mode));
  const double N = n_segments;
  const double h = std::sin(mode * std::numbers::pi / (2.0 * N));
  return 4.0 * N * N * h * h;
}

namespace {

/// A of z' = A z, z = (Y, Y_t, W[, Phi]); see PinnedMode in the header.
Eigen::MatrixXd pinned_system_matrix(const LinearBeam& p, double lambda) {
  const bool rlc = p.omega0 > 0;
  const int n = rlc ? 4 : 3;
  const double sk = std::sqrt(p.K_star);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  A(0, 1) = 1.0;
  A(1, 0) = -p.m_star * p.K_star * lambda * lambda;
  A(1, 2) = -p.alpha * p.m_star * sk * lambda;
  A(2, 1) = p.alpha * sk * lambda; // from Q_t = W_t - alpha sqrt(K) lambda Y_t
  A(2, 2) = -1.0 / p.beta;
  if (rlc) {
    A(2, 3) = -p.omega0 * p.omega0;
    A(3, 2) = 1.0;
  }
  return A;
}

/// Eigenvector matrices this ill-conditioned would lose more than ~8 digits.
constexpr double kMaxEigenvectorCondition = 1e8;

double condition_number(const Eigen::MatrixXcd& V) {
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(V);
  const auto& sv = svd.singularValues();
  const double smin = sv[sv.size() - 1];
  return smin > 0 ? sv[0] / smin : INFINITY;
}

} // namespace

PinnedMode::PinnedMode(const LinearBeam& p, double a, double lambda) : p_(p), lambda_(lambda) {
  check_params(p);
  if (!(lambda > 0) || !std::isfinite(a))
    throw std::invalid_argument("analytic::PinnedMode: need lambda > 0 and a finite, got "
                                "lambda = " +
                                std::to_string(lambda) + ", a = " + std::to_string(a));
  A_ = pinned_system_matrix(p, lambda);
  z0_ = Eigen::VectorXd::Zero(A_.rows());
  z0_[0] = a;

  Eigen::EigenSolver<Eigen::MatrixXd> es(A_);
  if (es.info() != Eigen::Success) throw std::runtime_error("PinnedMode: EigenSolver failed");
  eigenvalues_ = es.eigenvalues();
  eigenvectors_ = es.eigenvectors();
  use_eigen_ = condition_number(eigenvectors_) < kMaxEigenvectorCondition;
  if (use_eigen_) coefficients_ = eigenvectors_.fullPivLu().solve(z0_.cast<cplx>());
}

Eigen::VectorXd PinnedMode::evaluate(double t) const {
  if (!use_eigen_) return (A_ * t).exp() * z0_;
  Eigen::VectorXcd w = coefficients_;
  for (Eigen::Index j = 0; j < w.size(); ++j)
    w[j] *= std::exp(eigenvalues_[j] * t);
  // complex-conjugate pairs make the sum real; drop the round-off imaginary part
  return (eigenvectors_ * w).real();
}

double PinnedMode::y_amp(double t) const { return evaluate(t)[0]; }

double PinnedMode::v_amp(double t) const { return evaluate(t)[2]; }

ModalState PinnedMode::state(double t) const {
  const Eigen::VectorXd z = evaluate(t);
  return ModalState{z[0], z[1], z[2], z.size() > 3 ? z[3] : 0.0};
}

double PinnedMode::energy(double t) const {
  const ModalState z = state(t);
  const double w0 = p_.omega0;
  return z.y_t * z.y_t / (2.0 * p_.m_star) + p_.K_star * lambda_ * lambda_ * z.y * z.y / 2.0 +
         z.v * z.v / 2.0 + w0 * w0 * z.phi * z.phi / 2.0;
}

std::vector<cplx> PinnedMode::frequencies() const {
  std::vector<cplx> s(eigenvalues_.begin(), eigenvalues_.end());
  std::sort(s.begin(), s.end(), [](cplx x, cplx y) {
    return x.imag() != y.imag() ? x.imag() > y.imag() : x.real() > y.real();
  });
  return s;
}

} // namespace piezoflag::analytic

namespace piezoflag::analytic {

namespace {
using cplx = std::complex<double>;
} // namespace

Eigen::Vector4cd ElectrodeHeave::basis(const Piece& p, double s, int n) {
  // cos, sin of k (s - x0) and the decaying exponentials from each end (as in section 1:
  // every function O(1) on the piece, so the system stays well conditioned).
  const cplx k = p.k, u = k * (s - p.x0);
  const cplx e0 = std::exp(-k * (s - p.x0)), e1 = std::exp(-k * (p.x1 - s));
  const cplx kn = std::pow(k, n);
  static constexpr int cs_sign[4][2] = {{1, 0}, {0, -1}, {-1, 0}, {0, 1}}; // d^n cos: (cos, sin)
  const cplx c = std::cos(u), sn = std::sin(u);
  Eigen::Vector4cd b;
  b[0] = kn * (double(cs_sign[n][0]) * c + double(cs_sign[n][1]) * sn);
  static constexpr int sn_sign[4][2] = {{0, 1}, {1, 0}, {0, -1}, {-1, 0}}; // d^n sin: (cos, sin)
  b[1] = kn * (double(sn_sign[n][0]) * c + double(sn_sign[n][1]) * sn);
  b[2] = kn * (n % 2 ? -1.0 : 1.0) * e0;
  b[3] = kn * e1;
  return b;
}

ElectrodeHeave::ElectrodeHeave(double m_star, double K_star,
                               std::vector<LinearElectrode> electrodes, double omega)
    : m_(m_star), K_(K_star), omega_(omega), el_(std::move(electrodes)) {
  if (!(m_star > 0) || !(K_star > 0) || !(omega > 0))
    throw std::invalid_argument("analytic::ElectrodeHeave: need m_star, K_star, omega > 0");
  std::vector<double> breaks{0.0, 1.0};
  for (const LinearElectrode& e : el_) {
    if (!(0 <= e.a && e.a < e.b && e.b <= 1) || !(e.alpha > 0) || !(e.beta > 0) ||
        !(e.omega0 >= 0))
      throw std::invalid_argument("analytic::ElectrodeHeave: need 0 <= a < b <= 1, alpha > 0, "
                                  "beta > 0, omega0 >= 0");
    breaks.push_back(e.a);
    breaks.push_back(e.b);
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  int n_seg = 0;
  std::vector<int> seg_of(el_.size(), -1);
  for (std::size_t e = 0; e < el_.size(); ++e)
    if (el_[e].segment) seg_of[e] = n_seg++;
  for (std::size_t j = 0; j + 1 < breaks.size(); ++j) {
    Piece p;
    p.x0 = breaks[j];
    p.x1 = breaks[j + 1];
    p.K = K_;
    p.H = 0.0;
    const double mid = 0.5 * (p.x0 + p.x1);
    for (std::size_t e = 0; e < el_.size(); ++e)
      if (el_[e].a < mid && mid < el_[e].b) {
        if (p.electrode >= 0) throw std::invalid_argument("analytic::ElectrodeHeave: spans overlap");
        p.electrode = static_cast<int>(e);
        const LinearBeam lb{m_, K_, el_[e].alpha, el_[e].beta, el_[e].omega0};
        if (el_[e].segment)
          p.segment = seg_of[e];
        else {
          p.K = effective_stiffness(lb, omega);
          p.H = circuit_transfer(lb, omega);
        }
      }
    p.k = std::sqrt(std::sqrt(omega * omega / (m_ * p.K)));
    pieces_.push_back(p);
  }
  const int np = static_cast<int>(pieces_.size()), n = 4 * np + n_seg;
  Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(n, n);
  Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(n);
  int row = 0;
  // The moment of piece j at s: K_j Y'' - alpha_sqrt_k V_seg (a row of coefficients).
  auto put = [&](int r, int j, double s, int deriv, cplx scale) {
    const Eigen::Vector4cd b = basis(pieces_[j], s, deriv);
    for (int q = 0; q < 4; ++q)
      M(r, 4 * j + q) += scale * b[q];
  };
  auto put_moment = [&](int r, int j, double s, double sign) {
    put(r, j, s, 2, sign * pieces_[j].K);
    if (pieces_[j].segment >= 0) {
      const LinearElectrode& e = el_[pieces_[j].electrode];
      M(r, 4 * np + pieces_[j].segment) += -sign * e.alpha * std::sqrt(K_);
    }
  };
  put(row, 0, 0.0, 0, 1.0);
  rhs[row++] = 1.0;
  put(row++, 0, 0.0, 1, 1.0);
  for (int j = 0; j + 1 < np; ++j) {
    const double x = pieces_[j].x1;
    put(row, j, x, 0, 1.0);
    put(row++, j + 1, x, 0, -1.0);
    put(row, j, x, 1, 1.0);
    put(row++, j + 1, x, 1, -1.0);
    put_moment(row, j, x, 1.0);
    put_moment(row++, j + 1, x, -1.0);
    put(row, j, x, 3, pieces_[j].K);
    put(row++, j + 1, x, 3, -pieces_[j + 1].K);
  }
  put_moment(row++, np - 1, 1.0, 1.0);
  put(row++, np - 1, 1.0, 3, pieces_[np - 1].K);
  for (std::size_t e = 0; e < el_.size(); ++e) {
    if (!el_[e].segment) continue;
    // l V - H (Y'(b) - Y'(a)) = 0
    const LinearBeam lb{m_, K_, el_[e].alpha, el_[e].beta, el_[e].omega0};
    const cplx H = circuit_transfer(lb, omega);
    M(row, 4 * np + seg_of[e]) = el_[e].b - el_[e].a;
    put(row, piece_at(el_[e].b - 1e-14), el_[e].b, 1, -H);
    put(row, piece_at(el_[e].a + 1e-14), el_[e].a, 1, H);
    ++row;
  }
  const Eigen::VectorXcd sol = M.fullPivLu().solve(rhs);
  for (int j = 0; j < np; ++j)
    pieces_[j].c = sol.segment<4>(4 * j);
  seg_v_.assign(el_.size(), 0.0);
  for (std::size_t e = 0; e < el_.size(); ++e)
    if (seg_of[e] >= 0) seg_v_[e] = sol[4 * np + seg_of[e]];
}

int ElectrodeHeave::piece_at(double s) const {
  for (std::size_t j = 0; j < pieces_.size(); ++j)
    if (s <= pieces_[j].x1) return static_cast<int>(j);
  return static_cast<int>(pieces_.size()) - 1;
}

HarmonicShape ElectrodeHeave::at(double s) const {
  if (!(s >= 0 && s <= 1))
    throw std::invalid_argument("analytic::ElectrodeHeave::at: s must be in [0, 1]");
  const Piece& p = pieces_[piece_at(s)];
  HarmonicShape r;
  auto eval = [&](int n) {
    const Eigen::Vector4cd b = basis(p, s, n);
    cplx v = 0.0;
    for (int q = 0; q < 4; ++q)
      v += b[q] * p.c[q];
    return v;
  };
  r.Y = eval(0);
  r.Y_s = eval(1);
  r.Y_ss = eval(2);
  r.Y_sss = eval(3);
  if (p.segment >= 0)
    r.V = seg_v_[p.electrode];
  else
    r.V = p.H * r.Y_ss;
  r.Phi = r.V / (cplx(0.0, 1.0) * omega_);
  return r;
}

cplx ElectrodeHeave::segment_voltage(int k) const { return seg_v_.at(k); }

double ElectrodeHeave::mean_resistor_power() const {
  static constexpr double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                  0.9061798459386640};
  static constexpr double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                  0.2369268850561891, 0.2369268850561891};
  double sum = 0.0;
  for (const Piece& p : pieces_) {
    if (p.electrode < 0) continue;
    const double beta = el_[p.electrode].beta;
    if (p.segment >= 0) {
      sum += (p.x1 - p.x0) * std::norm(seg_v_[p.electrode]) / (2.0 * beta);
      continue;
    }
    const int panels = 4 + 2 * static_cast<int>(std::ceil(std::abs(p.k)));
    const double width = (p.x1 - p.x0) / panels;
    for (int j = 0; j < panels; ++j)
      for (int q = 0; q < 5; ++q) {
        const double s = p.x0 + (j + 0.5 + 0.5 * x[q]) * width;
        const Eigen::Vector4cd b = basis(p, s, 2);
        cplx yss = 0.0;
        for (int r = 0; r < 4; ++r)
          yss += b[r] * p.c[r];
        sum += w[q] * 0.5 * width * std::norm(p.H * yss) / (2.0 * beta);
      }
  }
  return sum;
}

double ElectrodeHeave::mean_clamp_power() const {
  const Piece& p = pieces_.front();
  const Eigen::Vector4cd b = basis(p, 0.0, 3);
  cplx y3 = 0.0;
  for (int q = 0; q < 4; ++q)
    y3 += b[q] * p.c[q];
  const cplx Ms = p.K * y3; // M' = K Y''' (the segment term is constant on a piece)
  return 0.5 * std::real(cplx(0.0, omega_) * std::conj(Ms));
}

} // namespace piezoflag::analytic
