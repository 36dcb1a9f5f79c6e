/// \file sweep_file.cpp
/// Sweep files: read [sweep] with toml++, flatten the key tables into `section.key`
/// names, expand ranges and products, and validate every case against the base.

#include "sweep/sweep_file.hpp"

#include "output/regular_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include "config.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag::sweep {
namespace {

/// A value in one of the key tables, under its flattened `section.key` name. Unquoted
/// dotted keys (`flag.heave.omega = 1`) are nested tables in TOML: flattening makes them
/// the same as the quoted form (`"flag.heave.omega" = 1`).
struct Leaf {
  std::string key;
  const toml::node* node;
};

/// Where a node sits in the sweep file, for messages: "sweep.toml:5:20".
std::string where(const std::filesystem::path& file, const toml::node& node) {
  const auto& b = node.source().begin;
  return fmt::format("{}:{}:{}", file.string(), b.line, b.column);
}

[[noreturn]] void fail(const std::filesystem::path& file, const toml::node& node,
                       const std::string& message) {
  throw InputError(fmt::format("{} ({})", message, where(file, node)));
}


/// A node as TOML text that `--set key=<text>` reads back to the same value.
std::string toml_text(const std::filesystem::path& file, const toml::node& node) {
  if (auto v = node.as_floating_point()) return real_text(v->get());
  if (auto v = node.as_integer()) return fmt::format("{}", v->get());
  if (auto v = node.as_boolean()) return v->get() ? "true" : "false";
  if (auto v = node.as_string()) return string_text(v->get());
  if (auto a = node.as_array()) {
    std::vector<std::string> items;
    for (const auto& item : *a)
      items.push_back(toml_text(file, item));
    return fmt::format("[{}]", fmt::join(items, ", "));
  }
  if (auto t = node.as_table()) {
    std::vector<std::string> items;
    for (auto&& [k, v] : *t)
      items.push_back(fmt::format("{} = {}", string_text(k.str()), toml_text(file, v)));
    return fmt::format("{{{}}}", fmt::join(items, ", "));
  }
  fail(file, node, "dates and times are not supported as sweep values");
}

Assignment make_assignment(const std::filesystem::path& file, const std::string& key,
                           const toml::node& node) {
  std::string text = toml_text(file, node);
  std::string display = node.is_string() ? std::string(node.as_string()->get()) : text;
  return {key, std::move(text), std::move(display)};
}

constexpr std::array<std::string_view, 4> kRangeKeys{"from", "to", "count", "spacing"};
constexpr std::array<std::string_view, 8> kSweepKeys{"base", "out",  "jobs", "mode",
                                                     "seed", "set",  "vary", "case"};

/// A table with any of the range keys is a range, not a group of keys: no case-file key
/// is named from, to, count or spacing (fluid.lines' from/to sit in an array of tables).
bool is_range(const toml::table& t) {
  return std::any_of(kRangeKeys.begin(), kRangeKeys.end(),
                     [&](std::string_view k) { return t.contains(k); });
}

/// `section.key` or deeper, bare-key characters only, as `--set` takes it.
bool is_case_key(std::string_view key) {
  if (key.find('.') == std::string_view::npos || key.front() == '.' || key.back() == '.' ||
      key.find("..") != std::string_view::npos)
    return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

void flatten(const std::filesystem::path& file, const toml::table& t, const std::string& prefix,
             bool ranges_allowed, const std::string& section, std::vector<Leaf>& out,
             bool list_case = false) {
  for (auto&& [k, v] : t) {
    if (list_case && prefix.empty() && k.str() == "seed_case") continue; // not a case key
    std::string key = prefix.empty() ? std::string() : prefix + ".";
    key += k.str();
    const toml::table* sub = v.as_table();
    if (sub && is_range(*sub) && !ranges_allowed)
      fail(file, v,
           fmt::format("{}: {} is a range {{ from, to, count, spacing }}: ranges belong in "
                       "[sweep.vary] (product mode)",
                       section, key));
    if (sub && !is_range(*sub)) {
      flatten(file, *sub, key, ranges_allowed, section, out);
      continue;
    }
    if (!is_case_key(key))
      fail(file, v,
           fmt::format("{}: '{}' is not a case-file key: expected section.key as --set takes "
                       "it, such as flag.stiffness",
                       section, key));
    if (key == "run.out")
      fail(file, v,
           fmt::format("{}: run.out cannot be swept: each case runs in OUT/case_NNNN", section));
    out.push_back({key, &v});
  }
}

/// The leaves of a key table in file order (toml++ keeps tables sorted by key).
std::vector<Leaf> leaves_of(const std::filesystem::path& file, const toml::table& t,
                            bool ranges_allowed, const std::string& section,
                            bool list_case = false) {
  std::vector<Leaf> out;
  flatten(file, t, "", ranges_allowed, section, out, list_case);
  std::stable_sort(out.begin(), out.end(), [](const Leaf& a, const Leaf& b) {
    const auto &pa = a.node->source().begin, &pb = b.node->source().begin;
    return std::pair(pa.line, pa.column) < std::pair(pb.line, pb.column);
  });
  for (std::size_t i = 1; i < out.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (out[i].key == out[j].key)
        fail(file, *out[i].node,
             fmt::format("{}: {} is given twice (also at {})", section, out[i].key,
                         where(file, *out[j].node)));
  return out;
}

const toml::table& require_table(const std::filesystem::path& file, const toml::node& node,
                                 const std::string& name) {
  const toml::table* t = node.as_table();
  if (!t) fail(file, node, fmt::format("{} must be a table", name));
  return *t;
}

std::string require_string(const std::filesystem::path& file, const toml::node& node,
                           const std::string& name) {
  const auto* s = node.as_string();
  if (!s) fail(file, node, fmt::format("{} = {} must be a string", name, toml_text(file, node)));
  return s->get();
}

double require_number(const std::filesystem::path& file, const toml::table& range,
                      std::string_view key, const std::string& name) {
  const toml::node* n = range.get(key);
  if (!n) fail(file, range, fmt::format("{}: the range needs {}", name, key));
  if (auto i = n->as_integer()) return static_cast<double>(i->get());
  if (auto f = n->as_floating_point()) return f->get();
  fail(file, *n, fmt::format("{}: {} = {} must be a number", name, key, toml_text(file, *n)));
}

/// The values of a range table; integer ends whose steps are whole give integers.
std::vector<Assignment> range_assignments(const std::filesystem::path& file, const std::string& key,
                                          const toml::table& range) {
  const std::string name = "sweep.vary: " + key;
  for (auto&& [k, v] : range)
    if (std::find(kRangeKeys.begin(), kRangeKeys.end(), k.str()) == kRangeKeys.end())
      fail(file, v,
           fmt::format("{}: unknown range key '{}': allowed from, to, count, spacing", name,
                       k.str()));
  const double from = require_number(file, range, "from", name);
  const double to = require_number(file, range, "to", name);
  const toml::node* count_node = range.get("count");
  if (!count_node) fail(file, range, fmt::format("{}: the range needs count", name));
  const auto* count = count_node->as_integer();
  if (!count)
    fail(file, *count_node,
         fmt::format("{}: count = {} must be an integer >= 1", name, toml_text(file, *count_node)));
  Spacing spacing = Spacing::Linear;
  if (const toml::node* s = range.get("spacing")) {
    const std::string text = require_string(file, *s, name + ": spacing");
    if (text == "log")
      spacing = Spacing::Log;
    else if (text != "linear")
      fail(file, *s,
           fmt::format("{}: spacing = \"{}\" is not allowed: allowed \"linear\", \"log\"", name,
                       text));
  }
  if (count->get() < 1 || count->get() > static_cast<std::int64_t>(kMaxCases))
    fail(file, *count_node,
         fmt::format("{}: count = {} is out of range: allowed 1 <= count <= {}", name, count->get(),
                     kMaxCases));
  std::vector<double> values;
  try {
    values = range_values(from, to, static_cast<int>(count->get()), spacing);
  } catch (const InputError& e) {
    fail(file, range, fmt::format("{}: {}", name, e.what()));
  }
  const bool integer_ends = range.get("from")->is_integer() && range.get("to")->is_integer();
  const bool whole = std::all_of(values.begin(), values.end(),
                                 [](double x) { return x == std::round(x) && std::abs(x) < 9e15; });
  std::vector<Assignment> out;
  for (double x : values) {
    const std::string text = integer_ends && whole
                                 ? fmt::format("{}", static_cast<std::int64_t>(std::round(x)))
                                 : real_text(x);
    out.push_back({key, text, text});
  }
  return out;
}

/// The values of one [sweep.vary] key: a non-empty list, or a range.
std::vector<Assignment> axis_values(const std::filesystem::path& file, const Leaf& leaf) {
  if (const toml::table* range = leaf.node->as_table())
    return range_assignments(file, leaf.key, *range);
  const toml::array* list = leaf.node->as_array();
  if (!list)
    fail(file, *leaf.node,
         fmt::format("sweep.vary: {} = {} must be a list [a, b, ...] or a range {{ from, to, "
                     "count, spacing }} (a single value belongs in [sweep.set])",
                     leaf.key, toml_text(file, *leaf.node)));
  if (list->empty())
    fail(file, *leaf.node,
         fmt::format("sweep.vary: {} = [] is empty: give at least one value", leaf.key));
  std::vector<Assignment> out;
  for (const auto& item : *list)
    out.push_back(make_assignment(file, leaf.key, item));
  return out;
}

void expand_product(const std::filesystem::path& file, const toml::table& vary, SweepSpec& spec) {
  const std::vector<Leaf> leaves = leaves_of(file, vary, true, "sweep.vary");
  if (leaves.empty()) fail(file, vary, "sweep.vary sets no keys: give at least one key to vary");
  std::vector<std::vector<Assignment>> axes;
  std::size_t total = 1;
  for (const Leaf& leaf : leaves) {
    axes.push_back(axis_values(file, leaf));
    spec.varied_keys.push_back(leaf.key);
    if (total > kMaxCases / axes.back().size())
      fail(file, vary, fmt::format("sweep.vary: the product has more than {} cases", kMaxCases));
    total *= axes.back().size();
  }
  // Mixed-radix counting, the last key fastest (nested loops in file order).
  for (std::size_t i = 0; i < total; ++i) {
    SweepCase c{i, {}, std::nullopt};
    std::size_t rest = i;
    c.varied.resize(axes.size());
    for (std::size_t a = axes.size(); a-- > 0;) {
      c.varied[a] = axes[a][rest % axes[a].size()];
      rest /= axes[a].size();
    }
    spec.cases.push_back(std::move(c));
  }
}

std::string key_list(const std::vector<Leaf>& leaves) {
  std::vector<std::string> keys;
  for (const Leaf& l : leaves)
    keys.push_back(l.key);
  std::sort(keys.begin(), keys.end());
  return fmt::format("{}", fmt::join(keys, ", "));
}

/// A list case's `seed_case = J` (the earlier case it starts from).
std::optional<std::size_t> take_seed_case(const std::filesystem::path& file, const toml::table& table,
                                          std::size_t i, const std::string& section) {
  const toml::node* node = table.get("seed_case");
  if (!node) return std::nullopt;
  const auto j = node->value<std::int64_t>();
  if (!node->is_integer() || !j || *j < 0 || static_cast<std::size_t>(*j) >= i)
    fail(file, *node,
         fmt::format("{}.seed_case = {}: allowed an earlier case's index, 0 to {} (the case "
                     "starts from that case's settled state)",
                     section, toml_text(file, *node), i == 0 ? std::string("none for the first case")
                                                             : fmt::format("{}", i - 1)));
  return static_cast<std::size_t>(*j);
}

void expand_list(const std::filesystem::path& file, const toml::node& cases_node, SweepSpec& spec) {
  const toml::array* cases = cases_node.as_array();
  if (!cases || !cases->is_array_of_tables())
    fail(file, cases_node, "sweep.case must be [[sweep.case]] tables of key = value");
  if (cases->empty()) fail(file, cases_node, "sweep.case is empty: give at least one case");
  if (cases->size() > kMaxCases)
    fail(file, cases_node, fmt::format("sweep.case: more than {} cases", kMaxCases));
  std::vector<Leaf> first;
  for (std::size_t i = 0; i < cases->size(); ++i) {
    const auto& table = *(*cases)[i].as_table();
    const std::string section = fmt::format("sweep.case[{}]", i);
    const std::optional<std::size_t> seed_case = take_seed_case(file, table, i, section);
    std::vector<Leaf> leaves = leaves_of(file, table, false, section, true);
    if (leaves.empty()) fail(file, table, section + " sets no keys");
    if (i == 0) {
      first = leaves;
      for (const Leaf& l : first)
        spec.varied_keys.push_back(l.key);
    } else if (key_list(leaves) != key_list(first)) {
      fail(file, table,
           fmt::format("{} sets {} but sweep.case[0] sets {}: every case sets the same keys",
                       section, key_list(leaves), key_list(first)));
    }
    SweepCase c{i, {}, seed_case};
    for (const std::string& key : spec.varied_keys) {
      const auto it =
          std::find_if(leaves.begin(), leaves.end(), [&](const Leaf& l) { return l.key == key; });
      c.varied.push_back(make_assignment(file, key, *it->node));
    }
    spec.cases.push_back(std::move(c));
  }
}

void read_mode(const std::filesystem::path& file, const toml::table& sweep, SweepSpec& spec) {
  const toml::node* mode = sweep.get("mode");
  if (!mode) return;
  const std::string text = require_string(file, *mode, "sweep.mode");
  if (text == "list")
    spec.mode = Mode::List;
  else if (text != "product")
    fail(file, *mode,
         fmt::format("sweep.mode = \"{}\" is not allowed: allowed \"product\", \"list\"", text));
}

void read_seed(const std::filesystem::path& file, const toml::table& sweep, SweepSpec& spec) {
  const toml::node* seed = sweep.get("seed");
  if (!seed) return;
  const std::string text = require_string(file, *seed, "sweep.seed");
  if (text == "neighbour")
    spec.seed = Seed::Neighbour;
  else if (text == "both")
    spec.seed = Seed::Both;
  else if (text != "rest")
    fail(file, *seed,
         fmt::format("sweep.seed = \"{}\" is not allowed: allowed \"rest\", \"neighbour\", "
                     "\"both\"",
                     text));
}

void read_jobs(const std::filesystem::path& file, const toml::table& sweep, SweepSpec& spec) {
  const toml::node* jobs = sweep.get("jobs");
  if (!jobs) return;
  const auto* j = jobs->as_integer();
  if (!j || j->get() < 1 || j->get() > 1024)
    fail(file, *jobs,
         fmt::format("sweep.jobs = {} is out of range: allowed an integer 1 <= jobs <= 1024",
                     toml_text(file, *jobs)));
  spec.jobs = static_cast<int>(j->get());
}

void read_paths(const std::filesystem::path& file, const toml::table& sweep, SweepSpec& spec) {
  const toml::node* base = sweep.get("base");
  if (!base)
    fail(file, sweep, "sweep.base is missing: give the base case file, relative to the sweep file");
  const std::string base_text = require_string(file, *base, "sweep.base");
  if (base_text.empty()) fail(file, *base, "sweep.base = \"\" is empty: give a case file");
  const std::filesystem::path b(base_text);
  spec.base = (b.is_absolute() ? b : file.parent_path() / b).lexically_normal();
  if (const toml::node* out = sweep.get("out")) {
    const std::string text = require_string(file, *out, "sweep.out");
    if (text.empty()) fail(file, *out, "sweep.out = \"\" is empty: give a directory");
    spec.out = text;
  } else {
    spec.out = file.stem();
  }
}

void check_set_not_varied(const std::filesystem::path& file, const std::vector<Leaf>& set,
                          const std::vector<std::string>& varied) {
  for (const Leaf& l : set)
    if (std::find(varied.begin(), varied.end(), l.key) != varied.end())
      fail(file, *l.node,
           fmt::format("sweep.set: {} is also varied: a key is either set or varied", l.key));
}

} // namespace

std::vector<std::string> SweepSpec::overrides(const SweepCase& c) const {
  std::vector<std::string> out;
  for (const Assignment& a : set)
    out.push_back(a.override_text());
  for (const Assignment& a : c.varied)
    out.push_back(a.override_text());
  return out;
}

std::vector<double> range_values(double from, double to, int count, Spacing spacing) {
  if (count < 1)
    throw InputError(fmt::format("count = {} is out of range: allowed count >= 1", count));
  if (!std::isfinite(from) || !std::isfinite(to))
    throw InputError(fmt::format("from = {}, to = {}: the ends must be finite numbers",
                                 real_text(from), real_text(to)));
  if (spacing == Spacing::Log && !(from > 0 && to > 0))
    throw InputError(fmt::format("from = {}, to = {} is out of range: log spacing needs "
                                 "from > 0 and to > 0",
                                 real_text(from), real_text(to)));
  std::vector<double> v(static_cast<std::size_t>(count));
  const double last = count - 1;
  for (int i = 0; i < count; ++i) {
    const double u = count == 1 ? 0.0 : i / last;
    // Weights of the ends, and logs taken apart: to - from and to / from overflow for
    // ends near the largest double (0.1 to 1e308 overflowed in to / from).
    v[static_cast<std::size_t>(i)] =
        spacing == Spacing::Linear
            ? from * (1 - u) + to * u
            : std::exp(std::log(from) * (1 - u) + std::log(to) * u);
  }
  // The ends as written, not as rounded by the formula.
  v.front() = from;
  if (count > 1) v.back() = to;
  return v;
}

SweepSpec parse_sweep(std::string_view text, const std::filesystem::path& file) {
  toml::table doc;
  try {
    doc = toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("sweep file {}:{}:{}: TOML syntax error: {}", file.string(),
                                 e.source().begin.line, e.source().begin.column, e.description()));
  }
  for (auto&& [k, v] : doc)
    if (k.str() != "sweep")
      fail(file, v,
           fmt::format("unknown key '{}' in sweep file: it holds only [sweep] (case keys go in "
                       "[sweep.set] or in the base case)",
                       k.str()));
  const toml::node* sweep_node = doc.get("sweep");
  if (!sweep_node)
    throw InputError(fmt::format("sweep file '{}' has no [sweep] table", file.string()));
  const toml::table& sweep = require_table(file, *sweep_node, "sweep");
  for (auto&& [k, v] : sweep)
    if (std::find(kSweepKeys.begin(), kSweepKeys.end(), k.str()) == kSweepKeys.end())
      fail(file, v,
           fmt::format("unknown key sweep.{}: allowed base, out, jobs, mode, seed, set, vary, "
                       "case",
                       k.str()));

  SweepSpec spec;
  spec.file = file;
  spec.text = std::string(text);
  read_paths(file, sweep, spec);
  read_jobs(file, sweep, spec);
  read_mode(file, sweep, spec);
  read_seed(file, sweep, spec);

  std::vector<Leaf> set;
  if (const toml::node* s = sweep.get("set"))
    set = leaves_of(file, require_table(file, *s, "sweep.set"), false, "sweep.set");
  for (const Leaf& l : set)
    spec.set.push_back(make_assignment(file, l.key, *l.node));

  const toml::node* vary = sweep.get("vary");
  const toml::node* cases = sweep.get("case");
  if (spec.mode == Mode::Product) {
    if (cases)
      fail(file, *cases,
           "sweep.case is for mode = \"list\": set mode = \"list\", or vary keys in "
           "[sweep.vary]");
    if (!vary)
      fail(file, sweep,
           "mode = \"product\" needs [sweep.vary] (or mode = \"list\" with "
           "[[sweep.case]])");
    expand_product(file, require_table(file, *vary, "sweep.vary"), spec);
  } else {
    if (vary)
      fail(file, *vary,
           "sweep.vary is for mode = \"product\": list mode takes [[sweep.case]] tables");
    if (!cases) fail(file, sweep, "mode = \"list\" needs [[sweep.case]] tables");
    expand_list(file, *cases, spec);
  }
  check_set_not_varied(file, set, spec.varied_keys);
  if (spec.seed == Seed::Rest)
    for (const SweepCase& c : spec.cases)
      if (c.seed_case)
        fail(file, *cases,
             fmt::format("sweep.case[{}].seed_case = {} with seed = \"rest\": a case starts "
                         "from another's state only with seed = \"neighbour\" or \"both\"",
                         c.index, *c.seed_case));
  return spec;
}

/// The largest sweep or base case file read (a long list of values is kB).
constexpr std::uintmax_t kMaxSweepFileBytes = std::uintmax_t(16) << 20;

SweepSpec load_sweep(const std::filesystem::path& file) {
  if (std::filesystem::is_directory(file))
    throw InputError(fmt::format("cannot open sweep file '{}': it is a directory", file.string()));
  std::string text;
  try {
    text = output::read_regular_file(file, kMaxSweepFileBytes);
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("sweep file: {}", e.what()));
  }
  return parse_sweep(text, file);
}

