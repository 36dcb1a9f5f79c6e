#pragma once
/// \file inductor_design.hpp
/// The paper's inductor guideline (Bi et al., eqs 4.4-4.7): for a load beta and the pure
/// mechanical flag's frequency omega_s, does an inductor help, in which band of omega0, and
/// which omega0 is best. Formulas only, no I/O; the `design` command prints them.
///
/// Derivation (the printed formulas came through a text conversion, so each is re-derived
/// here and tested). The leading DMD mode's efficiency (4.2) is largest when
/// beta (omega0^2/omega^2 - 1)^2 = 1/(beta omega^2) (4.3), a quadratic in omega^2 with roots
/// omega^2 = omega0^2 (1 + 2 zeta^2 -+ 2 zeta sqrt(1 + zeta^2)) (4.4), zeta = 1/(2 beta omega0).
/// Since 1 + 2z^2 -+ 2z sqrt(1 + z^2) = (sqrt(1 + z^2) -+ z)^2, the ratio of (4.5) is
///   Pi_-(z) = 1 / (sqrt(1 + z^2) - z) = sqrt(1 + z^2) + z   (underdamped branch, the RLC optimum)
///   Pi_+(z) = 1 / (sqrt(1 + z^2) + z) = sqrt(1 + z^2) - z   (overdamped branch, -> 0 = RC).
/// Pi_- increases with z, so on the underdamped side (z < 1) it is below Pi_-(1) = 1 + sqrt 2
/// (the paper's "2.4"). With omega < omega_s in flutter, the band (4.6) is
///   1/(2 beta) < omega0 < (1 + sqrt 2) omega_s     (lower end: zeta < 1),
/// non-empty iff beta omega_s > 1/(2 (1 + sqrt 2)) = (sqrt 2 - 1)/2 = 0.2071 (4.7, "0.21").
///
/// Non-dimensional groups (paper 3.13): beta = c U/(gamma L), omega0 = L/(U sqrt(l c)) with
/// c, gamma, 1/l per unit length. One patch pair of total capacitance C = c L feeding one
/// resistor R = 1/(gamma L) and one inductor L_ind = l/L (the elements along the flag are in
/// parallel, so C, 1/R and 1/L_ind add up) gives beta = R C U/L and
/// omega0 = L/(U sqrt(L_ind C)): the RC time and the LC period in units of L/U.

#include <string>

namespace piezoflag::analysis {

/// max (omega0/omega)_opt on the underdamped branch: Pi_-(1) = 1 + sqrt 2 = 2.414.
inline constexpr double kMaxOptimalRatio = 2.41421356237309504880;
/// The critical load of (4.7): beta omega_s must exceed 1/(2 (1 + sqrt 2)) = 0.2071.
inline constexpr double kCriticalLoad = 0.20710678118654752440;

/// Circuit damping ratio zeta = 1/(2 beta omega0); +infinity for omega0 = 0 (RC).
double damping_ratio(double beta, double omega0);

/// (omega0/omega)_opt of (4.5) on the underdamped branch (minus sign): sqrt(1 + z^2) + z.
double optimal_ratio_underdamped(double zeta);

/// (omega0/omega)_opt of (4.5) on the overdamped branch (plus sign): sqrt(1 + z^2) - z,
/// written as 1/(sqrt(1 + z^2) + z) so that it keeps its digits at large z.
double optimal_ratio_overdamped(double zeta);

/// The self-consistent optimum of (4.5): omega0 = omega Pi_-(1/(2 beta omega0)). With
/// x = omega0/omega and z = 1/(2 beta omega0), x - z = sqrt(1 + z^2) squares to
/// x^2 - 2 x z = 1, and 2 x z = 1/(beta omega), so x = sqrt(1 + 1/(beta omega)). Squaring
/// adds no root: from x^2 = 1 + 2 x z, x - z = (x^2 + 1)/(2x) > 0 for x > 0. Unique: the
/// residual omega0 - omega Pi_-(z(omega0)) increases strictly with omega0.
double optimal_omega0(double beta, double omega);

/// The searching band (4.6) for the optimal omega0.
struct InductorBand {
  double omega0_min = 0; ///< 1/(2 beta): critical damping, zeta = 1
  double omega0_max = 0; ///< (1 + sqrt 2) omega_s
  bool empty() const { return !(omega0_min < omega0_max); }
};

/// The band (4.6) for load beta and mechanical frequency omega_s (both > 0).
InductorBand inductor_band(double beta, double omega_s);

/// The whole answer for one load.
struct InductorDesign {
  double beta = 0;
  double omega_s = 0; ///< the frequency bound omega < omega_s used as omega
  InductorBand band;
  bool inductor_helps = false; ///< band non-empty: beta omega_s > kCriticalLoad (4.7)
  double omega0_opt = 0;    ///< optimal_omega0(beta, omega_s), computed even when it does not help
  double zeta_opt = 0;      ///< damping_ratio(beta, omega0_opt); < 1 iff inductor_helps
  double ratio_opt = 0;     ///< omega0_opt / omega_s
  bool opt_in_band = false; ///< omega0_min < omega0_opt < omega0_max (iff inductor_helps)
  /// What to build: omega0_opt with an inductor, 0 (RC, no inductor) without.
  double omega0_recommended() const { return inductor_helps ? omega0_opt : 0.0; }
};

/// The guideline for load beta and mechanical frequency omega_s. The optimum takes
/// omega = omega_s, which is an estimate: in flutter omega < omega_s, and the paper's
/// simulated optima lie slightly above (4.5) because the circuit also damps the flag.
/// Throws std::invalid_argument unless beta > 0 and omega_s > 0 (both finite).
InductorDesign design_inductor(double beta, double omega_s);

/// SI description of one patch pair feeding one load (all > 0).
struct CircuitSI {
  double resistance = 0;  ///< R (ohm)
  double capacitance = 0; ///< C, the patch pair's total capacitance (F)
  double length = 0;      ///< L, the flag length (m)
  double speed = 0;       ///< U, the free-stream speed (m/s)
  double time_scale() const { return length / speed; } ///< L/U (s)
};

/// beta = R C U / L.
double beta_from_si(const CircuitSI& c);

/// The inductance (H) that gives the non-dimensional omega0 (> 0): (L/(U omega0))^2 / C.
double inductance_for(double omega0, const CircuitSI& c);

/// The non-dimensional omega0 of an inductance L_ind (H, > 0): L/(U sqrt(L_ind C)).
double omega0_for(double inductance, const CircuitSI& c);

} // namespace piezoflag::analysis

