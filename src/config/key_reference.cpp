/// \file key_reference.cpp
/// The case-file key reference (docs/case-keys.md) as the schema documents itself.

#include <string>
#include <string_view>

#include <fmt/format.h>

#include "config.hpp"
#include "config/case_schema.hpp"

namespace piezoflag {

namespace config {

std::vector<TableDoc> case_key_tables() {
  DocWriter d;
  const Params defaults;
  for (const CaseSection& s : case_sections())
    s.entry.document(d, defaults, Pass::Tables); // a case's top level has tables only
  return d.tables;
}

} // namespace config

namespace {

/// Text for a Markdown table cell: pipes end a cell and `*` starts emphasis, so both are
/// escaped, except inside `code`, where a backslash would be shown.
std::string cell(std::string_view text) {
  std::string out;
  bool code = false;
  for (char c : text) {
    if (c == '`') code = !code;
    if (c == '|' || (c == '*' && !code)) out += '\\';
    out += c;
  }
  return out;
}

std::string table_heading(const config::TableDoc& t) {
  const bool top = t.path.find('.') == std::string::npos && !t.model;
  // "[flag] or [[flag]]": each table name in code, the "or" not.
  std::string title = "`" + t.title + "`";
  for (std::size_t at = title.find(" or "); at != std::string::npos; at = title.find(" or ", at + 6))
    title.replace(at, 4, "` or `");
  std::string heading = fmt::format("{} {}", top ? "##" : "###", title);
  if (t.model)
    heading += fmt::format(" (fluid.model = \"{}\" only)", to_string(*t.model));
  return heading;
}

std::string key_row(const config::KeyDoc& k) {
  // An empty default is a key without one (a probe's name): say so, not `""`.
  const std::string value = k.default_value == "\"\"" ? "none" : "`" + k.default_value + "`";
  return fmt::format("| `{}` | {} | {} | {} | {} |\n", k.name, k.type, cell(value),
                     cell(k.allowed), cell(k.doc));
}

constexpr std::string_view kPreamble = R"(# Case-file keys

<!-- Generated from the case schema (src/config/case_schema.cpp); do not edit by hand.
     Regenerate: ./build/piezoflag keys > docs/case-keys.md
     (the test suite `config` fails while this file and the schema disagree). -->

Every key of a case file, as the parser reads it (`src/config/case_schema.cpp`). Every key
is optional: a key that is not written keeps its default, the member initializer in
`include/piezoflag/params.hpp`; an unknown key or section is an error, and so is a value of
the wrong type or outside the allowed range (the message names the key, the value, what is
allowed and file:line:col). An integer is taken where a float is expected, not the other way
round. Everything is non-dimensional: lengths by L, speeds by U, times by L/U, density by
rho. `--set section.key=value` sets any key of a table below (not of an array of tables).

The keys of a fluid model are read only with that `fluid.model`, and are an error with
any other. `config.toml` in a run directory is the resolved case, written by the same schema:
the keys below in this order, each with the value the run used (`[flag]` and `[circuit]`
only with a flag, `[coupling]` and the keys of navier_stokes only with that model).
)";

} // namespace

std::string case_key_reference_markdown() {
  std::string out(kPreamble);
  for (const config::TableDoc& t : config::case_key_tables()) {
    out += fmt::format("\n{}\n\n{}\n", table_heading(t), t.doc);
    if (t.keys.empty()) continue;
    out += "\n| key | type | default | allowed | meaning |\n|---|---|---|---|---|\n";
    for (const config::KeyDoc& k : t.keys)
      out += key_row(k);
  }
  return out;
}

} // namespace piezoflag
