#pragma once
/// \file beam.hpp
/// The semi-discrete inextensible piezoelectric beam (docs/theory.md "Discretization of the flag").
///
/// Nodes X_k, k = 0..N at s_k = k ds (ds = 1/N), lumped masses w_k/m* (w_k = ds inside,
/// ds/2 at the ends). Segment j joins nodes j and j+1; its constraint
///     g_j = (|X_{j+1} - X_j|^2 - ds^2) / (2 ds) = 0
/// carries the tension sigma_j. Curvature lives at the interior nodes and at a clamped
/// node ("curvature nodes" i, weight w_i):
///     Lambda_i = c_i cross(A_i, B_i) / ds^3,
/// A_i = X_k - X_{k-1}, B_i = X_{k+1} - X_k (c_i = 1, w_i = ds); at a clamp the missing
/// side is ds * (clamp tangent) and c_i = 2, w_i = ds/2 (the second-order ghost-node clamp).
/// Forces are the exact gradient of the discrete energy
///     U = sum_i w_i (K* Lambda_i^2 / 2 - alpha sqrt(K*) v_i Lambda_i)   (v held fixed),
/// so the semi-discrete system keeps the energy identity of the continuous model exactly.
/// Circuit per curvature node: Q_i = v_i + alpha sqrt(K*) Lambda_i,
///     dQ_i/dt = -v_i/beta - omega0^2 phi_i,  dphi_i/dt = v_i.
///
/// The DAE vector (index 2, Gear–Gupta–Leimkuhler form) is laid out as
///     [ X_free | V_free | sigma (N) | mu (N) | Q (n_circ) | phi (RLC circuits) | V_seg ]
/// with residuals
///     X' - V + G^T mu = 0,   V'/m* - F/w = 0,   g(X) = 0,   G(X) V = 0,
///     Q' + v/beta + omega0^2 phi = 0,   phi' - v = 0.
///
/// Circuits (docs/circuits.md): the [circuit] shorthand has one per curvature node (the
/// layout above with n_circ = n_curv). [[electrode]] tables give circuits of two kinds,
/// each touching curvature nodes i through "taps" of weight omega_i = |cell_i ∩ span|
/// (cell_i: the node's share of arc length, of length w_i):
///  continuous  one circuit per tapped node, v = Q - alpha sqrt(K*) Lambda_i, length omega_i;
///  segment     one circuit per electrode with an algebraic unknown V (the V_seg block),
///              V - Q + alpha sqrt(K*) Theta / l = 0, Theta = sum_i omega_i Lambda_i (the
///              discrete curvature integral over the span), l = s1 - s0; Q is the charge
///              per unit length of electrode.
/// The energy is U = sum_i w_i K* Lambda_i^2 / 2 - sum_c alpha sqrt(K*) v_c sum_taps omega
/// Lambda (v held), so M_i = K* Lambda_i - sum_taps alpha sqrt(K*) v_c omega / w_i, and
/// e_elec = sum_c l_c (v_c^2 + omega0^2 phi_c^2) / 2, P_r = sum_c l_c v_c^2 / beta_c.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "piezoflag/params.hpp"
#include "piezoflag/results.hpp"

