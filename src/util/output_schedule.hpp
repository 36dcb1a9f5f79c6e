#pragma once
/// \file output_schedule.hpp
/// When a run writes its k-th sample, field snapshot or checkpoint: at the times k dt
/// (k = 1, 2, ...), the last at t_end. One rule for every driver: a time within
/// eps(t) = 1e-12 max(1, |t|) of a due time is at it, so that round-off in the step
/// sizes neither skips an output nor writes one twice.

#include <algorithm>
#include <cmath>

namespace piezoflag {

class OutputSchedule {
public:
  /// interval <= 0: nothing is due before t_end.
  OutputSchedule(double interval, double t_end) : dt_(interval), t_end_(t_end) {}

  /// Whether the schedule has due times of its own (interval > 0).
  bool active() const { return dt_ > 0; }
  /// The next due time (t_end when inactive or past the last multiple).
  double due_time() const { return active() ? std::min(t_end_, k_ * dt_) : t_end_; }
  /// True when t has reached the next due time (a driver whose steps do not land on due
  /// times writes at the first step at or after it).
  bool is_due(double t) const { return active() && t >= k_ * dt_ - eps(k_ * dt_); }
  /// True when t is the next due time itself (a driver that steps to due times).
  bool is_at(double t) const { return std::abs(t - due_time()) <= eps(t_end_); }
  /// Moves the next due time past t.
  void pass(double t) {
    if (!active()) return;
    while (k_ * dt_ <= t + eps(t))
      ++k_;
  }
  /// Index of the next due time (checkpoints store it), and its restoration.
  long index() const { return k_; }
  void set_index(long k) { k_ = k; }
  /// The index a schedule holds once it has passed t (1 when inactive): the first k >= 1
  /// with k dt beyond t. A restart checks a stored index against it.
  long index_after(double t) const {
    if (!active() || !(t >= 0)) return 1;
    const double k = std::floor(t / dt_) + 1;
    if (!(k < 1e15)) return static_cast<long>(1e15); // no run gets there: every budget is far below
    long n = static_cast<long>(k);
    while (n * dt_ <= t + eps(t))
      ++n;
    while (n > 1 && (n - 1) * dt_ > t + eps(t))
      --n;
    return n;
  }

  static double eps(double t) { return 1e-12 * std::max(1.0, std::abs(t)); }

private:
  double dt_, t_end_;
  long k_ = 1;
};

} // namespace piezoflag
