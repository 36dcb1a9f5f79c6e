#pragma once
/// \file summary_json.hpp
/// summary.json (DESIGN.md §6), written so that a reader never sees half a file.

#include <nlohmann/json.hpp>

#include <filesystem>

namespace piezoflag::output {

/// Writes `j` pretty-printed (2-space indent, trailing newline) to `path` + ".tmp",
/// then renames that onto `path`. The rename is atomic on POSIX file systems, so a
/// reader sees either the old file or the whole new one.
///
/// Non-finite doubles (NaN, +-inf) are written as `null`, as nlohmann::json does:
/// the file stays valid JSON, and a reader must treat null as "not available".
/// Strings that are not valid UTF-8 are written with U+FFFD in place of bad bytes
/// rather than failing the write.
///
/// Throws std::runtime_error naming the path if the file cannot be written or renamed;
/// the .tmp file is removed in that case.
void write_json_atomically(const std::filesystem::path& path, const nlohmann::json& j);

} // namespace piezoflag::output