namespace piezoflag {

using Vec2 = Eigen::Vector2d;

class SparsePattern;

/// External load per unit length on every node (the fluid's F); the beam feels -F.
/// Empty function = no load (vacuum): the beam then evaluates nothing for it.
using BeamLoad = std::function<void(double t, const std::vector<Vec2>& X,
                                    const std::vector<Vec2>& V, std::vector<Vec2>& F)>;

/// Offsets of the blocks of the DAE vector.
struct BeamLayout {
  int n_free = 0; ///< free position components
  int x = 0, v = 0, sigma = 0, mu = 0, q = 0, phi = 0;
  int volt = 0; ///< first segment-electrode voltage (algebraic)
  int vdc = 0;  ///< first rectifier's storage-capacitor voltage
  int n_rectifier = 0; ///< segment electrodes that feed a diode bridge
  int n_switching = 0; ///< circuits with modes and roots: the bridges and the SSHIs on a resistor
  int isw = 0;         ///< first resolved switching loop's current
  int n_switch = 0;    ///< SSHI/SECE electrodes with a resolved switching loop
  int ihold = 0;       ///< first trigger's clock (hold_off > 0)
  int n_hold = 0;      ///< motion-triggered switches with a hold-off
  int size = 0;
  int n_seg = 0, n_curv = 0;
  int n_circ = 0;     ///< circuits (charge unknowns); n_curv for the [circuit] shorthand
  int n_inductor = 0; ///< circuits with an inductor (flux unknowns)
  int n_segment = 0;  ///< segment electrodes (voltage unknowns)
  bool circuit = false, inductor = false;
  bool electrodes = false; ///< circuits come from [[electrode]] tables
};

/// One circuit of the DAE (see the file comment).
struct BeamCircuit {
  struct Tap {
    int node = 0;        ///< curvature index
    double weight = 0;   ///< omega: the overlap of the node's cell with the span
    double share = 0;    ///< omega / w_i (1 exactly for a fully covered cell)
  };
  int electrode = -1;    ///< index into CircuitParams::electrodes, -1 = the shorthand
  bool segment = false;
  double alpha = 0, alpha_sqrt_k = 0; ///< alpha and alpha sqrt(K*)
  double beta = 1, inv_beta = 1, omega0_sq = 0;
  bool inductor = false;
  double length = 0;     ///< l: capacitance weight of the circuit's energy and power
  std::vector<Tap> taps;
  int q = -1, phi = -1, volt = -1; ///< indices into the DAE vector (-1 = none)
  /// A diode bridge charging C_s = gamma C_e that feeds R_L (segment only): the bridge's
  /// DC voltage V_dc at index vdc; bridge_drop = the forward drop of the two conducting diodes.
  bool rectifier = false;
  double gamma = 0, inv_beta_load = 0, bridge_drop = 0;
  /// The bridge's interface: sshi inverts V to -inversion V when a conduction ends (the
  /// voltage's extremum); sece never conducts, and at each extremum of V moves the
  /// electrode's energy into C_s and leaves V = 0 (docs/circuits.md).
  /// series: series SSHI, the bridge behind the switching loop (it conducts only while
  /// the switch is closed, and the loop rings about its rail). ac: parallel SSHI on the
  /// resistor inv_beta (no bridge, rectifier false): inverted at each extremum of Theta.
  bool sshi = false, sece = false, series = false, ac = false;
  double inversion = 0;
  int vdc = -1;
  /// A resolved switching loop (switching_time > 0): its current j (per length of
  /// electrode, index isw) while the switch is closed (modes +-2), with
  ///     Q' = -j,   j' = omega_sw^2 V - 2 zeta omega_sw j
  /// (inductance 1/omega_sw^2 and resistance 2 zeta/omega_sw in units of C_e); zeta gives
  /// the inversion's gamma (0 for SECE's lossless primary).
  int isw = -1;
  double switch_omega = 0, switch_zeta = 0;
  /// A bridge of exponential (Shockley) diodes: each path's two diodes in series carry
  /// i = I_s (exp((+-V - V_dc) / u) - 1), u = 2 n V_T; smooth, no modes, no events.
  bool shockley = false;
  double sat_current = 0, diode_u = 0;
  /// A hold-off (hold_off > 0, motion-triggered switches): the time since the last
  /// switching is a state (index ihold, tau' = 1, reset at each closing or jump), and the
  /// trigger is held off (mode 1) until it reaches hold_off.
  int ihold = -1;
  double hold_off = 0;
  bool resolved() const { return isw >= 0; }
  bool held() const { return ihold >= 0; }
  /// Has modes and roots (bridge_mode): a bridge, or an SSHI on its resistor.
  bool switching() const { return rectifier || ac; }
  /// Switched at the extrema of Theta (the driver): SECE, series SSHI, SSHI on a resistor.
  bool motion_triggered() const { return sece || series || ac; }
};

/// Everything derived from (t, y) that residual, Jacobian and diagnostics share.
struct BeamKinematics {
  double t = 0;
  std::vector<Vec2> X, V;                ///< all nodes (held components filled from the motion law)
  std::vector<Vec2> tangent;             ///< t_j = (X_{j+1} - X_j)/ds
  std::vector<double> lambda;            ///< curvature at curvature nodes
  std::vector<std::array<Vec2, 3>> grad; ///< dLambda_i/dX at stencil nodes
  std::vector<double> volt;              ///< v at curvature nodes (the widest tap's circuit; 0 uncovered)
  std::vector<double> cvolt;             ///< v_c per circuit
  std::vector<double> cvdc;              ///< V_dc per circuit (rectifiers; 0 otherwise)
  std::vector<double> cdiode;            ///< current through the conducting diodes (>= 0 in a valid state)
  std::vector<double> cswitch;           ///< a resolved switching loop's current j (0 otherwise)
  std::vector<double> chold;             ///< a hold-off's clock, the time since the last switching (0 otherwise)
  std::vector<double> rate;              ///< dLambda_i/dt = grad Lambda_i . V (used with damping)
  std::vector<double> moment; ///< M_i = K* Lambda_i - alpha sqrt(K*) v_i + eta dLambda_i/dt
  std::vector<double> sigma;  ///< tension per segment (copied from y)
  std::vector<Vec2> force;    ///< internal force (bending + tension) on every node, not per length
  std::vector<Vec2> load;     ///< external load per unit length (zero without a load)
};

class Beam {
public:
  Beam(const FlagParams& flag, const CircuitParams& circuit, BeamLoad load = {});

