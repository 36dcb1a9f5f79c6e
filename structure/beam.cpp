#include "beam.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

#include "piezoflag/enum_names.hpp"
#include "sparse_pattern.hpp"

namespace piezoflag {

namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// cross(A, B) = A^T J B with J = [[0, 1], [-1, 0]]: cross_entry(a, b) = J_ab.
double cross_entry(int a, int b) { return a == b ? 0.0 : (a == 0 ? 1.0 : -1.0); }

// Weights of the stencil nodes (km, k, kp) in the backward difference A = X_k - X_km
// and the forward difference B = X_kp - X_k.
constexpr double kBackwardDiff[3] = {-1.0, 1.0, 0.0};
constexpr double kForwardDiff[3] = {0.0, -1.0, 1.0};

/// exp(x), continued linearly beyond x = 40: a Newton iterate far past conduction must not
/// overflow, and the law is never used there in a converged state.
constexpr double kExpCap = 40.0;
double capped_exp(double x) { return x <= kExpCap ? std::exp(x) : std::exp(kExpCap) * (1.0 + x - kExpCap); }
double capped_exp_slope(double x) { return std::exp(std::min(x, kExpCap)); }

/// A Shockley bridge's path currents (per length of electrode) and their slopes: the
/// positive path conducts for V > V_dc, the negative one for V < -V_dc; both leak -I_s
/// when blocking. The bridge's symmetric midpoint (its two pairs share the reverse voltage)
/// solves the electrode's floating node exactly for identical diodes.
struct PathCurrents {
  double plus = 0, minus = 0;   ///< i+ and i-
  double slope_plus = 0, slope_minus = 0; ///< di+/dV = -di+/dV_dc, -di-/dV = -di-/dV_dc
};
PathCurrents shockley_paths(const BeamCircuit& c, double v, double vdc) {
  const double xp = (v - vdc) / c.diode_u, xm = (-v - vdc) / c.diode_u;
  return {c.sat_current * (capped_exp(xp) - 1.0), c.sat_current * (capped_exp(xm) - 1.0),
          c.sat_current * capped_exp_slope(xp) / c.diode_u,
          c.sat_current * capped_exp_slope(xm) / c.diode_u};
}
/// The Shockley bridge's current out of the electrode, i+ - i-, per length.
double shockley_current(const BeamCircuit& c, double v, double vdc) {
  const PathCurrents b = shockley_paths(c, v, vdc);
  return b.plus - b.minus;
}
/// The Shockley bridge's diode loss per length: each path's drop times its current (>= 0).
double shockley_loss(const BeamCircuit& c, double v, double vdc) {
  const PathCurrents b = shockley_paths(c, v, vdc);
  return (v - vdc) * b.plus + (-v - vdc) * b.minus;
}

/// The bridge's conduction sign in a mode: +-1 conducting, 0 blocking or a closed switch;
/// a motion-triggered switch never conducts through +-1 (its mode 1 is the hold-off).
int conduction(const BeamCircuit& c, int mode) {
  return std::abs(mode) == 1 && !c.motion_triggered() ? mode : 0;
}
/// The sign the bridge conducts with: conduction's, and for series SSHI the closed
/// switch's (modes +-2: its loop's current goes through the bridge).
int bridge_sign(const BeamCircuit& c, int mode) {
  return c.series ? (std::abs(mode) == 2 ? mode / 2 : 0) : (c.rectifier ? conduction(c, mode) : 0);
}
/// Whether a held circuit's trigger is still held off at y (its clock below hold_off).
bool held_off(const BeamCircuit& c, const std::vector<double>& y) {
  return c.held() && y[c.ihold] < c.hold_off;
}
/// The voltage a closed loop rings about: 0 across the electrode (parallel SSHI, SECE's
/// primary), the conducting bridge's rail s (V_dc + 2 V_f) in series SSHI.
double switch_rail(const BeamCircuit& c, int mode, double vdc) {
  return c.series ? (mode / 2) * (vdc + c.bridge_drop) : 0.0;
}

/// j' of a closed switching loop: omega^2 (V - V_r) - 2 zeta omega j, V_r its rail.
double switch_drive(const BeamCircuit& c, double v, double j) {
  return c.switch_omega * (c.switch_omega * v - 2.0 * c.switch_zeta * j);
}
/// A resolved switching loop's Jacobian entries: Q' + j's column while the bridge does not
/// conduct (j held at 0 while the switch is open), and the rows of j' - omega^2 (V - V_r) +
/// 2 zeta omega j (closed) or j' (open), V_r the series rail s (V_dc + 2 V_f) (switch_rail).
void push_switch_loop(const BeamCircuit& c, int mode, double cj, SparsePattern& Jm) {
  const bool closed = std::abs(mode) == 2;
  const double w2 = c.switch_omega * c.switch_omega;
  Jm.add(c.q, c.isw, conduction(c, mode) == 0 ? 1.0 : 0.0);
  Jm.add(c.isw, c.isw, cj + (closed ? 2.0 * c.switch_zeta * c.switch_omega : 0.0));
  Jm.add(c.isw, c.volt, closed ? -w2 : 0.0);
  if (c.rectifier) Jm.add(c.isw, c.vdc, closed && c.series ? w2 * (mode / 2) : 0.0);
}
/// The loop resistor's power, l (2 zeta / omega) j^2.
double switch_loss_rate(const BeamCircuit& c, double j) {
  return c.resolved() ? c.length * 2.0 * c.switch_zeta / c.switch_omega * j * j : 0.0;
}
/// The loop inductor's energy, l j^2 / (2 omega^2).
double switch_energy(const BeamCircuit& c, double j) {
  return c.resolved() ? 0.5 * c.length * j * j / (c.switch_omega * c.switch_omega) : 0.0;
}

} // namespace

Beam::Beam(const FlagParams& flag, const CircuitParams& circuit, BeamLoad load)
    : flag_(flag), circuit_(circuit), load_(std::move(load)) {
  n_ = flag.n_segments;
  if (n_ < 4) throw std::invalid_argument("Beam: n_segments must be >= 4");
  ds_ = 1.0 / n_;
  build_dofs();
}

double Beam::sqrtK() const { return std::sqrt(flag_.stiffness); }

void Beam::build_dofs() {
  const bool inverted = flag_.orientation == Orientation::Inverted;
  dof_.assign(2 * (n_ + 1), 0);
  if (flag_.ends == Ends::PinnedPinned) {
    held_node_ = 0;
    roller_node_ = n_;
    tip_node_ = n_ / 2;
  } else {
    held_node_ = inverted ? n_ : 0;
    tip_node_ = inverted ? 0 : n_;
    clamped_ = flag_.ends == Ends::ClampedFree;
  }
  dof_[2 * held_node_] = dof_[2 * held_node_ + 1] = -1;
  if (roller_node_ >= 0) dof_[2 * roller_node_ + 1] = -1;
  int f = 0;
  for (auto& d : dof_)
    if (d == 0) d = f++;

  curv_.clear();
  curv_of_node_.assign(n_ + 1, -1);
  for (int k = 0; k <= n_; ++k) {
    CurvNode c;
    c.node = k;
    if (k > 0 && k < n_) {
      c.stencil = {k - 1, k, k + 1};
      c.weight = ds_;
      c.factor = 1.0;
    } else if (clamped_ && k == held_node_) {
      // Ghost-node clamp: the missing neighbour lies one ds back along the clamp tangent.
      c.stencil = k == 0 ? std::array<int, 3>{-1, 0, 1} : std::array<int, 3>{n_ - 1, n_, -1};
      c.weight = 0.5 * ds_;
      c.factor = 2.0;
    } else {
      continue; // free or pinned end: Lambda = 0 (M = 0), no patch unknown
    }
    curv_of_node_[k] = static_cast<int>(curv_.size());
    curv_.push_back(c);
  }

  BeamLayout& L = layout_;
  L.n_free = f;
  L.n_seg = n_;
  L.n_curv = static_cast<int>(curv_.size());
  L.x = 0;
  L.v = f;
  L.sigma = 2 * f;
  L.mu = L.sigma + n_;
  L.q = L.mu + n_;
  build_circuits();
}

double Beam::cell_overlap(int i, double s0, double s1) const {
  const CurvNode& c = curv_[i];
  const double sk = c.node * ds_;
  // A clamp node's cell is the half towards the beam; an interior node's is centred.
  double lo = sk - 0.5 * ds_, hi = sk + 0.5 * ds_;
  if (c.node == 0) lo = 0.0;
  if (c.node == n_) hi = 1.0;
  const double o = std::min(hi, s1) - std::max(lo, s0);
  return o > 1e-12 * ds_ ? o : 0.0;
}

