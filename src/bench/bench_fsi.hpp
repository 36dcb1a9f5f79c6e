#pragma once
/// \file bench_fsi.hpp
/// `piezoflag bench fsi`: the paper's inverted piezoelectric flag (Re 200, m* = 1,
/// K* = 0.25, alpha = 0.9, beta = 0.3, omega0 = 0) at its resolution (h = 0.011 near the
/// flag, N = 150). A spin-up to the saturated flutter writes a checkpoint; from it the run
/// continues over a measuring window at the CFL-limited step, and (with --reference) again
/// at the paper's fixed dt = 2e-4, side by side: frequency, amplitude, Cp and their
/// differences, wall seconds per flutter period, fluid steps per time unit, structure
/// substeps per fluid step; last line `fluid_steps_ratio_vs_paper R` (5000 / ours).
///
/// With `--grids` it measures grids instead of steps: every setting (`paper:H`, the paper's
/// grid family at spacing H with Peskin's kernel and ds/h = 0.66, or `fitted:H`, the
/// fitted block with the quadratic B-spline and ds = h, or `retracted:H`, that with the flag's
/// points held back from its edges as in the fitted example) spins up and measures its own
/// window, and the work–precision table puts each setting's cost beside its error against
/// the Richardson value in h (the grid error is what limits a coupled run's accuracy).

#include <optional>
#include <string>
#include <vector>

#include "piezoflag/params.hpp"

namespace piezoflag {

struct FsiBenchOptions {
  double spinup = 20.0;   ///< time to the saturated state (the checkpoint)
  double window = 10.0;   ///< measuring window after the checkpoint (>= one period, ~8.3)
  bool reference = false; ///< also run the window at the paper's dt = 2e-4 (7-10x longer)
  double h = 0.011;       ///< grid spacing near the flag
  int n_segments = 150;
  /// fluid.cfl of our windows (the spin-up runs at the first); the last line reports the
  /// last one.
  std::vector<double> cfl{0.5, 0.8};
  /// > 1: one more window at the last CFL with coupling.max_iterations = this (the
  /// structure–force iteration), for its cost and its effect side by side.
  int iterations = 0;
  /// Grid settings ("paper:H", "fitted:H" or "retracted:H"); when given, the CFL list's first value is
  /// every setting's step and the CFL windows are not run.
  std::vector<std::string> grids;
};

/// One grid setting of `bench fsi --grids`.
struct GridSetting {
  std::string family; ///< "paper", "fitted" or "retracted"
  double h = 0;
  double max_stretch = NavierStokesParams{}.max_stretch; ///< fluid.max_stretch of the outer grid
  /// The family with its stretching bound when that is not the default ("fitted:1.2"):
  /// the settings a Richardson estimate groups.
  std::string label() const;
};

/// Parses "paper:H", "fitted:H" or "retracted:H", optionally ":S" (H in [0.004, 0.1], S in (1, 1.25]);
/// InputError naming the setting and what is allowed otherwise.
GridSetting parse_grid_setting(const std::string& spec);

int bench_fsi(const FsiBenchOptions& opt);

/// What the accuracy column measures each setting against, for one quantity.
struct AccuracyReference {
  double value = 0;
  /// "Richardson in the CFL" (three or more CFL settings converging monotonically: the
  /// step error of a CFL-controlled run is a power of the CFL), "dt 2e-4" (the paper's
  /// step, with --reference), or "finest setting" (the smallest CFL) when neither applies.
  std::string source;
  /// The Richardson value's error band (Roache's GCI times |f1|), when it is one.
  std::optional<double> band;
};

/// The reference of one quantity from the plain windows' values at their CFL numbers (any
/// order) and the dt = 2e-4 window's value when there is one: Richardson from the three
/// smallest CFLs when they converge monotonically with an order between 0.5 and 4, else
/// the reference run, else the smallest CFL's value.
AccuracyReference accuracy_reference(const std::vector<double>& cfl,
                                     const std::vector<double>& values,
                                     std::optional<double> reference_run);

/// A window's flapping frequency and Cp, as `bench fsi` measures them.
struct WindowRates {
  double omega = 0, cp = 0;
  int half_periods = 0; ///< an even count (whole periods) from two on; 1 when only one
};

/// omega and Cp over the whole periods of a window (t, tip y, cumulative harvested work
/// w_r): the crossings of the window's mean both ways, cut to an even number of half
/// periods; one half period when that is all there is.
WindowRates window_rates(const std::vector<double>& t, const std::vector<double>& y,
                         const std::vector<double>& w_r);

/// The reference of one quantity from runs at grid spacings h (any order): Richardson from
/// the three finest when they converge monotonically with an order between 0.5 and 4
/// (source "Richardson in h, p = ..."), else the finest run's value ("finest setting").
AccuracyReference grid_reference(const std::vector<double>& h, const std::vector<double>& values);

} // namespace piezoflag
