#include "output/checkpoint_h5.hpp"

#include <H5Cpp.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

#include "output/hdf5_errors.hpp"
#include "util/provenance.hpp"

namespace piezoflag {

namespace {

/// The dataset that repeats the attribute "t" under a checksum (attributes have none).
constexpr const char* kTimeDataset = "_t";
/// Elements per chunk: a chunk is one checksum; 64 Ki doubles (512 KiB) keeps the
/// per-chunk overhead negligible and a flipped byte localised.
constexpr hsize_t kChunk = 65536;

/// Dataset names may not contain '/' groups we did not create: flatten them.
std::string dataset_name(const std::string& key) {
  std::string s = key;
  for (char& c : s)
    if (c == '/') c = '.';
  return s;
}

H5::StrType utf8_type() {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  return type;
}

void put_string(H5::H5File& f, const std::string& name, const std::string& value) {
  const H5::StrType type = utf8_type();
  f.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, value);
}

std::string get_string(const H5::H5File& f, const std::string& name) {
  if (!f.attrExists(name)) return {};
  std::string value;
  H5::Attribute a = f.openAttribute(name);
  a.read(a.getStrType(), value);
  return value;
}

/// The provenance (util/provenance.hpp) as root string attributes, as in fields.h5.
void write_provenance_attributes(H5::H5File& f) {
  const nlohmann::json pv = provenance();
  for (const auto& [key, value] : pv.items())
    put_string(f, "provenance_" + key, value.is_string() ? value.get<std::string>() : value.dump());
  put_string(f, "provenance", pv.dump());
}

/// One array, chunked with the Fletcher32 checksum (an empty one has no data to guard,
/// and HDF5 cannot chunk an empty fixed-size dataset).
void write_array(H5::H5File& f, const std::string& name, const std::vector<double>& values) {
  const hsize_t n = values.size();
  H5::DSetCreatPropList props;
  if (n > 0) {
    const hsize_t chunk = std::min(n, kChunk);
    props.setChunk(1, &chunk);
    props.setFletcher32();
  }
  H5::DataSet ds =
      f.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n), props);
  if (n > 0) ds.write(values.data(), H5::PredType::NATIVE_DOUBLE);
}

bool has_fletcher32(const H5::DataSet& ds) {
  const H5::DSetCreatPropList props = ds.getCreatePlist();
  const int n = props.getNfilters();
  for (int i = 0; i < n; ++i) {
    unsigned flags = 0, config = 0;
    size_t nelem = 0;
    char name[64];
    if (props.getFilter(i, flags, nelem, nullptr, sizeof name, name, config) ==
        H5Z_FILTER_FLETCHER32)
      return true;
  }
  return false;
}

/// The innermost HDF5 message of the last failed call that went through `guarded`: taken
/// at once, because destroying the call's HDF5 objects while the exception unwinds makes
/// HDF5 calls that clear the error stack.
thread_local std::string last_cause;

/// Runs one HDF5 call, keeping the cause of its failure in last_cause.
template <class F> decltype(auto) guarded(F&& f) {
  try {
    return f();
  } catch (const H5::Exception&) {
    last_cause = output::innermost_hdf5_cause();
    throw;
  }
}

/// "checkpoint 'F' is damaged: WHAT (HDF5: cause)": the innermost HDF5 message says why.
[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
  const std::string cause = std::exchange(last_cause, {});
  throw std::runtime_error(fmt::format("checkpoint '{}' is unreadable or damaged: {}{}{}",
                                       file.string(), what, cause.empty() ? "" : " (HDF5: ",
                                       cause.empty() ? "" : cause + ")"));
}

/// The number of doubles in dataset `name`, checked before anything is allocated for it:
/// rank 1, a floating-point type of 8 bytes, and no more elements than the file holds
/// bytes for (a header that declares 1e11 doubles in a 200 kB file is damaged or forged).
hsize_t checked_extent(const H5::DataSet& ds, const std::filesystem::path& file,
                       const std::string& name, std::uintmax_t file_bytes) {
  const H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  if (rank != 1)
    throw std::runtime_error(fmt::format(
        "checkpoint '{}': dataset '{}' has rank {}; a checkpoint holds rank-1 arrays only",
        file.string(), name, rank));
  const H5::DataType type = ds.getDataType();
  if (type.getClass() != H5T_FLOAT || type.getSize() != sizeof(double))
    throw std::runtime_error(fmt::format("checkpoint '{}': dataset '{}' is not of 8-byte "
                                         "floating point (HDF5 class {}, {} bytes)",
                                         file.string(), name, int(type.getClass()),
                                         type.getSize()));
  hsize_t n = 0;
  space.getSimpleExtentDims(&n);
  if (n > file_bytes / sizeof(double) || ds.getStorageSize() < n * sizeof(double))
    throw std::runtime_error(fmt::format(
        "checkpoint '{}': dataset '{}' declares {} values but the file stores {} bytes of it "
        "({} in all): damaged",
        file.string(), name, n, ds.getStorageSize(), file_bytes));
  return n;
}

