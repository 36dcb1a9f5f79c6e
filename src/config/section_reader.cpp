/// \file section_reader.cpp
/// The reads of one case-file table and their messages (section_reader.hpp).

#include "config/section_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "config.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag::config {

std::string location(const toml::source_region& src) {
  if (!src.path || src.path->empty()) return {};
  if (src.path->starts_with(kOverridePrefix)) return "from " + *src.path;
  return fmt::format("{}:{}:{}", *src.path, src.begin.line, src.begin.column);
}

void fail(const std::string& message, const toml::source_region& src) {
  const std::string where = location(src);
  throw InputError(where.empty() ? message : fmt::format("{} ({})", message, where));
}

std::string value_text(const toml::node& node) {
  if (auto v = node.as_floating_point()) return real_text(v->get());
  if (auto v = node.as_integer()) return fmt::format("{}", v->get());
  if (auto v = node.as_string()) return string_text(v->get());
  if (auto a = node.as_array()) {
    std::vector<std::string> items;
    for (const auto& item : *a)
      items.push_back(value_text(item));
    return fmt::format("[{}]", fmt::join(items, ", "));
  }
  if (node.is_table()) return "{ ... }";
  std::ostringstream os; // booleans, dates and times
  node.visit([&](const auto& v) { os << v; });
  return os.str();
}

namespace {

std::string type_text(const toml::node& node) {
  std::ostringstream os;
  os << node.type();
  return os.str();
}

} // namespace

std::string quoted_list(const std::vector<std::string>& names) {
  std::vector<std::string> quoted;
  for (const auto& n : names)
    quoted.push_back(string_text(n));
  return fmt::format("{}", fmt::join(quoted, ", "));
}

std::string pair_text(const std::array<double, 2>& v) {
  return fmt::format("[{}, {}]", v[0], v[1]);
}


std::string integer_range_text(std::string_view key, std::int64_t lo, std::int64_t hi) {
  // No upper bound worth stating when it is just the widest integer TOML has.
  return hi == std::numeric_limits<std::int64_t>::max()
             ? fmt::format("{} >= {}", key, lo)
             : fmt::format("{} <= {} <= {}", lo, key, hi);
}

// ---------------------------------------------------------------- Section

const toml::node* Section::find(std::string_view key) {
  // A key is listed once even when a check reads it again.
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
  return table_ ? table_->get(key) : nullptr;
}

std::string Section::full(std::string_view key) const {
  return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
}

toml::source_region Section::source(std::string_view key) const {
  if (!table_) return {};
  if (const toml::node* n = table_->get(key)) return n->source();
  return table_->source();
}

void Section::wrong_type(std::string_view key, const toml::node& n,
                         std::string_view expected) const {
  fail(fmt::format("{} = {} has the wrong type: expected {} (got {})", full(key), value_text(n),
                   expected, type_text(n)),
       n.source());
}

void Section::out_of_range(std::string_view key, const toml::node& n, const std::string& value,
                           const std::string& allowed) const {
  fail(fmt::format("{} = {} is out of range: allowed {}", full(key), value, allowed), n.source());
}

void Section::real(std::string_view key, double& out, const Range& range) {
  const toml::node* n = find(key);
  if (!n) return;
  double x = 0.0;
  if (auto i = n->as_integer())
    x = static_cast<double>(i->get());
  else if (auto f = n->as_floating_point())
    x = f->get();
  else
    wrong_type(key, *n, "a number (float or integer)");
  if (!std::isfinite(x))
    fail(fmt::format("{} = {} is not a finite number: allowed {}", full(key), value_text(*n),
                     range.text(key)),
         n->source());
  if (!range.contains(x)) out_of_range(key, *n, value_text(*n), range.text(key));
  out = x;
}

void Section::integer(std::string_view key, std::int64_t& out, std::int64_t lo, std::int64_t hi) {
  const toml::node* n = find(key);
  if (!n) return;
  auto i = n->as_integer();
  if (!i) wrong_type(key, *n, "an integer");
  const std::int64_t v = i->get();
  if (v < lo || v > hi) out_of_range(key, *n, fmt::format("{}", v), integer_range_text(key, lo, hi));
  out = v;
}

