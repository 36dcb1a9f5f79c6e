#pragma once
/// \file summary_json.hpp
/// The JSON files of a run directory (summary.json, analysis.json; docs/user-guide.md "The run
/// directory") and of a sweep (sweep_case.json), written so that a reader never sees half a file.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>

namespace piezoflag::output {

/// Writes `j` pretty-printed (2-space indent, trailing newline) to `path` through
/// write_text_atomically (atomic_file.hpp): a reader sees either the old file or the
/// whole new one.
///
/// Non-finite doubles (NaN, +-inf) are written as `null`, as nlohmann::json does:
/// the file stays valid JSON, and a reader must treat null as "not available".
/// Strings that are not valid UTF-8 are written with U+FFFD in place of bad bytes
/// rather than failing the write.
///
/// Throws std::runtime_error naming the path and the OS reason if the file cannot be
/// written or renamed; the temporary is removed in that case.
void write_json_atomically(const std::filesystem::path& path, const nlohmann::json& j);

/// The JSON object in `path`, or nothing when there is no such regular file, it is larger
/// than kMaxSmallFileBytes, or it does not hold a JSON object. Never waits: a FIFO or a device where a
/// summary belongs is no summary (output/regular_file.hpp). Never throws.
std::optional<nlohmann::json> read_json_object(const std::filesystem::path& path);

} // namespace piezoflag::output
