#pragma once
/// \file fields_h5.hpp
/// fields.h5 (docs/user-guide.md "The run directory"): beam field snapshots in HDF5.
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
/// These are the first flag's. Every flag m (0 included) also has the group /flags/m:
///
///     /flags/m/s, s_mid, x, y, v, curvature, tension   as above (for m = 0 soft links to
///                       the root datasets; for m >= 1 datasets of their own, rows as /time)
///     /flags/m/segments (N, 2) int  the node pairs of the N segments (the XDMF polyline)
///     /flags/m/xyz      (n, N+1, 3) (x, y, 0): a virtual view of x and y, for ParaView
///
/// and every fixed body k (add_body) a closed outline, static:
///
///     /bodies/k/xyz      (M, 3)    outline points (x, y, 0)
///     /bodies/k/segments (M, 2) int  point pairs, the last closing the outline
///
/// A file made by without_beam() (a scene with no beam) has no flag datasets.
///
/// Filters: every dataset with data of its own is chunked and carries HDF5's Fletcher32
/// checksum, so a flipped byte on disk fails the read (H5Dread) instead of returning a
/// wrong number; with compression 1..9 the snapshot series are also shuffled and deflated
/// at that level (run.field_compression). The virtual views hold no data (no filters).
///
/// Grid-fluid snapshots, after add_grid() (nx, ny cells in x and y):
///
///     /fluid/xc         (nx)          cell-centre x coordinates
///     /fluid/yc         (ny)          cell-centre y coordinates
///     /fluid/time       (n)           time of each grid snapshot
///     /fluid/u, /fluid/v, /fluid/p, /fluid/vorticity
///                       (n, ny, nx)   velocity, pressure, vorticity at the cell centres
///     /fluid/velocity   (n, ny, nx, 3) (u, v, 0): an HDF5 virtual dataset over /fluid/u
///                       and /fluid/v (no data of its own), for ParaView's vector filters
///
/// f[k, j, i] is snapshot k at (xc[i], yc[j]): x varies fastest, as in GridSnapshot.
/// fields.xmf (same stem, beside the .h5) describes the file for ParaView (Xdmf3ReaderT): a
/// temporal collection whose every step is a spatial collection of the grid (when there is
/// one), each flag (a polyline of N segments with v and curvature at the nodes, tension
/// per segment) and each body outline. With a grid the steps are the grid snapshots (each
/// with the flag rows of the same time); without one, the flag snapshots. It is rewritten
/// after every grid snapshot, after flag snapshots 1, 2, 4, 8, ... of a file without a
/// grid (so that rewriting it costs at most about twice its final size) and by
/// mark_complete(); it is replaced atomically, so it is always a complete XML file that
/// describes only snapshots already flushed to the .h5.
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

