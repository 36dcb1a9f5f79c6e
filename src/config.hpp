#pragma once
/// \file config.hpp
/// Case files (DESIGN.md §6): TOML in, validated Params out, and the resolved case
/// back out as TOML. Defaults live in params.hpp only; this file checks keys and ranges.

#include <string>
#include <string_view>
#include <vector>

#include "piezoflag/params.hpp"

namespace piezoflag {

/// Parse a TOML case file, apply `--set section.key=value` overrides (applied in order,
/// after the file), validate, and return the Params. Throws InputError on any bad input:
/// a file that cannot be read, a TOML syntax error, an unknown key, a wrong type, a value
/// out of range; the message names the key, the value, what is allowed and file:line:col.
Params load_case(const std::string& path, const std::vector<std::string>& overrides = {});

/// Same as load_case, from TOML text; `source_name` stands for the file in messages.
Params parse_case(std::string_view toml_text, const std::string& source_name,
                  const std::vector<std::string>& overrides = {});

/// The resolved case (every key, defaults filled in) as TOML text that parse_case reads
/// back to the same Params, bit for bit. Written to <run dir>/config.toml.
std::string resolved_toml(const Params& p);

} // namespace piezoflag
