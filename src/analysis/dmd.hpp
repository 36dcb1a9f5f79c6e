#pragma once
/// \file dmd.hpp
/// Exact dynamic mode decomposition (Tu et al. 2014; Kutz et al. 2016) of curvature
/// snapshots, and the electrical power each DMD mode feeds into the flag's circuit
/// (the paper's eq. 4.1 for RC, B11/B14 for RLC; Appendix B).
///
/// Per-mode power, derived for the circuit of this code (structure/beam.cpp): at each
/// curvature node, v = Q - alpha sqrt(K) Lambda, Q' + v/beta + omega0^2 phi = 0, phi' = v,
/// hence v'' + v'/beta + omega0^2 v = -alpha sqrt(K) Lambda''. A real oscillation
/// Lambda = Re(L e^{i W t}) drives, once the circuit's transient has died out,
/// v = Re(H(W) L e^{i W t}) with
///     H(W) = alpha sqrt(K) beta W^2 / (beta (omega0^2 - W^2) + i W)
/// (piezoflag/circuit_transfer.hpp, with the linear theory), and <v^2> = |H|^2 |L|^2 / 2.
/// A conjugate pair of DMD modes is Lambda(s_i, t) = 2 Re(b phi_i e^{omega t}), so
/// L_i = 2 b phi_i, and with sum_i |phi_i|^2 = 1 the power Cp = sum_i ds <v_i^2> / beta is
///     Cp_j = 2 |H(W)|^2 |b|^2 ds / beta
///          = 2 alpha^2 K W^4 |b|^2 ds / (beta (omega0^2 - W^2)^2 + W^2 / beta),  W = Im omega.
/// For omega0 = 0 this is 2 alpha^2 K |b|^2 ds / (beta + 1 / (beta W^2)): the paper's eq. 4.1
/// with its normalized |b|^2 = |b|^2 / N (B13), and B11 = 2 vhat^2 ds / beta with B14.
/// Typos in the paper's text: B10 reads sqrt(K W^2) for sqrt(K) W^2; B7 has the forcing's
/// sign flipped (the power does not see it); 4.2 drops the factor 2 (it is a "~").
/// The growth rate Re omega is ignored in the power, as in the paper (B7): it is meant for
/// (nearly) periodic responses, where Re omega ~ 0.

#include <Eigen/Core>

#include <complex>
#include <vector>

