/// \file optimize_file.cpp
/// Optimization files: [optimize] read with toml++, each key checked with a message that
/// names it and what it allows.

#include "optimize/optimize_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "output/regular_file.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag::optimize {

double Dimension::value(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  if (scale == Scale::Log) return min * std::pow(max / min, u);
  return min + (max - min) * u;
}

double Dimension::unit(double v) const {
  const double u = scale == Scale::Log ? std::log(v / min) / std::log(max / min)
                                       : (v - min) / (max - min);
  return std::clamp(u, 0.0, 1.0);
}

bool is_rectifier_load(const std::string& key) {
  constexpr std::string_view head = "electrode.", tail = ".load_beta";
  return key.size() > head.size() + tail.size() && key.starts_with(head) && key.ends_with(tail);
}

std::size_t OptimizeSpec::initial_count() const {
  const std::size_t n = initial > 0 ? initial : 2 * dims.size() + 2;
  return std::min(n, evaluations);
}

std::size_t OptimizeSpec::batch_size() const {
  if (batch > 0) return batch;
  return jobs > 0 ? static_cast<std::size_t>(jobs) : 2;
}

int OptimizeSpec::job_count() const {
  return jobs > 0 ? jobs : static_cast<int>(batch_size());
}

bool OptimizeSpec::guideline_applies() const {
  return std::any_of(dims.begin(), dims.end(), [](const Dimension& d) {
    return d.key == "circuit.omega0" || is_rectifier_load(d.key);
  });
}

std::string OptimizeSpec::settings_text() const {
  std::string out = fmt::format("base={}\nobjective={}\ngoal={}\nseed={}\nstart={}\ninitial={}\n",
                                base.string(), objective, maximize ? "max" : "min", seed,
                                start == Start::Nearest ? "nearest" : start == Start::Rest ? "rest" : "both",
                                initial_count());
  out += "set=" + set_toml + "\n";
  for (const Dimension& d : dims)
    out += fmt::format("vary={} {} {} {}\n", d.key, d.min, d.max,
                       d.scale == Scale::Log ? "log" : "linear");
  return out;
}

namespace {

constexpr std::array<std::string_view, 15> kKeys{
    "base", "out", "objective", "goal", "evaluations", "initial", "batch", "jobs",
    "seed", "start", "guideline", "omega_s", "set", "vary", "si"};

[[noreturn]] void fail(const std::filesystem::path& file, const toml::node& node,
                       const std::string& what) {
  const auto& b = node.source().begin;
  throw InputError(fmt::format("optimization file {}:{}:{}: {}", file.string(), b.line, b.column,
                               what));
}

std::string node_text(const toml::node& node) {
  std::ostringstream os;
  node.visit([&](auto&& v) { os << v; });
  return os.str();
}

double positive_number(const std::filesystem::path& file, const toml::node& node,
                       const std::string& key) {
  const auto v = node.value<double>();
  if (!v || !std::isfinite(*v) || *v <= 0)
    fail(file, node, fmt::format("{} = {}: allowed a number > 0", key, node_text(node)));
  return *v;
}

std::size_t count(const std::filesystem::path& file, const toml::node& node, const std::string& key,
                  std::size_t hi) {
  const auto v = node.value<std::int64_t>();
  if (!node.is_integer() || !v || *v < 1 || static_cast<std::uint64_t>(*v) > hi)
    fail(file, node, fmt::format("{} = {}: allowed an integer from 1 to {}", key, node_text(node), hi));
  return static_cast<std::size_t>(*v);
}

/// The key tables' leaves under their dotted names (`run.until`, however written).
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out, bool stop_at_bounds) {
  for (auto&& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const toml::table* sub = v.as_table();
    if (sub && !(stop_at_bounds && (sub->contains("min") || sub->contains("max")))) {
      flatten(*sub, key, out, stop_at_bounds);
      continue;
    }
    out.emplace_back(key, &v);
  }
}

