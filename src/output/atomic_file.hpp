#pragma once
/// \file atomic_file.hpp
/// The one way the program writes a whole file (config.toml, summary.json,
/// analysis.json, the .xmf, line probes, sweep tables): a reader (ParaView reloading the
/// .xmf, a user or a sweep reading summary.json mid-run, a restart reading config.toml)
/// sees either the old file or the whole new one.

#include <filesystem>
#include <string_view>

namespace piezoflag::output {

/// Writes `text` to `path`.tmp-<pid> beside it, fsyncs that file, then renames it onto
/// `path`. The rename is atomic on POSIX file systems; the fsync before it makes sure
/// that after a crash `path` is never the renamed but still empty file that delayed
/// allocation can leave. The pid keeps two processes that write the same file (two
/// `analyze` of one run) off each other's temporary. The directory is not fsynced: a
/// crash may then lose the rename, which leaves the old, complete file.
///
/// Throws std::runtime_error naming `path`, the step that failed and the OS reason
/// (strerror), e.g. "cannot write '/r/summary.json': cannot create
/// '/r/summary.json.tmp-42': Permission denied"; the temporary is removed then.
void write_text_atomically(const std::filesystem::path& path, std::string_view text);

/// The temporary write_text_atomically writes for `path` in this process.
std::filesystem::path atomic_temp_path(const std::filesystem::path& path);

} // namespace piezoflag::output
