#pragma once
/// \file checkpoint_h5.hpp
/// checkpoint.h5: a Checkpoint as one HDF5 file, one dataset per array (its name with
/// '/' written as '.'), the time as the root attribute "t".

#include <filesystem>

#include "coupling/checkpoint.hpp"

namespace piezoflag {

/// Writes `file` atomically (a temporary beside it, then a rename): a run killed while
/// writing keeps the previous checkpoint.
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c);
/// Reads a checkpoint; std::runtime_error naming the file if it is missing or unreadable.
Checkpoint read_checkpoint(const std::filesystem::path& file);

} // namespace piezoflag