namespace {
/// The switching loop of a resolved SSHI or SECE switch, from its on-time t_sw. SSHI: a
/// series RLC loop across C_e whose current returns to zero after half a damped period,
/// V -> -gamma V with gamma = exp(-pi zeta / sqrt(1 - zeta^2)), so zeta = a / sqrt(1 + a^2)
/// with a = -ln(gamma)/pi, omega_d = pi / t_sw. SECE: the flyback's lossless primary,
/// whose quarter period empties C_e: omega = pi / (2 t_sw).
void set_switch_loop(BeamCircuit& c, const ElectrodeParams& ep) {
  constexpr double pi = std::numbers::pi;
  if (ep.is_sshi()) {
    const double a = -std::log(ep.inversion) / pi;
    c.switch_zeta = a / std::sqrt(1.0 + a * a);
    c.switch_omega = (pi / ep.switching_time) / std::sqrt(1.0 - c.switch_zeta * c.switch_zeta);
  } else {
    c.switch_zeta = 0.0;
    c.switch_omega = pi / (2.0 * ep.switching_time);
  }
}
} // namespace

void Beam::build_circuits() {
  BeamLayout& L = layout_;
  circuits_.clear();
  const double sk = sqrtK();
  if (circuit_.active()) { // the shorthand: one patch per curvature node, the original form
    for (int i = 0; i < L.n_curv; ++i) {
      BeamCircuit c;
      c.alpha = circuit_.alpha;
      c.alpha_sqrt_k = circuit_.alpha * sk;
      c.beta = circuit_.beta;
      c.inv_beta = 1.0 / circuit_.beta;
      c.omega0_sq = circuit_.omega0 * circuit_.omega0;
      c.inductor = circuit_.has_inductor();
      c.length = curv_[i].weight;
      c.taps = {{i, curv_[i].weight, 1.0}};
      circuits_.push_back(c);
    }
  }
  for (std::size_t e = 0; e < circuit_.electrodes.size(); ++e) {
    const ElectrodeParams& ep = circuit_.electrodes[e];
    BeamCircuit base;
    base.electrode = static_cast<int>(e);
    base.segment = ep.kind == ElectrodeKind::Segment;
    base.alpha = ep.alpha;
    base.alpha_sqrt_k = ep.alpha * sk;
    base.beta = ep.beta;
    base.inv_beta = 1.0 / ep.beta;
    base.omega0_sq = ep.omega0 * ep.omega0;
    base.inductor = ep.has_inductor();
    // Series SSHI and SSHI on a resistor are triggered by the motion, whose ringing after
    // an instantaneous jump refires the trigger: a jump needs a hold-off (case_checks.cpp).
    if (ep.is_sshi() && ep.motion_triggered() && !ep.resolved_switch() && !(ep.hold_off > 0))
      throw std::invalid_argument(
          fmt::format("electrode {}: {} needs switching_time > 0 or hold_off > 0", e, to_string(ep.load)));
    if (ep.motion_triggered()) base.hold_off = ep.hold_off;
    if (ep.load == ElectrodeLoad::SshiAc) { // the resistor stays: inv_beta
      base.ac = base.sshi = true;
      base.inversion = ep.inversion;
      if (ep.resolved_switch()) set_switch_loop(base, ep);
    }
    if (ep.has_bridge()) {
      base.rectifier = true;
      base.sshi = ep.is_sshi();
      base.series = ep.load == ElectrodeLoad::SeriesSshi;
      base.sece = ep.load == ElectrodeLoad::Sece;
      base.inversion = base.sshi ? ep.inversion : 0.0;
      base.inv_beta = 0.0; // no resistor across the electrode: the bridge is its load
      base.gamma = ep.storage;
      base.inv_beta_load = 1.0 / ep.load_beta;
      base.bridge_drop = 2.0 * ep.diode_drop;
      if (ep.resolved_switch()) set_switch_loop(base, ep);
      if (ep.diode == DiodeModel::Shockley) {
        base.shockley = true;
        base.sat_current = ep.saturation_current;
        base.diode_u = 2.0 * ep.thermal_voltage; // two diodes in series per path
      }
    }
    std::vector<BeamCircuit::Tap> taps;
    for (int i = 0; i < L.n_curv; ++i) {
      const double o = cell_overlap(i, ep.span[0], ep.span[1]);
      if (o > 0) taps.push_back({i, o, o / curv_[i].weight});
    }
    if (base.segment) {
      base.length = ep.span[1] - ep.span[0];
      base.taps = taps;
      circuits_.push_back(base);
    } else {
      for (const auto& t : taps) {
        BeamCircuit c = base;
        c.length = t.weight;
        c.taps = {t};
        circuits_.push_back(c);
      }
    }
  }
  L.electrodes = circuit_.has_electrodes();
  L.n_circ = static_cast<int>(circuits_.size());
  L.circuit = L.n_circ > 0;
  L.phi = L.q + L.n_circ;
  int n_ind = 0, n_segment = 0;
  for (BeamCircuit& c : circuits_) {
    c.q = L.q + static_cast<int>(&c - circuits_.data());
    if (c.inductor) c.phi = L.phi + n_ind++;
  }
  L.n_inductor = n_ind;
  L.inductor = n_ind > 0;
  L.volt = L.phi + n_ind;
  for (BeamCircuit& c : circuits_)
    if (c.segment) c.volt = L.volt + n_segment++;
  L.n_segment = n_segment;
  L.vdc = L.volt + n_segment;
  int n_rect = 0;
  for (BeamCircuit& c : circuits_)
    if (c.rectifier) c.vdc = L.vdc + n_rect++;
  L.n_rectifier = n_rect;
  L.isw = L.vdc + n_rect;
  int n_switch = 0;
  for (BeamCircuit& c : circuits_)
    if (c.switch_omega > 0) c.isw = L.isw + n_switch++;
  L.n_switch = n_switch;
  L.ihold = L.isw + n_switch;
  int n_hold = 0;
  for (BeamCircuit& c : circuits_)
    if (c.hold_off > 0) c.ihold = L.ihold + n_hold++;
  L.n_hold = n_hold;
  L.n_switching = static_cast<int>(
      std::count_if(circuits_.begin(), circuits_.end(), [](const BeamCircuit& c) { return c.switching(); }));
  L.size = L.ihold + n_hold;
  bridge_mode_.assign(circuits_.size(), 0);

  taps_of_.assign(L.n_curv, {});
  std::vector<double> cont_a2(L.n_curv, 0.0);
  for (std::size_t c = 0; c < circuits_.size(); ++c)
    for (std::size_t t = 0; t < circuits_[c].taps.size(); ++t) {
      const auto& tap = circuits_[c].taps[t];
      taps_of_[tap.node].push_back({static_cast<int>(c), static_cast<int>(t)});
      if (!circuits_[c].segment) cont_a2[tap.node] += circuits_[c].alpha * circuits_[c].alpha * tap.share;
    }
  // M_i = K Lambda_i - sum alpha_sqrt_k (Q - alpha_sqrt_k Lambda_i) share over continuous taps: dM/dLambda
  // = K (1 + sum alpha^2 share), which is K (1 + alpha^2) for the shorthand, bit for bit.
  kc_.resize(L.n_curv);
  for (int i = 0; i < L.n_curv; ++i)
    kc_[i] = flag_.stiffness * (1.0 + cont_a2[i]);
}

Vec2 Beam::reference_position(int k) const { return {k * ds_, 0.0}; }

void Beam::held_motion(int k, int a, double t, double& pos, double& vel, double& acc) const {
  pos = reference_position(k)[a];
  vel = acc = 0.0;
  if (a == 1 && flag_.heave.active()) {
    const double A = flag_.heave.amplitude, w = flag_.heave.omega;
    pos += A * std::sin(w * t);
    vel = A * w * std::cos(w * t);
    acc = -A * w * w * std::sin(w * t);
  }
}

void Beam::compute_curvature(BeamKinematics& kin) const {
  const double inv_ds3 = 1.0 / (ds_ * ds_ * ds_);
  const Vec2 clamp_side = ds_ * clamp_tangent_;
  for (std::size_t i = 0; i < curv_.size(); ++i) {
    const CurvNode& c = curv_[i];
    const auto [km, k, kp] = c.stencil;
    const Vec2 A = km >= 0 ? Vec2(kin.X[k] - kin.X[km]) : clamp_side;
    const Vec2 B = kp >= 0 ? Vec2(kin.X[kp] - kin.X[k]) : clamp_side;
    const double scale = c.factor * inv_ds3;
    kin.lambda[i] = scale * cross(A, B);
    const Vec2 dA(B.y(), -B.x()), dB(-A.y(), A.x());
    auto& g = kin.grad[i];
    g[0] = km >= 0 ? Vec2(-scale * dA) : Vec2::Zero();
    g[1] = scale * ((km >= 0 ? dA : Vec2::Zero()) - (kp >= 0 ? dB : Vec2::Zero()));
    g[2] = kp >= 0 ? Vec2(scale * dB) : Vec2::Zero();
  }
}