  const BeamLayout& layout() const { return layout_; }
  int n_segments() const { return n_; }
  double ds() const { return ds_; }
  /// Index into the X_free block of node k, component a (0 = x, 1 = y); -1 if held.
  int free_index(int k, int a) const { return dof_[2 * k + a]; }
  /// Node of curvature node i.
  int curvature_node(int i) const { return curv_[i].node; }
  double curvature_weight(int i) const { return curv_[i].weight; }
  /// Node reported as "tip" (free end; the midpoint for pinned–pinned).
  int tip_node() const { return tip_node_; }

  /// Position, velocity and acceleration of the held component (k, a) at time t.
  void held_motion(int k, int a, double t, double& pos, double& vel, double& acc) const;
  /// Rest-frame position of node k's held component at t = 0 (no heave).
  Vec2 reference_position(int k) const;

  /// Fill kinematics from the DAE vector y at time t (forces included).
  void evaluate(double t, const double* y, BeamKinematics& kin) const;

  /// IDA residual r(t, y, y').
  void residual(double t, const double* y, const double* yp, double* r, BeamKinematics& kin) const;
  /// IDA Jacobian dr/dy + cj dr/dy' into the pattern (same entry sequence every call).
  void jacobian(double t, double cj, const double* y, SparsePattern& J, BeamKinematics& kin) const;

  /// Power into the beam from the moving held ends and the external load (w_in rate).
  /// The held ends' share is the reaction force times their velocity, and that force holds
  /// the tension, an algebraic unknown that IDA does not error-control: its integral is
  /// only as good as the Newton iteration leaves sigma (docs/convergence.md).
  double input_power(const BeamKinematics& kin) const;
  /// The same work from differential unknowns only: by the free nodes' momentum balance
  /// the held ends' reaction is -sum_free F_k, so their power is d/dt(held_momentum) plus
  /// input_work_rate's held part; w_in(t) = held_momentum |_t0^t + int input_work_rate dt.
  /// V_h . P, P = sum over free components of (w_k / m*) V_k (every held node moves alike).
  double held_momentum(const BeamKinematics& kin) const;
  /// -A_h . P + V_h . sum_free w_k (load_k - g) plus the external load's power on the
  /// free nodes; A_h, V_h the held ends' acceleration and velocity.
  double input_work_rate(const BeamKinematics& kin) const;
  /// Resistor power, integral of v^2/beta ds.
  double resistor_power(const BeamKinematics& kin) const;
  /// Internal damping power, sum_i w_i eta (dLambda_i/dt)^2.
  double damping_power(const BeamKinematics& kin) const;

  /// One time-series row (w_in, w_r left to the integrator).
  Sample diagnostics(const BeamKinematics& kin, const double* y) const;
  /// Field snapshot for fields.h5.
  FieldSnapshot snapshot(const BeamKinematics& kin, const double* y) const;
  /// max_j | |X_{j+1} - X_j| / ds - 1 |
  double constraint_error(const BeamKinematics& kin) const;