namespace piezoflag::analysis {

/// Truncation of the DMD's SVD.
struct DmdOptions {
  int rank = 0;            ///< SVD truncation rank r; 0 = automatic (below)
  double energy = 0.99999; ///< automatic rank: smallest r whose sum sigma_i^2 reaches this fraction
  int max_rank = 40;       ///< cap on the automatic rank
  /// Floor on the automatic rank (still capped by the numerical rank). The energy rule
  /// alone can stop at a rank that splits a periodic state's fundamental into a growing and
  /// a decaying mode; the paper reconstructs with 10 modes.
  int min_rank = 0;
  /// Time-delay embedding: stack this many time-shifted copies of the snapshots
  /// ([x_k; x_{k+1}; ...]) before the DMD. A standing wave phi(s) cos(w t) makes a rank-1
  /// snapshot matrix, whose reduced operator is 1 x 1 and real, so it cannot oscillate; one
  /// shift makes it rank 2 (Tu et al. 2014, sec. 3.3; Arbabi & Mezic 2017). The modes are
  /// reported on the first block (the physical points), normalized there.
  int delays = 0;
};

/// One DMD mode as reported: a real oscillation (a conjugate pair) once, or a real mode.
struct DmdMode {
  std::complex<double> lambda; ///< discrete eigenvalue (Im >= 0 for a reported mode)
  std::complex<double> omega;  ///< log(lambda) / dt (principal log)
  double frequency;            ///< Im omega (rad per time unit), >= 0; pi/dt for lambda < 0
  double growth_rate;          ///< Re omega
  /// Amplitude of the unit-norm mode at the first snapshot (t = 0 there): the snapshots
  /// are sum over all modes of b phi lambda^k, so a pair contributes 2 Re(b phi lambda^k).
  std::complex<double> b;
  /// |b| / sqrt(n), n = number of sample points: the paper's normalized |b_j| (B13,
  /// |b|^2 / N), which does not depend on n: amplitude^2 ~ int_0^1 |b phi(s)|^2 ds. For a
  /// pair, the real oscillation's amplitude A(s) = 2 |b phi(s)| has RMS 2 * amplitude.
  double amplitude;
  Eigen::VectorXcd phi; ///< exact DMD mode shape, unit 2-norm over the n sample points
  bool conjugate_pair;  ///< true when this entry stands for a +/- frequency pair
};

/// Result of exact_dmd.
struct DmdResult {
  std::vector<DmdMode> modes;          ///< sorted by amplitude, largest first
  int rank = 0;                        ///< SVD truncation rank used
  std::vector<double> singular_values; ///< all singular values of X_1^{m-1}, descending
  double reconstruction_error = 0;     ///< ||X - X_dmd||_F / ||X||_F over all m snapshots
  double dt = 0;                       ///< snapshot spacing
};

/// Exact DMD (Tu et al. 2014) of snapshots X (n points x m times, uniform spacing dt).
///
/// With X1 = columns 0..m-2, X2 = columns 1..m-1 and the rank-r SVD X1 ~ U S V^T:
/// A~ = U^T X2 V S^-1 (r x r, real), A~ w = lambda w, phi = X2 V S^-1 w / lambda normalized
/// to unit 2-norm. A~ is real and its eigenvalues come from a real Schur form, so complex
/// ones come in exact conjugate pairs: each pair is reported once (the Im lambda > 0 one,
/// conjugate_pair = true); real eigenvalues are single modes (lambda > 0: frequency 0, e.g.
/// the mean; lambda < 0: the Nyquist frequency pi/dt). Eigenvalues with |lambda| < 1e-12
/// (a mode gone after one step) are dropped.
///
/// The amplitudes b are the least-squares fit over ALL m snapshots,
/// min_b sum_k || x_k - sum_j b_j phi_j lambda_j^k ||^2 (Jovanovic et al. 2014), which
/// averages noise over the record instead of trusting the first snapshot alone; modes that
/// grow or decay by large factors over the record are scaled so that nothing overflows.
///
/// Rank: options.rank > 0 asks for that rank (at most min(n, m-1)); 0 picks the smallest r
/// with sum_{i<r} sigma_i^2 >= energy * sum sigma_i^2, at most max_rank. Either is cut to
/// the numerical rank (sigma_i > max(n, m) eps sigma_0) so that S^-1 stays finite;
/// DmdResult::rank is the rank used. When no mode is left (X1 = 0, or every eigenvalue is
/// 0: nothing carries over from one snapshot to the next), modes is empty and
/// reconstruction_error = 1.
///
/// Throws InputError for fewer than 3 snapshots, no rows, non-finite or all-zero data,
/// dt <= 0 or not finite, rank < 0 or > min(n, m-1), energy outside (0, 1], max_rank < 1.
DmdResult exact_dmd(const Eigen::MatrixXd& snapshots, double dt, const DmdOptions& options = {});

/// Circuit parameters needed for the per-mode energy (alpha, K*, beta, omega0 of the case).
struct ModeEnergyCircuit {
  double alpha;
  double stiffness;
  double beta;
  double omega0;
};

/// Per-mode harvested power Cp_j (paper eq 4.1 for RC, B11 for RLC; file comment) of a DMD
/// mode of the curvature sampled at n points with spacing ds (1/n for n points on [0, 1]):
///   conjugate pair:                2 |H(W)|^2 |b|^2 ds / beta
///   single mode at W = pi/dt:      |H(W)|^2 |b|^2 ds / (2 beta)  (real b phi cos(W t))
///   W = 0 (mean, slow drift):      0 (a steady curvature drives no current)
/// with W = mode.frequency. The sum over modes equals the total Cp when the frequencies
/// are distinct and the average runs over a long window (cross terms average out).
/// Uniform weights ds: the code's half-weight clamp node (beam.cpp) differs by O(ds).
/// Throws InputError for ds <= 0, beta <= 0, stiffness <= 0, alpha < 0, omega0 < 0, or a
/// non-finite value.
double mode_power(const DmdMode& mode, const ModeEnergyCircuit& circuit, double ds);

/// The mean of |e^{sigma t}|^2 over a window [0, span] from the DMD's first snapshot:
/// (e^{2 sigma span} - 1) / (2 sigma span) (1 for sigma = 0). mode_power() takes |b| at
/// the first snapshot, as the paper's eq. 4.1 does; times this factor it is the mode's mean
/// power over the window. A mode that decays by a few percent over the window (a flapping
/// amplitude still settling) otherwise carries that much too much: measured on the
/// section 4 flag, the leading mode's power 4.4% above the voltage's fundamental without
/// it, 0.02% with it (docs/paper-comparison.md).
double window_power_factor(double growth_rate, double span);

/// The same with quadrature weights w_i over the points (e.g. the trapezoid rule on the
/// beam's nodes, which is the code's own weighting of the voltage, with the clamp node at
/// ds/2): ds |phi|^2 is replaced by sum_i w_i |phi_i|^2. weights.size() must equal
/// mode.phi.size(), all >= 0; throws InputError otherwise.
double mode_power(const DmdMode& mode, const ModeEnergyCircuit& circuit,
                  const std::vector<double>& weights);

} // namespace piezoflag::analysis
