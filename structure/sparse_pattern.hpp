#pragma once
/// \file sparse_pattern.hpp
/// Assembles a sparse matrix from a fixed sequence of (row, col, value) pushes into
/// compressed sparse column (CSC) storage. The first pass records the structure and
/// builds the map from push number to CSC slot; later passes only add values, so the
/// Jacobian is refilled in O(nnz) with no sorting. Callers must push the same (row, col)
/// sequence every pass (push zeros rather than skipping), which is checked.

#include <cstdint>
#include <vector>

namespace piezoflag {

class SparsePattern {
public:
  explicit SparsePattern(int n) : n_(n) {}

  /// Start a fill pass (values reset to zero).
  void begin();
  /// Add v at (row, col).
  void add(int row, int col, double v);
  /// End the pass; the first one builds the structure.
  void end();

  int size() const { return n_; }
  bool built() const { return built_; }
  std::int64_t nnz() const { return static_cast<std::int64_t>(rowind_.size()); }
  const std::vector<std::int64_t>& colptr() const { return colptr_; }
  const std::vector<std::int64_t>& rowind() const { return rowind_; }
  const std::vector<double>& values() const { return values_; }

private:
  int n_;
  bool built_ = false;
  std::size_t cursor_ = 0;
  std::vector<int> rec_row_, rec_col_;
  std::vector<double> rec_val_;
  std::vector<std::int64_t> slot_;
  std::vector<std::int64_t> colptr_, rowind_;
  std::vector<double> values_;
};

} // namespace piezoflag
