#include "analysis/flag_summary.hpp"

#include <stdexcept>

#include "analysis/response_mode.hpp"
#include "analysis/time_series.hpp"

namespace piezoflag::analysis {

FlagSummaryStats flag_summary_stats(std::span<const double> t, std::span<const double> tip_y,
                                    std::span<const double> w_r, double rest_y, bool forced) {
  if (t.size() < 4 || tip_y.size() != t.size() || w_r.size() != t.size())
    throw std::invalid_argument(
        "flag_summary_stats: t, tip_y and w_r must have the same size >= 4");
  const PeriodicStats st = periodic_stats(t, tip_y);
  FlagSummaryStats r;
  r.omega = st.omega;
  r.periods = st.periods;
  // Without a whole period, the last half of the record (periodic_stats' default skip).
  const bool periodic = st.periods >= 1;
  r.t_begin = periodic ? st.t_begin : t[t.size() / 2];
  r.t_end = periodic ? st.t_end : t.back();
  r.tip_p2p = st.p2p;
  r.tip_mean_y = st.mean;
  r.cp = r.t_end > r.t_begin ? window_average_rate(t, w_r, r.t_begin, r.t_end) : 0.0;
  if (forced) {
    r.mode = "forced";
  } else {
    ModeInputs mi;
    mi.periods = st.periods;
    mi.p2p = st.p2p;
    mi.mean = st.mean - rest_y;
    mi.period_spread = st.period_spread;
    r.mode = classify_mode(mi);
  }
  return r;
}

} // namespace piezoflag::analysis
