/// \file config.cpp
/// Case files in and out: parse_case and load_case (TOML text, `--set` overrides), and
/// resolved_toml. Both walk the case schema (config/case_schema.cpp), which holds every
/// key once, with its range; this file holds the order of the sections' reads and the
/// overrides.

#include "config.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "config/case_schema.hpp"
#include "config/run_budget.hpp"
#include "config/section_reader.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag {

using config::fail;
using config::kOverridePrefix;
using config::Section;

/// Shortest text that reads back to the same double, and always reads back as a float.
std::string real_text(double x) {
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0"; // "n": nan, inf
  return s;
}

/// A TOML basic string, "..." with escapes: the same quotes as in messages' lists.
std::string string_text(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
    case '"': out += "\\\""; break;
    case '\\': out += "\\\\"; break;
    case '\n': out += "\\n"; break;
    case '\t': out += "\\t"; break;
    case '\r': out += "\\r"; break;
    default:
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
        out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(c)));
      else
        out += c;
    }
  }
  return out + '"';
}

namespace {

/// The sections in the schema's order; the checks across sections once the sections they
/// look at are read; then the sections held for after the checks; then unknown sections.
/// The order decides which error a case with several errors reports.
Params read_case(const toml::table& doc) {
  Params p;
  Section root(&doc, "");
  std::vector<const config::CaseSection*> held;
  for (const config::CaseSection& s : config::case_sections()) {
    if (s.after_case_checks) {
      held.push_back(&s);
      continue;
    }
    // A held section is named (and its type checked) before the next section is read, so
    // the list of allowed sections in messages keeps the schema's order.
    for (const config::CaseSection* h : held)
      root.section(h->entry.name);
    s.entry.read(root, p);
  }
  config::settle_case(root, p);
  for (const config::CaseSection* h : held)
    h->entry.read(root, p);
  root.finish();
  // Last: a case whose keys are each fine may still ask for more steps or output than
  // its budgets allow.
  check_run_budget(p);
  return p;
}

// ---------------------------------------------------------------- overrides

/// Tables merge key by key, so `--set flag.initial.shape=arc` keeps the rest of
/// [flag.initial]; anything else replaces what was there.
/// An array of tables takes `--set name.K.key=value` into its entry K (0-based), e.g.
/// body.1.diameter; an index past its end is an error naming the entries there are.
void merge(toml::table& into, toml::table&& from, const std::string& path = "");

void merge_into_entries(toml::array& entries, toml::table&& by_index, const std::string& path) {
  for (auto&& [index, node] : by_index) {
    const std::string k(index.str());
    const bool digits = !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
      return std::isdigit(static_cast<unsigned char>(c));
    });
    toml::table* sub = node.as_table();
    if (!digits || !sub)
      throw InputError(fmt::format("--set {}.{}: [[{}]] is an array of tables; address an "
                                   "entry by its 0-based index, {}.0.KEY=VALUE",
                                   path, k, path, path));
    const std::size_t i = std::stoul(k);
    if (k.size() > 6 || i >= entries.size())
      throw InputError(fmt::format("--set {}.{}: [[{}]] has {} entries (indices 0 to {})", path,
                                   k, path, entries.size(), entries.size() - 1));
    merge(*entries.get(i)->as_table(), std::move(*sub), path + "." + k);
  }
}

void merge(toml::table& into, toml::table&& from, const std::string& path) {
  for (auto&& [key, node] : from) {
    const std::string name = path.empty() ? std::string(key.str()) : path + "." + std::string(key.str());
    toml::table* sub = node.as_table();
    toml::table* target = into.get_as<toml::table>(key.str());
    toml::array* entries = into.get_as<toml::array>(key.str());
    if (sub && target)
      merge(*target, std::move(*sub), name);
    else if (sub && entries && !entries->empty() && entries->is_array_of_tables())
      merge_into_entries(*entries, std::move(*sub), name);
    else
      into.insert_or_assign(key, std::move(node));
  }
}