BoundCheckpoint read_checked(const std::filesystem::path& file) {
  H5::Exception::dontPrint();
  BoundCheckpoint out;
  std::error_code size_ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(file, size_ec);
  if (size_ec || !std::filesystem::is_regular_file(file))
    throw std::runtime_error(
        fmt::format("checkpoint '{}' is not a regular file that can be read", file.string()));
  Checkpoint& c = out.checkpoint;
  std::string object = "the file (truncated, or not HDF5)";
  try {
    last_cause.clear();
    H5::H5File f = guarded([&] { return H5::H5File(file.string(), H5F_ACC_RDONLY); });
    object = "the root attribute 't'";
    guarded([&] {
      H5::Attribute a = f.openAttribute("t");
      if (a.getSpace().getSimpleExtentNpoints() != 1)
        throw std::runtime_error(fmt::format(
            "checkpoint '{}': the root attribute 't' is not one value", file.string()));
      a.read(H5::PredType::NATIVE_DOUBLE, &c.t);
    });
    if (!std::isfinite(c.t))
      throw std::runtime_error(
          fmt::format("checkpoint '{}': its time t = {} is not finite", file.string(), c.t));
    object = "the case binding";
    out.binding.case_text = get_string(f, "case");
    out.binding.case_hash = get_string(f, "case_hash");
    bool time_checked = false;
    for (hsize_t k = 0; k < f.getNumObjs(); ++k) {
      const std::string name = f.getObjnameByIdx(k);
      object = fmt::format("dataset '{}'", name);
      H5::DataSet ds = guarded([&] { return f.openDataSet(name); });
      const hsize_t n = checked_extent(ds, file, name, file_bytes);
      if (n > 0 && !has_fletcher32(ds))
        throw std::runtime_error(fmt::format(
            "checkpoint '{}': dataset '{}' has no checksum (written by an older piezoflag?); "
            "it cannot be verified",
            file.string(), name));
      std::vector<double> v(n);
      if (n > 0) guarded([&] { ds.read(v.data(), H5::PredType::NATIVE_DOUBLE); });
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]))
          throw std::runtime_error(fmt::format(
              "checkpoint '{}': dataset '{}' holds {} at index {}: a run writes finite "
              "states only",
              file.string(), name, v[i], i));
      if (name == kTimeDataset) {
        if (n != 1 || !(v[0] == c.t))
          throw std::runtime_error(fmt::format(
              "checkpoint '{}' is damaged: its time attribute t = {} differs from the "
              "checksummed copy",
              file.string(), c.t));
        time_checked = true;
        continue;
      }
      std::string key = name;
      for (char& ch : key)
        if (ch == '.') ch = '/';
      c.arrays[key] = std::move(v);
    }
    if (!time_checked)
      throw std::runtime_error(fmt::format(
          "checkpoint '{}' has no checksummed time '_t' (written by an older piezoflag?); it "
          "cannot be verified",
          file.string()));
  } catch (const H5::Exception&) {
    fail(file, "cannot read " + object);
  }
  return out;
}

} // namespace

void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c,
                      const CaseBinding& binding) {
  H5::Exception::dontPrint();
  const std::filesystem::path tmp = file.string() + ".tmp";
  output::QuietHdf5Destructors quiet;
  std::string failure; // taken where the call failed, before unwinding clears the stack
  try {
    H5::H5File f(tmp.string(), H5F_ACC_TRUNC);
    const output::MuteHdf5OnUnwind mute(quiet);
    try {
    const hsize_t one = 1;
    H5::Attribute a = f.createAttribute("t", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &one));
    a.write(H5::PredType::NATIVE_DOUBLE, &c.t);
    if (!binding.case_text.empty()) {
      put_string(f, "case", binding.case_text);
      put_string(f, "case_hash", binding.case_hash);
    }
    write_provenance_attributes(f);
    write_array(f, kTimeDataset, {c.t});
    for (const auto& [key, values] : c.arrays)
      write_array(f, dataset_name(key), values);
    f.close();
    } catch (const H5::Exception& e) {
      failure = output::hdf5_failure(e.getDetailMsg());
      throw;
    }
  } catch (const H5::Exception& e) {
    if (failure.empty()) failure = output::hdf5_failure(e.getDetailMsg());
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(fmt::format("cannot write checkpoint '{}': {}", tmp.string(), failure));
  }
  // The previous checkpoint is replaced only by one that reads back whole: a write that
  // the disk lost or cut short leaves the last good one in place.
  try {
    read_checked(tmp);
  } catch (const std::runtime_error& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(
        fmt::format("checkpoint '{}' not replaced: the new one does not read back: {}",
                    file.string(), e.what()));
  }
  std::filesystem::rename(tmp, file);
}

BoundCheckpoint read_bound_checkpoint(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file))
    throw std::runtime_error(fmt::format("no checkpoint '{}': the run wrote none (set "
                                         "coupling.checkpoint_dt > 0)",
                                         file.string()));
  return read_checked(file);
}

Checkpoint read_checkpoint(const std::filesystem::path& file) {
  return read_bound_checkpoint(file).checkpoint;
}

} // namespace piezoflag
