#pragma once
/// \file regular_file.hpp
/// Reading a whole input file that may have come from anywhere (a run directory received
/// from a colleague, a path typed by mistake): only a regular file is read, and only up to
/// a cap, so that /dev/zero, a FIFO or a directory is refused at once instead of filling
/// the memory or waiting forever.

#include <cstdint>
#include <filesystem>
#include <string>

namespace piezoflag::output {

/// The cap for the small files a run directory holds beside its records (summary.json,
/// sweep_case.json, run.log, a sweep's cases.csv): far above any real one.
inline constexpr std::uintmax_t kMaxSmallFileBytes = std::uintmax_t(64) << 20;

/// The bytes of `path`. Throws std::runtime_error naming the path when it cannot be
/// opened, is not a regular file (a FIFO, a device, a directory) or is larger than
/// `max_bytes`. A FIFO is opened without waiting for a writer.
std::string read_regular_file(const std::filesystem::path& path, std::uintmax_t max_bytes);

} // namespace piezoflag::output