bool is_bare_key_path(std::string_view key) {
  if (key.empty() || key.front() == '.' || key.back() == '.' ||
      key.find("..") != std::string_view::npos)
    return false;
  for (char c : key)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return false;
  return true;
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

/// `section.key=value` as a one-entry TOML document whose nodes carry "--set ..." as
/// their source, so every later message can say the value came from the command line.
toml::table parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError(fmt::format("malformed --set '{}': expected section.key=value", text));
  const std::string key(trim(std::string_view(text).substr(0, eq)));
  const std::string value(trim(std::string_view(text).substr(eq + 1)));
  if (!is_bare_key_path(key))
    throw InputError(
        fmt::format("malformed --set '{}': expected section.key=value with a dotted key such as "
                    "flag.stiffness",
                    text));
  const std::string source = std::string(kOverridePrefix) + text;
  toml::table doc;
  try {
    doc = toml::parse(key + " = " + value, std::string_view(source));
  } catch (const toml::parse_error&) {
    // Not a TOML value: take it as a plain string, so `solver.method=ida` works.
    try {
      doc = toml::parse(key + " = " + string_text(value), std::string_view(source));
    } catch (const toml::parse_error& e) { // e.g. bytes that are not UTF-8
      throw InputError(fmt::format("malformed --set '{}': {}", text, e.description()));
    }
  }
  // A value with a newline in it could smuggle in more keys; allow exactly one path.
  const toml::table* level = &doc;
  std::string_view rest = key;
  while (true) {
    if (level->size() != 1)
      throw InputError(fmt::format("malformed --set '{}': expected a single value", text));
    const auto dot = rest.find('.');
    if (dot == std::string_view::npos) break;
    level = level->get_as<toml::table>(rest.substr(0, dot));
    rest = rest.substr(dot + 1);
  }
  return doc;
}

/// The key at the start of line `line` (1-based) of `text`, as written: up to the '='.
std::string key_written_at(std::string_view text, std::size_t line) {
  std::size_t at = 0;
  for (std::size_t l = 1; l < line && at != std::string_view::npos; ++l) {
    at = text.find('\n', at);
    if (at != std::string_view::npos) ++at;
  }
  if (at == std::string_view::npos) return {};
  const std::string_view rest = text.substr(at, text.find('\n', at) - at);
  const auto eq = rest.find('=');
  return eq == std::string_view::npos ? std::string() : std::string(trim(rest.substr(0, eq)));
}

/// toml++'s message, with a redefined key shown as the file writes it (its own rendering
/// of a quoted key is garbled: '"t_t_end" ' for "t_end").
std::string syntax_error_text(std::string_view text, const toml::parse_error& e) {
  const std::string description(e.description());
  if (description.find("cannot redefine existing") != std::string::npos &&
      description.find("existing table") == std::string::npos) {
    const std::string key = key_written_at(text, e.source().begin.line);
    if (!key.empty())
      return fmt::format("TOML syntax error: the key {} is given twice in its table", key);
  }
  return fmt::format("TOML syntax error: {}", description);
}

} // namespace

// ---------------------------------------------------------------- public

Params parse_case(std::string_view toml_text, const std::string& source_name,
                  const std::vector<std::string>& overrides) {
  toml::table doc;
  try {
    doc = toml::parse(toml_text, std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    fail(syntax_error_text(toml_text, e), e.source());
  }
  for (const std::string& text : overrides)
    merge(doc, parse_override(text));
  return read_case(doc);
}

/// The largest case file read (a sweep's base case with many [[body]] tables is kB).
constexpr std::size_t kMaxCaseFileBytes = std::size_t{16} << 20;

Params load_case(const std::string& path, const std::vector<std::string>& overrides) {
  if (std::filesystem::is_directory(path))
    throw InputError(fmt::format("cannot open case file '{}': it is a directory", path));
  // A FIFO would block the open, a device (/dev/zero) never end: only files are cases.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw InputError(fmt::format("cannot open case file '{}': it is not a regular file (a "
                                 "FIFO, a device or a socket)",
                                 path));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(fmt::format("cannot open case file '{}': {}", path, std::strerror(errno)));
  // Read at most the cap and one byte more: a case is a few kB, and /dev/zero or a
  // data file given by mistake must not fill the memory.
  std::string text(kMaxCaseFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InputError(fmt::format("cannot read case file '{}'", path));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxCaseFileBytes)
    throw InputError(fmt::format("case file '{}' is larger than {} MiB: not a case file", path,
                                 kMaxCaseFileBytes >> 20));
  return parse_case(text, path, overrides);
}

std::string resolved_toml(const Params& p) {
  config::TomlWriter w;
  w.out = "# The case as resolved: every key, defaults filled in (piezoflag run config.toml\n"
          "# repeats the run).\n";
  for (const config::CaseSection& s : config::case_sections())
    s.entry.write(w, p, config::Pass::Tables); // a case's top level has tables only
  return w.out;
}

} // namespace piezoflag
