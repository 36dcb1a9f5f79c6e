#pragma once
/// \file cli_numbers.hpp
/// The range checks of command-line numbers: every numeric option of every subcommand
/// goes through one of these CLI11 validators, as every numeric case-file key goes through
/// its schema range. A value that is not a number, not finite (nan, inf) or outside the
/// range is refused before the command runs; CLI11 prefixes the message with the
/// option's name and main() exits 2 (docs/reliability.md "Command-line numbers").

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

namespace piezoflag::cli {

/// An interval with open or closed ends; an infinite end is no bound on that side.
struct NumberRange {
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_open = false;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = false;

  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  /// "> 0", "in (0, 1)", "in [8, 2048]", "finite": what the message says is allowed.
  std::string text() const {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
      return fmt::format("in {}{:g}, {:g}{}", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
    if (has_lo) return fmt::format("{} {:g}", lo_open ? ">" : ">=", lo);
    if (has_hi) return fmt::format("{} {:g}", hi_open ? "<" : "<=", hi);
    return "any";
  }
};

/// A validator that accepts a finite number within `range` (integers as numbers).
inline CLI::Validator number_in(NumberRange range) {
  const std::string allowed = range.text();
  return CLI::Validator(
      [range, allowed](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(begin, &end);
        if (end == begin || *end != '\0')
          return fmt::format("'{}' is not a number; allowed: a finite number {}", text, allowed);
        if (!std::isfinite(x) || errno == ERANGE)
          return fmt::format("{} is not a finite number; allowed: {}", text, allowed);
        if (!range.contains(x)) return fmt::format("{} is out of range; allowed: {}", text, allowed);
        return {};
      },
      "NUMBER " + allowed, "number_in");
}

inline CLI::Validator positive() { return number_in({.lo = 0, .lo_open = true}); }
inline CLI::Validator non_negative() { return number_in({.lo = 0}); }
/// lo <= x <= hi.
inline CLI::Validator in_range(double lo, double hi) { return number_in({.lo = lo, .hi = hi}); }
/// lo < x < hi.
inline CLI::Validator in_open_range(double lo, double hi) {
  return number_in({.lo = lo, .lo_open = true, .hi = hi, .hi_open = true});
}
/// lo < x <= hi.
inline CLI::Validator above_up_to(double lo, double hi) {
  return number_in({.lo = lo, .lo_open = true, .hi = hi});
}

} // namespace piezoflag::cli