void Beam::compute_forces(BeamKinematics& kin, const double* y) const {
  const double K = flag_.stiffness, eta = flag_.damping;
  for (auto& f : kin.force)
    f.setZero();
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    kin.cvolt[c] = bc.segment ? y[bc.volt] : y[bc.q] - bc.alpha_sqrt_k * kin.lambda[bc.taps[0].node];
    kin.cvdc[c] = bc.rectifier ? y[bc.vdc] : 0.0;
    kin.cswitch[c] = bc.resolved() ? y[bc.isw] : 0.0;
    kin.chold[c] = bc.held() ? y[bc.ihold] : 0.0;
    kin.cdiode[c] = bc.rectifier ? diode_current(static_cast<int>(c), kin) : 0.0;
  }
  for (std::size_t i = 0; i < curv_.size(); ++i) {
    // The moment's piezoelectric part; a fully covered node's share is exactly 1, so the
    // shorthand's single term is alpha_sqrt_k v, as it always was.
    double piezo = 0.0, widest = 0.0;
    kin.volt[i] = 0.0;
    for (const auto& [c, t] : taps_of_[i]) {
      const BeamCircuit& bc = circuits_[c];
      piezo += bc.alpha_sqrt_k * kin.cvolt[c] * bc.taps[t].share;
      if (bc.taps[t].weight > widest) {
        widest = bc.taps[t].weight;
        kin.volt[i] = kin.cvolt[c];
      }
    }
    double rate = 0.0;
    if (eta > 0)
      for (int m = 0; m < 3; ++m)
        if (curv_[i].stencil[m] >= 0) rate += kin.grad[i][m].dot(kin.V[curv_[i].stencil[m]]);
    kin.rate[i] = rate;
    kin.moment[i] = K * kin.lambda[i] - piezo + eta * rate;
    for (int m = 0; m < 3; ++m) {
      const int p = curv_[i].stencil[m];
      if (p >= 0) kin.force[p] -= curv_[i].weight * kin.moment[i] * kin.grad[i][m];
    }
  }
  for (int j = 0; j < n_; ++j) {
    kin.sigma[j] = y[layout_.sigma + j];
    const Vec2 f = kin.sigma[j] * kin.tangent[j];
    kin.force[j] += f;
    kin.force[j + 1] -= f;
  }
  if (load_) load_(kin.t, kin.X, kin.V, kin.load);
}

void Beam::evaluate(double t, const double* y, BeamKinematics& kin) const {
  const int nn = n_ + 1;
  if (static_cast<int>(kin.X.size()) != nn) {
    kin.X.assign(nn, Vec2::Zero());
    kin.V.assign(nn, Vec2::Zero());
    kin.force.assign(nn, Vec2::Zero());
    kin.load.assign(nn, Vec2::Zero());
    kin.tangent.assign(n_, Vec2::Zero());
    kin.lambda.assign(curv_.size(), 0.0);
    kin.grad.assign(curv_.size(), {Vec2::Zero(), Vec2::Zero(), Vec2::Zero()});
    kin.volt.assign(curv_.size(), 0.0);
    kin.cvolt.assign(circuits_.size(), 0.0);
    kin.cvdc.assign(circuits_.size(), 0.0);
    kin.cdiode.assign(circuits_.size(), 0.0);
    kin.cswitch.assign(circuits_.size(), 0.0);
    kin.chold.assign(circuits_.size(), 0.0);
    kin.moment.assign(curv_.size(), 0.0);
    kin.rate.assign(curv_.size(), 0.0);
    kin.sigma.assign(n_, 0.0);
  }
  kin.t = t;
  const BeamLayout& L = layout_;
  for (int k = 0; k < nn; ++k)
    for (int a = 0; a < 2; ++a) {
      const int f = dof_[2 * k + a];
      if (f >= 0) {
        kin.X[k][a] = y[L.x + f];
        kin.V[k][a] = y[L.v + f];
      } else {
        double acc;
        held_motion(k, a, t, kin.X[k][a], kin.V[k][a], acc);
      }
    }
  for (int j = 0; j < n_; ++j)
    kin.tangent[j] = (kin.X[j + 1] - kin.X[j]) / ds_;
  compute_curvature(kin);
  compute_forces(kin, y);
}

double Beam::constraint_value(const BeamKinematics& kin, int j) const {
  return 0.5 * ds_ * (kin.tangent[j].squaredNorm() - 1.0);
}

void Beam::residual(double t, const double* y, const double* yp, double* r,
                    BeamKinematics& kin) const {
  evaluate(t, y, kin);
  const BeamLayout& L = layout_;
  const double inv_m = 1.0 / flag_.mass_ratio;
  const Vec2 grav(flag_.froude * inv_m * flag_.gravity_direction[0],
                  flag_.froude * inv_m * flag_.gravity_direction[1]);
  for (int p = 0; p <= n_; ++p)
    for (int a = 0; a < 2; ++a) {
      const int f = dof_[2 * p + a];
      if (f < 0) continue;
      double gmu = 0.0; // (G^T mu) for this component
      if (p < n_) gmu -= y[L.mu + p] * kin.tangent[p][a];
      if (p > 0) gmu += y[L.mu + p - 1] * kin.tangent[p - 1][a];
      r[L.x + f] = yp[L.x + f] - y[L.v + f] + gmu;
      r[L.v + f] = inv_m * yp[L.v + f] - kin.force[p][a] / node_weight(p) - grav[a] +
                   (load_ ? kin.load[p][a] : 0.0);
    }
  for (int j = 0; j < n_; ++j) {
    r[L.mu + j] = constraint_value(kin, j);
    r[L.sigma + j] = kin.tangent[j].dot(kin.V[j + 1] - kin.V[j]);
  }
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    const double v = kin.cvolt[c];
    const double phi = bc.inductor ? y[bc.phi] : 0.0;
    if (bc.shockley) {
      // the electrode's current i+ - i- out of it, i+ + i- into C_s
      const PathCurrents b = shockley_paths(bc, v, y[bc.vdc]);
      r[bc.q] = yp[bc.q] + (b.plus - b.minus);
      r[bc.vdc] = bc.gamma * yp[bc.vdc] + y[bc.vdc] * bc.inv_beta_load - (b.plus + b.minus);
    } else if (bc.rectifier) {
      // blocking: no current, Q' = 0; conducting (s = +-1): V = s (V_dc + 2 V_f), and the
      // current -Q' (per length of electrode) charges C_s through the bridge.
      // A closed resolved switch (m = +-2): the loop's current j drains the charge, the
      // bridge blocks; j is held at 0 (j' = 0) while the switch is open.
      // Series SSHI: the bridge conducts the closed loop's current, which rings about the
      // rail; open, the electrode is open-circuited.
      const int m = bridge_mode_[c];
      const int s = conduction(bc, m);
      const double j = bc.resolved() ? y[bc.isw] : 0.0;
      r[bc.q] = s == 0 ? yp[bc.q] + j : v - s * (y[bc.vdc] + bc.bridge_drop);
      r[bc.vdc] = bc.gamma * yp[bc.vdc] + y[bc.vdc] * bc.inv_beta_load + bridge_sign(bc, m) * yp[bc.q];
    } else if (bc.ac) {
      // SSHI on the resistor: a closed loop's current j drains the charge beside it.
      r[bc.q] = yp[bc.q] + v * bc.inv_beta + (bc.resolved() ? y[bc.isw] : 0.0);
    } else {
      r[bc.q] = yp[bc.q] + v * bc.inv_beta + bc.omega0_sq * phi;
    }
    if (bc.inductor) r[bc.phi] = yp[bc.phi] - v;
    if (bc.segment) r[bc.volt] = y[bc.volt] - y[bc.q] + bc.alpha_sqrt_k * segment_mean_curvature(bc, kin);
    if (bc.resolved()) { // the loop's j' (held at 0 while the switch is open)
      const int m = bridge_mode_[c];
      r[bc.isw] = std::abs(m) == 2
                      ? yp[bc.isw] - switch_drive(bc, v - switch_rail(bc, m, kin.cvdc[c]), y[bc.isw])
                      : yp[bc.isw];
    }
    if (bc.held()) r[bc.ihold] = yp[bc.ihold] - 1.0; // the trigger's clock
  }
}

double Beam::segment_mean_curvature_rate(const BeamCircuit& c, const BeamKinematics& kin) const {
  double rate = 0.0;
  for (const auto& t : c.taps) {
    const CurvNode& cn = curv_[t.node];
    double li = 0.0;
    for (int m = 0; m < 3; ++m)
      if (cn.stencil[m] >= 0) li += kin.grad[t.node][m].dot(kin.V[cn.stencil[m]]);
    rate += t.weight * li;
  }
  return rate / c.length;
}

double Beam::diode_loss(int c, const BeamKinematics& kin) const {
  const BeamCircuit& bc = circuits_[c];
  return bc.shockley ? shockley_loss(bc, kin.cvolt[c], kin.cvdc[c]) : bc.bridge_drop * kin.cdiode[c];
}