std::vector<Params> resolve_cases(const SweepSpec& spec) {
  std::ostringstream text;
  try {
    text << output::read_regular_file(spec.base, kMaxSweepFileBytes);
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("sweep file '{}': sweep.base: cannot open case file: {}",
                                 spec.file.string(), e.what()));
  }
  std::vector<Params> out;
  out.reserve(spec.cases.size());
  for (const SweepCase& c : spec.cases) {
    try {
      out.push_back(parse_case(text.str(), spec.base.string(), spec.overrides(c)));
    } catch (const InputError& e) {
      std::vector<std::string> values;
      for (const Assignment& a : c.varied)
        values.push_back(a.override_text());
      throw InputError(fmt::format("sweep file '{}', case {} ({}): {}", spec.file.string(), c.index,
                                   fmt::join(values, " "), e.what()));
    }
  }
  return out;
}

std::string case_dir_name(std::size_t index, std::size_t n_cases) {
  const std::size_t digits =
      std::max<std::size_t>(4, fmt::format("{}", n_cases > 0 ? n_cases - 1 : 0).size());
  return fmt::format("case_{:0{}}", index, digits);
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text)
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + '"';
}

std::string cases_csv(const SweepSpec& spec) {
  std::string out = "case";
  for (const std::string& key : spec.varied_keys) {
    out += ',';
    out += csv_field(key);
  }
  out += "\n";
  for (const SweepCase& c : spec.cases) {
    out += fmt::format("{}", c.index);
    for (const Assignment& a : c.varied) {
      out += ',';
      out += csv_field(a.display);
    }
    out += "\n";
  }
  return out;
}

} // namespace piezoflag::sweep
