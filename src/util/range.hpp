#pragma once
/// \file range.hpp
/// An interval of doubles with open or closed ends (an infinite end is no bound on that
/// side): the allowed values of a case-file key (src/config/) and of a command-line number
/// (src/commands/cli_numbers.hpp). One type, with the two ways their messages state it.

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>
#include <string_view>

namespace piezoflag {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_open = false;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = false;

  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  /// A key's range as a case-file message states it: "4 <= n_segments <= 100000",
  /// "mass_ratio > 0", "top_speed finite".
  std::string text(std::string_view name) const {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    const char* lo_op = lo_open ? "<" : "<=";
    const char* hi_op = hi_open ? "<" : "<=";
    if (has_lo && has_hi) return fmt::format("{} {} {} {} {}", lo, lo_op, name, hi_op, hi);
    if (has_lo) return fmt::format("{} {} {}", name, lo_open ? ">" : ">=", lo);
    if (has_hi) return fmt::format("{} {} {}", name, hi_op, hi);
    return fmt::format("{} finite", name);
  }
  /// The interval alone, as a command-line option's message states it beside the
  /// option's name: "> 0", "in (0, 1)", "in [8, 2048]", "any".
  std::string interval_text() const {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
      return fmt::format("in {}{:g}, {:g}{}", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
    if (has_lo) return fmt::format("{} {:g}", lo_open ? ">" : ">=", lo);
    if (has_hi) return fmt::format("{} {:g}", hi_open ? "<" : "<=", hi);
    return "any";
  }
};

} // namespace piezoflag