double Beam::diode_current(int c, const BeamKinematics& kin) const {
  const BeamCircuit& bc = circuits_[c];
  if (bc.series) return bridge_sign(bc, bridge_mode_[c]) * kin.cswitch[c]; // the loop's
  const int m = conduction(bc, bridge_mode_[c]);
  if (m == 0) return 0.0;
  // From the conducting equations: V_dc' = -(V_dc/beta_L + s alpha_sqrt_k Theta'/l) / (1 + gamma) and
  // -Q' = -(alpha_sqrt_k Theta'/l + s V_dc'), so s (-Q') = (V_dc/beta_L - gamma s alpha_sqrt_k Theta'/l)/(1 + gamma).
  const double th = bc.alpha_sqrt_k * segment_mean_curvature_rate(bc, kin);
  return (kin.cvdc[c] * bc.inv_beta_load - bc.gamma * m * th) / (1.0 + bc.gamma);
}

double Beam::segment_mean_curvature(const BeamCircuit& c, const BeamKinematics& kin) const {
  double theta = 0.0;
  for (const auto& t : c.taps)
    theta += t.weight * kin.lambda[t.node];
  return theta / c.length;
}

void Beam::push_force_jacobian(const BeamKinematics& kin, int row0, int col_x, int col_v,
                               double v_scale, int col_sigma, int col_q, SparsePattern& Jm,
                               int col_volt) const {
  const double eta = flag_.damping;
  const BeamLayout& L = layout_;
  const double inv_ds3 = 1.0 / (ds_ * ds_ * ds_);
  // Bending: F_p = -sum_i w_i M_i dLambda_i/dX_p, M_i = Kc Lambda_i - alpha_sqrt_k Q_i.
  for (int i = 0; i < L.n_curv; ++i) {
    const CurvNode& c = curv_[i];
    const double Kc = kc_[i];
    const bool curved_both = c.stencil[0] >= 0 && c.stencil[2] >= 0; // Hessian nonzero
    const double hs = c.factor * inv_ds3;
    for (int m1 = 0; m1 < 3; ++m1) {
      const int p = c.stencil[m1];
      if (p < 0) continue;
      const double rs = 1.0 / node_weight(p); // rows hold -F/w
      for (int a = 0; a < 2; ++a) {
        const int fp = dof_[2 * p + a];
        if (fp < 0) continue;
        const int row = row0 + fp;
        for (int m2 = 0; m2 < 3; ++m2) {
          const int q = c.stencil[m2];
          if (q < 0) continue;
          for (int b = 0; b < 2; ++b) {
            const int fq = dof_[2 * q + b];
            if (fq < 0) continue;
            double d2 = 0.0;
            if (curved_both)
              d2 = hs * (kBackwardDiff[m1] * kForwardDiff[m2] * cross_entry(a, b) + kForwardDiff[m1] * kBackwardDiff[m2] * cross_entry(b, a));
            double dF =
                -c.weight * (Kc * kin.grad[i][m1][a] * kin.grad[i][m2][b] + kin.moment[i] * d2);
            if (eta > 0) {
              // d(rate)/dX_q,b = sum_r H(q, r)_(b, c) V_r,c ; d(rate)/dV_q,b = grad_q,b
              double drate = 0.0;
              if (curved_both)
                for (int m3 = 0; m3 < 3; ++m3)
                  for (int cc = 0; cc < 2; ++cc)
                    drate +=
                        hs *
                        (kBackwardDiff[m2] * kForwardDiff[m3] * cross_entry(b, cc) + kForwardDiff[m2] * kBackwardDiff[m3] * cross_entry(cc, b)) *
                        kin.V[c.stencil[m3]][cc];
              dF -= c.weight * eta * kin.grad[i][m1][a] * drate;
              const double dFv = -c.weight * eta * kin.grad[i][m1][a] * kin.grad[i][m2][b];
              Jm.add(row, col_v + fq, -rs * v_scale * dFv);
            }
            Jm.add(row, col_x + fq, -rs * dF);
          }
        }
        for (const auto& [ci, t] : taps_of_[i]) {
          const BeamCircuit& bc = circuits_[ci];
          const double dF = -rs * bc.taps[t].weight * bc.alpha_sqrt_k * kin.grad[i][m1][a];
          if (bc.segment) {
            if (col_volt < 0)
              throw std::logic_error("push_force_jacobian: segment electrodes need a voltage column");
            Jm.add(row, col_volt + (bc.volt - L.volt), dF);
          } else {
            Jm.add(row, col_q + ci, dF);
          }
        }
      }
    }
  }
  // Tension: F_j += sigma_j t_j, F_{j+1} -= sigma_j t_j, with t_j = (X_{j+1} - X_j)/ds.
  for (int p = 0; p <= n_; ++p) {
    const double rs = 1.0 / node_weight(p);
    for (int a = 0; a < 2; ++a) {
      const int fp = dof_[2 * p + a];
      if (fp < 0) continue;
      const int row = row0 + fp;
      auto add_x = [&](int q, double v) {
        const int fq = dof_[2 * q + a];
        if (fq >= 0) Jm.add(row, col_x + fq, -rs * v);
      };
      if (p < n_) { // segment p pulls node p towards p+1
        const double s = kin.sigma[p] / ds_;
        add_x(p + 1, s);
        add_x(p, -s);
        Jm.add(row, col_sigma + p, -rs * kin.tangent[p][a]);
      }
      if (p > 0) {
        const double s = kin.sigma[p - 1] / ds_;
        add_x(p, -s);
        add_x(p - 1, s);
        Jm.add(row, col_sigma + p - 1, rs * kin.tangent[p - 1][a]);
      }
    }
  }
}

void Beam::push_constraint_jacobian(const BeamKinematics& kin, int row0, int col_x,
                                    SparsePattern& Jm) const {
  for (int j = 0; j < n_; ++j)
    for (int a = 0; a < 2; ++a) {
      const int f1 = dof_[2 * (j + 1) + a], f0 = dof_[2 * j + a];
      if (f1 >= 0) Jm.add(row0 + j, col_x + f1, kin.tangent[j][a]);
      if (f0 >= 0) Jm.add(row0 + j, col_x + f0, -kin.tangent[j][a]);
    }
}

void Beam::jacobian(double t, double cj, const double* y, SparsePattern& Jm,
                    BeamKinematics& kin) const {
  evaluate(t, y, kin);
  const BeamLayout& L = layout_;
  const double inv_m = 1.0 / flag_.mass_ratio;
  Jm.begin();
  // X' - V + G^T mu
  for (int p = 0; p <= n_; ++p)
    for (int a = 0; a < 2; ++a) {
      const int f = dof_[2 * p + a];
      if (f < 0) continue;
      const int row = L.x + f;
      Jm.add(row, L.x + f, cj);
      Jm.add(row, L.v + f, -1.0);
      auto add_x = [&](int q, double v) {
        const int fq = dof_[2 * q + a];
        if (fq >= 0) Jm.add(row, L.x + fq, v);
      };
      if (p < n_) { // -mu_p t_p
        const double m = y[L.mu + p] / ds_;
        add_x(p + 1, -m);
        add_x(p, m);
        Jm.add(row, L.mu + p, -kin.tangent[p][a]);
      }
      if (p > 0) { // +mu_{p-1} t_{p-1}
        const double m = y[L.mu + p - 1] / ds_;
        add_x(p, m);
        add_x(p - 1, -m);
        Jm.add(row, L.mu + p - 1, kin.tangent[p - 1][a]);
      }
    }
  // V'/m* - F/w
  for (int f = 0; f < L.n_free; ++f)
    Jm.add(L.v + f, L.v + f, cj * inv_m);
  push_force_jacobian(kin, L.v, L.x, L.v, 1.0, L.sigma, L.q, Jm, L.volt);
  // g(X) = 0 (rows of mu) and G(X) V = 0 (rows of sigma)
  push_constraint_jacobian(kin, L.mu, L.x, Jm);
  for (int j = 0; j < n_; ++j) {
    const Vec2 dv = (kin.V[j + 1] - kin.V[j]) / ds_;
    for (int a = 0; a < 2; ++a) {
      const int f1 = dof_[2 * (j + 1) + a], f0 = dof_[2 * j + a];
      if (f1 >= 0) {
        Jm.add(L.sigma + j, L.x + f1, dv[a]);
        Jm.add(L.sigma + j, L.v + f1, kin.tangent[j][a]);
      }
      if (f0 >= 0) {
        Jm.add(L.sigma + j, L.x + f0, -dv[a]);
        Jm.add(L.sigma + j, L.v + f0, -kin.tangent[j][a]);
      }
    }
  }
  // Circuit: Q' + v/beta + omega0^2 phi, phi' - v, with v = Q - alpha_sqrt_k Lambda(X).
  for (const BeamCircuit& c : circuits_) {
    if (c.held()) Jm.add(c.ihold, c.ihold, cj);
    if (c.shockley) {
      const PathCurrents b = shockley_paths(c, y[c.volt], y[c.vdc]);
      const double gp = b.slope_plus, gm = b.slope_minus;
      Jm.add(c.q, c.q, cj);
      Jm.add(c.q, c.volt, gp + gm);
      Jm.add(c.q, c.vdc, gm - gp);
      Jm.add(c.vdc, c.vdc, cj * c.gamma + c.inv_beta_load + gp + gm);
      Jm.add(c.vdc, c.volt, gm - gp);
      Jm.add(c.volt, c.volt, 1.0);
      Jm.add(c.volt, c.q, -1.0);
      for (const auto& t : c.taps)
        push_voltage_gradient(kin, t.node, c.volt, L.x, c.alpha_sqrt_k * t.weight / c.length, Jm);
      continue;
    }
    if (c.rectifier) {
      const int mode = bridge_mode_[&c - circuits_.data()];
      const int m = conduction(c, mode);
      Jm.add(c.q, c.q, m == 0 ? cj : 0.0);
      Jm.add(c.q, c.volt, m == 0 ? 0.0 : 1.0);
      Jm.add(c.q, c.vdc, m == 0 ? 0.0 : -double(m));
      Jm.add(c.vdc, c.vdc, cj * c.gamma + c.inv_beta_load);
      Jm.add(c.vdc, c.q, bridge_sign(c, mode) * cj);
      if (c.resolved()) push_switch_loop(c, mode, cj, Jm);
      Jm.add(c.volt, c.volt, 1.0);
      Jm.add(c.volt, c.q, -1.0);
      for (const auto& t : c.taps)
        push_voltage_gradient(kin, t.node, c.volt, L.x, c.alpha_sqrt_k * t.weight / c.length, Jm);
      continue;
    }
    if (c.segment) {
      // Q' + V/beta + omega0_sq phi (+ j), phi' - V, V - Q + alpha_sqrt_k Theta/l
      Jm.add(c.q, c.q, cj);
      Jm.add(c.q, c.volt, c.inv_beta);
      if (c.resolved()) push_switch_loop(c, bridge_mode_[&c - circuits_.data()], cj, Jm); // on the resistor
      if (c.inductor) {
        Jm.add(c.q, c.phi, c.omega0_sq);
        Jm.add(c.phi, c.phi, cj);
        Jm.add(c.phi, c.volt, -1.0);
      }
      Jm.add(c.volt, c.volt, 1.0);
      Jm.add(c.volt, c.q, -1.0);
      for (const auto& t : c.taps)
        push_voltage_gradient(kin, t.node, c.volt, L.x, c.alpha_sqrt_k * t.weight / c.length, Jm);
      continue;
    }
    const int i = c.taps[0].node;
    Jm.add(c.q, c.q, cj + c.inv_beta);
    if (c.inductor) Jm.add(c.q, c.phi, c.omega0_sq);
    push_voltage_gradient(kin, i, c.q, L.x, -c.alpha_sqrt_k * c.inv_beta, Jm);
    if (c.inductor) {
      Jm.add(c.phi, c.phi, cj);
      Jm.add(c.phi, c.q, -1.0);
      push_voltage_gradient(kin, i, c.phi, L.x, c.alpha_sqrt_k, Jm);
    }
  }
  Jm.end();
}

