#include "output/checkpoint_h5.hpp"

#include <H5Cpp.h>
#include <fmt/format.h>

#include <stdexcept>

#include "util/provenance.hpp"

namespace piezoflag {

namespace {
/// Dataset names may not contain '/' groups we did not create: flatten them.
std::string dataset_name(const std::string& key) {
  std::string s = key;
  for (char& c : s)
    if (c == '/') c = '.';
  return s;
}
/// The provenance (util/provenance.hpp) as root string attributes, as in fields.h5.
void write_provenance_attributes(H5::H5File& f) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  auto put = [&](const std::string& name, const std::string& value) {
    f.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, value);
  };
  const nlohmann::json pv = provenance();
  for (const auto& [key, value] : pv.items())
    put("provenance_" + key, value.is_string() ? value.get<std::string>() : value.dump());
  put("provenance", pv.dump());
}
} // namespace

void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  try {
    H5::H5File f(tmp.string(), H5F_ACC_TRUNC);
    const hsize_t one = 1;
    H5::Attribute a = f.createAttribute("t", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &one));
    a.write(H5::PredType::NATIVE_DOUBLE, &c.t);
    write_provenance_attributes(f);
    for (const auto& [key, values] : c.arrays) {
      const hsize_t n = values.size();
      H5::DataSet ds = f.createDataSet(dataset_name(key), H5::PredType::NATIVE_DOUBLE,
                                       H5::DataSpace(1, &n));
      if (n > 0) ds.write(values.data(), H5::PredType::NATIVE_DOUBLE);
    }
    f.close();
  } catch (const H5::Exception& e) {
    throw std::runtime_error(
        fmt::format("cannot write checkpoint '{}': {}", tmp.string(), e.getDetailMsg()));
  }
  std::filesystem::rename(tmp, file);
}

Checkpoint read_checkpoint(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file))
    throw std::runtime_error(fmt::format("no checkpoint '{}': the run wrote none (set "
                                         "coupling.checkpoint_dt > 0)",
                                         file.string()));
  Checkpoint c;
  try {
    H5::H5File f(file.string(), H5F_ACC_RDONLY);
    f.openAttribute("t").read(H5::PredType::NATIVE_DOUBLE, &c.t);
    for (hsize_t k = 0; k < f.getNumObjs(); ++k) {
      const std::string name = f.getObjnameByIdx(k);
      H5::DataSet ds = f.openDataSet(name);
      hsize_t n = 0;
      ds.getSpace().getSimpleExtentDims(&n);
      std::vector<double> v(n);
      if (n > 0) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
      std::string key = name;
      for (char& ch : key)
        if (ch == '.') ch = '/';
      c.arrays[key] = std::move(v);
    }
  } catch (const H5::Exception& e) {
    throw std::runtime_error(
        fmt::format("cannot read checkpoint '{}': {}", file.string(), e.getDetailMsg()));
  }
  return c;
}

} // namespace piezoflag
