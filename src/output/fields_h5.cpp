#include "output/fields_h5.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace piezoflag::output {

namespace {

/// The innermost message on HDF5's error stack (e.g. "unable to open file: ...
/// errno = 2, error message = 'No such file or directory'"): the C++ exception only
/// says which call failed, and dontPrint() hides the stack that says why.
std::string innermost_hdf5_error() {
  std::string message;
  auto take_first = [](unsigned n, const H5E_error2_t* err, void* out) -> herr_t {
    if (n == 0 && err->desc) *static_cast<std::string*>(out) = err->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, take_first, &message);
  return message;
}

/// Rethrows an HDF5 exception as std::runtime_error naming the file and the object.
[[noreturn]] void rethrow(const H5::Exception& e, const std::filesystem::path& path,
                          const std::string& object) {
  const std::string cause = innermost_hdf5_error();
  throw std::runtime_error(fmt::format("HDF5 file '{}', {}: {} failed: {}{}{}", path.string(),
                                       object, e.getFuncName(), e.getDetailMsg(),
                                       cause.empty() ? "" : ": ", cause));
}

/// Variable-length UTF-8 strings: h5py reads them as str, not bytes.
H5::StrType string_type() {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  t.setCset(H5T_CSET_UTF8);
  return t;
}

/// Opens attribute `name` if it exists with the wanted type class, else (re)creates it.
/// Replacing an attribute of another type keeps set_attribute() free of type clashes.
H5::Attribute open_or_create_attribute(H5::H5Object& obj, const std::string& name,
                                       const H5::DataType& type) {
  if (obj.attrExists(name)) {
    H5::Attribute a = obj.openAttribute(name);
    if (a.getTypeClass() == type.getClass()) return a;
    a.close();
    obj.removeAttr(name);
  }
  return obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
}

void write_string_attribute(H5::H5Object& obj, const std::string& name, const std::string& value) {
  const H5::StrType type = string_type();
  open_or_create_attribute(obj, name, type).write(type, value);
}

void write_double_attribute(H5::H5Object& obj, const std::string& name, double value) {
  const H5::DataType& type = H5::PredType::NATIVE_DOUBLE;
  open_or_create_attribute(obj, name, type).write(type, &value);
}

void describe(H5::DataSet& ds, const char* units, const char* description) {
  write_string_attribute(ds, "units", units);
  write_string_attribute(ds, "description", description);
}

/// Rows per chunk: about 64 KiB per chunk, so that appending one row at a time does
/// not rewrite large chunks, and reading a time range is not one I/O per row.
hsize_t chunk_rows(std::size_t width) {
  const std::size_t rows = (64 * 1024) / (sizeof(double) * std::max<std::size_t>(width, 1));
  return static_cast<hsize_t>(std::clamp<std::size_t>(rows, 1, 1024));
}

void check_length(const char* name, std::size_t got, std::size_t want) {
  if (got != want)
    throw std::invalid_argument(
        fmt::format("FieldsH5::append: '{}' has {} entries, expected {}", name, got, want));
}

std::size_t checked_node_count(const std::filesystem::path& path, std::span<const double> s_nodes,
                               std::span<const double> s_mid) {
  if (s_nodes.size() < 2 || s_mid.size() + 1 != s_nodes.size())
    throw std::invalid_argument(
        fmt::format("FieldsH5 '{}': need N+1 >= 2 nodes and N midpoints, got {} and {}",
                    path.string(), s_nodes.size(), s_mid.size()));
  return s_nodes.size();
}

H5::H5File create_file(const std::filesystem::path& path) {
  H5::Exception::dontPrint(); // errors are reported by our exceptions, not on stderr
  try {
    return H5::H5File(path.string(), H5F_ACC_TRUNC);
  } catch (const H5::Exception& e) {
    rethrow(e, path, "creating the file");
  }
}

} // namespace