void Beam::push_voltage_gradient(const BeamKinematics& kin, int i, int row, int col_x, double scale,
                                 SparsePattern& Jm) const {
  for (int m = 0; m < 3; ++m) {
    const int p = curv_[i].stencil[m];
    if (p < 0) continue;
    for (int a = 0; a < 2; ++a) {
      const int f = dof_[2 * p + a];
      if (f >= 0) Jm.add(row, col_x + f, scale * kin.grad[i][m][a]);
    }
  }
}

double Beam::input_power(const BeamKinematics& kin) const {
  double p = 0.0;
  for (int k = 0; k <= n_; ++k)
    for (int a = 0; a < 2; ++a) {
      if (dof_[2 * k + a] < 0)
        p -= kin.force[k][a] * kin.V[k][a]; // the holder supplies -F_int and moves with V
      else if (load_)
        p -= node_weight(k) * kin.load[k][a] * kin.V[k][a];
    }
  return p;
}

namespace {
// The held ends' velocity and acceleration, component by component (zero where no node
// holds that component): every held node moves by the same law (held_motion).
struct HeldMotion {
  Vec2 vel = Vec2::Zero(), acc = Vec2::Zero();
};
} // namespace

static HeldMotion held_ends_motion(const Beam& b, const std::vector<int>& dof, int n,
                                   double t) {
  HeldMotion h;
  for (int a = 0; a < 2; ++a)
    for (int k = 0; k <= n; ++k)
      if (dof[2 * k + a] < 0) {
        double pos, vel, acc;
        b.held_motion(k, a, t, pos, vel, acc);
        h.vel[a] = vel, h.acc[a] = acc;
        break;
      }
  return h;
}

double Beam::held_momentum(const BeamKinematics& kin) const {
  const HeldMotion h = held_ends_motion(*this, dof_, n_, kin.t);
  const double inv_m = 1.0 / flag_.mass_ratio;
  double p = 0.0;
  for (int k = 0; k <= n_; ++k)
    for (int a = 0; a < 2; ++a)
      if (dof_[2 * k + a] >= 0) p += h.vel[a] * node_weight(k) * inv_m * kin.V[k][a];
  return p;
}

double Beam::input_work_rate(const BeamKinematics& kin) const {
  const HeldMotion h = held_ends_motion(*this, dof_, n_, kin.t);
  const double inv_m = 1.0 / flag_.mass_ratio;
  const Vec2 grav(flag_.froude * inv_m * flag_.gravity_direction[0],
                  flag_.froude * inv_m * flag_.gravity_direction[1]);
  double p = 0.0;
  for (int k = 0; k <= n_; ++k)
    for (int a = 0; a < 2; ++a) {
      if (dof_[2 * k + a] < 0) continue;
      const double w = node_weight(k), load = load_ ? kin.load[k][a] : 0.0;
      // The residual's momentum row: inv_m dV/dt = F / w + g - load.
      p += -h.acc[a] * w * inv_m * kin.V[k][a] + h.vel[a] * w * (load - grav[a]);
      p -= w * load * kin.V[k][a];
    }
  return p;
}

double Beam::resistor_power(const BeamKinematics& kin) const {
  if (!layout_.circuit) return 0.0;
  double p = 0.0;
  if (!layout_.electrodes) { // the shorthand, summed as it always was
    for (int i = 0; i < layout_.n_curv; ++i)
      p += curv_[i].weight * kin.volt[i] * kin.volt[i];
    return p / circuit_.beta;
  }
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    if (bc.rectifier) // the DC load, the two conducting diodes and a closed switch's loop
      p += bc.length * (kin.cvdc[c] * kin.cvdc[c] * bc.inv_beta_load + diode_loss(c, kin)) +
           switch_loss_rate(bc, kin.cswitch[c]);
    else
      p += bc.length * kin.cvolt[c] * kin.cvolt[c] * bc.inv_beta + switch_loss_rate(bc, kin.cswitch[c]);
  }
  return p;
}

std::vector<std::string> Beam::electrode_columns() const {
  std::vector<std::string> names;
  for (std::size_t e = 0; e < circuit_.electrodes.size(); ++e) {
    const std::string k = "e" + std::to_string(e + 1) + "_";
    for (const char* n : {"v", "i", "p"})
      names.push_back(k + n);
    if (circuit_.electrodes[e].has_bridge())
      for (const char* n : {"vdc", "pdc", "estore", "pdiode"})
        names.push_back(k + n);
    if (circuit_.electrodes[e].resolved_switch()) names.push_back(k + "isw");
  }
  return names;
}

std::vector<double> Beam::electrode_values(const BeamKinematics& kin, const double* y) const {
  const std::vector<ElectrodeOutput> out = electrode_outputs(kin, y);
  std::vector<double> v;
  for (std::size_t e = 0; e < out.size(); ++e) {
    v.insert(v.end(), {out[e].voltage, out[e].current, out[e].power});
    if (!circuit_.electrodes[e].has_bridge() && !circuit_.electrodes[e].resolved_switch()) continue;
    for (std::size_t c = 0; c < circuits_.size(); ++c) {
      const BeamCircuit& bc = circuits_[c];
      if (bc.electrode != static_cast<int>(e)) continue;
      const double vdc = kin.cvdc[c];
      if (bc.rectifier)
        v.insert(v.end(), {vdc, bc.length * vdc * vdc * bc.inv_beta_load,
                           0.5 * bc.length * bc.gamma * vdc * vdc, bc.length * diode_loss(c, kin)});
      if (bc.resolved()) v.push_back(bc.length * kin.cswitch[c]);
    }
  }
  return v;
}