#include "output/hdf5_errors.hpp"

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
  /// `compression` 0 (none) .. 9: the deflate level of the snapshot series.
  FieldsH5(const std::filesystem::path& path, std::span<const double> s_nodes,
           std::span<const double> s_mid, int compression = 0);

  /// The same for a beam of n_segments equal segments: nodes s_k = k/N, midpoints
  /// (k + 1/2)/N.
  static FieldsH5 for_beam(const std::filesystem::path& path, int n_segments, int compression = 0);

  /// Creates (truncates) `path` with no beam datasets, for a scene without a beam;
  /// status is "partial". append() then throws; add_grid() adds the fluid group.
  static FieldsH5 without_beam(const std::filesystem::path& path, int compression = 0);

  /// Opens an existing file to continue a run (checkpoint/restart): drops the beam and
  /// grid snapshots later than t_keep, sets status "partial" and rewrites the .xmf.
  /// Throws std::runtime_error naming the file if it cannot be opened or read.
  static FieldsH5 reopen(const std::filesystem::path& path, double t_keep);
  /// What reopen() would find, read without changing the file: the flags' node counts
  /// (flag 0 first; none on a file without beam datasets). Throws std::runtime_error naming the file where reopen()
  /// would fail: a missing file or dataset, one of another rank, a time column shorter
  /// than the snapshots it dates. A restart calls it before it changes anything.
  struct Layout {
    std::vector<std::size_t> flag_nodes;
  };
  static Layout check_reopen(const std::filesystem::path& path, double t_keep);
  /// Destroyed by an exception (a write failed, and the exception says why), the HDF5
  /// objects' own complaints about closing are not printed.
  ~FieldsH5();
  FieldsH5(const FieldsH5&) = delete;
  FieldsH5& operator=(const FieldsH5&) = delete;

  /// Appends one snapshot to /time, /x, /y, /v, /curvature, /tension and flushes the file.
  /// Throws std::invalid_argument if a node array has not N+1 entries or tension not N
  /// (nothing is written then).
  /// Throws std::logic_error on a file made by without_beam().
  void append(const FieldSnapshot& snap);

  /// Adds flag number flags() (>= 1; flag 0 is the constructor's) of n_segments equal
  /// segments: the group /flags/m. Throws std::logic_error on a file without beam datasets
  /// or after the first snapshot; std::invalid_argument unless n_segments >= 1.
  std::size_t add_flag(int n_segments);
  /// Appends flag m's snapshot (m >= 1) to the row of the latest append(): call after
  /// append() of the same time. Throws std::invalid_argument on wrong sizes, a time that
  /// differs from the row's, or a row already written; nothing is written then.
  void append_flag(std::size_t m, const FieldSnapshot& snap);
  /// Number of flags (0 on a file made by without_beam()).
  std::size_t flags() const { return flags_.size(); }

  /// Adds a fixed body's closed outline (points x[i], y[i], >= 3 of them): /bodies/k.
  /// Throws std::invalid_argument on sizes that differ or fewer than 3 points.
  void add_body(std::span<const double> x, std::span<const double> y);
  std::size_t bodies() const { return n_bodies_; }

  /// Creates /fluid with the static /fluid/xc, /fluid/yc and empty extendible /fluid/time,
  /// /fluid/u, /fluid/v, /fluid/p, /fluid/vorticity (chunked by one snapshot), and flushes.
  /// Throws std::invalid_argument unless xc and yc each have >= 2 finite, strictly
  /// increasing values (a rectilinear mesh for ParaView); std::logic_error if called twice.
  void add_grid(std::span<const double> xc, std::span<const double> yc);

  /// Appends one grid snapshot, flushes the .h5, then rewrites the .xmf beside it.
  /// snap.xc and snap.yc must equal the grid given to add_grid() (the grid is static);
  /// u, v, p, vorticity must have nx * ny values each. Otherwise throws
  /// std::invalid_argument and writes nothing. Throws std::logic_error before add_grid().
  void append_grid(const GridSnapshot& snap);

  /// Sets the root attribute status = "complete", flushes and rewrites the .xmf.
  void mark_complete();

  /// Sets (or replaces) a double attribute on the root group.
  void set_attribute(const std::string& name, double value);
  /// Sets (or replaces) a string attribute on the root group.
  void set_attribute(const std::string& name, const std::string& value);

  /// Number of beam snapshots written.
  std::size_t snapshots() const { return rows_; }
  /// True once add_grid() has made (or reopen() found) the /fluid group.
  bool has_grid() const { return !xc_.empty(); }
  /// Number of grid snapshots written.
  std::size_t grid_snapshots() const { return grid_rows_; }

  /// The .h5 file and the .xmf file written beside it (fields.h5 -> fields.xmf).
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path xmf_path() const;

  /// Names of all beam datasets, in the order of the layout above (for the docs and tests).
  static std::vector<std::string> dataset_names();
  /// Full paths of all grid datasets, in the order of the layout above (/fluid/velocity,
  /// a virtual view, last).
  static std::vector<std::string> grid_dataset_names();

private:
  struct NoBeam {};
  FieldsH5(const std::filesystem::path& path, int compression, NoBeam);
  struct Reopen {};
  /// `dry`: open read-only and change nothing (check_reopen).
  FieldsH5(const std::filesystem::path& path, double t_keep, Reopen, bool dry = false);

  /// One flag's snapshot datasets (flag 0: the root ones).
  struct FlagSets {
    std::size_t n_nodes = 0, rows = 0;
    H5::DataSet x, y, v, curvature, tension;
  };

  void write_status_partial();
  void create_flag_group(std::size_t m, std::span<const double> s_nodes,
                         std::span<const double> s_mid);
  void create_segments(H5::Group& where, std::size_t n_points, bool closed);
  void reopen_flags();
  void append_flag_row(FlagSets& f, std::size_t row, const FieldSnapshot& snap,
                       const std::string& prefix);
  void create_static(H5::Group& where, const std::string& name, std::span<const double> values,
                     const char* units, const char* description);
  H5::DataSet create_series(H5::Group& where, const std::string& name,
                            const std::vector<hsize_t>& row_shape, const char* units,
                            const char* description);
  void create_view(H5::Group& where, const std::string& name, const std::string& x_path,
                   const std::string& y_path, const std::vector<hsize_t>& row_shape,
                   const char* units, const char* description);
  void append_slab(H5::DataSet& ds, const std::string& name, std::size_t index,
                   std::span<const double> values);
  void check_sizes(const FieldSnapshot& snap, std::size_t n_nodes) const;
  void check_grid_sizes(const GridSnapshot& snap) const;
  void write_xmf() const;
  void flush(const std::string& what);

  QuietHdf5Destructors quiet_; // first: destroyed after every HDF5 object below
  std::filesystem::path path_;
  bool dry_ = false; ///< opened read-only by check_reopen: nothing is written
  std::size_t rows_ = 0;
  H5::H5File file_;
  int compression_ = 0;
  H5::DataSet time_;
  std::vector<FlagSets> flags_;    ///< flags_[0] is the root datasets
  std::vector<double> flag_times_; ///< /time, for the .xmf
  std::size_t n_bodies_ = 0;
  std::vector<std::size_t> body_points_;

  // Grid fluid (after add_grid()).
  std::vector<double> xc_, yc_; ///< empty: no grid yet
  std::size_t grid_rows_ = 0;
  std::vector<double> grid_times_; ///< for the .xmf
  H5::Group fluid_;
  H5::DataSet grid_time_, u_, gv_, p_, vorticity_;
};

} // namespace piezoflag::output
