/// \file schema.cpp
/// The non-template parts of the schema machinery (schema.hpp).

#include "config/schema.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace piezoflag::config {

void TomlWriter::key(std::string_view name, const std::string& value) {
  out += fmt::format("{} = {}\n", name, value);
}

void TomlWriter::header(std::string_view text) {
  out += '\n';
  out += text;
  out += '\n';
}

TableDoc table_doc(std::string path, std::string title, std::string doc, bool array) {
  TableDoc t;
  t.path = std::move(path);
  t.title = std::move(title);
  t.doc = std::move(doc);
  t.array = array;
  return t;
}

std::pair<std::size_t, std::string> DocWriter::begin_table(TableDoc table) {
  if (!table.model) table.model = model; // a sub-table of a model's keys is that model's
  std::pair<std::size_t, std::string> saved{current, path};
  path = table.path;
  tables.push_back(std::move(table));
  current = tables.size() - 1;
  return saved;
}

void DocWriter::end_table(const std::pair<std::size_t, std::string>& saved) {
  current = saved.first;
  path = saved.second;
}

std::string join_path(std::string_view path, std::string_view name) {
  return path.empty() ? std::string(name) : fmt::format("{}.{}", path, name);
}

std::string pair_toml(const std::array<double, 2>& v) {
  return fmt::format("[{}, {}]", real_text(v[0]), real_text(v[1]));
}

void reject_model_keys(const Section& s, const std::vector<std::string>& names,
                       FluidModelKind model, FluidModelKind here) {
  if (!s.table()) return;
  for (auto&& [key, node] : *s.table()) {
    const std::string_view k = key.str();
    if (std::find(names.begin(), names.end(), k) == names.end()) continue;
    const std::string what = node.is_table() ? fmt::format("[{}]", s.full(k))
                             : node.is_array_of_tables()
                                 ? fmt::format("[[{}]]", s.full(k))
                                 : fmt::format("{} = {}", s.full(k), value_text(node));
    fail(fmt::format("{} applies only to {} = {} (here {} = {})", what, s.full("model"),
                     string_text(to_string(model)), s.full("model"), string_text(to_string(here))),
         key.source());
  }
}

} // namespace piezoflag::config
