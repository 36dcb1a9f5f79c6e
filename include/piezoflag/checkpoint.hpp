#pragma once
/// \file checkpoint.hpp
/// The whole state of a coupled run at one time, as named arrays of doubles (the flow's,
/// each flag's integrator and feedback, each body's, the coupling's counters and the
/// driver's output schedule). output/checkpoint_h5.hpp writes it to checkpoint.h5 in a run
/// directory; `piezoflag run --restart DIR` continues from it.

#include <map>
#include <string>
#include <vector>

namespace piezoflag {

struct Checkpoint {
  double t = 0;
  std::map<std::string, std::vector<double>> arrays;
  /// The array `name`; std::runtime_error naming it if absent or not of size n (n < 0: any).
  const std::vector<double>& at(const std::string& name, long n = -1) const;
  /// at(name, n), each value checked to be a whole number in [lo, hi] (counts, indices,
  /// modes: a value outside would be undefined as an integer); std::runtime_error naming
  /// the array and the index otherwise.
  const std::vector<double>& whole_numbers(const std::string& name, long n, double lo,
                                           double hi) const;
};

} // namespace piezoflag