Dimension read_dimension(const std::filesystem::path& file, const std::string& key,
                         const toml::node& node) {
  const std::string name = "optimize.vary." + key;
  const toml::table* t = node.as_table();
  if (!t || key.find('.') == std::string::npos)
    fail(file, node, fmt::format("{}: expected a case key (section.key) = {{ min = A, max = B, "
                                 "scale = \"linear\" | \"log\" }}",
                                 name));
  for (auto&& [k, v] : *t)
    if (k.str() != "min" && k.str() != "max" && k.str() != "scale")
      fail(file, v, fmt::format("unknown key {}.{}: allowed min, max, scale", name, k.str()));
  Dimension d;
  d.key = key;
  const toml::node* lo = t->get("min");
  const toml::node* hi = t->get("max");
  if (!lo || !hi) fail(file, node, fmt::format("{} needs both min and max", name));
  const auto a = lo->value<double>(), b = hi->value<double>();
  if (!a || !std::isfinite(*a)) fail(file, *lo, fmt::format("{}.min = {}: allowed a number", name, node_text(*lo)));
  if (!b || !std::isfinite(*b)) fail(file, *hi, fmt::format("{}.max = {}: allowed a number", name, node_text(*hi)));
  d.min = *a;
  d.max = *b;
  if (!(d.min < d.max))
    fail(file, node, fmt::format("{}: min = {} and max = {}: allowed min < max", name, d.min, d.max));
  if (const toml::node* s = t->get("scale")) {
    const auto text = s->value<std::string>();
    if (text == "linear") d.scale = Scale::Linear;
    else if (text == "log") d.scale = Scale::Log;
    else fail(file, *s, fmt::format("{}.scale = {}: allowed \"linear\", \"log\"", name, node_text(*s)));
  }
  if (d.scale == Scale::Log && d.min <= 0)
    fail(file, node, fmt::format("{}: scale = \"log\" with min = {}: allowed min > 0", name, d.min));
  if (key == "circuit.omega0" && d.min <= 0)
    fail(file, node,
         fmt::format("{}: min = {}: allowed min > 0. circuit.omega0 = 0 is the RC circuit (no "
                     "inductor), while a small omega0 > 0 is a large inductor that opens the "
                     "circuit (Cp -> 0): the two are not one continuous key. Search the RLC "
                     "circuit with min > 0; the report's guideline run shows the RC circuit "
                     "where the guideline recommends it",
                     name, d.min));
  return d;
}

void read_si(const std::filesystem::path& file, const toml::node& node, OptimizeSpec& spec) {
  const toml::table* t = node.as_table();
  if (!t) fail(file, node, "optimize.si must be a table: capacitance, length, speed");
  SiData si;
  for (auto&& [k, v] : *t) {
    const std::string key = "optimize.si." + std::string(k.str());
    if (k.str() == "capacitance") si.capacitance = positive_number(file, v, key + " (F)");
    else if (k.str() == "length") si.length = positive_number(file, v, key + " (m)");
    else if (k.str() == "speed") si.speed = positive_number(file, v, key + " (m/s)");
    else fail(file, v, fmt::format("unknown key {}: allowed capacitance, length, speed", key));
  }
  if (!(si.capacitance > 0 && si.length > 0 && si.speed > 0))
    fail(file, node, "optimize.si needs all of capacitance (F), length (m), speed (m/s)");
  spec.si = si;
}

} // namespace