FieldsH5::FieldsH5(const std::filesystem::path& path, std::span<const double> s_nodes,
                   std::span<const double> s_mid)
    : path_(path), n_nodes_(checked_node_count(path, s_nodes, s_mid)), file_(create_file(path)) {
  try {
    write_string_attribute(file_, "status", "partial");
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "root attribute status");
  }
  const std::size_t n_seg = n_nodes_ - 1;
  create_static("s", s_nodes, "1", "arc length at the nodes, by L");
  create_static("s_mid", s_mid, "1", "arc length at the segment midpoints, by L");
  time_ = create_series("time", 0, "1", "time of the snapshot, by L/U");
  x_ = create_series("x", n_nodes_, "1", "node x position, lengths by L");
  y_ = create_series("y", n_nodes_, "1", "node y position, lengths by L");
  v_ = create_series("v", n_nodes_, "1", "voltage at the nodes, normalized (DESIGN.md 2)");
  curvature_ = create_series("curvature", n_nodes_, "1",
                             "signed curvature Lambda = X_ss . n at the nodes, by 1/L");
  tension_ = create_series("tension", n_seg, "1",
                           "tension sigma per segment, non-dimensional (DESIGN.md 2)");
  flush("creating the datasets");
}

std::vector<std::string> FieldsH5::dataset_names() {
  return {"s", "s_mid", "time", "x", "y", "v", "curvature", "tension"};
}

void FieldsH5::create_static(const std::string& name, std::span<const double> values,
                             const char* units, const char* description) {
  try {
    const hsize_t dims[1] = {values.size()};
    H5::DataSet ds = file_.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims));
    ds.write(values.data(), H5::PredType::NATIVE_DOUBLE);
    describe(ds, units, description);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "dataset /" + name);
  }
}

// width 0 means a 1-d series (n); otherwise a 2-d one (n, width).
H5::DataSet FieldsH5::create_series(const std::string& name, std::size_t width, const char* units,
                                    const char* description) {
  try {
    const int rank = width == 0 ? 1 : 2;
    const hsize_t dims[2] = {0, width};
    const hsize_t maxdims[2] = {H5S_UNLIMITED, width};
    const hsize_t chunk[2] = {chunk_rows(width), width};
    H5::DSetCreatPropList props;
    props.setChunk(rank, chunk);
    H5::DataSet ds = file_.createDataSet(name, H5::PredType::NATIVE_DOUBLE,
                                         H5::DataSpace(rank, dims, maxdims), props);
    describe(ds, units, description);
    return ds;
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "dataset /" + name);
  }
}

void FieldsH5::check_sizes(const FieldSnapshot& snap) const {
  check_length("x", snap.x.size(), n_nodes_);
  check_length("y", snap.y.size(), n_nodes_);
  check_length("v", snap.v.size(), n_nodes_);
  check_length("curvature", snap.curvature.size(), n_nodes_);
  check_length("tension", snap.tension.size(), n_nodes_ - 1);
}

void FieldsH5::append(const FieldSnapshot& snap) {
  check_sizes(snap); // before any write, so a bad snapshot leaves the file consistent
  append_row(time_, "time", std::span<const double>(&snap.t, 1));
  append_row(x_, "x", snap.x);
  append_row(y_, "y", snap.y);
  append_row(v_, "v", snap.v);
  append_row(curvature_, "curvature", snap.curvature);
  append_row(tension_, "tension", snap.tension);
  ++rows_;
  flush(fmt::format("flushing snapshot {}", rows_));
}

// Grows `ds` by one row and writes `row` into it. rows_ is the index of the new row.
void FieldsH5::append_row(H5::DataSet& ds, const std::string& name, std::span<const double> row) {
  try {
    H5::DataSpace space = ds.getSpace();
    hsize_t dims[2] = {0, 0};
    space.getSimpleExtentDims(dims);
    dims[0] = rows_ + 1;
    ds.extend(dims);
    space = ds.getSpace();
    const hsize_t start[2] = {rows_, 0};
    const hsize_t count[2] = {1, row.size()};
    space.selectHyperslab(H5S_SELECT_SET, count, start);
    const hsize_t mem_dims[1] = {row.size()};
    ds.write(row.data(), H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, mem_dims), space);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "dataset /" + name);
  }
}

void FieldsH5::mark_complete() { set_attribute("status", std::string("complete")); }

void FieldsH5::set_attribute(const std::string& name, double value) {
  try {
    write_double_attribute(file_, name, value);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "root attribute " + name);
  }
  flush("root attribute " + name);
}

void FieldsH5::set_attribute(const std::string& name, const std::string& value) {
  try {
    write_string_attribute(file_, name, value);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "root attribute " + name);
  }
  flush("root attribute " + name);
}

// H5Fflush after every change: without it a crash can leave the superblock and
// B-trees stale, and the file unreadable.
void FieldsH5::flush(const std::string& what) {
  try {
    file_.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, what);
  }
}

} // namespace piezoflag::output