  /// Given positions and velocities of all nodes (held ones are overwritten by the motion
  /// law), build a consistent DAE state: velocities projected onto G V = 0, tension from
  /// the acceleration-level constraint, mu = 0, and y' to match (docs/theory.md, IDA).
  void consistent_state(double t, std::vector<Vec2> X, std::vector<Vec2> V,
                        const std::vector<double>& Q, const std::vector<double>& phi,
                        std::vector<double>& y, std::vector<double>& yp) const;

  /// Components of y that are differential (1) or algebraic (0), for IDASetId.
  std::vector<double> differential_mask() const;

  // -- pieces the fixed-step scheme reuses --------------------------------------
  /// Add -dF/d(X, V, sigma, Q) / w (the per-length force Jacobian, sign flipped) at rows
  /// row0 + free index. Velocity entries (damping only) go to columns col_v times v_scale,
  /// so a caller whose V is a function of X (fixed step: V = (X - X_n)/dt) can fold them.
  /// Segment voltages (IDA only) go to column col_volt + segment number.
  void push_force_jacobian(const BeamKinematics& kin, int row0, int col_x, int col_v,
                           double v_scale, int col_sigma, int col_q, SparsePattern& J,
                           int col_volt = -1) const;
  /// Push dg/dX at rows row0.. (N rows) and X columns col_x.
  void push_constraint_jacobian(const BeamKinematics& kin, int row0, int col_x,
                                SparsePattern& J) const;
  /// Push scale * dLambda_i/dX (free components) at row, X columns from col_x.
  void push_voltage_gradient(const BeamKinematics& kin, int i, int row, int col_x, double scale,
                             SparsePattern& J) const;
  /// Segment constraint value g_j.
  double constraint_value(const BeamKinematics& kin, int j) const;
  double node_weight(int k) const { return (k == 0 || k == n_) ? 0.5 * ds_ : ds_; }

  const FlagParams& flag() const { return flag_; }
  const CircuitParams& circuit() const { return circuit_; }
  const std::vector<BeamCircuit>& circuits() const { return circuits_; }
  /// Per-electrode outputs at kin: voltage (V for a segment, the length-weighted rms for
  /// a continuous field), current into the load, power into the load.
  struct ElectrodeOutput {
    double voltage = 0, current = 0, power = 0;
  };
  std::vector<ElectrodeOutput> electrode_outputs(const BeamKinematics& kin, const double* y) const;
  /// Names of the per-electrode time-series columns (after the standard ones) and their
  /// values at kin: e<k>_v, e<k>_i, e<k>_p, and for a rectifier e<k>_vdc, e<k>_pdc (into
  /// R_L), e<k>_estore (in C_s), e<k>_pdiode (diode losses).
  std::vector<std::string> electrode_columns() const;
  std::vector<double> electrode_values(const BeamKinematics& kin, const double* y) const;

  // -- diode bridges (rectifier electrodes) -----------------------------------------
  /// Conduction state of bridge circuit c: 0 blocking, +1 / -1 conducting with V = +-(V_dc +
  /// 2 V_f), +2 / -2 a resolved switch closed on a positive / negative voltage (the bridge
  /// blocking; in series SSHI conducting the loop's current). A motion-triggered switch
  /// (SECE, series SSHI, SSHI on a resistor) is 0 open and armed, 1 open and held off, +-2
  /// closed. Owned by the integrator that drives this beam (it finds the switchings).
  int bridge_mode(int c) const { return bridge_mode_[c]; }
  /// Every circuit's conduction state (0 where it has no bridge), and setting them back: a
  /// restart at an earlier state (the coupling's force iteration, a checkpoint) must
  /// restart in the modes of that state, which (y, y') alone do not say.
  const std::vector<int>& bridge_modes() const { return bridge_mode_; }
  /// Throws std::invalid_argument for a wrong size or a mode outside {-1, 0, 1} (and +-2
  /// for a resolved switch).
  void set_bridge_modes(const std::vector<int>& modes) const;
  /// Root functions of the switchings, two per switching circuit (a blocking bridge: V
  /// reaching +-(V_dc + 2 V_f); a conducting one: its diode current reaching 0, and a
  /// constant; an open switch triggered by the driver: Theta' = 0; a closed one: its
  /// current ringing back to 0).
  int n_roots() const { return 2 * layout_.n_switching; }
  void bridge_roots(const BeamKinematics& kin, double* g) const;
  /// Directions of those roots in the present modes (for IDASetRootDirection).
  std::vector<int> bridge_root_directions() const;
  /// Switch the bridges whose roots were found (IDAGetRootInfo's flags) and make (y, y')
  /// consistent with the new modes at t: the charge pinned to the constraint when a bridge
  /// starts to conduct, the circuit derivatives from the new equations. Returns the number
  /// of bridges switched.
  int switch_bridges(double t, const int* roots_found, std::vector<double>& y,
                     std::vector<double>& yp, BeamKinematics& kin,
                     double* dissipated = nullptr) const;

private:
  struct CurvNode {
    int node = 0;
    std::array<int, 3> stencil{-1, -1, -1}; ///< km, k, kp (-1 = clamp side)
    double weight = 0, factor = 1;
  };