void Section::text(std::string_view key, std::string& out) {
  const toml::node* n = find(key);
  if (!n) return;
  auto s = n->as_string();
  if (!s) wrong_type(key, *n, "a string");
  if (s->get().empty()) out_of_range(key, *n, "\"\"", "a non-empty string");
  out = s->get();
}

std::optional<std::string> Section::word(std::string_view key,
                                         const std::vector<std::string>& allowed) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  auto s = n->as_string();
  if (!s) wrong_type(key, *n, fmt::format("a string, one of {}", quoted_list(allowed)));
  for (const auto& name : allowed)
    if (s->get() == name) return name;
  fail(fmt::format("{} = {} is not allowed: expected one of {}", full(key), string_text(s->get()),
                   quoted_list(allowed)),
       n->source());
}

std::array<double, 2> Section::two_numbers(std::string_view key, const toml::node& n) const {
  const toml::array* a = n.as_array();
  if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
    wrong_type(key, n, "an array of 2 numbers [x, y]");
  std::array<double, 2> v{};
  for (std::size_t k = 0; k < 2; ++k)
    v[k] = (*a)[k].is_integer() ? static_cast<double>(*(*a)[k].value<std::int64_t>())
                                : *(*a)[k].value<double>();
  return v;
}

void Section::direction(std::string_view key, std::array<double, 2>& out) {
  const toml::node* n = find(key);
  if (!n) return;
  std::array<double, 2> v = two_numbers(key, *n);
  const double norm = std::hypot(v[0], v[1]);
  if (!std::isfinite(norm) || norm == 0.0)
    out_of_range(key, *n, value_text(*n), "a finite, nonzero vector [x, y]");
  // A vector that is already unit length (to rounding) is kept as it is, so that
  // resolved_toml -> parse_case returns the same bits instead of re-rounding them.
  if (std::abs(norm - 1.0) > 4 * std::numeric_limits<double>::epsilon())
    v = {v[0] / norm, v[1] / norm};
  out = v;
}

void Section::pair(std::string_view key, std::array<double, 2>& out) {
  const toml::node* n = find(key);
  if (!n) return;
  const std::array<double, 2> v = two_numbers(key, *n);
  if (!pair_range().contains(v[0]) || !pair_range().contains(v[1]))
    out_of_range(key, *n, value_text(*n), kPairAllowed);
  out = v;
}

std::vector<Section> Section::sections(std::string_view key) {
  const toml::node* n = find(key);
  if (!n) return {};
  const toml::array* a = n->as_array();
  if (!a || (!a->empty() && !a->is_array_of_tables()))
    wrong_type(key, *n, fmt::format("an array of tables [[{}]]", full(key)));
  std::vector<Section> out;
  for (std::size_t k = 0; k < a->size(); ++k)
    out.emplace_back((*a)[k].as_table(), fmt::format("{}[{}]", full(key), k));
  return out;
}

Section Section::section(std::string_view key) {
  const toml::node* n = find(key);
  if (n && !n->is_table()) wrong_type(key, *n, fmt::format("a table [{}]", full(key)));
  return Section(n ? n->as_table() : nullptr, full(key));
}

Section Section::view(std::string_view key) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  return Section(n ? n->as_table() : nullptr, full(key));
}

void Section::finish() const {
  if (!table_) return;
  for (auto&& [key, node] : *table_) {
    const std::string_view k = key.str();
    if (std::find(known_.begin(), known_.end(), k) != known_.end()) continue;
    const std::string allowed = fmt::format("{}", fmt::join(known_, ", "));
    const std::string where = location(key.source());
    const std::string what = path_.empty() && node.is_table()
                                 ? fmt::format("unknown section [{}]", k)
                                 : fmt::format("unknown key '{}'", full(k));
    throw InputError(
        fmt::format("{}{}; allowed {}: {}", what, where.empty() ? "" : " (" + where + ")",
                    path_.empty() ? "sections" : "keys in [" + path_ + "]", allowed));
  }
}

toml::source_region source_or(const Section& s, std::string_view key,
                              const toml::source_region& fallback) {
  toml::source_region src = s.source(key);
  return src.path ? src : fallback;
}

} // namespace piezoflag::config