namespace piezoflag::analysis {

/// The DC load of a full-wave bridge into a storage capacitor C_s >> C_e across R_L, for an
/// electrode of capacitance C_e driven at the flag's frequency omega (docs/circuits.md), in
/// the constant-amplitude model: per half period the electrode's current source gives
/// 2 I0/omega of charge, the swing of the electrode takes part of it, the rest feeds R_L.
/// - rectifier (the bridge alone): the swing from -V_dc to +V_dc takes 2 C_e V_dc, so
///   V_dc = 2 R_L I0 / (pi + 2 omega C_e R_L), P = V_dc^2 / R_L, largest at R_L C_e =
///   pi / (2 omega), P_max = I0^2 / (2 pi omega C_e), P / P_max = 4 r / (1 + r)^2 with
///   r = R_L / R_opt; the ripple of V_dc is pi / (omega R_L C_s), 2 C_e / C_s there;
/// - sshi (parallel): the electrode's voltage inverted to -gamma V where each conduction
///   ends, so only (1 - gamma) C_e V_dc of the half period's charge swings it:
///   V_dc = 2 R_L I0 / (pi + omega C_e R_L (1 - gamma)), optimum R_L C_e = pi / (omega
///   (1 - gamma)), P_max = I0^2 / (pi omega C_e (1 - gamma)): 2 / (1 - gamma) times the
///   standard bridge's; P / P_max = 4 r / (1 + r)^2 again; ripple (1 - gamma) C_e / C_s;
/// - series_sshi: the switch closed at each extremum of the open electrode's voltage, its
///   loop ringing about the bridge's rail: V_dc = k V0 / (1 + k), k = 2 omega R_L C_e (1 +
///   gamma) / (pi (1 - gamma)), V0 = I0 / (omega C_e); optimum R_L C_e = pi (1 - gamma) /
///   (2 omega (1 + gamma)), P_max (1 + gamma) / (1 - gamma) times the standard's; P / P_max
///   = 4 r / (1 + r)^2; ripple 2 (1 + gamma) C_e / ((1 - gamma) C_s);
/// - sece: the electrode emptied into C_s at each extremum of its voltage: P = 2 I0^2 /
///   (pi omega C_e), 4 times the standard's best, whatever the load (no optimum; the load
///   only sets V_dc = sqrt(P R_L)).
/// The standard bridge is gamma = -1 of the SSHI formulas.
struct BridgeDesign {
  std::string interface;    ///< "rectifier", "sshi", "series_sshi" or "sece"
  double omega = 0;         ///< the flag's frequency (units U/L)
  double inversion = 0;     ///< the SSHIs' gamma (0 otherwise)
  double load_beta_opt = 0; ///< R_L C_e U / L at the optimum (sece: 0, none)
  double storage = 0;       ///< C_s / C_e
  double ripple = 0;        ///< V_dc's peak-to-peak ripple over V_dc at the optimum (sece: 0)
  double gain = 1;          ///< P_max over the standard bridge's P_max
};
/// interface one of the four, omega > 0, storage > 0, 0 <= inversion < 1 (throws
/// std::invalid_argument otherwise).
BridgeDesign bridge_design(const std::string& interface, double omega, double storage,
                           double inversion = 0);
/// P(R_L) / P_max for R_L = r R_opt (r > 0): 4 r / (1 + r)^2, and 1 for sece.
double bridge_power_fraction(const std::string& interface, double r);
/// The optimum resistance in ohm (rectifier, sshi, series_sshi).
double bridge_resistance_si(const std::string& interface, double omega_si, double capacitance,
                            double inversion = 0);

} // namespace piezoflag::analysis
