#pragma once
/// \file errors.hpp
/// The two kinds of failure a run can have, mapped to exit codes in main:
/// bad input (exit 2, nothing written) and a solver failure mid-run (exit 3,
/// partial results kept and marked).

#include <stdexcept>
#include <string>

namespace piezoflag {

/// Bad input: an unknown key, a wrong type, a value out of range, a missing file.
/// The message names the key, the value and what is allowed.
class InputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A solver that gave up (IDA flag, Newton divergence, NaN) at simulation time t.
class SolverError : public std::runtime_error {
public:
  SolverError(const std::string& what, double t) : std::runtime_error(what), t_(t) {}
  double time() const { return t_; }

private:
  double t_;
};

} // namespace piezoflag
