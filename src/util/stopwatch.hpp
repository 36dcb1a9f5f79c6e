#pragma once
/// \file stopwatch.hpp
/// Wall-clock timing for cost reports: one clock for every driver and the coupling.

#include <chrono>

namespace piezoflag {

/// Seconds since it was started (steady clock: immune to changes of the system time).
class Stopwatch {
public:
  using Clock = std::chrono::steady_clock;
  Stopwatch() : start_(Clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  void restart() { start_ = Clock::now(); }

private:
  Clock::time_point start_;
};

/// Adds the seconds of its scope to an accumulator (the cost of one phase of a step).
class PhaseTimer {
public:
  explicit PhaseTimer(double& total) : total_(total) {}
  ~PhaseTimer() { total_ += watch_.seconds(); }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

private:
  double& total_;
  Stopwatch watch_;
};

} // namespace piezoflag