void Beam::bridge_roots(const BeamKinematics& kin, double* g) const {
  int k = 0;
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    if (!bc.switching()) continue;
    const double v = kin.cvolt[c], lim = kin.cvdc[c] + bc.bridge_drop;
    // A blocking bridge's roots sit a hair (1e-12 of the scale) beyond the threshold, so a
    // bridge that has just stopped conducting, or starts at V = V_dc = 0, is not at a root.
    const double eps = 1e-12 * (1.0 + std::abs(lim));
    const int m = bridge_mode_[c];
    if (bc.shockley) { // smooth: no switchings
      g[k++] = 1.0;
      g[k++] = 1.0;
    } else if (std::abs(m) == 2) {
      // A closed switch opens when its current has rung back to zero (SSHI, half a
      // period) or the electrode is empty (SECE, a quarter period): s j or s V falling
      // through a hair below zero (both start at or above it).
      const double jeps = 1e-12 * (1.0 + bc.switch_omega * std::abs(v));
      const int s = m / 2;
      g[k++] = bc.sshi ? s * kin.cswitch[c] + jeps : s * v + eps;
      // Parallel SSHI on the bridge: V reaching the opposite rail -s (V_dc + 2 V_f) while
      // the loop still rings (series SSHI rings about the rail; on a resistor, no rail).
      g[k++] = bc.sshi && !bc.motion_triggered() ? s * v + lim + eps : 1.0;
    } else if (m == 1 && bc.motion_triggered()) {
      // A motion-triggered switch held off: its clock reaching hold_off re-arms it.
      g[k++] = 1.0;
      g[k++] = kin.chold[c] - bc.hold_off;
    } else if (bc.motion_triggered()) {
      // The extrema of Theta: with Q held, V' = -alpha sqrt(K*) Theta'/l, and V restarts
      // from 0 at each extraction, so each is a maximum of |V|. The root is the mechanical
      // rate, which the extraction's jump of V and Q leaves alone (a root on V V' would
      // sit at 0 right after each extraction and chatter on the integrator's noise).
      // Series SSHI's open electrode likewise; on a resistor, the classic trigger of SSHI
      // at the motion's extrema.
      g[k++] = bc.alpha_sqrt_k * segment_mean_curvature_rate(bc, kin);
      g[k++] = 1.0;
    } else if (bridge_mode_[c] == 0) {
      g[k++] = v - lim - eps;
      g[k++] = v + lim + eps;
    } else {
      g[k++] = kin.cdiode[c];
      g[k++] = 1.0;
    }
  }
}

std::vector<int> Beam::bridge_root_directions() const {
  std::vector<int> d;
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    if (!circuits_[c].switching()) continue;
    if (circuits_[c].shockley)
      d.insert(d.end(), {0, 0});
    else if (std::abs(bridge_mode_[c]) == 2)
      d.insert(d.end(), {-1, -1}); // the closed switch's current (voltage) through 0; the rail
    else if (bridge_mode_[c] == 1 && circuits_[c].motion_triggered())
      d.insert(d.end(), {0, +1}); // the hold-off's clock reaching hold_off
    else if (circuits_[c].motion_triggered())
      d.insert(d.end(), {0, 0}); // Theta at a maximum or a minimum
    else if (bridge_mode_[c] == 0)
      d.insert(d.end(), {+1, -1}); // V rising through V_dc + 2V_f, falling through -(...)
    else
      d.insert(d.end(), {-1, 0}); // the diode current falling through 0
  }
  return d;
}

void Beam::set_bridge_modes(const std::vector<int>& modes) const {
  if (modes.size() != bridge_mode_.size())
    throw std::invalid_argument(fmt::format("set_bridge_modes: {} modes for {} circuits",
                                            modes.size(), bridge_mode_.size()));
  for (std::size_t c = 0; c < modes.size(); ++c)
    if (std::abs(modes[c]) > 2 || (modes[c] != 0 && !circuits_[c].switching()) ||
        (std::abs(modes[c]) == 2 && !circuits_[c].resolved()) ||
        (modes[c] != 0 && circuits_[c].shockley) ||
        (std::abs(modes[c]) == 1 && circuits_[c].motion_triggered() &&
         !(modes[c] == 1 && circuits_[c].held())))
      throw std::invalid_argument(
          fmt::format("set_bridge_modes: mode {} for circuit {}", modes[c], c));
  bridge_mode_ = modes;
}

int Beam::switch_bridges(double t, const int* roots_found, std::vector<double>& y,
                         std::vector<double>& yp, BeamKinematics& kin, double* dissipated) const {
  int k = 0, switched = 0;
  // The circuits whose voltage jumps here: an SSHI inversion, a SECE extraction.
  // 1: the inversion or extraction; 2: V clamped to the rail a bridge conducts on.
  std::vector<char> jump(circuits_.size(), 0);
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    if (!bc.switching()) continue;
    const int r0 = roots_found[k], r1 = roots_found[k + 1];
    k += 2;
    int& m = bridge_mode_[c];
    if (std::abs(m) == 2) {
      if (r0 == 0 && r1 == 0) continue;
      const double v = y[bc.volt], lim = bc.rectifier ? y[bc.vdc] + bc.bridge_drop : 0.0;
      if (bc.motion_triggered() && bc.sshi) {
        // Series SSHI, SSHI on a resistor: the loop's current has rung back to zero (the
        // bridge blocks it in series); its leftover is the root tolerance's.
        open_switch(c, y, dissipated, false);
        m = held_off(bc, y) ? 1 : 0;
      } else if (r0 == 0) {
        // The voltage has rung to the opposite rail before the current ended: the loop's
        // current commutates into the bridge, which conducts from here (SSHI only).
        open_switch(c, y, nullptr, true);
        m = -m / 2;
      } else {
        open_switch(c, y, dissipated, bc.sece);
        m = bc.sece && held_off(bc, y) ? 1 : 0;
        // The flag's motion can carry V past a rail within the on-time (a fast start):
        // the bridge then conducts at once, V clamped to it.
        if (bc.sshi && std::abs(v) > lim) {
          m = v > 0 ? 1 : -1;
          jump[c] = 2;
        }
      }
    } else if (bc.motion_triggered() && m == 1) {
      if (r1 == 0) continue;
      m = 0; // the hold-off is over: armed again
    } else if (bc.motion_triggered()) {
      if (r0 == 0) continue;
      const double v = y[bc.volt];
      // Series SSHI: the bridge conducts only for |V| beyond its rail.
      const bool fires = bc.series ? std::abs(v) > y[bc.vdc] + bc.bridge_drop : v != 0.0;
      if (!fires) continue;
      if (bc.held()) y[bc.ihold] = 0.0; // the hold-off counts from here
      if (!bc.resolved())
        jump[c] = 1, m = bc.held() ? 1 : 0;
      else
        m = v > 0 ? 2 : -2; // close the switch (SECE: the flyback's primary) on the electrode
    } else if (m == 0 && r0 != 0) {
      m = +1;
    } else if (m == 0 && r1 != 0) {
      m = -1;
    } else if (m != 0 && r0 != 0) {
      // The conduction ends at the voltage's extremum: the inversion starts.
      if (bc.sshi && bc.resolved())
        m *= 2;
      else if (bc.sshi)
        m = 0, jump[c] = 1;
      else
        m = 0;
    } else {
      continue;
    }
    ++switched;
  }
  if (switched == 0) return 0;
  if (std::find_if(jump.begin(), jump.end(), [](char j) { return j != 0; }) != jump.end())
    jump_voltages(t, jump, y, yp, kin, dissipated);
  // Consistent state in the new modes: the mechanical state and every voltage are
  // continuous; a bridge that starts to conduct has its V pinned to +-(V_dc + 2 V_f) (it
  // is there to the root tolerance), and the circuit derivatives follow its equations.
  evaluate(t, y.data(), kin);
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    if (!bc.switching()) continue;
    if (bc.shockley) continue; // no switching: IDA's own state is consistent
    const int mode = bridge_mode_[c];
    const int m = conduction(bc, mode);
    const double vdc = bc.rectifier ? y[bc.vdc] : 0.0;
    const double th = bc.alpha_sqrt_k * segment_mean_curvature_rate(bc, kin);
    if (bc.held()) yp[bc.ihold] = 1.0;
    if (bc.resolved()) {
      const bool closed = std::abs(mode) == 2;
      if (!closed) y[bc.isw] = 0.0;
      yp[bc.isw] = closed ? switch_drive(bc, y[bc.volt] - switch_rail(bc, mode, vdc), y[bc.isw]) : 0.0;
    }
    const double j = bc.resolved() ? y[bc.isw] : 0.0;
    if (bc.ac) {
      yp[bc.q] = -y[bc.volt] * bc.inv_beta - j;
    } else if (m == 0) {
      yp[bc.q] = -j;
      yp[bc.vdc] = (bridge_sign(bc, mode) * j - vdc * bc.inv_beta_load) / bc.gamma;
    } else {
      const double v = m * (vdc + bc.bridge_drop);
      y[bc.volt] = v;
      y[bc.q] = v + bc.alpha_sqrt_k * segment_mean_curvature(bc, kin);
      yp[bc.vdc] = -(vdc * bc.inv_beta_load + m * th) / (1.0 + bc.gamma);
      yp[bc.q] = th + m * yp[bc.vdc];
    }
  }
  return switched;
}

