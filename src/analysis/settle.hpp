#pragma once
/// \file settle.hpp
/// Whether a flag's statistics have settled: the test a run that stops when settled
/// (run.until = "settled") applies as it goes, and that a sweep's table reports.
///
/// The last 2 N cycles of the tip (cut at the upward crossings of the record's late mean)
/// make two windows of N cycles. Each window gives omega, the tip's p2p and mean, and Cp
/// (the resistor work's rate), each with its standard error over the window's cycles, and
/// its response mode (classify_mode). The statistics have settled when the windows agree
/// in mode and, for every quantity, their difference is within the larger of a drift
/// tolerance (relative to the later window's value; to its p2p for the mean) and z
/// standard errors of the difference. A periodic limit cycle repeats its cycles to the
/// sampling error, so there the tolerance decides; an irregular state has settled when its
/// statistics are stationary, which the standard errors (large for such a state) measure.
/// An irregular state's windows hold `irregular_factor` N cycles each, since N irregular
/// cycles estimate their own spread poorly. A still tip (p2p below the mode rule's
/// flutter threshold) compares two windows of `still_span` time units: mean and p2p within
/// the tolerance in units of the flag length.

#include <span>
#include <string>

namespace piezoflag::analysis {

/// The test's settings (run.settle_periods, run.settle_tolerance; the rest fixed here).
struct SettleOptions {
  int periods = 3;             ///< N: cycles in each window
  double tolerance = 0.005;    ///< drift allowed beyond the sampling error, relative
  double z = 2.0;              ///< the sampling allowance, in standard errors of the difference
  int irregular_factor = 2;    ///< an irregular state's windows hold this many times N cycles
  double still_span = 10.0;    ///< a still tip: each window's span (time units)
};

/// One window's statistics (standard errors over its cycles; 0 for a still tip's window).
struct WindowStats {
  double t_begin = 0, t_end = 0;
  int cycles = 0;
  double omega = 0, omega_se = 0;
  double p2p = 0, p2p_se = 0;   ///< mean of the cycles' p2p (a still tip: max - min)
  double mean = 0, mean_se = 0; ///< the tip's time mean, absolute
  double cp = 0, cp_se = 0;     ///< the resistor work's mean rate
  std::string mode;
};

/// The verdict on a record.
struct SettleVerdict {
  bool settled = false;
  /// "periodic", "irregular" or "still" (the later window's state); "" when the record is
  /// too short to judge.
  std::string state;
  std::string reason; ///< one line: what decided, with the numbers
  WindowStats earlier, later;
  double t_begin() const { return earlier.t_begin; } ///< the two windows' span
  double t_end() const { return later.t_end; }
};

/// The verdict on times t, tip lateral position tip_y and cumulative resistor work w_r
/// (all the same size, t strictly increasing); rest_y is the tip's rest position (for the
/// mode rule). Throws std::invalid_argument on sizes or options out of range (periods >= 2,
/// tolerance in (0, 1), z >= 0, irregular_factor >= 1, still_span > 0).
SettleVerdict judge_settled(std::span<const double> t, std::span<const double> tip_y,
                            std::span<const double> w_r, double rest_y,
                            const SettleOptions& opt = {});

} // namespace piezoflag::analysis
