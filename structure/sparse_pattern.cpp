#include "sparse_pattern.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace piezoflag {

void SparsePattern::begin() {
  cursor_ = 0;
  if (built_) {
    std::fill(values_.begin(), values_.end(), 0.0);
  } else {
    rec_row_.clear();
    rec_col_.clear();
    rec_val_.clear();
  }
}

void SparsePattern::add(int row, int col, double v) {
  if (!built_) {
    if (row < 0 || row >= n_ || col < 0 || col >= n_)
      throw std::logic_error("SparsePattern: entry outside the matrix");
    rec_row_.push_back(row);
    rec_col_.push_back(col);
    rec_val_.push_back(v);
    return;
  }
  if (cursor_ >= slot_.size() || rec_row_[cursor_] != row || rec_col_[cursor_] != col)
    throw std::logic_error("SparsePattern: push sequence differs from the recorded pattern");
  values_[slot_[cursor_++]] += v;
}

void SparsePattern::end() {
  if (built_) {
    if (cursor_ != slot_.size())
      throw std::logic_error("SparsePattern: fewer pushes than the recorded pattern");
    return;
  }
  // Sort the pushes by (col, row); duplicates share one slot.
  std::vector<std::size_t> order(rec_row_.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return rec_col_[a] != rec_col_[b] ? rec_col_[a] < rec_col_[b] : rec_row_[a] < rec_row_[b];
  });
  slot_.assign(order.size(), 0);
  colptr_.assign(n_ + 1, 0);
  rowind_.clear();
  int last_row = -1, last_col = -1;
  for (std::size_t idx : order) {
    if (rec_row_[idx] != last_row || rec_col_[idx] != last_col) {
      rowind_.push_back(rec_row_[idx]);
      ++colptr_[rec_col_[idx] + 1];
      last_row = rec_row_[idx];
      last_col = rec_col_[idx];
    }
    slot_[idx] = static_cast<std::int64_t>(rowind_.size()) - 1;
  }
  for (int c = 0; c < n_; ++c)
    colptr_[c + 1] += colptr_[c];
  values_.assign(rowind_.size(), 0.0);
  for (std::size_t idx = 0; idx < slot_.size(); ++idx)
    values_[slot_[idx]] += rec_val_[idx];
  built_ = true;
  cursor_ = slot_.size();
}

} // namespace piezoflag