void Beam::open_switch(int c, std::vector<double>& y, double* dissipated,
                       bool into_storage) const {
  const BeamCircuit& bc = circuits_[c];
  const double j = y[bc.isw];
  const double e_loop = switch_energy(bc, j);
  if (into_storage) {
    // SECE: the flyback's secondary moves the primary's energy l j^2 / (2 omega^2) into
    // C_s; SSHI at the rail: the loop's current goes on through the bridge into C_s.
    y[bc.vdc] = std::sqrt(y[bc.vdc] * y[bc.vdc] + 2.0 * e_loop / (bc.gamma * bc.length));
  } else if (dissipated) {
    *dissipated += e_loop; // the root tolerance's leftover ringing, lost in the loop
  }
  y[bc.isw] = 0.0;
}

void Beam::jump_voltages(double t, const std::vector<char>& jump, std::vector<double>& y,
                         std::vector<double>& yp, BeamKinematics& kin, double* dissipated) const {
  evaluate(t, y.data(), kin);
  double lost = 0.0;
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    if (!jump[c]) continue;
    const BeamCircuit& bc = circuits_[c];
    const double v0 = y[bc.volt];
    double v1 = 0.0;
    if (jump[c] == 2) {
      // Clamped to the rail the bridge conducts on: the excess charge's energy is lost.
      v1 = bridge_mode_[c] * (y[bc.vdc] + bc.bridge_drop);
      lost += 0.5 * bc.length * (v0 * v0 - v1 * v1);
    } else if (bc.series) {
      // Through the loop and the bridge for half a ringing period about the rail V_r: the
      // loop sees C_e and C_s in series, V - V_r -> -gamma (V - V_r), and the charge it
      // moves raises V_dc; the loop and the diodes' drop take the rest of the energy.
      const double s = v0 > 0 ? 1.0 : -1.0, vdc0 = y[bc.vdc];
      const double d0 = v0 - s * (vdc0 + bc.bridge_drop);
      const double q = (1.0 + bc.inversion) * d0 / (1.0 + 1.0 / bc.gamma);
      v1 = v0 - q;
      y[bc.vdc] = vdc0 + s * q / bc.gamma;
      lost += 0.5 * bc.length * (v0 * v0 - v1 * v1 + bc.gamma * (vdc0 * vdc0 - y[bc.vdc] * y[bc.vdc]));
    } else if (bc.sshi) {
      // Through the switch and its inductor for half a ringing period: V -> -gamma V, the
      // rest of the electrode's energy lost in the loop.
      v1 = -bc.inversion * v0;
      lost += 0.5 * bc.length * (v0 * v0 - v1 * v1);
    } else {
      // An ideal flyback moves the electrode's energy l V^2/2 into C_s = gamma l.
      y[bc.vdc] = std::sqrt(y[bc.vdc] * y[bc.vdc] + v0 * v0 / bc.gamma);
    }
    y[bc.volt] = v1;
    y[bc.q] = v1 + bc.alpha_sqrt_k * segment_mean_curvature(bc, kin);
  }
  if (dissipated) *dissipated += lost;
  // The voltage's jump changes the moment on the span: the tension and the accelerations
  // jump with it (positions and velocities do not).
  solve_tension(t, y, kin);
  evaluate(t, y.data(), kin);
  mechanical_rates(kin, y, yp);
}

std::vector<Beam::ElectrodeOutput> Beam::electrode_outputs(const BeamKinematics& kin,
                                                           const double*) const {
  std::vector<ElectrodeOutput> out(circuit_.electrodes.size());
  std::vector<double> len(out.size(), 0.0);
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    if (bc.electrode < 0) continue;
    ElectrodeOutput& o = out[bc.electrode];
    // the current out of the electrode: the resistor's, or the bridge's (signed)
    const double v = kin.cvolt[c];
    const double i = bc.shockley    ? bc.length * shockley_current(bc, v, kin.cvdc[c])
                     : bc.rectifier ? bc.length * bridge_sign(bc, bridge_mode_[c]) * kin.cdiode[c]
                                    : bc.length * v * bc.inv_beta;
    o.current += i;
    o.power += v * i;
    o.voltage += bc.length * v * v;
    len[bc.electrode] += bc.length;
    if (bc.segment) o.voltage = v; // one voltage: no rms
  }
  for (std::size_t e = 0; e < out.size(); ++e)
    if (circuit_.electrodes[e].kind == ElectrodeKind::Continuous && len[e] > 0)
      out[e].voltage = std::sqrt(out[e].voltage / len[e]);
  return out;
}

double Beam::damping_power(const BeamKinematics& kin) const {
  if (flag_.damping <= 0) return 0.0;
  double p = 0.0;
  for (int i = 0; i < layout_.n_curv; ++i)
    p += curv_[i].weight * kin.rate[i] * kin.rate[i];
  return flag_.damping * p;
}

double Beam::constraint_error(const BeamKinematics& kin) const {
  double e = 0.0;
  for (const Vec2& t : kin.tangent)
    e = std::max(e, std::abs(t.norm() - 1.0));
  return e;
}

namespace {
// Linear interpolation of node values at s (nodes at k/N).
double at_s(const std::vector<double>& f, double s) {
  const int n = static_cast<int>(f.size()) - 1;
  const double u = s * n;
  const int k = std::min(n - 1, std::max(0, static_cast<int>(std::floor(u))));
  const double w = u - k;
  return (1.0 - w) * f[k] + w * f[k + 1];
}
} // namespace

FieldSnapshot Beam::snapshot(const BeamKinematics& kin, const double* y) const {
  FieldSnapshot s;
  s.t = kin.t;
  const int nn = n_ + 1;
  s.x.resize(nn);
  s.y.resize(nn);
  s.v.assign(nn, 0.0);
  s.curvature.assign(nn, 0.0);
  for (int k = 0; k < nn; ++k) {
    s.x[k] = kin.X[k].x();
    s.y[k] = kin.X[k].y();
  }
  for (int i = 0; i < layout_.n_curv; ++i) {
    s.curvature[curv_[i].node] = kin.lambda[i];
    s.v[curv_[i].node] = kin.volt[i];
  }
  s.tension.assign(y + layout_.sigma, y + layout_.sigma + n_);
  return s;
}

Sample Beam::diagnostics(const BeamKinematics& kin, const double* y) const {
  const BeamLayout& L = layout_;
  Sample out;
  out.t = kin.t;
  const FieldSnapshot f = snapshot(kin, y);
  if (flag_.ends == Ends::PinnedPinned) {
    out.tip_x = at_s(f.x, 0.5);
    out.tip_y = at_s(f.y, 0.5);
  } else {
    out.tip_x = kin.X[tip_node_].x();
    out.tip_y = kin.X[tip_node_].y();
  }
  out.mid_y = at_s(f.y, 0.5);
  out.mid_v = at_s(f.v, 0.5);
  const double inv_m = 1.0 / flag_.mass_ratio;
  double kinetic = 0.0, gravity = 0.0;
  for (int k = 0; k <= n_; ++k)
    for (int a = 0; a < 2; ++a) {
      if (dof_[2 * k + a] < 0) continue;
      const double m = node_weight(k) * inv_m;
      kinetic += 0.5 * m * kin.V[k][a] * kin.V[k][a];
      gravity -= m * flag_.froude * flag_.gravity_direction[a] * kin.X[k][a];
    }
  double bending = 0.0, elec = 0.0;
  const double omega0_sq = circuit_.omega0 * circuit_.omega0;
  for (int i = 0; i < L.n_curv; ++i) {
    const double w = curv_[i].weight;
    bending += 0.5 * w * flag_.stiffness * kin.lambda[i] * kin.lambda[i];
    if (L.circuit && !L.electrodes) {
      const double phi = L.inductor ? y[L.phi + i] : 0.0;
      elec += 0.5 * w * (kin.volt[i] * kin.volt[i] + omega0_sq * phi * phi);
    }
  }
  if (L.electrodes)
    for (std::size_t c = 0; c < circuits_.size(); ++c) {
      const BeamCircuit& bc = circuits_[c];
      const double phi = bc.inductor ? y[bc.phi] : 0.0;
      elec += 0.5 * bc.length *
              (kin.cvolt[c] * kin.cvolt[c] + bc.omega0_sq * phi * phi + bc.gamma * kin.cvdc[c] * kin.cvdc[c]) +
          switch_energy(bc, kin.cswitch[c]);
    }
  out.e_mech = kinetic + bending + gravity;
  out.e_elec = elec;
  out.power = resistor_power(kin);
  out.constraint_err = constraint_error(kin);
  return out;
}

std::vector<double> Beam::differential_mask() const {
  const BeamLayout& L = layout_;
  std::vector<double> id(L.size, 1.0);
  for (int j = 0; j < n_; ++j)
    id[L.sigma + j] = id[L.mu + j] = 0.0;
  for (int k = 0; k < L.n_segment; ++k)
    id[L.volt + k] = 0.0;
  return id;
}

