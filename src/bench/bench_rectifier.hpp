#pragma once
/// \file bench_rectifier.hpp
/// `piezoflag bench rectifier`: what a diode bridge with its storage capacitor costs
/// against the RC circuit of the same scene, side by side in one process: the forced-heave
/// cantilever (one segment electrode over the whole flag, omega = 10, the bridge at its
/// optimum DC load), and with --flow the section 4 flag in a flow on a coarse grid (one
/// segment on the downstream half). Wall seconds (the best of --repeat alternating runs),
/// IDA steps, residual and Jacobian evaluations, switchings, and their ratios; the last
/// line `rectifier_over_rc_residuals R` (the heave scene). --interface sshi or sece runs
/// that interface in place of the plain bridge (lines `sshi_over_rc_...`).

#include <string>

namespace piezoflag {

struct RectifierBenchOptions {
  double t_end = 12.0;     ///< the heave scene's run time (omega = 10: 19 periods)
  int n_segments = 30;     ///< the heave scene's N
  int repeat = 3;          ///< alternating RC / rectifier runs; the best wall time is kept
  bool flow = false;       ///< also the flag in a flow
  double flow_t_end = 1.0; ///< the flow scene's run time
  /// The bridge's interface against the RC run: "rectifier", "sshi" (gamma = 0.8) or
  /// "sece", each at its optimum load with the same ripple.
  std::string interface = "rectifier";
  /// sshi, sece: the switch's on-time (0 = the instantaneous jump).
  double switching_time = 0.0;
};

int bench_rectifier(const RectifierBenchOptions& opt);

} // namespace piezoflag
