#pragma once
/// \file fields_h5.hpp
/// fields.h5 (DESIGN.md §6): beam field snapshots in HDF5.
///
/// Layout (all doubles; N = number of segments, n = snapshots written so far):
///
///     /s          (N+1)        arc length at the nodes
///     /s_mid      (N)          arc length at the segment midpoints
///     /time       (n)          time of each snapshot
///     /x, /y      (n, N+1)     node positions
///     /v          (n, N+1)     voltage at the nodes
///     /curvature  (n, N+1)     signed curvature Lambda at the nodes
///     /tension    (n, N)       tension sigma per segment
///
/// Every dataset has string attributes `units` and `description`. The root group has
/// the string attribute `status`: "partial" until mark_complete(), then "complete",
/// plus whatever set_attribute() adds.
///
/// While the writer has the file open, HDF5 1.10 holds a file lock: another process
/// (h5py, h5dump) can read it live only with HDF5_USE_FILE_LOCKING=FALSE. Once the
/// writer exits, or dies, the file opens normally.

#include <piezoflag/results.hpp>

#include <H5Cpp.h>

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace piezoflag::output {

/// Writes fields.h5, one row per snapshot, flushing after each so that a run that dies
/// leaves a readable file (marked "partial").
/// HDF5 failures are thrown as std::runtime_error naming the file and the dataset.
class FieldsH5 {
public:
  /// Creates (truncates) `path` with the static datasets /s and /s_mid and empty
  /// extendible ones for the snapshots; status is "partial".
  /// Throws std::invalid_argument unless s_mid.size() + 1 == s_nodes.size() >= 2.
  FieldsH5(const std::filesystem::path& path, std::span<const double> s_nodes,
           std::span<const double> s_mid);

  FieldsH5(const FieldsH5&) = delete;
  FieldsH5& operator=(const FieldsH5&) = delete;

  /// Appends one snapshot to /time, /x, /y, /v, /curvature, /tension and flushes the file.
  /// Throws std::invalid_argument if a node array has not N+1 entries or tension not N
  /// (nothing is written then).
  void append(const FieldSnapshot& snap);

  /// Sets the root attribute status = "complete" and flushes.
  void mark_complete();

  /// Sets (or replaces) a double attribute on the root group.
  void set_attribute(const std::string& name, double value);
  /// Sets (or replaces) a string attribute on the root group.
  void set_attribute(const std::string& name, const std::string& value);

  /// Number of snapshots written.
  std::size_t snapshots() const { return rows_; }

  /// Names of all datasets, in the order of the layout above (for the README and tests).
  static std::vector<std::string> dataset_names();

private:
  void create_static(const std::string& name, std::span<const double> values, const char* units,
                     const char* description);
  H5::DataSet create_series(const std::string& name, std::size_t width, const char* units,
                            const char* description);
  void append_row(H5::DataSet& ds, const std::string& name, std::span<const double> row);
  void check_sizes(const FieldSnapshot& snap) const;
  void flush(const std::string& what);

  std::filesystem::path path_;
  std::size_t n_nodes_;
  std::size_t rows_ = 0;
  H5::H5File file_;
  H5::DataSet time_, x_, y_, v_, curvature_, tension_;
};

} // namespace piezoflag::output