void Beam::consistent_state(double t, std::vector<Vec2> X, std::vector<Vec2> V,
                            const std::vector<double>& volt, const std::vector<double>& phi,
                            std::vector<double>& y, std::vector<double>& yp) const {
  const BeamLayout& L = layout_;
  const int nn = n_ + 1;
  if (static_cast<int>(X.size()) != nn || static_cast<int>(V.size()) != nn)
    throw std::invalid_argument("consistent_state: X and V need N+1 nodes");
  for (int k = 0; k < nn; ++k)
    for (int a = 0; a < 2; ++a)
      if (dof_[2 * k + a] < 0) {
        double acc;
        held_motion(k, a, t, X[k][a], V[k][a], acc);
      }
  project_onto_constraints(X, V);

  y.assign(L.size, 0.0);
  yp.assign(L.size, 0.0);
  for (int k = 0; k < nn; ++k)
    for (int a = 0; a < 2; ++a) {
      const int f = dof_[2 * k + a];
      if (f < 0) continue;
      y[L.x + f] = X[k][a];
      y[L.v + f] = V[k][a];
    }
  BeamKinematics kin;
  evaluate(t, y.data(), kin); // sigma = 0 here: curvature and geometry only
  if ((!volt.empty() && static_cast<int>(volt.size()) != L.n_circ) ||
      (!phi.empty() && static_cast<int>(phi.size()) != L.n_circ))
    throw std::invalid_argument("consistent_state: volt and phi need one value per circuit");
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    const double v = volt.empty() ? 0.0 : volt[c];
    if (bc.segment) {
      y[bc.volt] = v;
      y[bc.q] = v + bc.alpha_sqrt_k * segment_mean_curvature(bc, kin);
    } else {
      y[bc.q] = v + bc.alpha_sqrt_k * kin.lambda[bc.taps[0].node];
    }
    if (bc.inductor) y[bc.phi] = phi.empty() ? 0.0 : phi[c];
  }
  solve_tension(t, y, kin);
  // y' consistent with the residual: X' = V, V' from the force balance, circuit ODEs.
  evaluate(t, y.data(), kin);
  mechanical_rates(kin, y, yp);
  for (std::size_t c = 0; c < circuits_.size(); ++c) {
    const BeamCircuit& bc = circuits_[c];
    const double ph = bc.inductor ? y[bc.phi] : 0.0;
    if (bc.ac) bridge_mode_[c] = 0; // the switch starts open
    if (bc.held()) yp[bc.ihold] = 1.0;  // and armed: its clock from 0
    if (bc.rectifier) { // starts blocking with C_s empty: no current, V_dc' = 0
      bridge_mode_[c] = 0;
      yp[bc.q] = 0.0;
      yp[bc.vdc] = -y[bc.vdc] * bc.inv_beta_load / bc.gamma;
      continue;
    }
    yp[bc.q] = -kin.cvolt[c] / bc.beta - bc.omega0_sq * ph;
    if (bc.inductor) yp[bc.phi] = kin.cvolt[c];
  }
}

void Beam::mechanical_rates(const BeamKinematics& kin, const std::vector<double>& y,
                            std::vector<double>& yp) const {
  const BeamLayout& L = layout_;
  const int nn = n_ + 1;
  const double m = flag_.mass_ratio;
  for (int k = 0; k < nn; ++k)
    for (int a = 0; a < 2; ++a) {
      const int f = dof_[2 * k + a];
      if (f < 0) continue;
      yp[L.x + f] = y[L.v + f];
      yp[L.v + f] = m * kin.force[k][a] / node_weight(k) +
                    flag_.froude * flag_.gravity_direction[a] - m * (load_ ? kin.load[k][a] : 0.0);
    }
}

void Beam::solve_tension(double t, std::vector<double>& y, BeamKinematics& kin) const {
  // Acceleration-level constraint t_j . (A_{j+1} - A_j) + |V_{j+1} - V_j|^2 / ds = 0 with
  // A = A0 + S sigma (A0: acceleration at sigma = 0), which is linear and tridiagonal in sigma.
  const BeamLayout& L = layout_;
  const int nn = n_ + 1;
  for (int j = 0; j < n_; ++j)
    y[L.sigma + j] = 0.0;
  evaluate(t, y.data(), kin);
  const double m = flag_.mass_ratio;
  std::vector<Vec2> A0(nn, Vec2::Zero());
  std::vector<std::array<bool, 2>> is_free(nn);
  for (int k = 0; k < nn; ++k)
    for (int a = 0; a < 2; ++a) {
      is_free[k][a] = dof_[2 * k + a] >= 0;
      if (is_free[k][a]) {
        A0[k][a] = m * kin.force[k][a] / node_weight(k) +
                   flag_.froude * flag_.gravity_direction[a] - m * (load_ ? kin.load[k][a] : 0.0);
      } else {
        double pos, vel;
        held_motion(k, a, t, pos, vel, A0[k][a]);
      }
    }
  // Acceleration of node k per unit sigma_j (free components only).
  auto dA = [&](int k, int j) -> Vec2 {
    Vec2 d = Vec2::Zero();
    if (j == k)
      d = kin.tangent[j];
    else if (j == k - 1)
      d = -kin.tangent[j];
    else
      return d;
    for (int a = 0; a < 2; ++a)
      d[a] = is_free[k][a] ? m * d[a] / node_weight(k) : 0.0;
    return d;
  };
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs(n_);
  for (int j = 0; j < n_; ++j) {
    const Vec2& tj = kin.tangent[j];
    const Vec2 dv = kin.V[j + 1] - kin.V[j];
    rhs[j] = -tj.dot(A0[j + 1] - A0[j]) - dv.squaredNorm() / ds_;
    for (int jj = std::max(0, j - 1); jj <= std::min(n_ - 1, j + 1); ++jj) {
      const double c = tj.dot(dA(j + 1, jj) - dA(j, jj));
      if (c != 0.0) trip.emplace_back(j, jj, c);
    }
  }
  Eigen::SparseMatrix<double> Mt(n_, n_);
  Mt.setFromTriplets(trip.begin(), trip.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(Mt);
  if (lu.info() != Eigen::Success)
    throw std::runtime_error("consistent initial state: the tension system is singular");
  const Eigen::VectorXd sig = lu.solve(rhs);
  for (int j = 0; j < n_; ++j)
    y[L.sigma + j] = sig[j];
}

void Beam::project_onto_constraints(std::vector<Vec2>& X, std::vector<Vec2>& V) const {
  // Minimum-norm corrections of the free components: dX = G^T l with G G^T l = -g
  // (Newton, for positions) and dV = G^T l with G G^T l = -G V (velocities).
  const int nn = n_ + 1;
  const BeamLayout& L = layout_;
  auto build_G = [&](const std::vector<Vec2>& Xc) {
    std::vector<Eigen::Triplet<double>> trip;
    for (int j = 0; j < n_; ++j) {
      const Vec2 t = (Xc[j + 1] - Xc[j]) / ds_;
      for (int a = 0; a < 2; ++a) {
        const int f1 = dof_[2 * (j + 1) + a], f0 = dof_[2 * j + a];
        if (f1 >= 0) trip.emplace_back(j, f1, t[a]);
        if (f0 >= 0) trip.emplace_back(j, f0, -t[a]);
      }
    }
    Eigen::SparseMatrix<double> G(n_, L.n_free);
    G.setFromTriplets(trip.begin(), trip.end());
    return G;
  };
  auto apply = [&](std::vector<Vec2>& Z, const Eigen::VectorXd& dz) {
    for (int k = 0; k < nn; ++k)
      for (int a = 0; a < 2; ++a) {
        const int f = dof_[2 * k + a];
        if (f >= 0) Z[k][a] += dz[f];
      }
  };
  auto min_norm_step = [&](const Eigen::SparseMatrix<double>& G, const Eigen::VectorXd& r) {
    Eigen::SparseMatrix<double> GGt = G * G.transpose();
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(GGt);
    if (lu.info() != Eigen::Success)
      throw std::runtime_error("initial state: the constraint Jacobian is rank deficient");
    return Eigen::VectorXd(G.transpose() * lu.solve(r));
  };
  auto stretch = [&](const std::vector<Vec2>& Xc, Eigen::VectorXd& g) {
    double e = 0.0;
    for (int j = 0; j < n_; ++j) {
      g[j] = 0.5 * ((Xc[j + 1] - Xc[j]).squaredNorm() / ds_ - ds_);
      e = std::max(e, std::abs((Xc[j + 1] - Xc[j]).norm() / ds_ - 1.0));
    }
    return e;
  };
  Eigen::VectorXd g(n_);
  double err = stretch(X, g);
  for (int it = 0; it < 50 && err > 1e-13; ++it) {
    apply(X, min_norm_step(build_G(X), -g));
    err = stretch(X, g);
  }
  if (err > 1e-10) // round-off of |X_{j+1} - X_j| / ds is ~1e-15 N; anything more is a bad shape
    throw std::runtime_error(
        fmt::format("initial state: cannot make the shape inextensible (max stretch {:.3g})", err));
  const Eigen::SparseMatrix<double> G = build_G(X);
  Eigen::VectorXd gv(n_);
  for (int j = 0; j < n_; ++j)
    gv[j] = ((X[j + 1] - X[j]) / ds_).dot(V[j + 1] - V[j]);
  if (gv.cwiseAbs().maxCoeff() > 0.0) apply(V, min_norm_step(G, -gv));
}

} // namespace piezoflag