OptimizeSpec parse_optimize(std::string_view text, const std::filesystem::path& file) {
  toml::table doc;
  try {
    doc = toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("optimization file {}:{}:{}: TOML syntax error: {}", file.string(),
                                 e.source().begin.line, e.source().begin.column, e.description()));
  }
  for (auto&& [k, v] : doc)
    if (k.str() != "optimize")
      fail(file, v, fmt::format("unknown key '{}': an optimization file holds only [optimize] "
                                "(case keys go in [optimize.set] or in the base case)",
                                k.str()));
  const toml::table* opt = doc["optimize"].as_table();
  if (!opt) throw InputError(fmt::format("optimization file '{}' has no [optimize] table", file.string()));
  for (auto&& [k, v] : *opt)
    if (std::find(kKeys.begin(), kKeys.end(), k.str()) == kKeys.end())
      fail(file, v, fmt::format("unknown key optimize.{}: allowed base, out, objective, goal, "
                                "evaluations, initial, batch, jobs, seed, start, guideline, "
                                "omega_s, set, vary, si",
                                k.str()));
  OptimizeSpec spec;
  spec.file = file;
  spec.text = std::string(text);

  const auto base = (*opt)["base"].value<std::string>();
  if (!base || base->empty())
    throw InputError(fmt::format("optimization file {}: optimize.base is missing: give the case "
                                 "file every evaluation starts from",
                                 file.string()));
  spec.base = file.parent_path() / *base;
  if (const toml::node* n = opt->get("out")) {
    const auto o = n->value<std::string>();
    if (!o || o->empty()) fail(file, *n, "optimize.out: allowed a non-empty path");
    spec.out = *o;
  } else {
    spec.out = std::filesystem::path("runs") / file.stem();
  }
  if (const toml::node* n = opt->get("objective")) {
    const auto o = n->value<std::string>();
    if (!o || o->empty()) fail(file, *n, "optimize.objective: allowed a result column of sweep.csv, such as cp");
    spec.objective = *o;
  }
  if (const toml::node* n = opt->get("goal")) {
    const auto g = n->value<std::string>();
    if (g == "max") spec.maximize = true;
    else if (g == "min") spec.maximize = false;
    else fail(file, *n, fmt::format("optimize.goal = {}: allowed \"max\", \"min\"", node_text(*n)));
  }
  if (const toml::node* n = opt->get("evaluations"))
    spec.evaluations = count(file, *n, "optimize.evaluations", kMaxEvaluations);
  if (const toml::node* n = opt->get("initial"))
    spec.initial = count(file, *n, "optimize.initial", spec.evaluations);
  if (const toml::node* n = opt->get("batch"))
    spec.batch = count(file, *n, "optimize.batch", spec.evaluations);
  if (const toml::node* n = opt->get("jobs"))
    spec.jobs = static_cast<int>(count(file, *n, "optimize.jobs", 4096));
  if (const toml::node* n = opt->get("seed")) {
    const auto s = n->value<std::int64_t>();
    if (!n->is_integer() || !s || *s < 0)
      fail(file, *n, fmt::format("optimize.seed = {}: allowed an integer >= 0", node_text(*n)));
    spec.seed = static_cast<std::uint64_t>(*s);
  }
  if (const toml::node* n = opt->get("start")) {
    const auto s = n->value<std::string>();
    if (s == "nearest") spec.start = Start::Nearest;
    else if (s == "rest") spec.start = Start::Rest;
    else if (s == "both") spec.start = Start::Both;
    else fail(file, *n, fmt::format("optimize.start = {}: allowed \"nearest\", \"rest\", \"both\"", node_text(*n)));
  }
  if (const toml::node* n = opt->get("guideline")) {
    const auto g = n->value<bool>();
    if (!n->is_boolean() || !g) fail(file, *n, fmt::format("optimize.guideline = {}: allowed true, false", node_text(*n)));
    spec.guideline = *g;
  }
  if (const toml::node* n = opt->get("omega_s")) spec.omega_s = positive_number(file, *n, "optimize.omega_s");
  if (const toml::node* n = opt->get("si")) read_si(file, *n, spec);

  toml::table set;
  std::vector<std::pair<std::string, const toml::node*>> set_leaves;
  if (const toml::node* n = opt->get("set")) {
    const toml::table* t = n->as_table();
    if (!t) fail(file, *n, "optimize.set must be a table of case keys, as [sweep.set]");
    set = *t;
    flatten(*t, "", set_leaves, false);
  }
  {
    std::ostringstream os;
    os << toml::table{{"set", set}};
    spec.set_toml = os.str();
  }
  const toml::node* vary = opt->get("vary");
  if (!vary || !vary->as_table() || vary->as_table()->empty())
    throw InputError(fmt::format("optimization file {}: [optimize.vary] is missing or empty: give "
                                 "each searched key as \"section.key\" = {{ min = A, max = B }}",
                                 file.string()));
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  flatten(*vary->as_table(), "", leaves, true);
  for (const auto& [key, node] : leaves) {
    spec.dims.push_back(read_dimension(file, key, *node));
    for (const auto& [set_key, set_node] : set_leaves)
      if (set_key == key)
        fail(file, *set_node, fmt::format("{} is both set ([optimize.set]) and searched "
                                          "([optimize.vary]): give it in one of them",
                                          key));
  }
  if (spec.batch > spec.evaluations)
    fail(file, *opt->get("batch"), "optimize.batch: at most optimize.evaluations");
  return spec;
}

OptimizeSpec load_optimize(const std::filesystem::path& file) {
  constexpr std::uintmax_t kMaxBytes = std::uintmax_t(1) << 20;
  if (std::filesystem::is_directory(file))
    throw InputError(fmt::format("cannot open optimization file '{}': it is a directory", file.string()));
  std::string text;
  try {
    text = output::read_regular_file(file, kMaxBytes);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("cannot read optimization file: {}", e.what()));
  }
  return parse_optimize(text, file);
}

} // namespace piezoflag::optimize
