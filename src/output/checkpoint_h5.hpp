#pragma once
/// \file checkpoint_h5.hpp
/// checkpoint.h5: a Checkpoint as one HDF5 file, one dataset per array (its name with
/// '/' written as '.'), the time as the root attribute "t" and again as the dataset "_t".
/// Every non-empty dataset is chunked with HDF5's Fletcher32 checksum filter, so a
/// flipped or lost byte in the data is found when it is read. The root attributes
/// "case" (the resolved case text) and "case_hash" bind the checkpoint to its case.

#include <filesystem>
#include <string>

#include "piezoflag/checkpoint.hpp"

namespace piezoflag {

/// The case a checkpoint belongs to (config/case_binding.hpp).
struct CaseBinding {
  std::string case_text; ///< the resolved case (config.toml text)
  std::string case_hash; ///< case_hash() of it
};

/// A checkpoint with the case it was written for (empty when the file names none).
struct BoundCheckpoint {
  Checkpoint checkpoint;
  CaseBinding binding;
};

/// Writes `file` atomically: a temporary beside it, read back and checked, then a rename,
/// so a run killed (or a disk that fails) while writing keeps the previous checkpoint
/// whole. std::runtime_error naming the file and the cause when it cannot.
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c,
                      const CaseBinding& binding = {});
/// Reads a checkpoint, verifying every dataset's checksum; std::runtime_error naming the
/// file and what is wrong (missing, truncated, not HDF5, a dataset whose checksum fails,
/// written without checksums) otherwise.
BoundCheckpoint read_bound_checkpoint(const std::filesystem::path& file);
/// read_bound_checkpoint without the binding.
Checkpoint read_checkpoint(const std::filesystem::path& file);

} // namespace piezoflag