  void build_dofs();
  void build_circuits();
  /// Theta / l of a segment circuit: its taps' curvature integral over its length.
  double segment_mean_curvature(const BeamCircuit& c, const BeamKinematics& kin) const;
  /// The overlap of curvature node i's cell with [s0, s1].
  double cell_overlap(int i, double s0, double s1) const;
  void solve_tension(double t, std::vector<double>& y, BeamKinematics& kin) const;
  /// Open circuit c's closed resolved switch (its current set to 0): the loop's energy
  /// goes into C_s (into_storage: SECE's flyback, SSHI's loop commutating into the bridge)
  /// or to *dissipated (SSHI's leftover at its zero current, the root tolerance's).
  void open_switch(int c, std::vector<double>& y, double* dissipated, bool into_storage) const;
  /// The SSHI inversions and SECE extractions of the circuits marked in `jump` (1), and
  /// the clamps of a voltage past its bridge's rail (2), at t: V and Q set, V_dc raised by
  /// a SECE extraction, the tension and the mechanical rates made consistent; the loss of
  /// each (l (V^2 - V'^2) / 2) added to *dissipated.
  void jump_voltages(double t, const std::vector<char>& jump, std::vector<double>& y,
                     std::vector<double>& yp, BeamKinematics& kin, double* dissipated) const;
  /// X' = V and V' from the force balance of kin (evaluated at y) into yp.
  void mechanical_rates(const BeamKinematics& kin, const std::vector<double>& y,
                        std::vector<double>& yp) const;
  void project_onto_constraints(std::vector<Vec2>& X, std::vector<Vec2>& V) const;
  void compute_curvature(BeamKinematics& kin) const;
  void compute_forces(BeamKinematics& kin, const double* y) const;
  double sqrtK() const;

  FlagParams flag_;
  CircuitParams circuit_;
  BeamLoad load_;
  int n_ = 0;
  double ds_ = 0;
  std::vector<int> dof_; ///< 2(N+1) entries: free index or -1
  std::vector<CurvNode> curv_;
  std::vector<int> curv_of_node_; ///< node -> curvature index or -1
  std::vector<BeamCircuit> circuits_;
  /// Per curvature node: (circuit, tap index) of every circuit tapping it.
  std::vector<std::vector<std::pair<int, int>>> taps_of_;
  std::vector<double> kc_; ///< per curvature node: dM_i/dLambda_i at fixed charges
  mutable std::vector<int> bridge_mode_; ///< per circuit (see bridge_mode)
  /// Theta'/l of a segment circuit from the node velocities.
  double segment_mean_curvature_rate(const BeamCircuit& c, const BeamKinematics& kin) const;
  /// The current through a conducting bridge's diodes (s I, >= 0 while it conducts).
  double diode_current(int c, const BeamKinematics& kin) const;
  /// The diodes' loss per length of electrode: 2 V_f s I (ideal), the paths' drops times
  /// their currents (Shockley).
  double diode_loss(int c, const BeamKinematics& kin) const;
  int held_node_ = -1;            ///< the clamped/pinned node (heave applies), -1 none
  int roller_node_ = -1;          ///< pinned–pinned sliding end (y held, x free)
  Vec2 clamp_tangent_{1.0, 0.0};
  bool clamped_ = false;
  int tip_node_ = 0;
  BeamLayout layout_;
};

} // namespace piezoflag
